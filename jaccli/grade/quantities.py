"""The quantities a question can ask for, computed through the numeric modules.

In: a chain, configurations ``Q`` (N, n) (radians, lengths) and the question's options
(rows, frame, wrench, twist, ...). Out: the expected value per configuration, e.g.
(N, 4, 4) for fk, (N, r, n) for jacobian. :data:`QUANTITIES` maps each quantity name to
its function, its kind (numeric, rotation, bool, set, ik: how answers are compared) and the
question keys it takes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..kinematics import forward, jacobian_from_pose


def jacobian_at(chain, Q, frame="base"):
    return jacobian_from_pose(chain, forward(chain, Q), frame)


def expected_fk(chain, Q, opts):
    """T(q) = base · A_1 ⋯ A_n · tool: (N, 4, 4)."""
    return forward(chain, Q).T


def expected_jacobian(chain, Q, opts):
    """The geometric Jacobian [J_v; J_ω] in ``frame`` axes, the selected rows: (N, r, n)."""
    return jacobian_at(chain, Q, opts["frame"])[:, opts["rows"]]


def expected_det(chain, Q, opts):
    """det J_rows, the selected rows of J in ``frame`` axes (square): (N,)."""
    return np.linalg.det(expected_jacobian(chain, Q, opts))


def expected_singular(chain, Q, opts):
    """True where J_rows loses rank (σ_min ≤ tol · σ_max): :func:`jaccli.singular.measures`, (N,)."""
    from ..singular import measures

    return measures(chain, Q, opts["rows"]).singular


def expected_euler_zyz(chain, Q, opts):
    """The tool rotation R (N, 3, 3); answers (φ, θ, ψ) are compared as Rz(φ) Ry(θ) Rz(ψ)."""
    return forward(chain, Q).T[:, :3, :3]


def expected_tau(chain, Q, opts):
    """τ = Jᵀ F (the lecture's virtual work), F = [f; n] exerted by the tool at its origin,
    in ``wrench_frame`` axes: :func:`jaccli.statics.joint_torques`, (N, n)."""
    from ..statics import joint_torques

    return joint_torques(chain, Q, opts["wrench"], opts["wrench_frame"])


def expected_twist(chain, Q, opts):
    """ξ = J q̇ in ``frame`` axes, [v; ω] of the tool origin or of ``point`` (tool axes,
    v_P = v_O + ω × r): :func:`jaccli.velocity.twist`, (N, 6)."""
    from ..velocity import twist

    return twist(chain, Q, opts["qdot"], opts["frame"], opts.get("point"))


def expected_jdot(chain, Q, opts):
    """J̇ = Σ_k (∂J/∂q_k) q̇_k along ``qdot`` in ``frame`` axes, the selected rows:
    :func:`jaccli.second_order.jacobian_dot`, (N, r, n)."""
    from ..second_order import jacobian_dot

    return jacobian_dot(chain, Q, opts["qdot"], opts["frame"])[:, opts["rows"]]


def expected_acceleration(chain, Q, opts):
    """[a; α] = J q̈ + J̇ q̇ of the tool origin or of ``point`` (tool axes), in ``frame`` axes:
    :func:`jaccli.second_order.tool_acceleration`, (N, 6)."""
    from ..second_order import tool_acceleration

    return tool_acceleration(chain, Q, opts["qdot"], opts["qddot"], opts.get("point"), opts["frame"])


def expected_qdot(chain, Q, opts):
    """q̇ for the wanted twist on the selected rows: J_rows⁻¹ ξ (square, regular), else
    pinv(J_rows) ξ, or damped least squares with ``damping``: :func:`jaccli.velocity.joint_rates`,
    (N, n). With ``null_space`` (and ``gain``, ``rest``) the projected rates
    ``J⁺ξ + (I − J⁺J) k ∇H`` of :func:`jaccli.nullspace.null_space_rates` (as ``velocity
    --null-space``; ∇H taken as 0 where undefined)."""
    from ..velocity import joint_rates

    if "null_space" in opts:
        return _null_space_qdot(chain, Q, opts)
    return joint_rates(chain, Q, opts["twist"], opts["rows"], opts.get("damping"), opts["frame"],
                       opts.get("point")).qdot


def _null_space_qdot(chain, Q, opts):
    from .. import nullspace as ns
    from ..errors import InputError
    from ..velocity import jacobian_at

    name, point = opts["null_space"], opts.get("point")
    if name == "manipulability" and point is not None:
        raise InputError("null_space manipulability is that of the tool origin's J; it does not take point")
    try:
        H, g = ns.objective(name, chain, Q, opts["rows"], opts["frame"], opts.get("rest"))
    except ns.NoLimits as exc:
        raise InputError(f"null_space limits: {exc}") from None
    Js = jacobian_at(chain, Q, opts["frame"], point)[:, opts["rows"]]
    return ns.projected_rates(Js, opts["twist"], np.nan_to_num(g), H, opts.get("gain", ns.DEFAULT_GAIN),
                              opts.get("damping")).qdot


def expected_ik(chain, Q, opts):
    """The target pose (N, 4, 4): the question's own (``T``, or ``xyz`` with an orientation:
    ``opts["target"]``), else T(q) of each configuration. An answer (joint values) is right
    when fk of it reproduces this pose on the selected rows and it lies within the joint
    limits (any solution counts): :func:`ik_errors`."""
    if "target" in opts:
        return np.broadcast_to(opts["target"], (len(Q), 4, 4))
    return forward(chain, Q).T


def ik_errors(chain, given, target, rows):
    """(M, 3): the position and rotation residuals of fk(given) against ``target`` on
    ``rows`` (:func:`jaccli.ik.residual`, 0 for a part not asked) and how far the answer
    lies outside the joint limits (0 inside; rad or length, of each joint's own value: a
    mimic joint θ = m q + o with its limits on q (:attr:`jaccli.chain.Joint.limits`) is
    |m| times as far outside as its variable)."""
    from ..ik import Bounds, residual

    res = np.nan_to_num(residual(forward(chain, given).T, target, rows), nan=0.0)
    b = Bounds(chain, mimic=False)
    outside = np.maximum(np.maximum(b.lo - given, given - b.hi), 0.0).max(axis=1)
    for j in chain.joints:
        if j.mimic is not None and j.limits is not None:
            q = given[:, j.source]
            outside = np.maximum(outside, abs(j.multiplier) * np.maximum(np.maximum(j.limits[0] - q, q - j.limits[1]), 0.0))
    return np.column_stack([res, outside])


@dataclass(frozen=True)
class Quantity:
    compute: Callable[..., Any] | None  # expected_<name>(chain, Q, opts) -> (N, ...); None: graded otherwise
    kind: str  # numeric | rotation | bool | set
    options: tuple[str, ...]  # question keys this quantity takes


QUANTITIES = {
    "fk": Quantity(expected_fk, "numeric", ()),
    "jacobian": Quantity(expected_jacobian, "numeric", ("frame", "rows", "task")),
    "det": Quantity(expected_det, "numeric", ("frame", "rows", "task")),
    "singular": Quantity(expected_singular, "bool", ("rows", "task")),
    "singularities": Quantity(None, "set", ("rows", "task")),
    "euler_zyz": Quantity(expected_euler_zyz, "rotation", ()),
    "tau": Quantity(expected_tau, "numeric", ("wrench", "wrench_frame")),
    "qdot": Quantity(expected_qdot, "numeric", ("twist", "rows", "task", "frame", "point", "damping", "null_space",
                                                "gain", "rest")),
    "twist": Quantity(expected_twist, "numeric", ("qdot", "frame", "point")),
    "ik": Quantity(expected_ik, "ik", ("rows", "task", "T", "xyz", "rpy", "zyz", "quat")),
    "jdot": Quantity(expected_jdot, "numeric", ("qdot", "frame", "rows", "task")),
    "acceleration": Quantity(expected_acceleration, "numeric", ("qdot", "qddot", "frame", "point")),
}
OPTION_KEYS = set().union(*(spec.options for spec in QUANTITIES.values()))  # every question option
