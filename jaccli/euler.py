r"""Z-Y-Z Euler angles: the forward map, the inverse problem, the rate matrix B and the
analytic Jacobian, batched over leading axes.

The lecture's representation (seed, "More on representation of orientation")::

    R(φ, θ, ψ) = Rz(φ) · Ry(θ) · Rz(ψ)        (rotations about the current z, y', z'')

Conventions, stated once for every function here and for ``jaccli euler-zyz``:

* Angles are radians, wrapped to (−π, π].
* Regular case (|sin θ| > tol): two solutions. The first has θ ∈ (0, π),
  θ = atan2(+√(r31² + r32²), r33), φ = atan2(r23, r13), ψ = atan2(r32, −r31); the
  second is its θ < 0 counterpart (φ + π, −θ, ψ + π), which gives the same R because
  Rz(π) Ry(−θ) Rz(π) = Ry(θ).
* Singular case (|sin θ| ≤ tol, θ = 0 or π, the *representation* singularity): only
  φ + ψ (θ = 0) or φ − ψ (θ = π) is determined. jaccli follows the seed's convention
  φ = 0: θ = 0, ψ = atan2(−r12, r11); θ = π, ψ = atan2(r12, −r11). Both rows of the
  returned solutions are then this one solution. RTB ``tr2eul`` also sets φ = 0; scipy
  and KDL set the third angle to 0 instead: compare answers as rotations.
"""

from __future__ import annotations

import numpy as np

TOL = 1e-12
"""Default threshold on |sin θ| below which the representation is singular.

With it, every reported solution reproduces its rotation to 1e-12: in the singular case
the dropped off-axis entries (r13, r23, r31, r32) are at most |sin θ| in size."""

ORTHO_TOL = 1e-6
"""How far ‖RᵀR − I‖ (Frobenius) and |det R − 1| may be from a rotation's values."""


def wrap(angle):
    """Angles wrapped to (−π, π]: ``π − ((π − a) mod 2π)``, so −π maps to +π; angles
    already in (−π, π] are returned as they are (−0 as 0)."""
    a = np.asarray(angle, dtype=float)
    return np.where((a > -np.pi) & (a <= np.pi), a, np.pi - np.mod(np.pi - a, 2 * np.pi)) + 0.0


def zyz_to_matrix(angles) -> np.ndarray:
    r"""The forward map R = Rz(φ) · Ry(θ) · Rz(ψ), from ``angles`` (..., 3) = (φ, θ, ψ).

    .. math::
        R = \begin{bmatrix}
        c_φ c_θ c_ψ - s_φ s_ψ & -c_φ c_θ s_ψ - s_φ c_ψ & c_φ s_θ \\
        s_φ c_θ c_ψ + c_φ s_ψ & -s_φ c_θ s_ψ + c_φ c_ψ & s_φ s_θ \\
        -s_θ c_ψ & s_θ s_ψ & c_θ \end{bmatrix}

    (the seed's (*)). Returns (..., 3, 3).
    """
    a = np.asarray(angles, dtype=float)
    if a.shape[-1:] != (3,):
        raise ValueError(f"angles must have shape (..., 3), got {a.shape}")
    cf, ct, cp = np.cos(a[..., 0]), np.cos(a[..., 1]), np.cos(a[..., 2])
    sf, st, sp = np.sin(a[..., 0]), np.sin(a[..., 1]), np.sin(a[..., 2])
    R = np.empty(a.shape[:-1] + (3, 3))
    R[..., 0, 0] = cf * ct * cp - sf * sp
    R[..., 0, 1] = -cf * ct * sp - sf * cp
    R[..., 0, 2] = cf * st
    R[..., 1, 0] = sf * ct * cp + cf * sp
    R[..., 1, 1] = -sf * ct * sp + cf * cp
    R[..., 1, 2] = sf * st
    R[..., 2, 0] = -st * cp
    R[..., 2, 1] = st * sp
    R[..., 2, 2] = ct
    return R


def matrix_to_zyz(R, tol: float = TOL) -> tuple[np.ndarray, np.ndarray]:
    r"""The inverse problem: both Z-Y-Z solutions of rotations ``R`` (..., 3, 3).

    Returns ``solutions`` (..., 2, 3), rows (φ, θ, ψ) in (−π, π], and ``singular``
    (...) bool, true where |sin θ| ≤ ``tol``.

    Regular case (seed): θ = atan2(√(r31² + r32²), r33) ∈ (0, π), φ = atan2(r23, r13),
    and ψ from the first column of Rz(ψ) = Ry(θ)ᵀ Rz(φ)ᵀ R:

    .. math:: ψ = \operatorname{atan2}(-s_φ r_{11} + c_φ r_{21},\;
              c_θ (c_φ r_{11} + s_φ r_{21}) - s_θ r_{31})

    which equals the seed's ψ = atan2(r32, −r31) for an exact rotation with s_θ ≠ 0, but
    stays accurate as s_θ → 0 (where r31, r32 and the error in φ are both of order
    ε/s_θ, and the seed's form would lose φ + ψ). Row 2 is (φ + π, −θ, ψ + π).

    Singular case (|sin θ| ≤ tol): φ = 0 and, as in the seed, θ = 0 with
    ψ = atan2(−r12, r11) (r33 > 0) or θ = π with ψ = atan2(r12, −r11); both rows are
    this solution. It reproduces R up to the dropped entries, which are ≤ |sin θ|.
    """
    R = np.asarray(R, dtype=float)
    if R.shape[-2:] != (3, 3):
        raise ValueError(f"R must have shape (..., 3, 3), got {R.shape}")
    r = lambda i, j: R[..., i - 1, j - 1]  # noqa: E731  (the textbook's 1-based r_ij)
    s_theta = np.hypot(r(3, 1), r(3, 2))
    theta = np.arctan2(s_theta, r(3, 3))
    phi = np.arctan2(r(2, 3), r(1, 3))
    cf, sf, ct, st = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
    psi = np.arctan2(-sf * r(1, 1) + cf * r(2, 1), ct * (cf * r(1, 1) + sf * r(2, 1)) - st * r(3, 1))

    singular = s_theta <= tol
    upright = r(3, 3) > 0
    phi = np.where(singular, 0.0, phi)
    theta = np.where(singular, np.where(upright, 0.0, np.pi), theta)
    psi = np.where(singular, np.where(upright, np.arctan2(-r(1, 2), r(1, 1)), np.arctan2(r(1, 2), -r(1, 1))), psi)

    first = np.stack([wrap(phi), theta, wrap(psi)], axis=-1)
    second = np.stack([wrap(phi + np.pi), -theta, wrap(psi + np.pi)], axis=-1)
    second = np.where(singular[..., None], first, second)
    return np.stack([first, second], axis=-2), singular


def rate_matrix(phi, theta) -> np.ndarray:
    r"""The ZYZ rate matrix B(φ, θ) with ω = B · [φ̇ θ̇ ψ̇]ᵀ (ω in base axes).

    Adding the angular velocities of the three elementary rotations: φ̇ about z, θ̇ about
    Rz(φ)'s y', ψ̇ about Rz(φ)Ry(θ)'s z'':

    .. math:: B = \begin{bmatrix} 0 & -s_φ & c_φ s_θ \\ 0 & c_φ & s_φ s_θ \\
              1 & 0 & c_θ \end{bmatrix}, \qquad \det B = -s_θ

    ``phi``, ``theta`` of any (broadcastable) shape (...); returns (..., 3, 3).
    """
    phi, theta = np.broadcast_arrays(np.asarray(phi, dtype=float), np.asarray(theta, dtype=float))
    cf, sf, ct, st = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
    B = np.zeros(phi.shape + (3, 3))
    B[..., 0, 1], B[..., 0, 2] = -sf, cf * st
    B[..., 1, 1], B[..., 1, 2] = cf, sf * st
    B[..., 2, 0], B[..., 2, 2] = 1.0, ct
    return B


def rate_matrix_inverse(phi, theta) -> np.ndarray:
    r"""B(φ, θ)⁻¹ in closed form (singular at s_θ = 0, where it divides by zero):

    .. math:: B^{-1} = \begin{bmatrix} -c_φ c_θ / s_θ & -s_φ c_θ / s_θ & 1 \\
              -s_φ & c_φ & 0 \\ c_φ / s_θ & s_φ / s_θ & 0 \end{bmatrix}
    """
    phi, theta = np.broadcast_arrays(np.asarray(phi, dtype=float), np.asarray(theta, dtype=float))
    cf, sf, ct, st = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
    Binv = np.zeros(phi.shape + (3, 3))
    Binv[..., 0, 0], Binv[..., 0, 1], Binv[..., 0, 2] = -cf * ct / st, -sf * ct / st, 1.0
    Binv[..., 1, 0], Binv[..., 1, 1] = -sf, cf
    Binv[..., 2, 0], Binv[..., 2, 1] = cf / st, sf / st
    return Binv


class RepresentationSingular(ValueError):
    """The ZYZ angles are at θ = 0 or π, where B(φ, θ) has no inverse."""


def analytic_jacobian(J, R, tol: float = TOL) -> np.ndarray:
    r"""The analytic Jacobian J_a = blkdiag(I₃, B(φ, θ)⁻¹) · J.

    ``J`` (..., 6, n) is the geometric Jacobian [v; ω] in base axes, ``R`` (..., 3, 3)
    the tool rotation; (φ, θ) are the first ZYZ solution of R (θ ∈ (0, π)). J_a maps q̇
    to [ṗ; φ̇ θ̇ ψ̇]. Raises :class:`RepresentationSingular` where |sin θ| ≤ ``tol``.
    """
    J = np.asarray(J, dtype=float)
    solutions, singular = matrix_to_zyz(R, tol)
    if np.any(singular):
        raise RepresentationSingular(
            "the tool orientation is at the Z-Y-Z representation singularity (theta = 0 or 180 deg): "
            "B(phi, theta) is singular, so [phi_dot theta_dot psi_dot] is not determined by w. "
            "This is a singularity of the Euler angles, not of the robot")
    first = solutions[..., 0, :]
    return with_rate_rows(J, rate_matrix_inverse(first[..., 0], first[..., 1]))


def with_rate_rows(J, inverse) -> np.ndarray:
    """blkdiag(I₃, ``inverse``) · J: the angular rows of ``J`` (..., 6, n) mapped by the
    inverse rate matrix (..., 3, 3) of an angle representation (B⁻¹, E⁻¹)."""
    Ja = np.array(J, dtype=float)
    Ja[..., 3:, :] = inverse @ Ja[..., 3:, :]
    return Ja


def rotation_error(R) -> tuple[np.ndarray, np.ndarray]:
    """How far ``R`` (..., 3, 3) is from a rotation: (‖RᵀR − I‖ Frobenius, det R)."""
    R = np.asarray(R, dtype=float)
    off = np.linalg.norm(np.swapaxes(R, -1, -2) @ R - np.eye(3), axis=(-2, -1))
    return off, np.linalg.det(R)


def is_rotation(R, tol: float = ORTHO_TOL) -> np.ndarray:
    """True where ‖RᵀR − I‖ ≤ tol and |det R − 1| ≤ tol."""
    off, det = rotation_error(R)
    return (off <= tol) & (np.abs(det - 1.0) <= tol)


def nearest_rotation(M) -> np.ndarray:
    r"""The rotation nearest to ``M`` (..., 3, 3) in the Frobenius norm (SVD projection):

    .. math:: M = U Σ V^T \;\Rightarrow\; R = U \operatorname{diag}(1, 1, \det(U V^T)) V^T

    (the orthogonal Procrustes solution restricted to det R = +1).
    """
    U, _, Vt = np.linalg.svd(np.asarray(M, dtype=float))
    d = np.sign(np.linalg.det(U @ Vt))
    D = np.ones(U.shape[:-2] + (3,))
    D[..., 2] = np.where(d == 0, 1.0, d)
    return (U * D[..., None, :]) @ Vt
