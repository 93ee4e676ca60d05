"""jaccli jacobian: the geometric Jacobian J (6 x n), and with --analytic zyz J_a.

In: the chain and Q (N, n); out: a Result with J (N, 6, n) (and J_a, the tool's Z-Y-Z
angles) and the fields its table shows. Numbers from :mod:`jaccli.kinematics` and
:mod:`jaccli.euler`.
"""

from __future__ import annotations

import math

import click
import numpy as np

from .options import CONVENTIONS, per_configuration, symbolic_options


def jacobian_report(model, fmt: str, short: bool, frame: str = "base"):
    """``jaccli jacobian --symbolic``: the 6×n J in closed form, rows [v; ω]."""
    from ..output import TWIST_ROWS
    from ..symbolic import symbolic_jacobian
    from .closed_forms import report

    title = f"J ({frame} frame, rows [v; w] of the tool origin)"
    return report(model, [("J", title, "J", TWIST_ROWS, model.variables, symbolic_jacobian(model, frame))],
                  fmt, short, {"frame": frame})


@click.command(epilog=CONVENTIONS)
@click.option("--frame", type=click.Choice(["base", "tool"]), default="base", show_default=True,
              help="Axes of both halves of J: base (as RTB jacob0) or tool (as RTB jacobe).")
@click.option("--analytic", type=click.Choice(["zyz"]), default=None,
              help="Also the analytic Jacobian J_a = blkdiag(I, B(phi, theta)^-1) J, rows "
                   "[vx vy vz phi_dot theta_dot psi_dot], with the Z-Y-Z angles of the tool "
                   "(first solution, theta in (0, 180); see `jaccli euler-zyz --help`). Base frame only.")
@symbolic_options(jacobian_report)
@per_configuration
def jacobian(chain, Q, frame, analytic):
    """The 6xn geometric Jacobian of the tool origin.

    Rows are vx vy vz wx wy wz ([v; w]); column i belongs to joint i:
    revolute [z_{i-1} x (O_n - O_{i-1}); z_{i-1}], prismatic [z_{i-1}; 0].

    With --analytic zyz: J_a = blkdiag(I3, B^-1) J maps qdot to [p_dot; phi_dot
    theta_dot psi_dot], where w = B(phi, theta) [phi_dot theta_dot psi_dot]^T and
    B = [[0, -s_phi, c_phi s_theta], [0, c_phi, s_phi s_theta], [1, 0, c_theta]].
    At theta = 0 or 180 (|sin theta| <= 1e-12) B is singular (det B = -sin theta):
    an error, since that is the representation singularity, not a robot one.
    JSON adds J_a, angles (rad) and analytic; table, csv and latex show J_a.

    \b
    Examples:
      jaccli jacobian planar-2r -q 30,45 --deg
      jaccli jacobian scara -q 0,90,0.1,0 --deg --format latex
      jaccli jacobian ur5 -q 0,-90,90,0,90,0 --deg --frame tool --json
      jaccli jacobian puma560 -q 0,45,-45,0,30,0 --deg --analytic zyz
      jaccli jacobian scara --symbolic --short --format latex
      jaccli jacobian puma560 --symbolic -q q1=0,q4=0
    """
    from ..kinematics import forward, jacobian_from_pose
    from ..output import TWIST_ROWS, Field, Result

    pose = forward(chain, Q)
    J = jacobian_from_pose(chain, pose, frame)
    if analytic:
        return _analytic_result(chain, pose, J, frame)
    title = f"J ({frame} frame, rows [v; w] of the tool origin)"
    return Result({"J": J}, constants={"frame": frame}, show=[Field("J", title, "J", TWIST_ROWS, chain.variables)])


def _analytic_result(chain, pose, J, frame):
    """jacobian --analytic zyz: J_a = blkdiag(I3, B^-1) J with the tool's first ZYZ solution."""
    from ..errors import InputError
    from ..euler import TOL, RepresentationSingular, analytic_jacobian, matrix_to_zyz
    from ..output import TWIST_ROWS, Field, Result

    if frame != "base":
        raise InputError("--analytic zyz uses the base-frame Jacobian (it maps qdot to the rates of the "
                         "base-frame pose): drop --frame tool")
    R = pose.T[:, :3, :3]
    solutions, singular = matrix_to_zyz(R, TOL)
    try:
        Ja = analytic_jacobian(J, R, TOL)
    except RepresentationSingular as exc:
        at = f" (configuration {int(np.argmax(singular)) + 1} of {len(R)})" if len(R) > 1 else ""
        raise InputError(f"--analytic zyz{at}: {exc}; use the geometric Jacobian here (omit --analytic)") from None
    angles = solutions[:, 0]
    deg = np.degrees(angles)

    def lines(i):
        out = [f"Z-Y-Z angles of the tool: phi = {deg[i, 0]:.6g}°, theta = {deg[i, 1]:.6g}°, psi = {deg[i, 2]:.6g}°"]
        if abs(math.sin(angles[i, 1])) < 1e-6:
            out.append("Note: near the representation singularity (theta = 0 or 180): the rate rows grow as "
                       "1/sin theta")
        return out

    rows = TWIST_ROWS[:3] + ["phi_dot", "theta_dot", "psi_dot"]
    title = "J_a (analytic, Z-Y-Z: rows [p_dot; phi_dot theta_dot psi_dot] of the tool)"
    return Result({"J": J, "J_a": Ja, "angles": angles}, constants={"frame": frame, "analytic": "zyz"},
                  show=[Field("J_a", title, "J_a", rows, chain.variables)], lines=lines)
