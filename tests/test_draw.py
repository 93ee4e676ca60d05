"""jaccli draw: the drawing's data against an independent product of the chain's pieces
and against the SVD of J_v, and the pictures it writes.

The oracle for points and axes multiplies the chain's constant transforms and joint
motions one by one (Rodrigues' formula for a rotation about the joint's own axis), so it
shares nothing with kinematics.forward, which turns every axis onto z at compile time.
"""

import math

import numpy as np
import pytest

from conftest import BUILTINS, load, random_q
from jaccli import drawing

URDFS = [("tests/data/urdf/panda.urdf", "panda_hand_tcp"), ("tests/data/urdf/ur5.urdf", "tool0")]


def _rot(axis, theta):
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    M = np.eye(4)
    M[:3, :3] = np.eye(3) + math.sin(theta) * K + (1 - math.cos(theta)) * K @ K
    return M


def naive(chain, q):
    """(frames (m, 4, 4), axis origins (m, 3), axis directions (m, 3), T): the chain's product
    base · ∏ pre_i M_i(θ_i) post_i · tool, one factor at a time."""
    T = chain.base.copy()
    frames, origins, directions = [], [], []
    for j in chain.joints:
        T = T @ j.pre
        axis = np.asarray(j.axis, float) / np.linalg.norm(j.axis)
        origins.append(T[:3, 3].copy())
        directions.append(T[:3, :3] @ axis)
        theta = j.multiplier * q[j.source] + j.offset
        if j.type == "prismatic":
            M = np.eye(4)
            M[:3, 3] = theta * axis
        else:
            M = _rot(axis, theta)
        T = T @ M @ j.post
        frames.append(T.copy())
    return np.array(frames), np.array(origins), np.array(directions), T @ chain.tool


def chains():
    out = [(name, load(name)) for name in BUILTINS]
    out += [(f"{path}:{tip}", load(path, tip=tip)) for path, tip in URDFS]
    return out


CHAINS = chains()


@pytest.mark.parametrize("name,chain", CHAINS, ids=[n for n, _ in CHAINS])
def test_points_axes_and_frames_equal_the_chain_product(name, chain):
    rng = np.random.default_rng(19)
    Q = random_q(chain, rng, 8)
    sk = drawing.skeleton(chain, Q, frames=True)
    m = len(chain.joints)
    assert sk.points.shape == (8, m + 2, 3) and sk.frames.shape == (8, m + 2, 4, 4)
    for i, q in enumerate(Q):
        F, o, z, T = naive(chain, q)
        np.testing.assert_allclose(sk.points[i, 0], chain.base[:3, 3], atol=1e-12)
        np.testing.assert_allclose(sk.points[i, 1:-1], F[:, :3, 3], atol=1e-12)
        np.testing.assert_allclose(sk.points[i, -1], T[:3, 3], atol=1e-12)
        np.testing.assert_allclose(sk.axis_origin[i], o, atol=1e-12)
        np.testing.assert_allclose(sk.axis_direction[i], z, atol=1e-12)
        np.testing.assert_allclose(sk.frames[i, 0], chain.base, atol=1e-12)
        np.testing.assert_allclose(sk.frames[i, 1:-1], F, atol=1e-12)
        np.testing.assert_allclose(sk.frames[i, -1], T, atol=1e-12)
    assert sk.frame_names[0].endswith("0") or "(" in sk.frame_names[0]
    assert sk.frame_names[-1] == "tool" and len(sk.frame_names) == m + 2


@pytest.mark.parametrize("name", ["planar-2r", "puma560", "stanford", "scara", "ur5"])
def test_standard_dh_axis_i_is_z_of_dh_frame_i_minus_1(name):
    """The lecture's Jacobian column i uses z_{i-1} at O_{i-1}: the drawing's axis of joint
    i is the z column and origin of DH frame i-1, and is labelled z{i-1}."""
    chain = load(name)
    assert chain.convention == "standard"
    q = random_q(chain, np.random.default_rng(1))
    F, _, _, _ = naive(chain, q)
    F = np.concatenate([chain.base[None], F])
    sk = drawing.skeleton(chain, q, frames=True)
    for i in range(len(chain.joints)):
        np.testing.assert_allclose(sk.axis_origin[0, i], F[i, :3, 3], atol=1e-12)
        np.testing.assert_allclose(sk.axis_direction[0, i], F[i, :3, 2], atol=1e-12)
    assert sk.axis_labels == [f"z{i}" for i in range(len(chain.joints))]
    assert sk.frame_names[1:-1] == [f"DH frame {i}" for i in range(1, len(chain.joints) + 1)]


def test_modified_dh_axis_i_is_z_of_frame_i():
    chain = load("panda")
    q = random_q(chain, np.random.default_rng(2))
    F, _, _, _ = naive(chain, q)
    sk = drawing.skeleton(chain, q, frames=True)
    np.testing.assert_allclose(sk.axis_direction[0], F[:, :3, 2], atol=1e-12)
    np.testing.assert_allclose(sk.axis_origin[0], F[:, :3, 3], atol=1e-12)
    assert sk.axis_labels[0] == "z1" and sk.frame_names[1] == "frame 1"


def test_urdf_frames_are_named_by_link():
    chain = load(*URDFS[0][:1], tip=URDFS[0][1])
    sk = drawing.skeleton(chain, np.zeros(chain.dof), frames=True)
    assert sk.frame_names[0] == "frame 0 (panda_link0)"
    assert sk.frame_names[1] == "frame 1 (panda_link1)"


@pytest.mark.parametrize("name,chain", CHAINS, ids=[n for n, _ in CHAINS])
def test_axes_give_the_jacobian_columns(name, chain):
    """[z × (p − o); z] (revolute) or [z; 0] (prismatic) from the drawn axes is J (mimic-free
    chains: one column per joint)."""
    from jaccli.kinematics import jacobian

    if chain.dof != len(chain.joints):
        pytest.skip("mimic joints add into their source's column")
    Q = random_q(chain, np.random.default_rng(3), 5)
    sk = drawing.skeleton(chain, Q)
    J = jacobian(chain, Q)
    for i in range(len(Q)):
        p = sk.points[i, -1]
        for k, t in enumerate(sk.types):
            z, o = sk.axis_direction[i, k], sk.axis_origin[i, k]
            col = np.concatenate([z, np.zeros(3)]) if t == "prismatic" else np.concatenate([np.cross(z, p - o), z])
            np.testing.assert_allclose(J[i, :, k], col, atol=1e-12)


def _fd_jv(chain, q, rows, h=1e-6):
    """J_v rows by central differences of the naive chain product (not kinematics.jacobian)."""
    cols = []
    for k in range(len(q)):
        dq = np.zeros(len(q))
        dq[k] = h
        cols.append((naive(chain, q + dq)[3][:3, 3] - naive(chain, q - dq)[3][:3, 3]) / (2 * h))
    return np.array(cols).T[rows]


@pytest.mark.parametrize("name,chain", CHAINS, ids=[n for n, _ in CHAINS])
@pytest.mark.parametrize("kind", drawing.KINDS)
def test_ellipsoid_semi_axes_are_the_svd_of_jv(name, chain, kind):
    """Σ a_i a_iᵀ over the semi-axes is J_v J_vᵀ (velocity) or its inverse (force), a test that
    does not depend on the signs or order the SVD picks; lengths are the singular values."""
    rng = np.random.default_rng(4)
    Q = random_q(chain, rng, 4)
    rows = [0, 1] if name.startswith("planar") else [0, 1, 2]
    ell = drawing.ellipsoid(chain, Q, kind, rows)
    for i, q in enumerate(Q):
        Jv = _fd_jv(chain, q, rows)
        A, lengths = ell.semi_axes(i)
        sigma = np.linalg.svd(Jv, compute_uv=False)
        assert ell.rank[i] == len(rows) and not ell.lost[i].size
        assert not A[:, [r for r in range(3) if r not in rows]].any()
        A = A[:, rows]
        G = Jv @ Jv.T
        np.testing.assert_allclose(A.T @ A, G if kind == "velocity" else np.linalg.inv(G),
                                   rtol=1e-6, atol=1e-7 * max(1.0, np.abs(np.linalg.inv(G)).max()))
        expect = sigma if kind == "velocity" else 1 / sigma[::-1]
        np.testing.assert_allclose(lengths, expect, rtol=1e-6)
        assert np.all(np.diff(lengths) <= 0)  # longest first
        np.testing.assert_allclose(np.linalg.norm(A, axis=1), lengths, rtol=1e-12)
        np.testing.assert_allclose(ell.center[i], naive(chain, q)[3][:3, 3], atol=1e-12)


def test_stretched_two_link_velocity_ellipse_is_a_segment_along_the_normal():
    """q = (30°, 0): J_v = [[-2s, -s], [2c, c]] (s, c of 30°) has rank 1: the tool moves only
    along the arm's normal n = (-s, c), at σ = √5 per unit |q̇|, and cannot move along the
    arm, (c, s) = 0.866·vx + 0.5·vy."""
    chain = load("planar-2r")
    s, c = math.sin(math.radians(30)), math.cos(math.radians(30))
    ell = drawing.ellipsoid(chain, [math.radians(30), 0.0], "velocity", rows=[0, 1])
    A, lengths = ell.semi_axes(0)
    assert ell.rank[0] == 1 and A.shape == (1, 3)
    np.testing.assert_allclose(lengths, [math.sqrt(5)], rtol=1e-12)
    np.testing.assert_allclose(abs(A[0] @ [-s, c, 0]), math.sqrt(5), rtol=1e-12)
    np.testing.assert_allclose(ell.lost[0], [[c, s, 0]], atol=1e-12)
    assert ell.lost_names[0] == ["0.866·vx + 0.5·vy"]
    d = ell.as_dict(0)
    assert d["degenerate"] and d["lost_directions"][0]["name"] == "0.866·vx + 0.5·vy"
    force = drawing.ellipsoid(chain, [math.radians(30), 0.0], "force", rows=[0, 1])
    A, lengths = force.semi_axes(0)
    np.testing.assert_allclose(lengths, [1 / math.sqrt(5)], rtol=1e-12)  # the finite one
    np.testing.assert_allclose(force.lost[0], [[c, s, 0]], atol=1e-12)  # unbounded along the arm


def test_planar_arm_with_three_rows_loses_vz():
    ell = drawing.ellipsoid(load("planar-2r"), [0.3, 0.7], "velocity")
    assert ell.rank[0] == 2 and ell.lost_names[0] == ["vz"]
    np.testing.assert_allclose(ell.lost[0], [[0, 0, 1]], atol=1e-12)


def test_ellipsoid_rejects_angular_rows():
    with pytest.raises(ValueError):
        drawing.ellipsoid(load("planar-2r"), [0, 1], rows=[0, 5])


@pytest.mark.parametrize("name,planar", [("planar-2r", True), ("planar-3r", True), ("scara", False),
                                         ("puma560", False)])
def test_planar_arms_are_recognised(name, planar):
    chain = load(name)
    sk = drawing.skeleton(chain, random_q(chain, np.random.default_rng(5), 3))
    assert drawing.is_planar(chain, sk) is planar
