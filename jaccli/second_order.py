"""Second-order velocity kinematics on a :class:`~jaccli.chain.Chain`: J̇, the tool's
acceleration, the kinematic Hessian and the gradients of manipulability and condition number.

Shapes and conventions are those of :mod:`jaccli.kinematics`: ``q`` (and ``q̇``, ``q̈``)
of shape ``(n,)`` or ``(N, n)``; rows ``[v; ω]`` of the tool origin; ``frame="base"``
(base axes) or ``"tool"`` (tool axes, ``J_tool = blkdiag(Rᵀ, Rᵀ) J_base``).

The formulas (Haviland & Corke, "Manipulator Differential Kinematics, Part II:
Acceleration and Advanced Applications", IEEE Robotics & Automation Magazine, 2023).
Chain joint ``i`` has the axis ``z_i`` through ``o_i`` (base axes, before the joint
moves, as in :func:`jaccli.kinematics.forward`) and the column

    revolute:  J_i = [z_i × (p − o_i); z_i]        prismatic:  J_i = [z_i; 0]

Write ``J_i = [v_i; w_i]`` (``w_i = 0`` for a prismatic joint). Joint ``j`` turns (about
``w_j``) everything after it, so for chain joints ``i``, ``j``::

    ∂J_i/∂θ_j = [w_j × v_i;  w_j × w_i]    j < i   (z_i and p − o_i both turn with joint j)
    ∂J_i/∂θ_j = [w_i × v_j;  0        ]    j ≥ i   (only p moves, by v_j)

(the first case is ``(w_j × z_i) × (p − o_i) + z_i × (w_j × (p − o_i))``, Jacobi's
identity). Along a motion with joint rates ``θ̇`` this is the issue's closed form
``J̇_i = [ż_i × (p − o_i) + z_i × (ṗ − ȯ_i); ż_i]``, ``ż_i = ω_i × z_i``; summed over
``j`` with the running sums ``ω_i = Σ_{j≤i} w_j θ̇_j`` (the angular velocity of the link
that carries axis i, plus the term j = i, which adds nothing) and ``ṗ_{>i} = Σ_{j>i} v_j θ̇_j``::

    J̇_i = [ω_i × v_i + w_i × ṗ_{>i};  ω_i × w_i]

Joint values are ``θ_i = m_i q_{s(i)} + c_i`` (a mimic joint follows its source ``s(i)``
with the multiplier ``m_i``), so by the chain rule ``∂J/∂q_k`` sums ``m_j ∂J_i/∂θ_j``
over the joints ``j`` driven by ``q_k``, each column ``i`` added times ``m_i`` into the
column of ``q_{s(i)}``, as :func:`jaccli.kinematics.jacobian` does; ``θ̇ = m q̇_s``,
``θ̈ = m q̈_s``.

Tool axes: ``J_tool = blkdiag(Rᵀ, Rᵀ) J`` and ``Ṙ = S(ω) R`` (the lecture's derivative of
a rotation matrix; ``ω`` the tool's angular velocity, base axes), so
``d(Rᵀ)/dt = −Rᵀ S(ω)`` and, half by half (each 3-row block ``X`` of a column),

    J̇_tool = blkdiag(Rᵀ, Rᵀ) (J̇ − [ω × X])        H_tool[k] = blkdiag(Rᵀ, Rᵀ) (H[k] − [w_k × X])

with ``w_k`` the angular rows of J's column k (``∂R/∂q_k = S(w_k) R``).

Computed like J: one forward pass per chunk of :data:`CHUNK` configurations, structure
of arrays (configuration last), whole-array cross products.
"""

from __future__ import annotations

import numpy as np

from .chain import Chain
from .kinematics import _as_batch, _forward_chunk, _plan

CHUNK = 1024
"""Configurations per pass: a quarter of :data:`jaccli.kinematics.CHUNK`, as J̇ keeps
about ten (3, m, CHUNK) arrays at once (measured on the Panda: 1.4x faster than 4096)."""

DEFAULT_TOL = 1e-8
"""Relative rank tolerance of the gradients (as :data:`jaccli.singular.measure.DEFAULT_TOL`)."""


def _chunks(N: int):
    for start in range(0, N, CHUNK):
        yield slice(start, min(start + CHUNK, N))


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b along the first axis (both (3, ...), broadcast)."""
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _cross_into(a: np.ndarray, b: np.ndarray, out: np.ndarray, tmp: np.ndarray) -> np.ndarray:
    """out = a × b along the first axis, for (3, ...) arrays of out's shape; ``tmp`` one
    row of scratch."""
    for r, (s, t) in enumerate(((1, 2), (2, 0), (0, 1))):
        np.multiply(a[s], b[t], out=out[r])
        np.multiply(a[t], b[s], out=tmp)
        out[r] -= tmp
    return out


def _columns(plan, Q: np.ndarray, work: dict | None = None):
    """One forward pass for Q (n_c, n): ``T`` (3, 4, n_c) and the chain joints' columns
    ``v``, ``w`` (3, m, n_c) of the module docstring (before multipliers). ``work``: the
    chunk's scratch arrays from :func:`_workspace` (reused chunk after chunk)."""
    m, N = len(plan.prismatic), Q.shape[0]
    work = work or _workspace(m, N)
    Z, O, v, tmp = (work[k][..., :N] for k in ("Z", "O", "v", "tmp"))
    X = _forward_chunk(plan, Q, Z, O, None)
    T = np.empty((3, 4, N))
    for b in range(4):
        T[:, b] = X[b]
    np.subtract(T[:, 3, None, :], O, out=O)  # p − o_i
    _cross_into(Z, O, v, tmp)
    w = Z
    if plan.prismatic.any():
        v[:, plan.prismatic] = Z[:, plan.prismatic]
        w = Z.copy()
        w[:, plan.prismatic] = 0.0
    return T, v, w


def _workspace(m: int, N: int) -> dict:
    """Scratch for chunks of up to N configurations: (3, m, N) arrays and one (m, N) row."""
    work = {k: np.empty((3, m, N)) for k in ("Z", "O", "v", "omega", "p_after", "cross")}
    work["tmp"] = np.empty((m, N))
    return work


def _running_sum(X: np.ndarray) -> np.ndarray:
    """X[:, i] ← Σ_{j≤i} X[:, j], in place, in order (faster than cumsum on axis 1)."""
    for i in range(1, X.shape[1]):
        X[:, i] += X[:, i - 1]
    return X


def _total(X: np.ndarray) -> np.ndarray:
    """Σ over axis 1, added in order (so a configuration's result does not depend on its batch)."""
    out = X[:, 0].copy()
    for i in range(1, X.shape[1]):
        out += X[:, i]
    return out


def _rates(plan, Qd: np.ndarray) -> np.ndarray:
    """θ̇ = m q̇_s (or θ̈ from q̈) joint-first: (m, n_c)."""
    Qt = Qd.T
    return Qt if plan.direct else Qt[plan.source] * plan.multiplier[:, None]


def _to_variables(plan, dof: int, X: np.ndarray, axis: int) -> np.ndarray:
    """Columns of chain joints (``axis`` of X) times multipliers, summed per variable."""
    if plan.direct:
        return X
    shape = list(X.shape)
    shape[axis] = dof
    out = np.zeros(shape)
    Xm, outm = np.moveaxis(X, axis, 0), np.moveaxis(out, axis, 0)
    for i, (k, mult) in enumerate(zip(plan.source, plan.multiplier)):
        outm[k] += mult * Xm[i]
    return out


def _in_tool_axes(R: np.ndarray, X: np.ndarray) -> np.ndarray:
    """blkdiag(Rᵀ, Rᵀ) X for X (6, ..., n_c), R (3, 3, n_c)."""
    extra = (None,) * (X.ndim - 2)
    out = np.empty_like(X)
    for half in (0, 3):
        for a in range(3):
            out[half + a] = sum(R[b, a][extra] * X[half + b] for b in range(3))
    return out


def _jdot_chunk(plan, dof: int, Q, Qd, frame: str, want_J: bool = False, out: np.ndarray | None = None,
                work: dict | None = None):
    """``T`` (3, 4, n_c), J (when ``want_J`` or in tool axes, else None) and J̇
    (6, n, n_c) in ``frame`` axes (written into ``out`` when it is given)."""
    N = Q.shape[0]
    work = work or _workspace(len(plan.prismatic), N)
    T, v, w = _columns(plan, Q, work)
    omega, p_after, scratch, tmp = (work[k][..., :N] for k in ("omega", "p_after", "cross", "tmp"))
    thd = np.ascontiguousarray(_rates(plan, Qd))
    _running_sum(np.multiply(w, thd, out=omega))  # ω_i = Σ_{j≤i} w_j θ̇_j
    _running_sum(np.multiply(v, thd, out=p_after))
    np.subtract(p_after[:, -1:].copy(), p_after, out=p_after)  # ṗ_{>i} = Σ_{j>i} v_j θ̇_j
    direct = out is not None and plan.direct and frame == "base"
    Jd = out if direct else np.empty((6,) + v.shape[1:])
    _cross_into(omega, v, Jd[:3], tmp)
    Jd[:3] += _cross_into(w, p_after, scratch, tmp)
    _cross_into(omega, w, Jd[3:], tmp)
    J = None
    if want_J or frame == "tool":
        J = _to_variables(plan, dof, np.concatenate([v, w]), 1)
    Jd = _to_variables(plan, dof, Jd, 1)
    if frame == "tool":
        wt = omega[:, -1, None].copy()  # the tool's angular velocity, base axes
        Jd = np.concatenate([Jd[:3] - _cross(wt, J[:3]), Jd[3:] - _cross(wt, J[3:])])
        R = T[:, :3]
        J, Jd = _in_tool_axes(R, J), _in_tool_axes(R, Jd)
    if out is not None and Jd is not out:
        out[...] = Jd
    return T, J, Jd


def _check_frame(frame: str) -> None:
    if frame not in ("base", "tool"):
        raise ValueError(f"frame must be 'base' or 'tool', not {frame!r}")


def _rates_batch(Q: np.ndarray, qd, name: str) -> np.ndarray:
    Qd = np.asarray(qd, dtype=float)
    if Qd.shape[-1:] != Q.shape[-1:] or Qd.ndim > 2 or (Qd.ndim == 2 and Qd.shape[0] not in (1, Q.shape[0])):
        raise ValueError(f"{name} must have shape (n,) or (N, n) like q {Q.shape}, got {Qd.shape}")
    return np.broadcast_to(Qd, Q.shape)


def jacobian_dot(chain: Chain, q, qdot, frame: str = "base") -> np.ndarray:
    """J̇ = dJ/dt = Σ_k (∂J/∂q_k) q̇_k along q(t) with rate ``qdot``: (..., 6, n).

    The time derivative of exactly what :func:`jaccli.kinematics.jacobian` returns in the
    same ``frame``; closed forms of the module docstring (revolute
    ``J̇_i = [ż_i × (p − o_i) + z_i × (ṗ − ȯ_i); ż_i]``, prismatic ``[ż_i; 0]``, tool axes
    ``blkdiag(Rᵀ, Rᵀ)(J̇ − ω × J)``). ``qdot`` (n,) (the same rates for every
    configuration) or (N, n). Pinocchio: ``getFrameJacobianTimeVariation`` with
    ``LOCAL_WORLD_ALIGNED`` (base) or ``LOCAL`` (tool); RTB ``jacob0_dot``.
    """
    _check_frame(frame)
    Q, single = _as_batch(chain, q)
    Qd = _rates_batch(Q, qdot, "qdot")
    plan = _plan(chain)
    out = np.empty((6, chain.dof, Q.shape[0]))
    work = _workspace(len(plan.prismatic), min(Q.shape[0], CHUNK))
    for sl in _chunks(Q.shape[0]):
        _jdot_chunk(plan, chain.dof, Q[sl], Qd[sl], frame, out=out[:, :, sl], work=work)
    Jd = out.transpose(2, 0, 1)
    return Jd[0] if single and np.ndim(qdot) == 1 else Jd


def tool_acceleration(chain: Chain, q, qdot, qddot, point=None, frame: str = "base") -> np.ndarray:
    """The tool's acceleration ``[a; α] = J q̈ + J̇ q̇`` (base-axes J): (..., 6).

    ``a = p̈`` is the classical (not spatial) linear acceleration of the tool origin and
    ``α = ω̇``, in base axes (Pinocchio ``getFrameClassicalAcceleration`` with
    ``LOCAL_WORLD_ALIGNED``). With ``point`` (tool-frame coordinates, as ``velocity
    --point``), the acceleration of that point, at ``r = R point`` from the origin:
    ``a_P = a + α × r + ω × (ω × r)`` (the derivative of ``v_P = v + ω × r`` with
    ``ṙ = ω × r``). ``frame="tool"`` gives the same two vectors in tool axes,
    ``blkdiag(Rᵀ, Rᵀ) [a; α]`` (Pinocchio's ``LOCAL`` classical acceleration; not the
    derivative of the tool-axes twist). ``qdot``, ``qddot``: (n,) or (N, n).
    """
    _check_frame(frame)
    Q, single = _as_batch(chain, q)
    Qd, Qdd = _rates_batch(Q, qdot, "qdot"), _rates_batch(Q, qddot, "qddot")
    plan = _plan(chain)
    out = np.empty((6, Q.shape[0]))
    for sl in _chunks(Q.shape[0]):
        T, J, Jd = _jdot_chunk(plan, chain.dof, Q[sl], Qd[sl], "base", want_J=True)
        qd, qdd = Qd[sl].T, Qdd[sl].T
        acc = _total(J * qdd[None]) + _total(Jd * qd[None])
        R = T[:, :3]
        if point is not None:
            r = _total(R * np.asarray(point, dtype=float)[None, :, None])
            omega = _total(J[3:] * qd[None])
            acc[:3] += _cross(acc[3:], r) + _cross(omega, _cross(omega, r))
        if frame == "tool":
            acc = _in_tool_axes(R, acc[:, None])[:, 0]
        out[:, sl] = acc
    A = out.T
    return A[0] if single and np.ndim(qdot) == 1 and np.ndim(qddot) == 1 else A


def _hessian_chunk(plan, dof: int, Q, frame: str):
    """J (6, n, n_c) and H (6, n, n, n_c) with H[r, k, c] = ∂J[r, c]/∂q_k."""
    T, v, w = _columns(plan, Q)
    m = v.shape[1]
    wv = _cross(w[:, :, None], v[:, None, :])  # wv[:, j, i] = w_j × v_i
    ww = _cross(w[:, :, None], w[:, None, :])
    j, i = np.indices((m, m))
    Hv = wv[:, np.minimum(i, j), np.maximum(i, j)]  # j < i: w_j × v_i; j ≥ i: w_i × v_j
    Hw = ww * (j < i)[None, :, :, None]
    H = np.concatenate([Hv, Hw])  # (6, m [j: ∂θ_j], m [i: column], n_c)
    J = _to_variables(plan, dof, np.concatenate([v, w]), 1)
    H = _to_variables(plan, dof, _to_variables(plan, dof, H, 2), 1)
    if frame == "tool":
        wk = J[3:, :, None]  # w_k: ∂R/∂q_k = S(w_k) R
        H = np.concatenate([H[:3] - _cross(wk, J[:3, None]), H[3:] - _cross(wk, J[3:, None])])
        R = T[:, :3]
        J, H = _in_tool_axes(R, J), _in_tool_axes(R, H)
    return J, H


def hessian(chain: Chain, q, frame: str = "base") -> np.ndarray:
    """The kinematic Hessian: (..., n, 6, n) with ``H[..., k, :, :] = ∂J/∂q_k``.

    ``J`` is :func:`jaccli.kinematics.jacobian` in the same ``frame``. Closed forms of
    the module docstring (Haviland & Corke 2023, Part II, eq. for ∂J_i/∂q_j; RTB
    ``hessian0``/``hessiane``, Pinocchio ``getFrameKinematicHessian``); mimic joints by
    the chain rule through their multipliers. ``Σ_k H[k] q̇_k`` is
    :func:`jacobian_dot`.
    """
    _check_frame(frame)
    Q, single = _as_batch(chain, q)
    plan = _plan(chain)
    n = chain.dof
    out = np.empty((n, 6, n, Q.shape[0]))
    for sl in _chunks(Q.shape[0]):
        out[:, :, :, sl] = _hessian_chunk(plan, n, Q[sl], frame)[1].transpose(1, 0, 2, 3)
    H = out.transpose(3, 0, 1, 2)
    return H[0] if single else H


def _gradients(chain: Chain, Q: np.ndarray, rows, frame: str, tol: float):
    """∂w/∂q and ∂κ/∂q (N, n) of the selected rows, chunk by chunk."""
    from .singular.measure import row_indices

    rows = row_indices(rows)
    plan = _plan(chain)
    n, N = chain.dof, Q.shape[0]
    dw, dk = np.empty((N, n)), np.empty((N, n))
    step = max(1, min(CHUNK, (32 << 20) // (8 * 6 * max(n, 1) ** 2 * 2)))
    for start in range(0, N, step):
        sl = slice(start, min(start + step, N))
        J, H = _hessian_chunk(plan, n, Q[sl], frame)
        Js = J[rows].transpose(2, 0, 1)  # (n_c, r, n)
        Hs = H[rows].transpose(3, 1, 0, 2)  # (n_c, n [k], r, n)
        r = len(rows)
        k = min(r, n)
        if k == 0:
            dw[sl], dk[sl] = 0.0, 0.0
            continue
        U, S, Vh = np.linalg.svd(Js, full_matrices=False)  # U (n_c, r, k), Vh (n_c, k, n)
        singular = S[:, -1] <= tol * S[:, 0]
        # dσ_i/dq_k = u_iᵀ H[k] v_i (simple σ_i)
        dS = np.einsum("cai,ckab,cib->cki", U, Hs, Vh)
        if r <= n:
            # w = Π σ_i, so ∂w/∂q_k = Σ_i (Π_{j≠i} σ_j) dσ_i = w · tr((J Jᵀ)⁻¹ J H[k]ᵀ)
            others = np.prod(np.where(np.eye(k, dtype=bool)[None], 1.0, S[:, None, :]), axis=2)
            g = np.einsum("ci,cki->ck", others, dS)
            g[singular] = np.nan
        else:
            g = np.zeros((sl.stop - sl.start, n))  # w ≡ 0 when rows > n (as measures)
        dw[sl] = g
        with np.errstate(divide="ignore", invalid="ignore"):
            c = (dS[:, :, 0] * S[:, -1, None] - S[:, 0, None] * dS[:, :, -1]) / S[:, -1, None] ** 2
        if k > 1:
            repeated = (S[:, 0] - S[:, 1] <= tol * S[:, 0]) | (S[:, -2] - S[:, -1] <= tol * S[:, 0])
            c[singular | repeated] = np.nan
        else:
            c[:] = 0.0  # κ ≡ 1
        dk[sl] = c
    return dw, dk


def manipulability_gradient(chain: Chain, q, rows=None, frame: str = "base", tol: float = DEFAULT_TOL) -> np.ndarray:
    """∂w/∂q of Yoshikawa's ``w = √det(J_s J_sᵀ)`` for the rows ``rows``: (..., n).

    ``J_s`` = the selected rows (indices, names or ``"vx,vy"``; None: all six) of J in
    ``frame`` axes, ``w`` as :class:`jaccli.singular.measure.Measures` computes it.
    ``∂w/∂q_k = w · tr((J_s J_sᵀ)⁻¹ J_s H_s[k]ᵀ)`` (Yoshikawa, "Manipulability of robotic
    mechanisms", IJRR 4(2), 1985; Park & Kim 1998; RTB ``jacobm``), evaluated from the
    SVD ``J_s = U Σ Vᵀ`` as ``Σ_i (Π_{j≠i} σ_j) u_iᵀ H_s[k] v_i``, which needs no inverse.

    Where ``J_s`` is singular (σ_k ≤ tol · σ_1, the rank rule of ``singularities``) the
    gradient is NaN: w = Π σ_i is not differentiable there (like |det J| at det J = 0,
    its one-sided slopes differ in sign). With more rows than joints w ≡ 0 and so is its
    gradient.
    """
    _check_frame(frame)
    Q, single = _as_batch(chain, q)
    g = _gradients(chain, Q, rows, frame, tol)[0]
    return g[0] if single else g


def condition_number_gradient(chain: Chain, q, rows=None, frame: str = "base", tol: float = DEFAULT_TOL) -> np.ndarray:
    """∂κ/∂q of the condition number ``κ = σ_1 / σ_k`` of the selected rows: (..., n).

    ``∂κ/∂q_k = (σ_k ∂σ_1/∂q_k − σ_1 ∂σ_k/∂q_k) / σ_k²`` with ``∂σ_i/∂q_k = u_iᵀ H_s[k] v_i``
    (the derivative of a simple singular value). NaN where ``J_s`` is singular (κ is
    then NaN in ``singularities`` too) or where σ_1 or σ_k is repeated (within tol · σ_1):
    κ is not differentiable there. 0 with a single row (κ ≡ 1).
    """
    _check_frame(frame)
    Q, single = _as_batch(chain, q)
    g = _gradients(chain, Q, rows, frame, tol)[1]
    return g[0] if single else g
