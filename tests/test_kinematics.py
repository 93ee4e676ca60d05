"""The numeric core against closed forms (the lecture), finite differences and identities."""

import numpy as np
import pytest
from conftest import BUILTINS, fd_jacobian, load, random_q

from jaccli.chain import Chain, Joint
from jaccli.kinematics import fk, jacobian, link_frames
from jaccli.robotfile import compile_document
from jaccli.transforms import dh_modified, dh_standard, translation

RNG = np.random.default_rng(20261214)


def two_link_closed_form(q1, q2, L1=1.0, L2=1.0):
    """The lecture's 2-link RR Jacobian, all six rows."""
    s1, c1, s12, c12 = np.sin(q1), np.cos(q1), np.sin(q1 + q2), np.cos(q1 + q2)
    return np.array([
        [-L1 * s1 - L2 * s12, -L2 * s12],
        [L1 * c1 + L2 * c12, L2 * c12],
        [0, 0], [0, 0], [0, 0],
        [1, 1],
    ])


@pytest.mark.parametrize("q", [(0.0, 0.0), (np.pi / 6, np.pi / 4), (-2.0, 1.3), (3.0, -3.1), (1.0, np.pi)])
def test_two_link_matches_lecture(q):
    chain = load("planar-2r")
    assert np.allclose(jacobian(chain, q), two_link_closed_form(*q), atol=1e-14)
    T = fk(chain, q)
    assert np.allclose(T[:2, 3], [np.cos(q[0]) + np.cos(sum(q)), np.sin(q[0]) + np.sin(sum(q))], atol=1e-14)


def test_two_link_parameters_override():
    chain = load("planar-2r", {"L1": "2", "L2": "0.5"})
    q = (0.3, -1.1)
    assert np.allclose(jacobian(chain, q), two_link_closed_form(*q, L1=2.0, L2=0.5), atol=1e-14)


@pytest.mark.parametrize("seed", range(5))
def test_scara_matches_lecture(seed):
    """Spong's SCARA Jacobian: rows vx vy from the planar arm, vz = -d3', wz = q1'+q2'-q4'."""
    chain = load("scara")
    a1, a2 = 0.425, 0.375
    rng = np.random.default_rng(seed)
    q = random_q(chain, rng)
    q1, q2 = q[0], q[1]
    s1, c1, s12, c12 = np.sin(q1), np.cos(q1), np.sin(q1 + q2), np.cos(q1 + q2)
    expected = np.array([
        [-a1 * s1 - a2 * s12, -a2 * s12, 0, 0],
        [a1 * c1 + a2 * c12, a2 * c12, 0, 0],
        [0, 0, -1, 0],
        [0, 0, 0, 0],
        [0, 0, 0, 0],
        [1, 1, 0, -1],
    ])
    assert np.allclose(jacobian(chain, q), expected, atol=1e-14)
    T = fk(chain, q)
    assert np.allclose(T[:3, 3], [a1 * c1 + a2 * c12, a1 * s1 + a2 * s12, -q[2] - 0.1], atol=1e-14)


@pytest.mark.parametrize("name", BUILTINS)
def test_jacobian_matches_finite_differences(name):
    chain = load(name)
    for _ in range(10):
        q = random_q(chain, RNG)
        J = jacobian(chain, q)
        J_fd = fd_jacobian(lambda x: fk(chain, x), q)
        assert np.allclose(J, J_fd, atol=1e-7), np.abs(J - J_fd).max()


@pytest.mark.parametrize("name", BUILTINS)
def test_tool_frame_is_rotated_base_frame(name):
    chain = load(name)
    Q = random_q(chain, RNG, N=20)
    Jb, Jt, T = jacobian(chain, Q, "base"), jacobian(chain, Q, "tool"), fk(chain, Q)
    Rt = np.swapaxes(T[:, :3, :3], -1, -2)
    assert np.allclose(Jt[:, :3], Rt @ Jb[:, :3], atol=1e-13)
    assert np.allclose(Jt[:, 3:], Rt @ Jb[:, 3:], atol=1e-13)


@pytest.mark.parametrize("name", BUILTINS)
def test_batch_equals_single(name):
    chain = load(name)
    Q = random_q(chain, RNG, N=7)
    Jb, Tb = jacobian(chain, Q), fk(chain, Q)
    assert Jb.shape == (7, 6, chain.dof) and Tb.shape == (7, 4, 4)
    for k in range(7):
        assert np.array_equal(jacobian(chain, Q[k]), Jb[k])
        assert np.array_equal(fk(chain, Q[k]), Tb[k])


@pytest.mark.parametrize("name", BUILTINS)
def test_fk_is_product_of_dh_matrices(name):
    """fk against the DH matrices multiplied out directly (transforms.dh_*), not the chain."""
    chain = load(name)
    q = random_q(chain, RNG)
    T = chain.base.copy()
    frames = []
    for row, v in zip(chain.table, q):
        rev = row["type"] == "revolute"
        theta = v + row["offset"] if rev else row["theta"]
        d = row["d"] if rev else v + row["offset"]
        A = (dh_standard if chain.convention == "standard" else dh_modified)(theta, d, row["a"], row["alpha"])
        T = T @ A
        frames.append(T)
    assert np.allclose(link_frames(chain, q), frames, atol=1e-13)
    assert np.allclose(fk(chain, q), T @ chain.tool, atol=1e-13)


def test_standard_and_modified_tables_of_one_arm_agree():
    """Puma 560 in Craig's modified DH (his Fig. 3.21 form) equals the standard table."""
    std = load("puma560")
    a2, a3, d3, d4, d1 = 0.4318, 0.0203, 0.15005, 0.4318, 0.67183
    mod = compile_document({
        "convention": "modified", "angle_unit": "deg",
        "joints": [
            {"d": d1}, {"alpha": 90}, {"a": a2, "d": d3},
            {"a": a3, "alpha": -90, "d": d4}, {"alpha": 90}, {"alpha": -90},
        ],
    }, "puma-modified")
    for _ in range(20):
        q = random_q(std, RNG)
        assert np.allclose(fk(std, q), fk(mod, q), atol=1e-13)
        assert np.allclose(jacobian(std, q), jacobian(mod, q), atol=1e-13)


def test_base_and_tool_transforms_compose():
    doc = {"convention": "standard", "joints": [{"a": 1.0}, {"a": 0.5, "type": "prismatic", "theta": 0.3}],
           "base": {"xyz": [0.1, 0.2, 0.3], "rpy": [0.1, -0.2, 0.3]},
           "tool": {"xyz": [0, 0, 0.2], "rpy": [0.5, 0, 0]}}
    chain = compile_document(doc, "t")
    bare = compile_document({k: v for k, v in doc.items() if k not in ("base", "tool")}, "t")
    q = np.array([0.4, 0.7])
    assert np.allclose(fk(chain, q), chain.base @ fk(bare, q) @ chain.tool, atol=1e-14)
    J_fd = fd_jacobian(lambda x: fk(chain, x), q)
    assert np.allclose(jacobian(chain, q), J_fd, atol=1e-7)


def test_base_and_tool_rpy_are_urdf_fixed_axis_angles():
    """``rpy: [r, p, y]`` is URDF's fixed-axis roll, pitch, yaw: R = Rz(y) Ry(p) Rx(r),
    scipy's extrinsic "xyz"; angles in the file's unit."""
    Rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    rng = np.random.default_rng(31)
    for _ in range(10):
        xyz, rpy_base, rpy_tool = rng.uniform(-1, 1, 3), rng.uniform(-np.pi, np.pi, 3), rng.uniform(-np.pi, np.pi, 3)
        for unit, scale in (("rad", 1.0), ("deg", 180 / np.pi)):
            chain = compile_document({"convention": "standard", "angle_unit": unit, "joints": [{"a": 1.0}],
                                      "base": {"xyz": xyz.tolist(), "rpy": (scale * rpy_base).tolist()},
                                      "tool": {"rpy": (scale * rpy_tool).tolist()}}, "t")
            assert np.allclose(chain.base[:3, :3], Rotation.from_euler("xyz", rpy_base).as_matrix(), atol=1e-14)
            assert np.allclose(chain.base[:3, 3], xyz, atol=0) and np.allclose(chain.tool[:3, 3], 0, atol=0)
            assert np.allclose(chain.tool[:3, :3], Rotation.from_euler("xyz", rpy_tool).as_matrix(), atol=1e-14)


def test_mimic_column_adds_into_source():
    """θ2 = 2 q1 + 0.1: the Jacobian is J_full @ dθ/dq."""
    pre = np.eye(4)
    post = translation([1.0, 0.0, 0.0])
    z = np.array([0.0, 0.0, 1.0])
    j1 = Joint("a", "revolute", z, pre, post, 0)
    j2 = Joint("b", "revolute", z, pre, post, 0, multiplier=2.0, offset=0.1, mimic="a")
    j3 = Joint("c", "prismatic", np.array([1.0, 0, 0]), pre, post, 1)
    chain = Chain("mimic", (j1, j2, j3))
    assert chain.variables == ["a", "c"]
    q = np.array([0.3, 0.2])
    J_fd = fd_jacobian(lambda x: fk(chain, x), q)
    assert np.allclose(jacobian(chain, q), J_fd, atol=1e-7)


def _mimic_chain():
    pre, post, z = np.eye(4), translation([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])
    return Chain("mimic", (Joint("a", "revolute", z, pre, post, 0),
                           Joint("b", "revolute", z, pre, post, 0, multiplier=2.0, offset=0.1, mimic="a"),
                           Joint("c", "prismatic", np.array([1.0, 0, 0]), pre, post, 1)))


@pytest.mark.parametrize("name", BUILTINS + ["mimic"])
def test_pose_and_jacobian_of_short_batches(name):
    """The configuration-last pass of the IK solver: T as fk, J as finite differences of fk,
    for every built-in arm (prismatic joints included) and a chain with a mimic joint."""
    from jaccli.kinematics import pose_and_jacobian

    chain = _mimic_chain() if name == "mimic" else load(name)
    Q = np.array([random_q(chain, RNG) for _ in range(6)])
    T, J = pose_and_jacobian(chain, Q.T)
    assert T.shape == (3, 4, 6) and J.shape == (6, chain.dof, 6)
    assert np.allclose(T.transpose(2, 0, 1), fk(chain, Q)[:, :3], atol=1e-13)
    for k, q in enumerate(Q):
        J_fd = fd_jacobian(lambda x: fk(chain, x), q)
        assert np.allclose(J[..., k], J_fd, atol=1e-7), np.abs(J[..., k] - J_fd).max()
