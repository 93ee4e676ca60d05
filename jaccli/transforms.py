"""Homogeneous transforms and rotations, batched over leading axes.

Every function takes angles of any shape ``(...)`` and returns ``(..., 4, 4)`` or
``(..., 3, 3)`` arrays, so one call serves a single configuration or a million.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike


def skew(a: ArrayLike) -> np.ndarray:
    r"""The skew-symmetric matrix S(a) with S(a) p = a × p.

    .. math:: S(a) = \begin{bmatrix} 0 & -a_z & a_y \\ a_z & 0 & -a_x \\ -a_y & a_x & 0 \end{bmatrix}

    ``a`` has shape ``(..., 3)``; the result ``(..., 3, 3)``.
    """
    a = np.asarray(a, dtype=float)
    S = np.zeros(a.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2] = -a[..., 2], a[..., 1]
    S[..., 1, 0], S[..., 1, 2] = a[..., 2], -a[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -a[..., 1], a[..., 0]
    return S


def unskew(S: np.ndarray) -> np.ndarray:
    """The vector a of a (nearly) skew-symmetric S, from its antisymmetric part."""
    A = 0.5 * (S - np.swapaxes(S, -1, -2))
    return np.stack([A[..., 2, 1], A[..., 0, 2], A[..., 1, 0]], axis=-1)


def rot_axis(axis: ArrayLike, theta: ArrayLike) -> np.ndarray:
    r"""Rotation by ``theta`` about the unit vector ``axis`` (Rodrigues' formula).

    .. math:: R = \cos\theta\, I + \sin\theta\, S(k) + (1 - \cos\theta)\, k k^T

    ``axis`` is ``(3,)``, ``theta`` any shape ``(...)``; the result ``(..., 3, 3)``.
    """
    k = np.asarray(axis, dtype=float)
    theta = np.asarray(theta, dtype=float)
    c: np.ndarray = np.cos(theta)[..., None, None]
    s: np.ndarray = np.sin(theta)[..., None, None]
    R: np.ndarray = c * np.eye(3) + s * skew(k) + (1.0 - c) * np.outer(k, k)
    return R


def rotx(theta: ArrayLike) -> np.ndarray:
    """4×4 rotation about x by ``theta`` (batched)."""
    return homogeneous(rot_axis([1.0, 0.0, 0.0], theta))


def rotz(theta: ArrayLike) -> np.ndarray:
    """4×4 rotation about z by ``theta`` (batched)."""
    return homogeneous(rot_axis([0.0, 0.0, 1.0], theta))


def translation(p: ArrayLike) -> np.ndarray:
    """4×4 pure translation by ``p`` of shape ``(..., 3)``."""
    p = np.asarray(p, dtype=float)
    T: np.ndarray = np.broadcast_to(np.eye(4), p.shape[:-1] + (4, 4)).copy()
    T[..., :3, 3] = p
    return T


def homogeneous(R: np.ndarray, p: np.ndarray | None = None) -> np.ndarray:
    """Assemble ``(..., 4, 4)`` from a rotation ``(..., 3, 3)`` and a translation ``(..., 3)``."""
    R = np.asarray(R, dtype=float)
    T = np.zeros(R.shape[:-2] + (4, 4))
    T[..., :3, :3] = R
    if p is not None:
        T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def rpy_matrix(rpy: ArrayLike) -> np.ndarray:
    r"""URDF's fixed-axis roll-pitch-yaw as a 3×3 rotation, batched over ``rpy`` (..., 3).

    .. math:: R = R_z(\text{yaw})\, R_y(\text{pitch})\, R_x(\text{roll})
    """
    r, p, y = np.moveaxis(np.asarray(rpy, dtype=float), -1, 0)
    R: np.ndarray = rot_axis([0.0, 0.0, 1.0], y) @ rot_axis([0.0, 1.0, 0.0], p) @ rot_axis([1.0, 0.0, 0.0], r)
    return R


def quaternion_matrix(wxyz: ArrayLike) -> np.ndarray:
    r"""The rotation of the unit quaternion ``(w, x, y, z)`` (..., 4), normalised first:

    .. math:: R = \begin{bmatrix} 1 - 2(y^2 + z^2) & 2(xy - wz) & 2(xz + wy) \\
              2(xy + wz) & 1 - 2(x^2 + z^2) & 2(yz - wx) \\
              2(xz - wy) & 2(yz + wx) & 1 - 2(x^2 + y^2) \end{bmatrix}

    (scalar first, as ``fk --orientation quat`` writes it and as Eigen's
    ``Quaternion(w, x, y, z)`` constructor; scipy's ``Rotation.from_quat`` and ROS
    ``geometry_msgs/Quaternion`` take ``x, y, z, w``). A zero quaternion raises ValueError.
    """
    q = np.asarray(wxyz, dtype=float)
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm == 0) or not np.all(np.isfinite(norm)):
        raise ValueError("a quaternion must be finite and not zero")
    w, x, y, z = np.moveaxis(q / norm, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=-2)


def xyz_rpy(xyz: ArrayLike, rpy: ArrayLike) -> np.ndarray:
    """4×4 transform with translation ``xyz`` and URDF rotation ``rpy``."""
    return homogeneous(rpy_matrix(rpy), np.asarray(xyz, dtype=float))


def dh_standard(theta: ArrayLike, d: ArrayLike, a: ArrayLike, alpha: ArrayLike) -> np.ndarray:
    r"""Standard (distal) DH link transform, batched over its arguments.

    .. math:: A_i = R_z(\theta_i)\, T_z(d_i)\, T_x(a_i)\, R_x(\alpha_i)
    """
    theta, d, a, alpha = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (theta, d, a, alpha)))
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    T = np.zeros(theta.shape + (4, 4))
    T[..., 0, :] = np.stack([ct, -st * ca, st * sa, a * ct], axis=-1)
    T[..., 1, :] = np.stack([st, ct * ca, -ct * sa, a * st], axis=-1)
    T[..., 2, 1], T[..., 2, 2], T[..., 2, 3] = sa, ca, d
    T[..., 3, 3] = 1.0
    return T


def dh_modified(theta: ArrayLike, d: ArrayLike, a_prev: ArrayLike, alpha_prev: ArrayLike) -> np.ndarray:
    r"""Modified (Craig, proximal) DH link transform, batched over its arguments.

    .. math:: A_i = R_x(\alpha_{i-1})\, T_x(a_{i-1})\, R_z(\theta_i)\, T_z(d_i)
    """
    theta, d, a, alpha = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (theta, d, a_prev, alpha_prev))
    )
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    T = np.zeros(theta.shape + (4, 4))
    T[..., 0, :] = np.stack([ct, -st, np.zeros_like(ct), a], axis=-1)
    T[..., 1, :] = np.stack([st * ca, ct * ca, -sa, -sa * d], axis=-1)
    T[..., 2, :] = np.stack([st * sa, ct * sa, ca, ca * d], axis=-1)
    T[..., 3, 3] = 1.0
    return T


def inverse(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms ``(..., 4, 4)``: [Rᵀ, −Rᵀp; 0, 1]."""
    R = np.swapaxes(T[..., :3, :3], -1, -2)
    return homogeneous(R, -np.einsum("...ij,...j->...i", R, T[..., :3, 3]))
