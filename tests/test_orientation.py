"""fk --orientation (rpy, quaternion, Z-Y-Z, axis-angle) against scipy's Rotation, and
jacobian --analytic rpy against finite differences of the angles."""

import json

import numpy as np
import pytest
from conftest import check_schema, load, random_q, run_json

from jaccli.kinematics import fk, jacobian
from jaccli.orientation import (matrix_to_axis_angle, matrix_to_quaternion, matrix_to_rpy, rpy_rate_matrix,
                                rpy_rate_matrix_inverse)
from jaccli.transforms import rpy_matrix

Rotation = pytest.importorskip("scipy.spatial.transform").Rotation


def random_rotations(N, seed=0):
    R = Rotation.random(N, random_state=seed).as_matrix()
    # special cases: identity, half turns about each axis and a diagonal, gimbal lock
    special = [np.eye(3), np.diag([1.0, -1, -1]), np.diag([-1.0, 1, -1]), np.diag([-1.0, -1, 1]),
               Rotation.from_rotvec(np.pi * np.array([1, 1, 0]) / np.sqrt(2)).as_matrix(),
               Rotation.from_euler("xyz", [0.3, np.pi / 2, -0.4]).as_matrix(),
               Rotation.from_euler("xyz", [0.3, -np.pi / 2, -0.4]).as_matrix()]
    return np.concatenate([R, np.array(special)])


def test_rpy_matches_scipy_extrinsic_xyz_and_reproduces_R():
    R = random_rotations(500)
    rpy, singular = matrix_to_rpy(R)
    assert np.allclose(rpy_matrix(rpy), R, atol=1e-12)
    assert singular.sum() == 2 and (np.abs(rpy[singular, 0]) == 0).all()  # gimbal lock: roll = 0
    regular = ~singular
    ref = Rotation.from_matrix(R[regular]).as_euler("xyz")  # lowercase: fixed axes, roll first
    assert np.allclose(rpy[regular], ref, atol=1e-9)
    assert (np.abs(rpy[:, 1]) <= np.pi / 2).all() and (rpy[:, [0, 2]] > -np.pi).all()


def test_quaternion_and_axis_angle_match_scipy():
    """(w, x, y, z), scalar first, against scipy's as_quat (x, y, z, w) reordered and
    sign-normalised to w >= 0."""
    R = random_rotations(500, seed=1)
    q = matrix_to_quaternion(R)
    ref = Rotation.from_matrix(R).as_quat()[:, [3, 0, 1, 2]]  # scipy: (x, y, z, w)
    ref = np.where((ref[:, 0] < 0)[:, None], -ref, ref)
    close = np.isclose(np.abs(q[:, 0]), 0, atol=1e-12)  # w = 0: q and -q both have w = 0
    assert close.sum() == 4 and (~close).sum() == len(R) - 4  # the half turns
    assert np.allclose(q[~close], ref[~close], atol=1e-12)
    assert np.allclose(np.abs(q[close]), np.abs(ref[close]), atol=1e-12)
    assert np.allclose(Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix(), R, atol=1e-12)
    assert (q[:, 0] >= 0).all() and np.allclose(np.linalg.norm(q, axis=1), 1)
    axis, angle = matrix_to_axis_angle(R)
    assert np.allclose(Rotation.from_rotvec(axis * angle[:, None]).as_matrix(), R, atol=1e-12)
    assert np.allclose(angle, np.linalg.norm(Rotation.from_matrix(R).as_rotvec(), axis=1), atol=1e-12)
    assert ((angle >= 0) & (angle <= np.pi)).all()
    axis0, angle0 = matrix_to_axis_angle(np.eye(3))
    assert angle0 == 0 and list(axis0) == [0, 0, 1]


def test_rpy_rate_matrix_maps_angle_rates_to_omega():
    """E(r, p, y) [r' p' y'] = w, with w from the finite-difference derivative of R."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        a, da, h = rng.uniform(-1.4, 1.4, 3), rng.normal(size=3), 1e-6
        dR = (rpy_matrix(a + h * da) - rpy_matrix(a - h * da)) / (2 * h)
        S = dR @ rpy_matrix(a).T
        w = np.array([S[2, 1], S[0, 2], S[1, 0]])
        assert np.allclose(rpy_rate_matrix(a) @ da, w, atol=1e-8)
        assert np.allclose(rpy_rate_matrix_inverse(a) @ rpy_rate_matrix(a), np.eye(3), atol=1e-12)
        assert np.isclose(np.linalg.det(rpy_rate_matrix(a)), np.cos(a[1]))


@pytest.mark.parametrize("orientation, fields", [("rpy", ["rpy", "rpy_singular"]), ("quat", ["quat"]),
                                                 ("zyz", ["zyz", "zyz_singular"]), ("axis-angle", ["axis", "angle"])])
def test_fk_orientation_json_and_csv(run, orientation, fields):
    chain = load("puma560")
    Q = random_q(chain, np.random.default_rng(4), 6)
    text = "".join(",".join(repr(float(v)) for v in q) + "\n" for q in Q)
    lines = [json.loads(line) for line in run("fk", "puma560", "--batch", "-", "--orientation", orientation,
                                               input=text).stdout.splitlines()]
    R = fk(chain, Q)[:, :3, :3]
    for data, Rk in zip(lines, R):
        check_schema("fk", data)
        assert set(fields) <= set(data)
        if orientation == "rpy":
            assert np.allclose(data["rpy"], Rotation.from_matrix(Rk).as_euler("xyz"), atol=1e-9)
        elif orientation == "quat":  # (w, x, y, z); scipy takes (x, y, z, w)
            w, x, y, z = data["quat"]
            assert w >= 0 and np.allclose(Rotation.from_quat([x, y, z, w]).as_matrix(), Rk, atol=1e-12)
        elif orientation == "zyz":
            assert np.allclose(Rotation.from_euler("ZYZ", data["zyz"]).as_matrix(), Rk, atol=1e-12)
        else:
            assert np.allclose(Rotation.from_rotvec(np.multiply(data["axis"], data["angle"])).as_matrix(), Rk,
                               atol=1e-12)
    csv = run("fk", "puma560", "--batch", "-", "--orientation", orientation, "--format", "csv", input=text).stdout
    header, *rows = csv.splitlines()
    names = header.split(",")
    expected = {"rpy": ["rpy_roll", "rpy_pitch", "rpy_yaw", "rpy_singular"], "quat": ["quat_w", "quat_x", "quat_y",
                "quat_z"], "zyz": ["zyz_phi", "zyz_theta", "zyz_psi", "zyz_singular"],
                "axis-angle": ["axis_x", "axis_y", "axis_z", "angle"]}[orientation]
    assert names[-len(expected):] == expected and names[6] == "T_x_n"
    values = np.array([[float(v) for v in row.split(",")] for row in rows])
    for k, name in enumerate(expected):
        key, _, part = name.partition("_")
        if name in ("rpy_singular", "zyz_singular", "angle"):
            got = [float(d[name]) for d in lines]
        else:
            idx = {"roll": 0, "pitch": 1, "yaw": 2, "phi": 0, "theta": 1, "psi": 2, "x": 0, "y": 1, "z": 2}
            if key == "quat":
                idx = {"w": 0, "x": 1, "y": 2, "z": 3}
            got = [d[key][idx[part]] for d in lines]
        assert np.array_equal(values[:, len(names) - len(expected) + k], got)


def test_fk_orientation_table_names_the_gimbal_lock(run):
    res = run("fk", "puma560", "-q", "0,0,-90,0,0,0", "--deg", "--orientation", "rpy")
    assert res.exit_code == 0 and "gimbal lock" in res.stdout and "roll = 0" in res.stdout
    data = run_json(run, "fk", "puma560", "-q", "0,0,-90,0,0,0", "--deg", "--orientation", "rpy")
    assert data["rpy_singular"] is True and data["rpy"][0] == 0


def test_analytic_rpy_is_the_derivative_of_position_and_angles(run):
    """J_a q' = d/dt [p; roll, pitch, yaw] along q + t q' (central differences)."""
    chain = load("ur5")
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, dq, h = random_q(chain, rng), rng.normal(size=6), 1e-6
        data = run_json(run, "jacobian", "ur5", "-q", ",".join(repr(float(v)) for v in q), "--analytic", "rpy")
        check_schema("jacobian", data)
        x = lambda t: np.concatenate([fk(chain, q + t * dq)[:3, 3], matrix_to_rpy(fk(chain, q + t * dq)[:3, :3])[0]])  # noqa: E731
        assert np.allclose(np.array(data["J_a"]) @ dq, (x(h) - x(-h)) / (2 * h), atol=1e-6)
        assert np.allclose(data["J"], jacobian(chain, q, "base"))
        assert data["analytic"] == "rpy"


def test_analytic_rpy_names_its_singular_case(run):
    res = run("jacobian", "puma560", "-q", "0,0,-90,0,0,0", "--deg", "--analytic", "rpy")
    assert res.exit_code == 2
    assert "pitch = +-90 deg" in res.stderr and "gimbal lock" in res.stderr and "not of the robot" in res.stderr
    res = run("jacobian", "puma560", "--batch", "-", "--analytic", "rpy", "--keep-going",
              input="0,0,-1.5707963267948966,0,0,0\n0,0.1,0.2,0.3,0.4,0.5\n")
    assert res.exit_code == 1 and "line 1:" in res.stderr and len(res.stdout.splitlines()) == 1


def test_quaternion_order_matches_pinocchio():
    """Pinocchio's Quaternion: built from R its (w, x, y, z) is ours (sign-normalised to
    w >= 0), and its scalar-first constructor gives the rotation ik --quat reads."""
    pin = pytest.importorskip("pinocchio")
    from jaccli.transforms import quaternion_matrix

    R = random_rotations(200, seed=7)
    ours = matrix_to_quaternion(R)
    for Rk, q in zip(R, ours):
        p = pin.Quaternion(Rk)
        ref = np.array([p.w, p.x, p.y, p.z])
        ref = -ref if ref[0] < 0 or (abs(ref[0]) < 1e-12 and ref[np.flatnonzero(np.abs(ref) > 1e-12)[0]] < 0) else ref
        assert np.allclose(q, ref, atol=1e-12)
        w, x, y, z = q
        assert np.allclose(pin.Quaternion(w, x, y, z).toRotationMatrix(), Rk, atol=1e-12)
        assert np.allclose(quaternion_matrix(q), Rk, atol=1e-12)


@pytest.mark.parametrize("robot", ["puma560", "ur5"])
def test_fk_quat_feeds_ik_quat(run, robot):
    """jaccli fk R -q … --orientation quat --json, then jaccli ik R --xyz p --quat <the four
    printed>: ik solves, and fk of its solution is the pose fk gave."""
    chain = load(robot)
    rng = np.random.default_rng(8)
    for q in random_q(chain, rng, 3):
        q = np.clip(q, [j.limits[0] if j.limits else -np.pi for j in chain.variable_joints],
                    [j.limits[1] if j.limits else np.pi for j in chain.variable_joints])
        data = run_json(run, "fk", robot, "-q", ",".join(map(repr, q.tolist())), "--orientation", "quat")
        check_schema("fk", data)
        T, quat = np.array(data["T"]), data["quat"]
        res = run("ik", robot, "--xyz", ",".join(map(repr, T[:3, 3].tolist())), "--quat",
                  ",".join(map(repr, quat)), "--json")
        assert res.exit_code == 0, res.stderr
        out = json.loads(res.stdout)
        assert out["success"] and np.allclose(out["target"], T, atol=1e-12)
        assert np.allclose(fk(chain, np.array(out["solutions"][0])), T, atol=1e-9)
