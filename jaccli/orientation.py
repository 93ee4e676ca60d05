r"""Orientation forms of a rotation matrix besides Z-Y-Z (:mod:`jaccli.euler`): roll-pitch-yaw,
unit quaternion and axis-angle, batched over leading axes, and the RPY rate matrix.

Conventions, stated once for every function here, for ``fk --orientation`` and for
``jacobian --analytic rpy``:

* **rpy** (roll, pitch, yaw) as URDF and ROS use them: rotations about the fixed base
  axes x, then y, then z, so

  .. math:: R = R_z(y)\, R_y(p)\, R_x(r)

  (scipy ``Rotation.as_euler('xyz')``, lowercase = extrinsic). Roll and yaw in (−π, π],
  pitch in [−π/2, π/2]: p = atan2(−r31, √(r11² + r21²)), y = atan2(r21, r11),
  r = atan2(r32, r33). At cos p ≤ ``tol`` (pitch = ±90°, gimbal lock) only yaw − roll
  (p = +90°) or yaw + roll (p = −90°) is determined; jaccli sets roll = 0 there (as the
  Z-Y-Z form sets φ = 0) and flags it ``singular``.
* **quaternion** (w, x, y, z), scalar first, as ``ik --quat`` reads it and as the
  Robotics Toolbox's ``UnitQuaternion`` and the ``Quaternion(w, x, y, z)`` constructors
  of Eigen and Pinocchio take it (ROS ``geometry_msgs/Quaternion`` and scipy ``as_quat`` are
  x, y, z, w, scalar last). Unit length, w ≥ 0 (of q and −q, the one with w ≥ 0; at
  w = 0 the first non-zero of x, y, z positive). Shepperd's method: the largest of
  w², x², y², z² is taken from the trace or a diagonal entry, the rest from
  off-diagonal sums.
* **axis-angle**: R = exp(θ [k]×) with θ ∈ [0, π] and k a unit axis, from the
  quaternion: θ = 2 atan2(‖(x, y, z)‖, w), k = (x, y, z) / ‖(x, y, z)‖; at θ = 0 the axis
  is undetermined and reported as (0, 0, 1).
"""

from __future__ import annotations

import numpy as np

from .euler import TOL, with_rate_rows, wrap


def matrix_to_rpy(R, tol: float = TOL) -> tuple[np.ndarray, np.ndarray]:
    """Roll, pitch, yaw of rotations ``R`` (..., 3, 3): ``(angles (..., 3), singular (...))``
    (see the module docstring for the formula and the gimbal-lock choice roll = 0)."""
    R = np.asarray(R, dtype=float)
    r = lambda i, j: R[..., i - 1, j - 1]  # noqa: E731  (the textbook's 1-based r_ij)
    c_pitch = np.hypot(r(1, 1), r(2, 1))
    pitch = np.arctan2(-r(3, 1), c_pitch) + 0.0
    yaw = np.arctan2(r(2, 1), r(1, 1))
    roll = np.arctan2(r(3, 2), r(3, 3))
    singular = c_pitch <= tol
    # gimbal lock, roll = 0: R = Rz(y) Ry(±90°), whose second column is (-sin y, cos y, 0)
    roll = np.where(singular, 0.0, roll)
    yaw = np.where(singular, np.arctan2(-r(1, 2), r(2, 2)), yaw)
    return np.stack([wrap(roll), pitch, wrap(yaw)], axis=-1), singular


def matrix_to_quaternion(R) -> np.ndarray:
    """Unit quaternions (w, x, y, z), w ≥ 0, of rotations ``R`` (..., 3, 3) (Shepperd)."""
    R = np.asarray(R, dtype=float)
    m = lambda i, j: R[..., i, j]  # noqa: E731
    trace = m(0, 0) + m(1, 1) + m(2, 2)
    # 4·(w², x², y², z²) from the trace and the diagonal; pick the largest for accuracy
    four = np.stack([1 + trace, 1 + m(0, 0) - m(1, 1) - m(2, 2), 1 - m(0, 0) + m(1, 1) - m(2, 2),
                     1 - m(0, 0) - m(1, 1) + m(2, 2)], axis=-1)
    k = np.argmax(four, axis=-1)
    s = np.sqrt(np.maximum(np.take_along_axis(four, k[..., None], -1)[..., 0], 0.0)) * 2  # 4·|component|
    a, b, c = m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)  # 4w·(x, y, z)
    d, e, f = m(0, 1) + m(1, 0), m(0, 2) + m(2, 0), m(1, 2) + m(2, 1)  # 4·(xy, xz, yz)
    q = np.empty(R.shape[:-2] + (4,))
    cases = [np.stack([s * s / 4, a, b, c], -1), np.stack([a, s * s / 4, d, e], -1),
             np.stack([b, d, s * s / 4, f], -1), np.stack([c, e, f, s * s / 4], -1)]
    for case, vals in enumerate(cases):
        sel = k == case
        q[sel] = vals[sel] / s[sel][..., None]
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    # the sign: w > 0, or at w = 0 the first non-zero of x, y, z positive
    lead = np.where(np.abs(q[..., 0]) > 1e-15, q[..., 0],
                    np.where(np.abs(q[..., 1]) > 1e-15, q[..., 1], np.where(np.abs(q[..., 2]) > 1e-15, q[..., 2],
                                                                           q[..., 3])))
    return np.where((lead < 0)[..., None], -q, q) + 0.0


def matrix_to_axis_angle(R) -> tuple[np.ndarray, np.ndarray]:
    """Unit axes (..., 3) and angles (...) in [0, π] of rotations ``R`` (..., 3, 3)."""
    q = matrix_to_quaternion(R)
    v = np.linalg.norm(q[..., 1:], axis=-1)
    angle = 2 * np.arctan2(v, q[..., 0])
    tiny = v < 1e-300
    axis = np.where(tiny[..., None], np.array([0.0, 0.0, 1.0]), q[..., 1:] / np.where(tiny, 1.0, v)[..., None])
    return axis + 0.0, angle


def rpy_rate_matrix(rpy) -> np.ndarray:
    r"""E(r, p, y) with ω = E · [ṙ ṗ ẏ]ᵀ (ω in base axes), for R = Rz(y) Ry(p) Rx(r).

    Adding the angular velocities: ẏ about z, ṗ about Rz(y)'s y axis, ṙ about
    Rz(y) Ry(p)'s x axis:

    .. math:: E = \begin{bmatrix} c_y c_p & -s_y & 0 \\ s_y c_p & c_y & 0 \\
              -s_p & 0 & 1 \end{bmatrix}, \qquad \det E = c_p
    """
    a = np.asarray(rpy, dtype=float)
    cp, cy, sp, sy = np.cos(a[..., 1]), np.cos(a[..., 2]), np.sin(a[..., 1]), np.sin(a[..., 2])
    E = np.zeros(a.shape[:-1] + (3, 3))
    E[..., 0, 0], E[..., 0, 1] = cy * cp, -sy
    E[..., 1, 0], E[..., 1, 1] = sy * cp, cy
    E[..., 2, 0], E[..., 2, 2] = -sp, 1.0
    return E


class GimbalLock(ValueError):
    """The roll-pitch-yaw angles are at pitch = ±90°, where E(r, p, y) has no inverse."""


def analytic_jacobian_rpy(J, R, tol: float = TOL) -> np.ndarray:
    r"""The analytic Jacobian J_a = blkdiag(I₃, E(r, p, y)⁻¹) · J for roll-pitch-yaw.

    ``J`` (..., 6, n) is the geometric Jacobian [v; ω] in base axes, ``R`` (..., 3, 3)
    the tool rotation; J_a maps q̇ to [ṗ; ṙ ṗ ẏ] (position rates, then roll, pitch and
    yaw rates). Raises :class:`GimbalLock` where |cos pitch| ≤ ``tol``.
    """
    rpy, singular = matrix_to_rpy(R, tol)
    if np.any(singular):
        raise GimbalLock(
            "the tool orientation is at the roll-pitch-yaw representation singularity (pitch = +-90 deg, "
            "gimbal lock): E(roll, pitch, yaw) is singular, so the roll and yaw rates are not determined by w. "
            "This is a singularity of the angles, not of the robot")
    return with_rate_rows(J, rpy_rate_matrix_inverse(rpy))


def rpy_rate_matrix_inverse(rpy) -> np.ndarray:
    r"""E(r, p, y)⁻¹ in closed form (singular at c_p = 0, where it divides by zero):

    .. math:: E^{-1} = \begin{bmatrix} c_y / c_p & s_y / c_p & 0 \\ -s_y & c_y & 0 \\
              c_y s_p / c_p & s_y s_p / c_p & 1 \end{bmatrix}
    """
    a = np.asarray(rpy, dtype=float)
    cp, cy, sp, sy = np.cos(a[..., 1]), np.cos(a[..., 2]), np.sin(a[..., 1]), np.sin(a[..., 2])
    Einv = np.zeros(a.shape[:-1] + (3, 3))
    Einv[..., 0, 0], Einv[..., 0, 1] = cy / cp, sy / cp
    Einv[..., 1, 0], Einv[..., 1, 1] = -sy, cy
    Einv[..., 2, 0], Einv[..., 2, 1], Einv[..., 2, 2] = cy * sp / cp, sy * sp / cp, 1.0
    return Einv
