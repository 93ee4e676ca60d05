"""jaccli jacobian: the geometric Jacobian J (6 x n), and with --analytic zyz J_a.

In: the chain and Q (N, n); out: a Result with J (N, 6, n) (and J_a, the tool's Z-Y-Z
angles) and the fields its table shows. Numbers from :mod:`jaccli.kinematics` and
:mod:`jaccli.euler`.
"""

from __future__ import annotations

import dataclasses

import click
import numpy as np

from .options import CONVENTIONS, PerConfiguration, Rows, Symbolic, option, per_configuration


def jacobian_report(model, fmt: str, short: bool, frame: str = "base", dot: bool = False,
                    rows: list[int] | None = None):
    """``jaccli jacobian --symbolic``: the 6×n J in closed form, rows [v; ω] (those of
    --rows/--task); with --dot J̇ in the joint variables and their rates (symbols qd1, …)."""
    from ..symbolic import rate_names, symbolic_jacobian, symbolic_jacobian_dot
    from .closed_forms import report

    rows = list(range(6)) if rows is None else rows
    TWIST_ROWS, rows_text = _labels(rows)

    if dot:
        rates = rate_names(model)
        title = f"Jdot = dJ/dt ({frame} frame, {rows_text} of the tool origin; rates {', '.join(rates)})"
        symbols = {**model.symbols(), **{r: {"kind": "joint rate", "of": v, "joint_type": t,
                                             "unit": "rad/s" if t == "revolute" else "length/s"}
                                         for r, v, t in zip(rates, model.variables, model.types)}}
        return report(model, [("Jdot", title, "\\dot{J}", TWIST_ROWS, model.variables,
                               _select(symbolic_jacobian_dot(model, frame), rows))], fmt, short,
                      {"frame": frame, "symbols": symbols, **_rows_constant(rows)})
    title = f"J ({frame} frame, {rows_text} of the tool origin)"
    return report(model, [("J", title, "J", TWIST_ROWS, model.variables,
                           _select(symbolic_jacobian(model, frame), rows))], fmt, short,
                  {"frame": frame, **_rows_constant(rows)})


def _labels(rows):
    """The row labels of J's selected ``rows`` and the words for them in a title."""
    from ..output import TWIST_ROWS
    from ..rows import names

    if len(rows) == len(TWIST_ROWS):
        return TWIST_ROWS, "rows [v; w]"
    return [TWIST_ROWS[r] for r in rows], f"rows {','.join(names(rows))}"


def _rows_constant(rows):
    """JSON ``rows`` (their names) when --rows/--task selects fewer than all six."""
    from ..rows import ROWS, names

    return {} if len(rows) == len(ROWS) else {"rows": names(rows)}


def _select(M, rows):
    """The rows ``rows`` of the sympy Matrix ``M``."""
    return M.extract(rows, list(range(M.cols)))


@dataclasses.dataclass(frozen=True, kw_only=True)
class JacobianOptions(PerConfiguration, Rows, Symbolic):
    frame: str = option("--frame", type=click.Choice(["base", "tool"]), default="base", show_default=True,
                        group="Jacobian", help="Axes of both halves of J: base (as RTB jacob0) or tool (as RTB jacobe).")
    analytic: str | None = option("--analytic", type=click.Choice(["zyz", "rpy"]), group="Jacobian",
                                  help="Also the analytic Jacobian J_a = blkdiag(I, B^-1) J for the tool's Z-Y-Z "
                                       "angles (rows vx vy vz phi_dot theta_dot psi_dot; first solution, see "
                                       "`jaccli euler-zyz --help`) or its roll-pitch-yaw (rows vx vy vz roll_dot "
                                       "pitch_dot yaw_dot; as fk --orientation rpy). Base frame only.")
    dot: bool = option("--dot", is_flag=True, group="Jacobian",
                       help="Also Jdot = dJ/dt along the joint rates --qdot, in the same frame (JSON Jdot; the "
                            "table shows Jdot). With --batch each line holds q then qdot (2n values).")
    qdot_text: str | None = option("--qdot", metavar="RATES", group="Jacobian",
                                   help="With --dot: the joint rates (rad/s; length/s for prismatic), chain order; "
                                        "with --batch, the same rates for every line (q only on each).")
    hessian: bool = option("--hessian", is_flag=True, group="Jacobian",
                           help="Also the kinematic Hessian H[k] = dJ/dq_k (JSON H, n x 6 x n; the table shows "
                                "one 6 x n block per joint).")


def _rates(o):
    """The joint rates jacobian needs: q-dot with --dot."""
    from ..errors import InputError

    if o.qdot_text is not None and not o.dot:
        raise InputError("--qdot goes with --dot (the rates along which J changes)")
    if (o.dot or o.hessian) and o.analytic:
        raise InputError(f"{'--dot' if o.dot else '--hessian'} is for the geometric Jacobian: drop --analytic")
    if o.analytic and o.given & {"rows_text", "task"}:
        raise InputError(f"--rows/--task select rows of the geometric J (vx ... wz); J_a's rows differ: "
                         f"drop --rows/--task or --analytic {o.analytic}")
    return ("qdot",) if o.dot else ()


@per_configuration(JacobianOptions, symbolic=jacobian_report, rates=_rates, epilog=CONVENTIONS)
def jacobian(chain, Q, frame, analytic, dot, hessian, rows, qdot=None):
    """The 6xn geometric Jacobian of the tool origin.

    Rows are vx vy vz wx wy wz ([v; w]); column i belongs to joint i:
    revolute [z_{i-1} x (O_n - O_{i-1}); z_{i-1}], prismatic [z_{i-1}; 0].
    --rows/--task print only those rows of J (and of Jdot, H[k] and the closed
    form), labelled; e.g. --rows vx,vy: the 2 x 2 J_v of a planar 2R arm. JSON
    then holds the selected rows and their names (rows). Not with --analytic.

    With --analytic zyz: J_a = blkdiag(I3, B^-1) J maps qdot to [p_dot; phi_dot
    theta_dot psi_dot], where w = B(phi, theta) [phi_dot theta_dot psi_dot]^T and
    B = [[0, -s_phi, c_phi s_theta], [0, c_phi, s_phi s_theta], [1, 0, c_theta]].
    At theta = 0 or 180 (|sin theta| <= 1e-12) B is singular (det B = -sin theta):
    an error, since that is the representation singularity, not a robot one.

    With --dot: Jdot = dJ/dt = sum_k (dJ/dq_k) qdot_k, the time derivative of this
    J in the same frame, in closed form: revolute column i
    [z' x (O_n - O_{i-1}) + z_{i-1} x (v_n - v_{i-1}); z'], z' = w_{i-1} x z_{i-1}
    (w_{i-1} the angular velocity of the link carrying the axis, v_n and v_{i-1}
    the velocities of O_n and O_{i-1}); prismatic [z'; 0]. Tool frame:
    blkdiag(R^T, R^T) (Jdot_base - [w x J]), w the tool's angular velocity.
    With --hessian: H[k] = dJ/dq_k, the kinematic Hessian (n blocks of 6 x n;
    sum_k H[k] qdot_k = Jdot). Haviland & Corke, "Manipulator Differential
    Kinematics, Part II", IEEE RA Magazine 2023; as RTB jacob0_dot / hessian0.
    --symbolic --dot: Jdot in closed form in the joint variables, their rates
    (symbols qd1, qd2, ...; NAME_dot for a joint not named q<digits>) and the
    parameters, grouped by products of sines and cosines.

    With --analytic rpy: the same with R = Rz(yaw) Ry(pitch) Rx(roll) and
    w = E [roll_dot pitch_dot yaw_dot]^T, E = [[c_y c_p, -s_y, 0], [s_y c_p, c_y, 0],
    [-s_p, 0, 1]], det E = cos pitch: singular (an error) at pitch = +-90
    (|cos pitch| <= 1e-12), gimbal lock, again the angles' singularity.
    JSON adds J_a, angles (rad) and analytic; table, csv and latex show J_a.

    \b
    Examples:
      jaccli jacobian planar-2r -q 30,45 --deg
      jaccli jacobian planar-2r -q 30,45 --deg --rows vx,vy --format latex
      jaccli jacobian scara -q 0,90,0.1,0 --deg --format latex
      jaccli jacobian ur5 -q 0,-90,90,0,90,0 --deg --frame tool --json
      jaccli jacobian puma560 -q 0,45,-45,0,30,0 --deg --analytic zyz
      jaccli jacobian ur5 -q 0,-90,90,0,90,0 --deg --analytic rpy
      jaccli jacobian planar-2r -q 30,45 --deg --qdot 1,0.5 --dot
      jaccli jacobian planar-2r -q 30,45 --deg --hessian --json
      jaccli jacobian scara --symbolic --short --format latex
      jaccli jacobian puma560 --symbolic -q q1=0,q4=0
      jaccli jacobian planar-2r --symbolic --dot --short
    """
    from ..kinematics import forward, jacobian_from_pose
    from ..output import Field, Result

    pose = forward(chain, Q)
    J = jacobian_from_pose(chain, pose, frame)
    if analytic:
        return _analytic_result(chain, pose, J, frame, analytic)
    if dot or hessian:
        return _second_order_result(chain, Q, J, frame, qdot if dot else None, hessian, rows)
    labels, rows_text = _labels(rows)
    return Result({"J": J[:, rows]}, constants={"frame": frame, **_rows_constant(rows)},
                  show=[Field("J", f"J ({frame} frame, {rows_text} of the tool origin)", "J", labels,
                              chain.variables)])


def _second_order_result(chain, Q, J, frame, qdot, with_hessian, rows):
    """jacobian --dot (J̇ along ``qdot``) and/or --hessian (H[k] = ∂J/∂q_k), with J; the
    rows ``rows`` of each."""
    from ..output import Field, Result
    from ..second_order import hessian, jacobian_dot

    labels, rows_text = _labels(rows)
    fields, matrices, show = {"J": J[:, rows]}, {}, []
    if qdot is not None:
        fields["Jdot"] = jacobian_dot(chain, Q, qdot, frame)[:, rows]
        show.append(Field("Jdot", f"Jdot = dJ/dt ({frame} frame, {rows_text} of the tool origin)", "\\dot{J}",
                          labels, chain.variables))
    if with_hessian:
        fields["H"] = H = hessian(chain, Q, frame)[:, :, rows]
        for k, name in enumerate(chain.variables):
            matrices[f"H_{name}"] = H[:, k]
            show.append(Field(f"H_{name}", f"∂J/∂{name} ({frame} frame; H[{k + 1}] of the Hessian)",
                              f"\\frac{{\\partial J}}{{\\partial {name}}}", labels, chain.variables))
    return Result(fields, constants={"frame": frame, **_rows_constant(rows)}, matrices=matrices, show=show)


def _analytic_result(chain, pose, J, frame, form="zyz"):
    """jacobian --analytic zyz|rpy: J_a = blkdiag(I3, B^-1) J with the tool's first Z-Y-Z
    solution, or blkdiag(I3, E^-1) J with its roll-pitch-yaw."""
    from ..errors import InputError
    from ..euler import TOL, RepresentationSingular, analytic_jacobian, matrix_to_zyz
    from ..orientation import GimbalLock, analytic_jacobian_rpy, matrix_to_rpy
    from ..output import TWIST_ROWS, Field, Result

    if frame != "base":
        raise InputError(f"--analytic {form} uses the base-frame Jacobian (it maps qdot to the rates of the "
                         "base-frame pose): drop --frame tool")
    R = pose.T[:, :3, :3]
    if form == "zyz":
        solutions, singular = matrix_to_zyz(R, TOL)
        angles, compute, other = solutions[:, 0], analytic_jacobian, ""
        what, names, title = "Z-Y-Z angles", ("phi", "theta", "psi"), "Z-Y-Z"
        near = np.abs(np.sin(angles[:, 1])) < 1e-6
        note = "near the representation singularity (theta = 0 or 180): the rate rows grow as 1/sin theta"
    else:
        angles, singular = matrix_to_rpy(R, TOL)
        compute, other = analytic_jacobian_rpy, ", or --analytic zyz"
        what, names, title = "Roll-pitch-yaw", ("roll", "pitch", "yaw"), "roll-pitch-yaw"
        near = np.abs(np.cos(angles[:, 1])) < 1e-6
        note = "near gimbal lock (pitch = ±90°): the rate rows grow as 1/cos pitch"
    try:
        Ja = compute(J, R, TOL)
    except (RepresentationSingular, GimbalLock) as exc:
        at = f" (configuration {int(np.argmax(singular)) + 1} of {len(R)})" if len(R) > 1 else ""
        raise InputError(f"--analytic {form}{at}: {exc}; use the geometric Jacobian here (omit --analytic)"
                         f"{other}") from None
    deg = np.degrees(angles)

    def lines(i):
        angles_text = ", ".join(f"{n} = {v:.6g}°" for n, v in zip(names, deg[i]))
        return [f"{what} of the tool: {angles_text}"] + ([f"Note: {note}"] if near[i] else [])

    rates = [f"{n}_dot" for n in names]
    rows = TWIST_ROWS[:3] + rates
    title = f"J_a (analytic, {title}: rows [p_dot; {' '.join(rates)}] of the tool)"
    return Result({"J": J, "J_a": Ja, "angles": angles}, constants={"frame": frame, "analytic": form},
                  show=[Field("J_a", title, "J_a", rows, chain.variables)], lines=lines)
