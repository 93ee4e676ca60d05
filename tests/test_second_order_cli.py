"""The second order on the command line: ``jacobian --dot/--hessian``, ``velocity
--qddot`` and ``singularities``' manipulability gradient.

Oracles: the library functions of jaccli.second_order (which tests/test_second_order.py
proves), central differences of the command's own first-order output (``jacobian
--json`` at nearby configurations) and Pinocchio on the DH built-ins.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import check_schema, load, random_q, run_json

from jaccli.second_order import hessian, jacobian_dot

RNG = np.random.default_rng(25)
H = 1e-6


def csv(values) -> str:
    return ",".join(repr(float(v)) for v in values)


def cli_J(run, robot, q, frame="base"):
    return np.array(run_json(run, "jacobian", robot, "-q", csv(q), "--frame", frame)["J"])


# ---------------------------------------------------------------- jacobian --dot / --hessian


@pytest.mark.parametrize("robot", ["puma560", "scara", "stanford", "ur5"])
@pytest.mark.parametrize("frame", ["base", "tool"])
def test_jdot_and_hessian_json_are_the_library_and_the_derivatives_of_jacobian(run, robot, frame):
    chain = load(robot)
    q, qd = random_q(chain, RNG), RNG.normal(size=chain.dof)
    data = run_json(run, "jacobian", robot, "-q", csv(q), "--qdot", csv(qd), "--dot", "--hessian", "--frame", frame)
    check_schema("jacobian", data)
    Jd, Hq = np.array(data["Jdot"]), np.array(data["H"])
    assert Jd.shape == (6, chain.dof) and Hq.shape == (chain.dof, 6, chain.dof)
    assert np.array_equal(Jd, jacobian_dot(chain, q, qd, frame))
    assert np.array_equal(Hq, hessian(chain, q, frame))
    assert data["qdot"] == qd.tolist() and data["frame"] == frame
    # J̇ is the derivative of the J the command prints, along q + t q̇
    fd = (cli_J(run, robot, q + H * qd, frame) - cli_J(run, robot, q - H * qd, frame)) / (2 * H)
    assert np.allclose(Jd, fd, rtol=0, atol=1e-7 * max(1.0, np.abs(Jd).max()))
    k = int(RNG.integers(chain.dof))  # and H[k] its derivative along q_k
    e = np.eye(chain.dof)[k]
    fd = (cli_J(run, robot, q + H * e, frame) - cli_J(run, robot, q - H * e, frame)) / (2 * H)
    assert np.allclose(Hq[k], fd, rtol=0, atol=1e-7)


def test_jdot_against_pinocchio(run):
    from test_oracles import _pin_model

    chain = load("puma560")
    pin, model, fid = _pin_model(chain)
    pdata = model.createData()
    for _ in range(3):
        q, qd = random_q(chain, RNG), RNG.normal(size=6)
        pin.computeJointJacobiansTimeVariation(model, pdata, q, qd)
        pin.updateFramePlacements(model, pdata)
        for frame, ref in (("base", pin.LOCAL_WORLD_ALIGNED), ("tool", pin.LOCAL)):
            data = run_json(run, "jacobian", "puma560", "-q", csv(q), "--qdot", csv(qd), "--dot", "--frame", frame)
            want = pin.getFrameJacobianTimeVariation(model, pdata, fid, ref)
            assert np.allclose(data["Jdot"], want, rtol=0, atol=1e-9 * max(1.0, np.abs(want).max()))


def test_the_lecture_arm_jdot_in_closed_form(run):
    """Planar 2R (L1 = L2 = 1): J̇ rows vx, vy = d/dt [[-s1 - s12, -s12], [c1 + c12, c12]]."""
    q1, q2, qd1, qd2 = 0.3, 1.1, 0.7, -1.9
    data = run_json(run, "jacobian", "planar-2r", "-q", f"{q1},{q2}", "--qdot", f"{qd1},{qd2}", "--dot")
    s1, c1, s12, c12, w12 = np.sin(q1), np.cos(q1), np.sin(q1 + q2), np.cos(q1 + q2), qd1 + qd2
    want = [[-c1 * qd1 - c12 * w12, -c12 * w12], [-s1 * qd1 - s12 * w12, -s12 * w12]]
    assert np.allclose(np.array(data["Jdot"])[:2], want, rtol=0, atol=1e-14)
    assert np.abs(np.array(data["Jdot"])[2:]).max() == 0


def test_jdot_table_csv_and_hessian_blocks(run):
    res = run("jacobian", "planar-2r", "-q", "30,45", "--deg", "--qdot", "1,0.5", "--dot")
    assert res.exit_code == 0 and res.stdout.splitlines()[1].startswith("Jdot = dJ/dt (base frame")
    res = run("jacobian", "planar-2r", "-q", "30,45", "--deg", "--hessian")
    assert res.exit_code == 0
    assert [line for line in res.stdout.splitlines() if line.startswith("∂J/∂")] == [
        "∂J/∂q1 (base frame; H[1] of the Hessian)", "∂J/∂q2 (base frame; H[2] of the Hessian)"]
    res = run("jacobian", "planar-2r", "-q", "30,45", "--deg", "--hessian", "--format", "csv")
    values = [float(v) for line in res.stdout.split() for v in line.split(",")]
    assert np.array_equal(values, hessian(load("planar-2r"), np.radians([30, 45])).ravel())


def test_jdot_batch_lines_hold_q_then_qdot(run, tmp_path):
    chain = load("ur5")
    Q, Qd = random_q(chain, RNG, 7), RNG.normal(size=(7, 6))
    lines = [csv(np.r_[q, qd]) for q, qd in zip(Q, Qd)]
    lines[3] = json.dumps({"qdot": Qd[3].tolist(), "q": Q[3].tolist()})
    path = tmp_path / "q_qdot.txt"
    path.write_text("\n".join(lines) + "\n")
    res = run("jacobian", "ur5", "--batch", path, "--dot", "--frame", "tool")
    assert res.exit_code == 0, res.stderr
    docs = [json.loads(line) for line in res.stdout.splitlines()]
    assert [d["q"] for d in docs] == Q.tolist() and [d["qdot"] for d in docs] == Qd.tolist()
    for d, q, qd in zip(docs, Q, Qd):
        assert np.array_equal(d["Jdot"], jacobian_dot(chain, q, qd, "tool"))
    # bad lines: stop at the first (the lines before it written), or skip with --keep-going
    path.write_text("\n".join(lines[:2] + [csv(Q[2])] + lines[3:]) + "\n")
    res = run("jacobian", "ur5", "--batch", path, "--dot")
    assert res.exit_code == 2 and len(res.stdout.splitlines()) == 2
    assert res.stderr.strip() == "Error: line 3: expected 12 values (q, qdot: 6 each), got 6"
    res = run("jacobian", "ur5", "--batch", path, "--dot", "--keep-going")
    assert res.exit_code == 1 and len(res.stdout.splitlines()) == 6
    assert "line 3" in res.stderr and "(skipped)" in res.stderr
    # --qdot with --batch: the same rates for every line, which holds q only
    path.write_text("".join(csv(q) + "\n" for q in Q))
    res = run("jacobian", "ur5", "--batch", path, "--dot", "--qdot", csv(Qd[0]), "--format", "csv")
    assert res.exit_code == 0, res.stderr
    rows = np.array([[float(v) for v in line.split(",")] for line in res.stdout.splitlines()[1:]])
    assert np.array_equal(rows[:, 6:], jacobian_dot(chain, Q, Qd[0]).reshape(7, 36))


@pytest.mark.parametrize("args, message", [
    (["--dot"], "Error: give --qdot RATES"),
    (["--qdot", "1,2"], "Error: --qdot goes with --dot"),
    (["--qdot", "1,2,3", "--dot"], "Error: --qdot: expected 2 values"),
    (["--qdot", "1,x", "--dot"], "Error: --qdot: value 2 (q2)"),
    (["--dot", "--qdot", "1,2", "--analytic", "zyz"], "Error: --dot is for the geometric Jacobian"),
    (["--hessian", "--analytic", "rpy"], "Error: --hessian is for the geometric Jacobian"),
])
def test_jdot_bad_input(run, args, message):
    res = run("jacobian", "planar-2r", "-q", "30,45", "--deg", *args)
    assert res.exit_code == 2 and res.stderr.startswith(message) and len(res.stderr.splitlines()) == 1, res.stderr
