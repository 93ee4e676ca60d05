"""jaccli info: the parsed robot as a table (DH table, or the chain of a URDF/chain file).

In: a loaded Chain; out: a Report with the chain's data and its rich table and notes.
"""

from __future__ import annotations

import math

import click

from .options import CONVENTIONS, robot_options, output_options


KINDS = {"standard": "standard DH", "modified": "modified DH", "urdf": "URDF chain", "chain": "chain form"}


@click.command(epilog=CONVENTIONS)
@robot_options
@output_options
def info(chain):
    """The parsed robot: joints, types, DH values or URDF origins, limits, mimics, DOF.

    Angles in the table are in degrees; JSON gives radians. For a URDF (and a chain-form
    file) each row is a moving joint: its origin (xyz, rpy) from the previous moving
    link with the fixed joints folded in, axis, limits, and the joint it mimics
    (theta = multiplier * theta_source + offset).

    \b
    Examples:
      jaccli info puma560
      jaccli info examples/planar-2r.yaml -p L1=2 --json
      jaccli info tests/data/urdf/panda.urdf --tip panda_hand
    """
    from ..output import Report, escape_markup

    rows = [dict(r) for r in chain.table]
    data = {"robot": chain.name, "joints": chain.variables, "dof": chain.dof,
            "convention": chain.convention, "source": chain.source, "table": rows,
            "base": chain.base, "tool": chain.tool}
    kind = KINDS.get(chain.convention, chain.convention)
    if chain.table and chain.table[0].get("parent") and chain.table[-1].get("tip"):
        kind += f" {chain.table[0]['parent']} -> {chain.table[-1]['tip']}"
    report = Report(data, header=[f"[bold]{escape_markup(chain.name)}[/bold]: {chain.dof} DOF, "
                                  f"{kind}, from {escape_markup(chain.source)}"])
    if chain.convention in ("urdf", "chain"):
        report.footer = [lambda: _chain_table(chain)] + [escape_markup(line) for line in _chain_notes(chain)]
    else:
        report.footer = [lambda: _info_table(chain)]
    return report


def _fmt_angle(v):
    return "" if v is None else f"{math.degrees(v):.5g}°"


def _fmt_length(v):
    return "" if v is None else f"{v:.6g}"


def _fmt_limits(lim, angle: bool):
    fmt_ = _fmt_angle if angle else _fmt_length
    return "" if not lim else f"{fmt_(lim[0])} .. {fmt_(lim[1])}"


def _info_table(chain):
    from rich.table import Table

    ang, length = _fmt_angle, _fmt_length
    mod = chain.convention == "modified"
    table = Table(title=f"DH table ({chain.convention})", title_justify="left")
    for col in ["joint", "type", "a_{i-1}" if mod else "a", "alpha_{i-1}" if mod else "alpha",
                "d", "theta", "offset", "limits"]:
        table.add_column(col, justify="left" if col in ("joint", "type") else "right")
    for r in chain.table:
        rev = r["type"] == "revolute"
        table.add_row(r["name"], r["type"], length(r["a"]), ang(r["alpha"]),
                      "q" if not rev else length(r["d"]), "q" if rev else ang(r["theta"]),
                      ang(r["offset"]) if rev else length(r["offset"]), _fmt_limits(r.get("limits"), rev))
    return table


def _mimic_text(m) -> str:
    """``2·q1 + 0.1``: the right-hand side of a mimic joint's theta = multiplier * theta_source + offset."""
    off = m["offset"]
    off_s = "" if off == 0 else f" {'+' if off > 0 else '-'} {abs(off):.6g}"
    return f"{m['multiplier']:.6g}·{m['joint']}{off_s}"


def _chain_table(chain):
    from rich.markup import escape
    from rich.table import Table

    table = Table(title="Chain: each origin from the previous moving link (fixed joints folded in)",
                  title_justify="left")
    for col in ("joint", "type", "xyz", "rpy", "axis", "limits"):
        table.add_column(col, justify="left", no_wrap=col == "joint")
    for r in chain.table:
        angle = r["type"] != "prismatic"
        table.add_row(escape(r["name"]), r["type"], " ".join(f"{v:.6g}" for v in r["xyz"]),
                      " ".join(_fmt_angle(v) for v in r["rpy"]), " ".join(f"{v:.4g}" for v in r["axis"]),
                      _fmt_limits(r.get("limits"), angle))
    return table


def _chain_notes(chain) -> list[str]:
    out = []
    for r in chain.table:
        if r.get("mimic"):
            out.append(f"{r['name']} mimics {r['mimic']['joint']}: "
                       f"theta = {_mimic_text(r['mimic'])} (no -q value; its Jacobian column adds into "
                       f"{r['mimic']['joint']}'s)")
        if r.get("folded"):
            out.append(f"{r['name']}: fixed joints folded into its origin: {', '.join(r['folded'])}")
        if r.get("note"):
            out.append(f"{r['name']}: {r['note']}")
    return out
