"""Null-space motion of redundant arms (jaccli.nullspace, velocity --null-space): the task
is kept, the objective rises, a direct numpy implementation agrees, the gradients are
those of H, and on arms without redundancy nothing changes."""

import numpy as np
import pytest

from conftest import check_schema, load, random_q, run_json
from jaccli import nullspace as ns
from jaccli import velocity as vel

# (robot, rows, objectives it has): redundant for those rows
REDUNDANT = [("panda", list(range(6)), ns.OBJECTIVES),
             ("planar-3r", [0, 1], ("manipulability", "posture")),
             ("ur5", [0, 1, 2], ("manipulability", "posture")),
             ("ur5", [0, 1, 2, 3, 4], ("manipulability", "posture"))]
CASES = [(robot, rows, obj) for robot, rows, objs in REDUNDANT for obj in objs]


def regular_configurations(chain, rows, rng, N=12):
    """Random configurations (within the limits where there are some) whose J_s is well
    conditioned (κ < 1e3), so that relative tolerances mean something."""
    Q = random_q(chain, rng, 4 * N)
    for k, j in enumerate(chain.variable_joints):
        if j.limits:
            Q[:, k] = rng.uniform(*j.limits, size=len(Q))
    Js = vel.jacobian_at(chain, Q)[:, rows]
    keep = vel.condition(vel.singular_values(Js)) < 1e3
    return Q[keep][:N], Js[keep][:N]


def H_direct(name, chain, Q, rows):
    """H written out here, from the formulas (manipulability: √det(J_s J_sᵀ) by det)."""
    Q = np.atleast_2d(Q)
    if name == "manipulability":
        Js = vel.jacobian_at(chain, Q)[:, rows]
        return np.sqrt(np.linalg.det(Js @ np.swapaxes(Js, 1, 2)))
    if name == "limits":
        lim = np.array([j.limits for j in chain.variable_joints])
        mid, width = lim.mean(axis=1), lim[:, 1] - lim[:, 0]
        return -np.sum(((Q - mid) / width) ** 2, axis=1) / (2 * chain.dof)
    rest = ns.default_rest(chain)
    return -0.5 * np.sum((Q - rest) ** 2, axis=1)


def fd_gradient(f, Q, h=1e-6):
    G = np.empty_like(Q)
    for k in range(Q.shape[1]):
        e = np.zeros(Q.shape[1])
        e[k] = h
        G[:, k] = (f(Q + e) - f(Q - e)) / (2 * h)
    return G


@pytest.mark.parametrize("robot, rows, name", CASES)
def test_task_is_kept_to_1e_12(robot, rows, name):
    chain = load(robot)
    rng = np.random.default_rng(26)
    Q, Js = regular_configurations(chain, rows, rng)
    xi = rng.normal(size=(len(Q), len(rows)))
    r = ns.null_space_rates(chain, Q, xi, rows, name, gain=2.0)
    assert np.abs(r.qdot_null).max() > 1e-6  # there is a null-space term to keep out of the task
    err = np.linalg.norm(np.einsum("nij,nj->ni", Js, r.qdot) - xi, axis=1)
    assert np.all(err <= 1e-12 * np.linalg.norm(xi, axis=1)), err.max()
    assert np.allclose(r.qdot, r.qdot_task + r.qdot_null, rtol=0, atol=1e-15)


@pytest.mark.parametrize("robot, rows, name", CASES)
def test_matches_a_direct_pinv_implementation(robot, rows, name):
    chain = load(robot)
    rng = np.random.default_rng(7)
    Q, Js = regular_configurations(chain, rows, rng, N=6)
    xi = rng.normal(size=len(rows))
    k = 0.7
    r = ns.null_space_rates(chain, Q, xi, rows, name, gain=k)
    _, g = ns.objective(name, chain, Q, rows)
    for i in range(len(Q)):
        P = np.linalg.pinv(Js[i])
        expect = P @ xi + (np.eye(chain.dof) - P @ Js[i]) @ (k * g[i])
        assert np.allclose(r.qdot[i], expect, rtol=0, atol=1e-10 * max(1, np.abs(expect).max()))
        assert r.rate[i] == pytest.approx(g[i] @ expect, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("robot, rows, name", CASES[:5])
def test_damped_inverse_in_both_terms(robot, rows, name):
    """q̇ = J^# ξ + (I − J^# J) k ∇H with J^# = Jᵀ (J Jᵀ + λ² I)⁻¹, written out; the task
    is then disturbed by exactly λ² (J Jᵀ + λ² I)⁻¹ J k ∇H."""
    chain = load(robot)
    rng = np.random.default_rng(3)
    Q, Js = regular_configurations(chain, rows, rng, N=5)
    xi, k, lam = rng.normal(size=len(rows)), 1.5, 0.1
    r = ns.null_space_rates(chain, Q, xi, rows, name, gain=k, damping=lam)
    _, g = ns.objective(name, chain, Q, rows)
    m = len(rows)
    for i in range(len(Q)):
        J = Js[i]
        A = J @ J.T + lam**2 * np.eye(m)
        Jd = J.T @ np.linalg.inv(A)
        assert np.allclose(r.qdot_task[i], Jd @ xi, atol=1e-10)
        assert np.allclose(r.qdot_null[i], (np.eye(chain.dof) - Jd @ J) @ (k * g[i]), atol=1e-10)
        assert np.allclose(J @ r.qdot_null[i], lam**2 * np.linalg.solve(A, J @ (k * g[i])), atol=1e-10)


@pytest.mark.parametrize("robot, rows, name", CASES)
def test_objective_rises(robot, rows, name):
    """With ξ = 0, Ḣ = k |P ∇H|² > 0; with a twist, a small step along q̇ ends higher
    than one along the minimum-norm rates (by about ε k |P ∇H|²), H evaluated directly."""
    chain = load(robot)
    rng = np.random.default_rng(11)
    Q, _ = regular_configurations(chain, rows, rng, N=8)
    k = 1.0
    still = ns.null_space_rates(chain, Q, np.zeros(len(rows)), rows, name, gain=k)
    _, g = ns.objective(name, chain, Q, rows)
    Pg = still.qdot_null / k
    has = np.linalg.norm(Pg, axis=1) > 1e-6 * np.linalg.norm(g, axis=1)
    assert has.sum() >= len(Q) // 2
    assert np.all(still.rate[has] > 0)
    assert np.allclose(still.rate, k * np.sum(Pg * Pg, axis=1), rtol=1e-9, atol=1e-15)
    xi = rng.normal(size=len(rows))
    r = ns.null_space_rates(chain, Q, xi, rows, name, gain=k)
    eps = 1e-4
    gain_H = H_direct(name, chain, Q + eps * r.qdot, rows) - H_direct(name, chain, Q + eps * r.qdot_task, rows)
    expect = eps * k * np.sum(Pg * Pg, axis=1)
    assert np.all(gain_H[has] > 0)
    assert np.allclose(gain_H[has], expect[has], rtol=0.05)


@pytest.mark.parametrize("name", ["limits", "posture", "manipulability"])
def test_gradients_are_those_of_H(name):
    chain = load("panda")
    rows = list(range(6))
    Q, _ = regular_configurations(chain, rows, np.random.default_rng(5), N=6)
    H, g = ns.objective(name, chain, Q, rows)
    assert np.allclose(H, H_direct(name, chain, Q, rows), rtol=1e-10, atol=1e-14)
    fd = fd_gradient(lambda X: H_direct(name, chain, X, rows), Q)
    assert np.allclose(g, fd, rtol=1e-6, atol=1e-8)


def test_limits_leave_out_joints_without_limits():
    """A chain with one unlimited joint: its term and gradient entry are 0; n stays the
    number of joint variables (Siciliano eq. 3.57 with that term dropped)."""
    import dataclasses

    panda = load("panda")
    joints = list(panda.joints)
    joints[2] = dataclasses.replace(joints[2], limits=None)
    chain = dataclasses.replace(panda, joints=tuple(joints))
    q = np.array([0.3, -0.2, 2.0, -1.5, 0.1, 1.8, 0.4])
    H, g = ns.limits_objective(chain, q)
    lim = np.array([j.limits or (np.nan, np.nan) for j in chain.variable_joints])
    mid, width = lim.mean(axis=1), lim[:, 1] - lim[:, 0]
    d = (q - mid) / width
    d[2] = 0.0
    assert H[0] == pytest.approx(-np.sum(d**2) / 14, rel=1e-14)
    assert g[0, 2] == 0.0
    assert np.allclose(g[0], -d / (7 * np.where(np.isnan(width), 1, width)), rtol=1e-14)
    assert ns.default_rest(chain)[2] == 0.0 and ns.default_rest(chain)[0] == pytest.approx(mid[0])
    with pytest.raises(ns.NoLimits):
        ns.limits_objective(load("planar-3r"), [0, 0, 0])


@pytest.mark.parametrize("robot, rows", [("planar-2r", [0, 1]), ("puma560", list(range(6))),
                                         ("ur5", list(range(6))), ("planar-3r", [0, 1, 5])])
@pytest.mark.parametrize("name", ["manipulability", "posture"])
def test_no_redundancy_gives_the_plain_rates(robot, rows, name):
    chain = load(robot)
    rng = np.random.default_rng(2)
    Q, _ = regular_configurations(chain, rows, rng, N=6)
    xi = rng.normal(size=len(rows))
    r = ns.null_space_rates(chain, Q, xi, rows, name, gain=3.0)
    plain = vel.joint_rates(chain, Q, xi, rows)
    assert np.array_equal(r.qdot, plain.qdot)
    assert np.array_equal(r.qdot_null, np.zeros_like(Q))
    assert np.all(r.null_dim == 0)
    assert list(r.rates.method) == list(plain.method)


# ---------------------------------------------------------------- the command


def test_worked_planar_3r_example(run):
    """docs/velocity.md's example by hand: at q = (0, 90°, 90°) the links are (1, 0),
    (0, 1), (−1, 0), J_v = [[−1, −1, 0], [0, −1, −1]], J J^T = [[2, 1], [1, 2]], the null
    space is n = (1, −1, 1)/√3; J⁺ (0, 1) = (1, −1, −2)/3; with q_rest = (0, 90°, 0),
    ∇H = q_rest − q = (0, 0, −π/2) and (I − J⁺J) ∇H = n (n · ∇H) = (−π/6, π/6, −π/6)."""
    data = run_json(run, "velocity", "planar-3r", "-q", "0,90,90", "--deg", "--twist", "0,1", "--rows", "vx,vy",
                    "--null-space", "posture", "--rest", "0,90,0")
    check_schema("velocity", data)
    pi = np.pi
    assert np.allclose(data["qdot_task"], [1 / 3, -1 / 3, -2 / 3], atol=1e-14)
    assert np.allclose(data["qdot_null"], [-pi / 6, pi / 6, -pi / 6], atol=1e-14)
    assert np.allclose(data["qdot"], np.add(data["qdot_task"], data["qdot_null"]), atol=1e-15)
    assert data["objective"] == pytest.approx(-pi**2 / 8, rel=1e-14)
    assert data["objective_rate"] == pytest.approx(pi / 3 + pi**2 / 12, rel=1e-13)
    assert data["null_space_dimension"] == 1 and data["null_space"] == "posture" and data["gain"] == 1.0
    assert data["rest"] == pytest.approx([0, pi / 2, 0])
    doubled = run_json(run, "velocity", "planar-3r", "-q", "0,90,90", "--deg", "--twist", "0,1", "--rows", "vx,vy",
                       "--null-space", "posture", "--rest", "0,90,0", "--gain", "2")
    assert np.allclose(doubled["qdot_null"], [-pi / 3, pi / 3, -pi / 3], atol=1e-14)


def test_command_defaults_and_no_redundancy(run):
    data = run_json(run, "velocity", "panda", "-q", "0,-0.5,0,-2,0,1.5,0.8", "--twist", "0.1,0,0,0,0,0",
                    "--null-space", "limits")
    check_schema("velocity", data)
    assert data["null_space_dimension"] == 1 and data["objective_rate"] > 0
    plain = run_json(run, "velocity", "planar-2r", "-q", "30,45", "--deg", "--twist", "-1,0", "--rows", "vx,vy")
    res = run("velocity", "planar-2r", "-q", "30,45", "--deg", "--twist", "-1,0", "--rows", "vx,vy",
              "--null-space", "manipulability")
    assert res.exit_code == 0 and "no null space" in res.stdout
    data = run_json(run, "velocity", "planar-2r", "-q", "30,45", "--deg", "--twist", "-1,0", "--rows", "vx,vy",
                    "--null-space", "manipulability")
    check_schema("velocity", data)
    assert data["qdot"] == plain["qdot"] and data["qdot_null"] == [0.0, 0.0] and data["null_space_dimension"] == 0


@pytest.mark.parametrize("args, message", [
    (["--twist", "0,1", "--rows", "vx,vy", "--gain", "2"], "--gain goes with --null-space"),
    (["--twist", "0,1", "--rows", "vx,vy", "--rest", "0,0,0"], "--rest goes with --null-space"),
    (["--twist", "0,1", "--rows", "vx,vy", "--null-space", "manipulability", "--rest", "0,0,0"],
     "--rest is the rest posture"),
    (["--twist", "0,1", "--rows", "vx,vy", "--null-space", "limits"], "no joint of Planar 3R has limits"),
    (["--qdot", "1,0,0", "--null-space", "posture"], "--null-space is for the inverse"),
    (["--twist", "0,1", "--rows", "vx,vy", "--null-space", "manipulability", "--point", "0,0,0.1"],
     "does not combine with --point"),
    (["--twist", "0,1", "--rows", "vx,vy", "--null-space", "posture", "--rest", "0,0"], "--rest: got 2 values"),
    (["--twist", "0,1", "--rows", "vx,vy", "--null-space", "posture", "--gain", "0"], "--gain"),
])
def test_bad_options(run, args, message):
    res = run("velocity", "planar-3r", "-q", "0,90,90", "--deg", *args)
    assert res.exit_code == 2
    assert message in res.stderr and "Traceback" not in res.stderr


# ---------------------------------------------------------------- path


def test_path_with_null_space_stays_on_the_line_with_the_velocity_rates():
    chain = load("panda")
    q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    rows = [0, 1, 2]
    xdot = np.array([0.3, 0.0, 0.0])
    P = ns.null_space_path(chain, q0, xdot, rows, 1.0, 20, "posture", gain=2.0)
    assert P.stopped is None and P.error.max() <= vel.LINE_TOL
    assert np.allclose(P.p, P.p[0] + np.outer(P.t, xdot), atol=1e-10)
    r = ns.null_space_rates(chain, P.q, xdot, rows, "posture", gain=2.0)
    assert np.allclose(P.qdot, r.qdot, rtol=0, atol=1e-12)
    assert np.allclose(P.objective, H_direct("posture", chain, P.q, rows), rtol=1e-13)
    plain = vel.resolved_rate_path(chain, q0, xdot, rows, 1.0, 20)
    assert P.objective[-1] > H_direct("posture", chain, plain.q[-1:], rows)[0]


def test_manipulability_keeps_panda_lines_further_from_singularities():
    """A seeded family of Panda lines (random start within the limits, 0.3 m in a random
    direction, position rows): of those the arm can follow to the end and that come closer
    to a singularity than their start, every one has a higher minimum σ_min along the way
    with --null-space manipulability (gain 10) than without."""
    chain = load("panda")
    rng = np.random.default_rng(2026)
    lim = np.array([j.limits for j in chain.variable_joints])
    rows, compared = [0, 1, 2], []
    for _ in range(12):
        q0 = rng.uniform(lim[:, 0], lim[:, 1])
        d = rng.normal(size=3)
        xdot = 0.3 * d / np.linalg.norm(d)
        plain = vel.resolved_rate_path(chain, q0, xdot, rows, 1.0, 40)
        if plain.stopped or np.argmin(plain.sigma_min) == 0:
            continue
        M = ns.null_space_path(chain, q0, xdot, rows, 1.0, 40, "manipulability", gain=10.0)
        assert M.stopped is None and M.error.max() <= vel.LINE_TOL
        compared.append((plain.sigma_min.min(), M.sigma_min.min()))
    assert len(compared) >= 4
    for without, with_ in compared:
        assert with_ > without


def test_path_command_null_space(run):
    args = ["path", "panda", "-q", "0,-0.3,0,-2.2,0,2,0.8", "--velocity", "0.3,0,0", "--task", "position",
            "--duration", "1", "--steps", "10"]
    data = run_json(run, *args, "--null-space", "limits")
    check_schema("path", data)
    assert data["null_space"] == "limits" and data["gain"] == 1.0
    chain = load("panda")
    Q = np.array([s["q"] for s in data["steps"]])
    assert np.allclose([s["objective"] for s in data["steps"]], H_direct("limits", chain, Q, [0, 1, 2]), rtol=1e-13)
    res = run(*args, "--null-space", "manipulability", "--gain", "10")
    assert res.exit_code == 0 and "null space: manipulability, gain k = 10" in res.stdout
    res = run(*args, "--rest", "0,0,0,0,0,0,0")
    assert res.exit_code == 2 and "--rest goes with --null-space" in res.stderr



def test_path_compare(run, tmp_path):
    args = ["path", "panda", "-q", "0,-0.3,0,-2.2,0,2,0.8", "--velocity", "0.3,0,0", "--task", "position",
            "--duration", "1", "--steps", "10"]
    png = tmp_path / "compare.png"
    data = run_json(run, *args, "--null-space", "manipulability", "--gain", "10", "--compare", "--plot", png)
    check_schema("path", data)
    plain = vel.resolved_rate_path(load("panda"), [0, -0.3, 0, -2.2, 0, 2, 0.8], [0.3, 0, 0], [0, 1, 2], 1.0, 10)
    assert data["compare"] == {"min_sigma_min": pytest.approx(plain.sigma_min.min(), rel=1e-12), "stopped": None}
    assert min(s["sigma_min"] for s in data["steps"]) > data["compare"]["min_sigma_min"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    res = run(*args, "--compare")
    assert res.exit_code == 2 and "--compare goes with --null-space" in res.stderr


def test_path_documented_null_space_line_keeps_clear_of_the_singularity(run):
    """docs/path.md's Panda line (the command of examples/pictures/path-null-space.png, as
    JSON): the plain path passes near the shoulder singularity (smallest sigma_min 0.0184),
    with --null-space manipulability it stays clear (0.129); both follow the whole line.
    The sigma_min are checked against numpy's SVD of J_v at the configurations reached."""
    import pathlib
    import shlex

    docs = (pathlib.Path(__file__).resolve().parents[1] / "docs/path.md").read_text()
    (line,) = [ln for ln in docs.splitlines() if ln.startswith("jaccli path ") and "path-null-space.png" in ln]
    argv = shlex.split(line.split("  #")[0].split(" --plot ")[0])[1:]
    data = run_json(run, *argv)
    assert data["stopped"] is None and data["compare"]["stopped"] is None
    assert data["steps"][-1]["t"] == pytest.approx(data["duration"]) and data["max_error"] < 1e-9
    chain = load("panda")
    Q = np.array([s["q"] for s in data["steps"]])
    sigma = np.linalg.svd(vel.jacobian_at(chain, Q)[:, :3], compute_uv=False)[:, -1]
    assert np.allclose(sigma, [s["sigma_min"] for s in data["steps"]], rtol=1e-9, atol=0)
    lim = np.array([j.limits for j in chain.variable_joints])
    assert np.all((Q >= lim[:, 0]) & (Q <= lim[:, 1]))
    plain = vel.resolved_rate_path(chain, data["q"], data["velocity"], [0, 1, 2], data["duration"], len(Q) - 1)
    plain_sigma = np.linalg.svd(vel.jacobian_at(chain, plain.q)[:, :3], compute_uv=False)[:, -1]
    assert plain.stopped is None and data["compare"]["min_sigma_min"] == pytest.approx(plain_sigma.min(), rel=1e-9)
    assert plain_sigma.min() < 0.025 and 0.2 < plain.t[np.argmin(plain_sigma)] < 1.3  # a dip, not an end
    assert sigma.min() > 0.1  # 0.129: about seven times the plain path's smallest value


# ---------------------------------------------------------------- ik --rest


def test_ik_rest_moves_along_the_family_to_a_nearer_member():
    """toward_rest: every result reproduces the target (fk within 1e-10), within the limits,
    nearer q_rest than the solution it started from, and there the posture gradient has no
    null-space part left (a local minimum on the family) unless a limit is reached."""
    from jaccli import ik
    from jaccli.kinematics import forward

    chain = load("panda")
    rng = np.random.default_rng(12)
    bounds = ik.Bounds(chain)
    Qt = bounds.random(6, rng, spread=0.8)
    Td = forward(chain, Qt).T
    plain = ik.solve(chain, Td)
    assert plain.success.all()
    rest = bounds.random(1, rng, spread=0.8)[0]
    moved = ns.toward_rest(chain, plain.q, Td, range(6), rest)
    res = ik.residual(forward(chain, moved).T, Td, range(6))
    assert np.all(res <= 1e-10) and bounds.inside(moved).all()
    before = np.linalg.norm(ik.joint_difference(rest, plain.q, bounds), axis=1)
    after = np.linalg.norm(ik.joint_difference(rest, moved, bounds), axis=1)
    assert np.all(after < before)
    inner = (moved > bounds.lo + 1e-3).all(axis=1) & (moved < bounds.hi - 1e-3).all(axis=1)
    step, _ = ns.null_term(vel.jacobian_at(chain, moved), ik.joint_difference(rest, moved, bounds))
    assert np.all(np.linalg.norm(step[inner], axis=1) < 1e-6)


def test_ik_command_rest(run):
    from jaccli import ik
    from jaccli.kinematics import forward

    chain = load("panda")
    target = ["--xyz", "0.5,0,0.4", "--rpy", "180,0,0", "--deg"]
    rest_deg = [20, -30, 10, -120, 10, 90, 45]
    rest = np.radians(rest_deg)
    plain = run_json(run, "ik", "panda", *target)
    data = run_json(run, "ik", "panda", *target, "--rest", ",".join(map(str, rest_deg)))
    check_schema("ik", data)
    assert data["rest"] == pytest.approx(rest)
    bounds = ik.Bounds(chain)
    q = np.array(data["solutions"])
    Td = np.array(data["target"])
    assert np.all(ik.residual(forward(chain, q).T, Td, range(6)) <= 1e-10) and bounds.inside(q).all()
    assert np.linalg.norm(q[0] - rest) < np.linalg.norm(np.array(plain["solutions"][0]) - rest)
    every = run_json(run, "ik", "panda", *target, "--rest", ",".join(map(str, rest_deg)), "--all")
    check_schema("ik", every)
    S = np.array(every["solutions"])
    d = np.linalg.norm(S - rest, axis=1)
    assert np.all(np.diff(d) >= 0) and np.all(ik.residual(forward(chain, S).T, Td, range(6)) <= 1e-10)
    assert every["families"] is True
    unchanged = run_json(run, "ik", "puma560", "--xyz", "0.5,0.2,0.3", "--rpy", "0,90,0", "--deg")
    with_rest = run_json(run, "ik", "puma560", "--xyz", "0.5,0.2,0.3", "--rpy", "0,90,0", "--deg", "-q",
                         ",".join(map(str, np.degrees(unchanged["solutions"][0]))), "--rest", "0,0,0,0,0,0")
    assert np.allclose(with_rest["solutions"][0], unchanged["solutions"][0], atol=1e-9)  # no family to move in


# ---------------------------------------------------------------- grade


def _self_check(run, tmp_path, questions, answers):
    import json

    path = tmp_path / "hw.json"
    path.write_text(json.dumps({"rtol": 1e-10, "atol": 1e-10, "questions": questions, "answers": answers}))
    return run("grade", path, "--json")


def test_grade_qdot_with_null_space(run, tmp_path):
    """The worked example as a question: q = (0, 90°, 90°), ξ = (0, 1) on vx,vy, posture with
    q_rest = (0, 90°, 0): q̇ = (1/3 − π/6, −1/3 + π/6, −2/3 − π/6); gain 2 doubles q̇_null."""
    import json

    pi = np.pi
    common = {"robot": "planar-3r", "quantity": "qdot", "q": [0, 90, 90], "unit": "deg", "twist": [0, 1],
              "rows": "vx,vy", "null_space": "posture", "rest": [0, 90, 0]}
    qs = [{"id": "k1", **common}, {"id": "k2", **common, "gain": 2}, {"id": "plain", **common}]
    del qs[2]["null_space"], qs[2]["rest"]
    task, null = np.array([1, -1, -2]) / 3, np.array([-pi, pi, -pi]) / 6
    answers = {"k1": (task + null).tolist(), "k2": (task + 2 * null).tolist(), "plain": task.tolist()}
    res = _self_check(run, tmp_path, qs, answers)
    assert res.exit_code == 0, res.stdout + res.stderr
    verdicts = {c["id"]: c["verdict"] for c in json.loads(res.stdout)["submissions"][0]["questions"]}
    assert verdicts == dict.fromkeys(answers, "correct")
    wrong = {"k1": task.tolist(), "k2": (task + null).tolist(), "plain": (task + null).tolist()}
    res = _self_check(run, tmp_path, qs, wrong)
    verdicts = {c["id"]: c["verdict"] for c in json.loads(res.stdout)["submissions"][0]["questions"]}
    assert res.exit_code == 1 and verdicts == dict.fromkeys(answers, "wrong")


@pytest.mark.parametrize("change, says", [
    ({"gain": 2}, "gain goes with null_space"),
    ({"null_space": "manipulability", "rest": [0, 0, 0]}, "rest is the rest posture"),
    ({"null_space": "posture", "gain": 0}, "gain must be a finite number > 0"),
    ({"null_space": "limits"}, "no joint of Planar 3R has limits"),
])
def test_grade_bad_null_space_questions(run, tmp_path, change, says):
    q = {"id": "a", "robot": "planar-3r", "quantity": "qdot", "q": [0, 1, 1], "twist": [0, 1], "rows": "vx,vy",
         **change}
    res = _self_check(run, tmp_path, [q], {"a": [0, 0, 0]})
    assert res.exit_code == 2 and says in res.stderr, res.stderr


def test_null_term_lies_in_the_null_motions_of_singularities(run):
    q = "0.3,-0.5,0.2,-2,0.1,1.6,0.7"
    s = run_json(run, "singularities", "panda", "-q", q)
    v = run_json(run, "velocity", "panda", "-q", q, "--twist", "0.1,0,0,0,0,0.2", "--null-space", "posture",
                 "--rest", "0,0,0,-1.5,0,1.5,0")
    N = np.array(s["null_motions"])
    assert v["null_space_dimension"] == len(N) == 1
    qn = np.array(v["qdot_null"])
    assert np.linalg.norm(qn) > 1e-3 and np.allclose(N.T @ (N @ qn), qn, atol=1e-12)
