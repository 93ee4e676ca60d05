"""jaccli fk: the tool transform T (and with --all every link frame T_0^i).

In: the chain and Q (N, n) from :func:`per_configuration`; out: a Result with T (N, 4, 4)
and its table fields. With --symbolic: :func:`fk_report`, the closed form.
"""

from __future__ import annotations

import click

from .options import CONVENTIONS, per_configuration, symbolic_options


def fk_report(model, fmt: str, short: bool, all_frames: bool = False):
    """``jaccli fk --symbolic``: T (and with ``all_frames`` every T_0^i) in closed form."""
    from ..output import T_COLS, T_ROWS
    from ..symbolic import symbolic_fk
    from .closed_forms import report

    T, link_frames = symbolic_fk(model, all_frames=True)
    shown = [("T", f"T: base -> tool ({model.name})", "T", T_ROWS, T_COLS, T)]
    data = {}
    if all_frames:
        names = [f"T_0^{k + 1}" for k in range(len(link_frames))]
        shown = [(name, f"{name}: link frame of {joint}", f"T_0^{{{k + 1}}}", T_ROWS, T_COLS, F)
                 for k, (name, joint, F) in enumerate(zip(names, model.variables, link_frames))] + shown
    rep = report(model, shown, fmt, short, data)
    if all_frames:
        rep.data["frames"] = [{"joint": joint, "T": rep.data.pop(name)}
                              for name, joint in zip(names, model.variables)]
    return rep


@click.command(epilog=CONVENTIONS)
@click.option("--all", "all_frames", is_flag=True, help="Also give every link frame T_0^i.")
@symbolic_options(fk_report)
@per_configuration
def fk(chain, Q, all_frames):
    """Forward kinematics: the 4x4 transform base -> tool.

    Columns of T are the tool's x, y, z axes (n, o, a) and origin p, in base
    coordinates. With --all, also each joint's link frame T_0^i (DH frame i),
    the frames the Jacobian is built from.

    \b
    Examples:
      jaccli fk planar-2r -q 30,45 --deg
      jaccli fk puma560 -q 0,45,-45,0,30,0 --deg --all --format latex
      jaccli fk stanford -q 0,0,0.5,0,0,0 --json | jq .T
      jaccli fk planar-2r --symbolic --short
    """
    from ..kinematics import forward
    from ..output import T_COLS, T_ROWS, Field, Result

    pose = forward(chain, Q, frames=all_frames)
    result = Result({"T": pose.T}, show=[Field("T", f"T: base -> tool ({chain.name})", "T", T_ROWS, T_COLS)])
    if all_frames:
        names = [j.name for j in chain.joints]
        result.fields["frames"] = [[{"joint": name, "T": F[k]} for k, name in enumerate(names)]
                                   for F in pose.frames]
        frames = [Field(f"T_0^{k + 1}", f"T_0^{k + 1}: link frame of {name}", f"T_0^{{{k + 1}}}", T_ROWS, T_COLS)
                  for k, name in enumerate(names)]
        result.matrices = {f.name: pose.frames[:, k] for k, f in enumerate(frames)}
        result.show = frames + result.show
    return result
