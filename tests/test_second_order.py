"""Second-order kinematics (jaccli.second_order): J̇, the tool acceleration, the kinematic
Hessian and the gradients of manipulability and condition number.

Oracles: central differences of jaccli's own ``jacobian`` and ``fk`` (every built-in, both
DH conventions, prismatic joints, base and tool transforms, mimic joints on and off the
chain), Pinocchio (``getFrameJacobianTimeVariation``, ``getFrameClassicalAcceleration``,
``getFrameKinematicHessian``) on the DH built-ins and on URDFs of example-robot-data, the
lecture's 2-link arm in closed form, and the Robotics Toolbox when installed.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from conftest import BUILTINS, load, random_q, rtb_dh_robot

from jaccli.kinematics import fk, jacobian
from jaccli.robotfile import load_text
from jaccli.second_order import (condition_number_gradient, hessian, jacobian_dot, manipulability_gradient,
                                 tool_acceleration)
from jaccli.singular.measure import measures
from jaccli.transforms import unskew

RNG = np.random.default_rng(20261221)
H = 1e-6  # central-difference step: truncation ~1e-12 · |d³J|, rounding ~1e-10
FD_TOL = 1e-7
TOL = 1e-9  # against Pinocchio and the closed forms, relative to the largest entry

# Mimic joints: one following a joint on the chain (prismatic, times 0.01), one following
# it with a negative multiplier and an offset, and two following a joint off the chain
# with different multipliers (their columns and cross terms add into one variable).
MIMIC_YAML = """
convention: chain
base: {xyz: [0.1, -0.2, 0.3], rpy: [0.2, -0.4, 0.7]}
joints:
  - {name: shoulder, type: revolute, origin: {xyz: [0, 0, 0.3]}, axis: [0, 0, 1]}
  - {name: elbow, type: revolute, origin: {xyz: [0.5, 0, 0], rpy: [0.3, 0, 0]}, axis: [0, 1, 1]}
  - {name: slide, type: prismatic, origin: {xyz: [0.2, 0.1, 0]}, axis: [1, 0, 0], mimic: {joint: elbow, multiplier: 0.01}}
  - {name: wrist, type: revolute, origin: {xyz: [0.1, 0, 0.2]}, axis: [1, 0, 0], mimic: {joint: shoulder, multiplier: -1.5, offset: 0.2}}
  - {name: finger, type: revolute, origin: {xyz: [0.05, 0, 0]}, axis: [0, 1, 0], mimic: {joint: drive, multiplier: -1}}
  - {name: tip, type: revolute, origin: {xyz: [0.03, 0, 0]}, axis: [0, 0, -1], mimic: {joint: drive, multiplier: 0.5}}
off_chain:
  - {name: drive, type: revolute}
tool: {xyz: [0.02, 0.01, 0.05], rpy: [0.1, 0.2, 0.3]}
"""


def mimic_chain():
    return load_text(MIMIC_YAML, "mimic.yaml")


def _transform(rng):
    from jaccli.transforms import rot_axis

    T = np.eye(4)
    axis = rng.normal(size=3)
    T[:3, :3] = rot_axis(axis / np.linalg.norm(axis), rng.uniform(-math.pi, math.pi))
    T[:3, 3] = rng.uniform(-0.5, 0.5, 3)
    return T


def with_base_and_tool(chain, rng=RNG):
    """The same chain between a random base and a random tool transform."""
    return dataclasses.replace(chain, base=_transform(rng), tool=_transform(rng))


def cases():
    """(id, chain): every built-in (standard and modified DH, prismatic joints) plain and
    with a base and tool, and the mimic chain."""
    out = [(name, load(name)) for name in BUILTINS]
    out += [(name + "+base+tool", with_base_and_tool(load(name), np.random.default_rng(k)))
            for k, name in enumerate(BUILTINS)]
    out.append(("mimic-yaml", mimic_chain()))
    out.append(("panda-urdf-finger (mimic off the chain)", load("tests/data/urdf/panda.urdf", tip="panda_rightfinger")))
    return out


CASES = cases()
IDS = [c[0] for c in CASES]


def sample(chain, rng=RNG):
    q = random_q(chain, rng)
    return q, rng.uniform(-1.5, 1.5, chain.dof), rng.uniform(-2, 2, chain.dof)


def close(a, b, tol=TOL):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(1.0, float(np.abs(b).max()))
    return float(np.abs(a - b).max()) <= tol * scale


# ---------------------------------------------------------------- against jaccli's own J and fk


@pytest.mark.parametrize("frame", ["base", "tool"])
@pytest.mark.parametrize("label,chain", CASES, ids=IDS)
def test_hessian_and_jdot_are_the_derivatives_of_jacobian(label, chain, frame):
    for _ in range(3):
        q, qd, _ = sample(chain)
        Hq = hessian(chain, q, frame)
        assert Hq.shape == (chain.dof, 6, chain.dof)
        for k, e in enumerate(np.eye(chain.dof)):
            fd = (jacobian(chain, q + H * e, frame) - jacobian(chain, q - H * e, frame)) / (2 * H)
            assert close(Hq[k], fd, FD_TOL), (k, np.abs(Hq[k] - fd).max())
        Jd = jacobian_dot(chain, q, qd, frame)
        fd = (jacobian(chain, q + H * qd, frame) - jacobian(chain, q - H * qd, frame)) / (2 * H)
        assert close(Jd, fd, FD_TOL), np.abs(Jd - fd).max()
        assert close(Jd, np.einsum("krc,k->rc", Hq, qd), 1e-12)  # J̇ = Σ_k H[k] q̇_k


@pytest.mark.parametrize("label,chain", CASES, ids=IDS)
def test_tool_acceleration_is_the_second_derivative_of_fk(label, chain):
    """Along q(t) = q + q̇t + q̈t²/2: a = p̈ (second difference of fk's position), α = ω̇
    (difference of ω = J_ω q̇(t)), and the velocity's difference for both at once."""
    for _ in range(3):
        q, qd, qdd = sample(chain)

        def q_at(t):
            return q + qd * t + qdd * t * t / 2

        acc = tool_acceleration(chain, q, qd, qdd)
        h = 1e-4
        p = [fk(chain, q_at(t))[:3, 3] for t in (-h, 0.0, h)]
        assert close(acc[:3], (p[2] - 2 * p[1] + p[0]) / h**2, 1e-5)
        twist = [jacobian(chain, q_at(t)) @ (qd + qdd * t) for t in (-H, H)]
        assert close(acc, (twist[1] - twist[0]) / (2 * H), FD_TOL)
        # ω from fk's rotation (Ṙ Rᵀ = S(ω)), then its difference: α without J at all
        def omega(t, d=1e-5):
            return unskew((fk(chain, q_at(t + d))[:3, :3] - fk(chain, q_at(t - d))[:3, :3]) / (2 * d)
                          @ fk(chain, q_at(t))[:3, :3].T)
        h = 1e-3
        assert close(acc[3:], (omega(h) - omega(-h)) / (2 * h), 1e-5)


@pytest.mark.parametrize("label,chain", CASES, ids=IDS)
def test_point_acceleration(label, chain):
    """The acceleration of a tool-frame point is the second difference of its position."""
    q, qd, qdd = sample(chain)
    point = np.array([0.05, -0.1, 0.2])

    def position(t):
        T = fk(chain, q + qd * t + qdd * t * t / 2)
        return T[:3, :3] @ point + T[:3, 3]

    h = 1e-4
    a = tool_acceleration(chain, q, qd, qdd, point=point)
    assert close(a[:3], (position(h) - 2 * position(0) + position(-h)) / h**2, 1e-5)
    assert close(a[3:], tool_acceleration(chain, q, qd, qdd)[3:], 1e-14)
    R = fk(chain, q)[:3, :3]
    at = tool_acceleration(chain, q, qd, qdd, point=point, frame="tool")
    assert close(at, np.concatenate([R.T @ a[:3], R.T @ a[3:]]), 1e-13)


@pytest.mark.parametrize("label,chain", CASES, ids=IDS)
def test_batches_equal_one_at_a_time(label, chain):
    N = 5
    Q = random_q(chain, RNG, N)
    Qd, Qdd = RNG.uniform(-1, 1, (N, chain.dof)), RNG.uniform(-1, 1, (N, chain.dof))
    Jd, A, Hs = jacobian_dot(chain, Q, Qd, "tool"), tool_acceleration(chain, Q, Qd, Qdd), hessian(chain, Q)
    assert Jd.shape == (N, 6, chain.dof) and A.shape == (N, 6) and Hs.shape == (N, chain.dof, 6, chain.dof)
    for i in range(N):
        assert np.array_equal(Jd[i], jacobian_dot(chain, Q[i], Qd[i], "tool"))
        assert np.array_equal(A[i], tool_acceleration(chain, Q[i], Qd[i], Qdd[i]))
        assert np.array_equal(Hs[i], hessian(chain, Q[i]))
    # one rate vector for every configuration
    assert np.array_equal(jacobian_dot(chain, Q, Qd[0]), jacobian_dot(chain, Q, np.tile(Qd[0], (N, 1))))


def test_long_batches_cross_chunks():
    from jaccli.second_order import CHUNK

    chain = load("stanford")
    N = 2 * CHUNK + 7
    Q, Qd, Qdd = random_q(chain, RNG, N), RNG.uniform(-1, 1, (N, chain.dof)), RNG.uniform(-1, 1, (N, chain.dof))
    Jd, A, Hs = jacobian_dot(chain, Q, Qd, "tool"), tool_acceleration(chain, Q, Qd, Qdd), hessian(chain, Q)
    g = manipulability_gradient(chain, Q)
    for i in (0, CHUNK - 1, CHUNK, N - 1):
        assert np.array_equal(Jd[i], jacobian_dot(chain, Q[i], Qd[i], "tool"))
        assert np.array_equal(A[i], tool_acceleration(chain, Q[i], Qd[i], Qdd[i]))
        assert np.array_equal(Hs[i], hessian(chain, Q[i]))
        assert np.allclose(g[i], manipulability_gradient(chain, Q[i]), rtol=1e-12, atol=1e-15)


def test_bad_arguments():
    chain = load("planar-2r")
    with pytest.raises(ValueError, match="frame"):
        jacobian_dot(chain, [0, 0], [0, 0], frame="world")
    with pytest.raises(ValueError, match="qdot"):
        jacobian_dot(chain, [0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="qddot"):
        tool_acceleration(chain, [[0, 0]] * 3, [0, 0], [[0, 0]] * 2)


# ---------------------------------------------------------------- the gradients


def task_rows(chain):
    return {2: [0, 1], 3: [0, 1, 5], 4: [0, 1, 2, 5]}.get(chain.dof, list(range(6)))


@pytest.mark.parametrize("label,chain", CASES, ids=IDS)
def test_gradients_are_the_derivatives_of_the_measures(label, chain):
    rows = task_rows(chain)
    for _ in range(3):
        q = random_q(chain, RNG)
        m = measures(chain, q, rows)
        if m.singular[0]:
            continue
        E = np.eye(chain.dof)
        Qp, Qm = q + H * E, q - H * E
        mp, mm = measures(chain, Qp, rows), measures(chain, Qm, rows)
        fd_w = (mp.manipulability - mm.manipulability) / (2 * H)
        fd_k = (mp.condition_number - mm.condition_number) / (2 * H)
        g = manipulability_gradient(chain, q, rows)
        assert close(g, fd_w, FD_TOL), (g, fd_w)
        gk = condition_number_gradient(chain, q, rows)
        assert close(gk, fd_k, 1e-6 * max(1.0, m.condition_number[0])), (gk, fd_k)
        # the formula of the docstring: w · tr((J Jᵀ)⁻¹ J H[k]ᵀ)
        if len(rows) <= chain.dof:
            J = jacobian(chain, q)[rows]
            Hs = hessian(chain, q)[:, rows]
            w = m.manipulability[0]
            A = np.linalg.inv(J @ J.T)
            assert close(g, [w * np.trace(A @ J @ Hk.T) for Hk in Hs], 1e-8)


def test_gradients_with_more_rows_than_joints_and_at_singularities():
    chain = load("planar-2r")
    assert np.array_equal(manipulability_gradient(chain, [0.3, 0.4]), [0.0, 0.0])  # w ≡ 0 on six rows
    assert np.isnan(manipulability_gradient(chain, [0.3, 0.0], "vx,vy")).all()  # stretched: |sin q2| has a kink
    assert np.isnan(condition_number_gradient(chain, [0.3, 0.0], "vx,vy")).all()
    Q = np.array([[0.3, 0.0], [0.3, 1.0]])
    g = manipulability_gradient(chain, Q, ["vx", "vy"])
    assert np.isnan(g[0]).all() and np.isfinite(g[1]).all()
    assert np.array_equal(condition_number_gradient(chain, [0.3, 1.0], [0]), [0.0, 0.0])  # κ ≡ 1 on one row


# ---------------------------------------------------------------- the lecture's 2-link arm


def test_lecture_two_link_closed_forms():
    """J = [[−L1 s1 − L2 s12, −L2 s12], [L1 c1 + L2 c12, L2 c12], 0, 0, 0, [1, 1]]; its rate
    J̇ = [[−L1 c1 q̇1 − L2 c12 (q̇1 + q̇2), −L2 c12 (q̇1 + q̇2)],
         [−L1 s1 q̇1 − L2 s12 (q̇1 + q̇2), −L2 s12 (q̇1 + q̇2)], 0, …]; w = L1 L2 |sin q2|."""
    L1, L2 = 0.7, 0.4
    chain = load("planar-2r", {"L1": str(L1), "L2": str(L2)})
    for _ in range(10):
        q1, q2 = RNG.uniform(-3, 3, 2)
        qd1, qd2 = RNG.uniform(-2, 2, 2)
        qdd1, qdd2 = RNG.uniform(-2, 2, 2)
        s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
        Jd = np.zeros((6, 2))
        Jd[0] = [-L1 * c1 * qd1 - L2 * c12 * (qd1 + qd2), -L2 * c12 * (qd1 + qd2)]
        Jd[1] = [-L1 * s1 * qd1 - L2 * s12 * (qd1 + qd2), -L2 * s12 * (qd1 + qd2)]
        assert close(jacobian_dot(chain, [q1, q2], [qd1, qd2]), Jd)
        Hq = np.zeros((2, 6, 2))
        Hq[0, 0] = [-L1 * c1 - L2 * c12, -L2 * c12]
        Hq[0, 1] = [-L1 * s1 - L2 * s12, -L2 * s12]
        Hq[1, 0] = [-L2 * c12, -L2 * c12]
        Hq[1, 1] = [-L2 * s12, -L2 * s12]
        assert close(hessian(chain, [q1, q2]), Hq)
        # x = L1 c1 + L2 c12, y = L1 s1 + L2 s12 differentiated twice
        w12, a12 = qd1 + qd2, qdd1 + qdd2
        ax = -L1 * (c1 * qd1**2 + s1 * qdd1) - L2 * (c12 * w12**2 + s12 * a12)
        ay = -L1 * (s1 * qd1**2 - c1 * qdd1) - L2 * (s12 * w12**2 - c12 * a12)
        assert close(tool_acceleration(chain, [q1, q2], [qd1, qd2], [qdd1, qdd2]), [ax, ay, 0, 0, 0, a12])
        dw = [0.0, L1 * L2 * math.cos(q2) * math.copysign(1.0, math.sin(q2))]
        assert close(manipulability_gradient(chain, [q1, q2], "vx,vy"), dw)
        # κ of [[−L1 s1 − L2 s12, …]]: the J_v of the lecture, independent of q1
        assert abs(condition_number_gradient(chain, [q1, q2], "vx,vy")[0]) < 1e-9


# ---------------------------------------------------------------- Pinocchio


def _pin_hessian(pin, model, data, fid, rf):
    """The frame's kinematic Hessian as H[k, r, c] = ∂J[r, c]/∂q_k. Pinocchio's Python
    binding returns its column-major (6, nv, nv) tensor's memory read in C order."""
    Hp = pin.getFrameKinematicHessian(model, data, fid, rf)
    nv = model.nv
    return np.ascontiguousarray(Hp).ravel().reshape((6, nv, nv), order="F").transpose(2, 0, 1)


def _pin_compare(pin, model, data, fid, chain, q, qd, qdd, pq, pv, cols, R_base=None, mimic=False):
    """Every second-order quantity of ``chain`` at (q, q̇, q̈) against Pinocchio's; ``pq``,
    ``pv`` map jaccli's values to Pinocchio's q and v, ``cols`` its columns; ``R_base``
    rotates Pinocchio's world axes into the chain's base axes; ``mimic``: the model has
    mimic joints (see below; Pinocchio has no kinematic Hessian for those)."""
    def base_axes(X):
        if R_base is None:
            return X
        return np.concatenate([np.tensordot(R_base.T, X[:3], 1), np.tensordot(R_base.T, X[3:], 1)])

    pin.computeJointJacobiansTimeVariation(model, data, pq(q), pv(qd))
    pin.updateFramePlacements(model, data)
    for frame, rf in (("base", pin.LOCAL_WORLD_ALIGNED), ("tool", pin.LOCAL)):
        Jd = pin.getFrameJacobianTimeVariation(model, data, fid, rf)[:, cols]
        if mimic:
            # Pinocchio 4.1's J̇ in a model with mimic joints is not the derivative of its
            # own J (0.95 off in the Panda finger's LOCAL column, up to 1.5 on PR2's arm in
            # LOCAL_WORLD_ALIGNED; its J is right, tests/test_urdf_corpus.py): compare with
            # the central difference of that J instead
            def J_pin(x):
                pin.computeJointJacobians(model, data, pq(x))
                pin.updateFramePlacements(model, data)
                return pin.getFrameJacobian(model, data, fid, rf)[:, cols]

            fd = (J_pin(q + H * qd) - J_pin(q - H * qd)) / (2 * H)
            assert close(jacobian_dot(chain, q, qd, frame), base_axes(fd) if frame == "base" else fd, FD_TOL)
            continue
        assert close(jacobian_dot(chain, q, qd, frame), base_axes(Jd) if frame == "base" else Jd), frame
    pin.forwardKinematics(model, data, pq(q), pv(qd), pv(qdd))
    pin.updateFramePlacements(model, data)
    for frame, rf in (("base", pin.LOCAL_WORLD_ALIGNED), ("tool", pin.LOCAL)):
        a = pin.getFrameClassicalAcceleration(model, data, fid, rf).vector
        assert close(tool_acceleration(chain, q, qd, qdd, frame=frame), base_axes(a) if frame == "base" else a)
    if mimic:
        return
    pin.computeJointJacobians(model, data, pq(q))
    pin.computeJointKinematicHessians(model, data, pq(q))
    pin.updateFramePlacements(model, data)
    for frame, rf in (("base", pin.LOCAL_WORLD_ALIGNED), ("tool", pin.LOCAL)):
        Hp = _pin_hessian(pin, model, data, fid, rf)[np.ix_(cols, range(6), cols)]
        if frame == "base":
            Hp = base_axes(Hp.transpose(1, 0, 2)).transpose(1, 0, 2)
        assert close(hessian(chain, q, frame), Hp), frame


@pytest.mark.parametrize("name", BUILTINS)
@pytest.mark.parametrize("placed", [False, True], ids=["plain", "base+tool"])
def test_dh_builtins_against_pinocchio(name, placed):
    from test_oracles import _pin_model

    chain = load(name)
    if placed:
        chain = with_base_and_tool(chain, np.random.default_rng(len(name)))
    pin, model, fid = _pin_model(chain)
    data = model.createData()
    offsets = np.array([r["offset"] for r in chain.table])
    cols = list(range(chain.dof))
    for _ in range(10):
        q, qd, qdd = sample(chain)
        _pin_compare(pin, model, data, fid, chain, q, qd, qdd, lambda x: x + offsets, lambda x: x, cols)


URDFS = ["panda_description/urdf/panda.urdf", "ur_description/urdf/ur5_robot.urdf",
         "talos_data/robots/talos_left_arm.urdf", "tiago_description/robots/tiago.urdf",
         "double_pendulum_description/urdf/double_pendulum_continuous.urdf", "kinova_description/robots/kinova.urdf",
         "pr2_description/urdf/pr2.urdf"]


def _corpus_paths():
    from corpus import name, urdf_paths

    return {name(p): p for p in urdf_paths()}


@pytest.mark.parametrize("key", URDFS)
def test_urdfs_against_pinocchio(key):
    """Up to three chains per file (tests/corpus.py: the longest, one with mimic joints, one
    from a base below the root), Pinocchio's own model of the file (``mimic=True``), joints
    above the chain's base held still. For a model with mimic joints H is checked as
    J̇ = Σ H[k] q̇_k (see :func:`_pin_compare` for J̇ there)."""
    from corpus import chains
    from test_urdf_corpus import Oracle

    path = _corpus_paths().get(key)
    if path is None:
        pytest.skip(f"{key} is not in this example-robot-data")
    oracle = Oracle(path)
    if not oracle.folded:
        pytest.skip("Pinocchio cannot fold this file's mimic joints")
    pin, model, data = oracle.pin, oracle.model, oracle.data
    has_mimic = any(jm.shortname().startswith("JointModelMimic") for jm in model.joints)
    rng = np.random.default_rng(len(key))
    for base, tip in chains(path):
        chain = load(str(path), base=base, tip=tip)
        cols = [model.joints[model.getJointId(n)].idx_v for n in chain.variables]
        fixed = rng.uniform(-1, 1, 64)  # the joints above the base: held at a configuration

        def pq(x):
            values = {name: fixed[k % 64] for k, name in enumerate(model.names)}
            values.update(zip(chain.variables, x))
            return oracle.q(values)

        def pv(x):
            v = np.zeros(model.nv)
            v[cols] = x
            return v

        for _ in range(3):
            q = rng.uniform(-1.2, 1.2, chain.dof)
            for k, j in enumerate(chain.variable_joints):
                if j.limits:
                    q[k] = rng.uniform(*j.limits)
            qd, qdd = rng.uniform(-1.5, 1.5, chain.dof), rng.uniform(-2, 2, chain.dof)
            pin.framesForwardKinematics(model, data, pq(q))
            R_base = data.oMf[oracle.frame(base)].rotation.copy()
            fid = oracle.frame(tip)
            _pin_compare(pin, model, data, fid, chain, q, qd, qdd, pq, pv, cols, R_base, mimic=has_mimic)
            assert close(np.einsum("krc,k->rc", hessian(chain, q), qd), jacobian_dot(chain, q, qd), 1e-12)


# ---------------------------------------------------------------- the Robotics Toolbox (optional)


@pytest.mark.parametrize("name", BUILTINS)
def test_against_robotics_toolbox(name):
    rtb = pytest.importorskip("roboticstoolbox")
    chain = load(name)
    robot = rtb_dh_robot(rtb, chain)
    for _ in range(10):
        q, qd, _ = sample(chain)
        assert close(jacobian_dot(chain, q, qd), robot.jacob0_dot(q, qd))
        assert close(hessian(chain, q), robot.hessian0(q))  # (n, 6, n), H[k] = ∂J/∂q_k
        for axes, rows in (("all", range(6)), ("trans", range(3))):
            if len(rows) <= chain.dof and not measures(chain, q, rows).singular[0]:
                assert close(manipulability_gradient(chain, q, rows), np.ravel(robot.jacobm(q, axes=axes)))
