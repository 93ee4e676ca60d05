"""Velocity kinematics: twists from joint rates, joint rates from twists, straight-line paths.

Forward (the lecture's "derivation of the Jacobian")::

    ξ = [v; ω] = J(q) q̇

with ``v`` the velocity of the tool origin and ``ω`` the tool's angular velocity, in base
or tool axes. For a point P fixed in the tool frame at ``r`` from the tool origin (the
lecture's "linear velocity of a point attached to a moving frame")::

    v_P = v_O + ω × r  =  (J_v − S(r) J_ω) q̇

Inverse, on the selected rows ``J_s`` of J (``--rows``), with singular values
``σ_1 ≥ … ≥ σ_k`` (k = min(rows, n)) and condition number ``κ = σ_1 / σ_k``:

* ``inverse``: ``q̇ = J_s⁻¹ ξ`` when J_s is square and regular (σ_k > SINGULAR_RTOL · σ_1);
* ``pinv``: otherwise the Moore–Penrose pseudo-inverse ``q̇ = J_s⁺ ξ`` (least squares,
  and of those the minimum norm), singular values ≤ SINGULAR_RTOL · σ_1 treated as zero;
* ``dls``: with a damping λ > 0, damped least squares
  ``q̇ = J_sᵀ (J_s J_sᵀ + λ² I)⁻¹ ξ = Σ σ_i / (σ_i² + λ²) v_i u_iᵀ ξ``.

The residual ``‖J_s q̇ − ξ‖`` says how much of ξ the rates do not deliver. Near a
singularity means ``κ > NEAR_SINGULAR_CONDITION``.

Path (resolved-rate motion, :func:`resolved_rate_path`): the tool's selected task
coordinates follow ``x_d(t) = x_0 + ẋ t`` (base axes); each step is an RK4 step of
``q̇ = J_s⁺(q) ẋ`` followed by Newton corrections ``q ← q + J_s⁺ (x_d(t) − x(q))`` until the
tool is back on the line (within :data:`LINE_TOL`).

Arrays are batched: ``Q`` is (N, n); twists come back as (N, 6), rates as (N, n).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .chain import Chain
from .kinematics import Pose, forward, jacobian_from_pose
from .transforms import rot_axis, skew, unskew

SINGULAR_RTOL = 1e-10
"""σ_min ≤ SINGULAR_RTOL · σ_max: the selected J is treated as singular (rank deficient)."""

NEAR_SINGULAR_CONDITION = 100.0
"""κ = σ_max / σ_min above this is reported as near a singularity (a warning on stderr)."""

LINE_TOL = 1e-10
"""The path's Newton correction stops when ‖x_d(t) − x(q)‖ ≤ LINE_TOL (length units / rad)."""

LINE_GIVE_UP = 1e-6
"""A path step whose correction cannot get within this of the line ends the path."""

METHODS = ("inverse", "pinv", "dls")


# ---------------------------------------------------------------- forward


def point_offset(pose: Pose, point, frame: str = "base") -> np.ndarray:
    """``r``: the tool-frame point ``point`` (tool axes) as an offset from the tool origin,
    in the axes of ``frame``: ``R p`` in base axes, ``p`` itself in tool axes. (N, 3)."""
    p = np.broadcast_to(np.asarray(point, dtype=float), (pose.T.shape[0], 3))
    if frame == "tool":
        return p.copy()
    return np.einsum("nij,nj->ni", pose.T[:, :3, :3], p)


def point_jacobian(J: np.ndarray, r: np.ndarray) -> np.ndarray:
    """The Jacobian of a point at offset ``r`` from the tool origin (same axes as J).

    ``v_P = v_O + ω × r = J_v q̇ − r × (J_ω q̇)``, so ``J_P = [J_v − S(r) J_ω; J_ω]``.
    ``J`` is (N, 6, n), ``r`` (N, 3).
    """
    JP = J.copy()
    JP[:, :3] -= skew(r) @ J[:, 3:]
    return JP


def jacobian_at(chain: Chain, Q: np.ndarray, frame: str = "base", point=None) -> np.ndarray:
    """J (N, 6, n) of the tool origin, or of the tool-frame point ``point`` when given."""
    pose = forward(chain, Q)
    J = jacobian_from_pose(chain, pose, frame)
    return J if point is None else point_jacobian(J, point_offset(pose, point, frame))


def twist(chain: Chain, Q, qdot, frame: str = "base", point=None) -> np.ndarray:
    """ξ = [v; ω] = J(q) q̇ for a batch: (N, 6), rows vx vy vz wx wy wz.

    ``Q`` is (N, n) or (n,); ``qdot`` (n,) (the same rates for every configuration) or
    (N, n). ``frame``: the axes of v and ω (``base`` or ``tool``). ``point``: a point fixed
    in the tool frame, coordinates in tool axes; v is then ``v_P = v_O + ω × r``.
    """
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    qdot = np.broadcast_to(np.asarray(qdot, dtype=float), Q.shape)
    return np.einsum("nij,nj->ni", jacobian_at(chain, Q, frame, point), qdot)


# ---------------------------------------------------------------- inverse


class Rates(NamedTuple):
    """Joint rates from a twist: ``qdot`` (N, n), ``residual`` ‖J_s q̇ − ξ‖ (N,),
    ``method`` (N,) one of :data:`METHODS`, ``condition_number`` κ = σ_max/σ_min (N,)."""

    qdot: np.ndarray
    residual: np.ndarray
    method: np.ndarray
    condition_number: np.ndarray


def singular_values(Js: np.ndarray) -> np.ndarray:
    """σ_1 ≥ … ≥ σ_k of each selected Jacobian (N, m, n) → (N, k), k = min(m, n)."""
    return np.linalg.svd(Js, compute_uv=False)


def condition(s: np.ndarray) -> np.ndarray:
    """κ = σ_max / σ_min from singular values (N, k); inf where σ_min = 0."""
    smax, smin = s[:, 0], s[:, -1]
    out = np.full(smax.shape, np.inf)
    np.divide(smax, smin, out=out, where=smin > 0)
    return out


def is_singular(s: np.ndarray) -> np.ndarray:
    """σ_min ≤ SINGULAR_RTOL · σ_max (or J = 0): (N,) bool."""
    return s[:, -1] <= SINGULAR_RTOL * s[:, 0]


def solve(Js: np.ndarray, xi, damping: float | None = None) -> Rates:
    """Joint rates for the selected Jacobians ``Js`` (N, m, n) and twists ``xi`` (m,) or (N, m).

    The method per configuration is the module docstring's: ``inverse`` (square, regular),
    ``pinv`` (otherwise) or ``dls`` (``damping`` λ > 0 given).
    """
    N, m, n = Js.shape
    xi = np.broadcast_to(np.asarray(xi, dtype=float), (N, m))
    U, s, Vt = np.linalg.svd(Js, full_matrices=False)
    Utxi = np.einsum("nik,ni->nk", U, xi)
    singular = is_singular(s)
    if damping is not None:
        gain = s / (s**2 + damping**2)
        method = np.full(N, "dls", dtype=object)
    else:
        keep = s > SINGULAR_RTOL * s[:, :1]
        gain = np.divide(1.0, s, out=np.zeros_like(s), where=keep)
        method = np.where((m == n) & ~singular, "inverse", "pinv").astype(object)
    qdot = np.einsum("nkj,nk->nj", Vt, gain * Utxi)
    regular = method == "inverse"
    if regular.any():  # q̇ = J⁻¹ ξ literally, by LU, where J is square and regular
        qdot[regular] = np.linalg.solve(Js[regular], xi[regular][..., None])[..., 0]
    residual = np.linalg.norm(np.einsum("nij,nj->ni", Js, qdot) - xi, axis=1)
    return Rates(qdot, residual, method, condition(s))


def joint_rates(chain: Chain, Q, xi, rows, damping: float | None = None, frame: str = "base",
                point=None) -> Rates:
    """q̇ from a twist ``xi`` given on the rows ``rows`` (indices into vx vy vz wx wy wz).

    ``xi`` has len(rows) components, (len(rows),) or (N, len(rows)); ``frame`` gives its
    axes and ``point`` (tool axes) the tool-frame point whose velocity it is (default the
    tool origin). Returns :class:`Rates`: ``(qdot, residual, method, condition_number)``.
    """
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    Js = jacobian_at(chain, Q, frame, point)[:, list(rows)]
    return solve(Js, xi, damping)


# ---------------------------------------------------------------- path


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """The rotation vector θ k of rotations R (…, 3, 3), θ ∈ [0, π] (the log map).

    ``R − Rᵀ = 2 sin θ S(k)`` and ``tr R = 1 + 2 cos θ`` give θ = atan2(‖a‖, cos θ) with
    ``a = sin θ · k`` (accurate for every θ, and exactly π where R is symmetric) and
    ``θ k = (θ / sin θ) a``. Near θ = π the direction of ``a`` is lost in rounding, so
    there (cos θ < 0 and sin θ < 1/2) k comes from the symmetric part instead:
    ``(R + Rᵀ)/2 − cos θ · I = (1 − cos θ) k kᵀ``, its column j of largest diagonal
    entry divided by √((1 − cos θ) B_jj), signed so that k · a ≥ 0.
    """
    R = np.asarray(R, dtype=float)
    a = unskew(R)  # sin θ · k
    sin = np.linalg.norm(a, axis=-1)
    cos = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    theta = np.arctan2(sin, cos)
    scale = np.divide(theta, sin, out=np.ones_like(theta), where=sin > 1e-12)
    out = a * scale[..., None]
    near_pi = (cos < 0) & (sin < 0.5)
    if np.any(near_pi):
        Rn, an, cn = R[near_pi], a[near_pi], cos[near_pi]
        B = 0.5 * (Rn + np.swapaxes(Rn, -1, -2)) - cn[:, None, None] * np.eye(3)
        j = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
        col = np.take_along_axis(B, j[:, None, None], axis=-1)[..., 0]
        k = col / np.sqrt(np.maximum((1.0 - cn)[:, None] * np.take_along_axis(col, j[:, None], axis=-1), 1e-300))
        k *= np.where(np.einsum("ij,ij->i", k, an) < 0, -1.0, 1.0)[:, None]
        out[near_pi] = k * theta[near_pi][:, None]
    return out


@dataclass
class Path:
    """A resolved-rate path sampled at ``t`` (K,): ``q`` (K, n), ``qdot`` (K, n) the rates
    at each sample, ``p`` (K, 3) tool positions, ``sigma_min`` and ``condition_number`` (K,)
    of the selected J, ``method`` (K,), ``error`` (K,) ‖x_d(t) − x(q)‖ after correction, and
    ``stopped``: why the path ended early (None when it ran to the end)."""

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    p: np.ndarray
    sigma_min: np.ndarray
    condition_number: np.ndarray
    method: np.ndarray
    error: np.ndarray
    stopped: str | None = None
    objective: np.ndarray | None = None  # H(q) at each sample, with a null-space objective


class StartSingular(ValueError):
    """The start configuration is singular for the selected rows and no damping was given."""


class Unreachable(ValueError):
    """The velocity asked for is not in the range of the selected J at the start."""


def _task_error(rows, T, p_d, R_d):
    """x_d − x on the selected rows: [p_d − p; rotvec(R_d Rᵀ)] in base axes, (N, m)."""
    e = np.concatenate([p_d - T[:, :3, 3], rotation_vector(R_d @ np.swapaxes(T[:, :3, :3], -1, -2))], axis=1)
    return e[:, rows]


def resolved_rate_path(chain: Chain, q0, velocity, rows, duration: float, steps: int,
                       damping: float | None = None, null=None) -> Path:
    """Move the tool with the constant task velocity ``velocity`` (on ``rows``, base axes).

    Desired task coordinates at time t: ``p_d = p_0 + v t`` for the selected linear rows and
    ``R_d = exp(S(ω t)) R_0`` for the angular ones (ω: the selected components, others 0).
    From each sample ``q_k`` (k = 0 … steps, h = duration / steps): the rates
    ``q̇_k = J_s⁺(q_k) ẋ`` (:func:`solve`), an RK4 step of ``q̇ = J_s⁺(q) ẋ`` to a prediction,
    then up to 20 Newton corrections ``q ← q + J_s⁺(q) (x_d(t_{k+1}) − x(q))`` on the
    selected rows (position error; rotation vector of ``R_d Rᵀ`` for angular rows) until
    within :data:`LINE_TOL`. A step that cannot get within :data:`LINE_GIVE_UP` ends the
    path (``stopped`` says when and why).

    ``null(q, Js) -> (q̇_null (1, n), H (1,))``: a term added to the rates at every stage of
    the RK4 step, and the objective recorded at each sample (``objective``); the Newton
    corrections are the same, so the tool stays on the line as without.
    :func:`jaccli.nullspace.null_space_path` gives ``(I − J_s⁺ J_s) k ∇H(q)``.

    Raises :class:`StartSingular` when J_s(q0) is singular and ``damping`` is None, and
    :class:`Unreachable` when ``velocity`` is not in the range of J_s(q0) (residual > 1e-9).
    """
    rows = list(rows)
    v = np.zeros(6)
    v[rows] = velocity
    q = np.asarray(q0, dtype=float)[None, :]
    h = duration / steps

    def jac(q):
        pose = forward(chain, q)
        return pose.T, jacobian_from_pose(chain, pose)[:, rows]

    def rate(q, Js=None):
        Js = jac(q)[1] if Js is None else Js
        qdot = solve(Js, velocity, damping).qdot
        return qdot if null is None else qdot + null(q, Js)[0]

    T0, Js0 = jac(q)
    s0 = singular_values(Js0)
    if damping is None and is_singular(s0)[0]:
        raise StartSingular(f"sigma_min = {s0[0, -1]:.3g}")
    first = solve(Js0, velocity, damping)
    scale = max(1.0, float(np.linalg.norm(velocity)))
    if damping is None and first.residual[0] > 1e-9 * scale:
        raise Unreachable(f"residual |J qdot - xdot| = {first.residual[0]:.3g}")
    p0, R0 = T0[:, :3, 3], T0[:, :3, :3]
    w = np.linalg.norm(v[3:])
    axis = v[3:] / w if w > 0 else np.array([0.0, 0.0, 1.0])

    def target(t):
        return p0 + v[:3] * t, rot_axis(axis, w * t)[None] @ R0

    out: dict[str, list] = {k: [] for k in ("t", "q", "qdot", "p", "sigma_min", "condition_number", "method", "error")}
    if null is not None:
        out["objective"] = []
    stopped = None
    for k in range(steps + 1):
        t = k * duration / steps
        T, Js = jac(q)
        r = solve(Js, velocity, damping)
        s = singular_values(Js)
        p_d, R_d = target(t)
        qdot = r.qdot
        if null is not None:
            extra, H = null(q, Js)
            qdot = qdot + extra
            out["objective"].append(H[0])
        for name, val in (("t", t), ("q", q[0]), ("qdot", qdot[0]), ("p", T[0, :3, 3]),
                          ("sigma_min", s[0, -1]), ("condition_number", r.condition_number[0]),
                          ("method", r.method[0]),
                          ("error", np.linalg.norm(_task_error(rows, T, p_d, R_d)))):
            out[name].append(val)
        if k == steps:
            break
        k1 = qdot
        k2 = rate(q + 0.5 * h * k1)
        k3 = rate(q + 0.5 * h * k2)
        k4 = rate(q + h * k3)
        q_next = q + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        p_d, R_d = target((k + 1) * duration / steps)
        err, sm = float("inf"), float("nan")
        for _ in range(20):
            if not np.all(np.isfinite(q_next)):
                break
            T, Js = jac(q_next)
            e = _task_error(rows, T, p_d, R_d)
            err, sm = float(np.linalg.norm(e)), singular_values(Js)[0, -1]
            if err <= LINE_TOL:
                break
            q_next = q_next + solve(Js, e, damping).qdot
        if not (err <= LINE_GIVE_UP and np.all(np.isfinite(q_next))):
            stopped = (f"at t = {(k + 1) * duration / steps:.6g}: the tool cannot stay on the line (distance {err:.3g}, "
                       f"sigma_min = {sm:.3g}): a singularity or the workspace boundary")
            break
        q = q_next
    arrays = {k: np.array(v_, dtype=object if k == "method" else float) for k, v_ in out.items()}
    return Path(**arrays, stopped=stopped)


def near_singular_spans(t: np.ndarray, kappa: np.ndarray) -> list[tuple[float, float]]:
    """The intervals [t_a, t_b] of consecutive samples with κ > NEAR_SINGULAR_CONDITION."""
    near = ~(kappa <= NEAR_SINGULAR_CONDITION)  # inf and nan count as near
    spans, start = [], None
    for k, flag in enumerate(near):
        if flag and start is None:
            start = k
        if start is not None and (not flag or k == len(near) - 1):
            end = k if flag else k - 1
            spans.append((float(t[start]), float(t[end])))
            start = None
    return spans
