"""``jaccli dh``: the Denavit–Hartenberg table of any serial chain (numbers: :mod:`jaccli.dh`)."""

from __future__ import annotations

import json
import math

import click
import numpy as np

from .options import robot_options

FORMATS = ("table", "json", "latex", "yaml")

STANDARD = "A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)"
MODIFIED = "A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)"

HELP = f"""The Denavit-Hartenberg table of any serial chain, exact: checked by fk.

ROBOT is a URDF (the chain from --base to --tip), a chain-form or DH file (a
DH file in the other convention is converted), or a built-in. The table comes
with the constant base and tool transforms that make its fk the robot's own.

At the zero configuration each joint axis is a line; between consecutive axes
the common normal gives a and alpha (skew: the unique normal; intersecting:
a = 0, x along z_(i-1) x z_i; parallel: the normal placed so that d = 0;
coincident: a = alpha = 0); the notes name each row's case. z axes are the
joint axes with their sign; each x is signed so that theta offsets lie in
(-90, 90] deg. Frame 0 is on axis 1 nearest the base origin; the last standard
frame is the tool frame when that is a DH frame. Residue below 1e-12 is shown
as the exact 0 or +-90 deg. Axes within 1e-6 rad of parallel are taken as
parallel, and the output says so (not exact). The table's fk is compared with
the robot's at 64 configurations. Where nearly parallel axes cost digits (their
common normal lies far away) the table is flagged ill-conditioned in the notes
and JSON, exit 0; exit 1 only if the table differs beyond what they explain.

\b
Conventions:
  standard    {STANDARD}
  modified    {MODIFIED}
              (Craig; the row holds a_(i-1), alpha_(i-1))
  transform   T = base * A_1(q_1) ... A_n(q_n) * tool
  variables   revolute theta_i = q_i + offset, prismatic d_i = q_i + offset;
              a mimic joint's = multiplier * its source's + offset
  units       table: degrees and the file's length unit; JSON, yaml: radians

\b
--format: table (default), json (schemas/dh.schema.json), latex (a tabular
for homework), yaml (a jaccli DH robot file: the same fk and Jacobians).

\b
Examples:
  jaccli dh tests/data/urdf/ur5.urdf --tip tool0
  jaccli dh tests/data/urdf/panda.urdf --tip panda_link8 --convention modified
  jaccli dh tests/data/urdf/ur5.urdf --tip tool0 --format yaml > ur5-dh.yaml
  jaccli dh puma560 --convention modified --format latex
"""


def _degrees(v: float, precision: int) -> str:
    """An angle in degrees: exact multiples of 90 deg as whole numbers."""
    deg = math.degrees(v)
    if v in (0.0, math.pi / 2, -math.pi / 2, math.pi):
        return f"{round(deg):d}°"
    return _decimal(deg, precision) + "°"


def _decimal(v: float, precision: int) -> str:
    s = f"{v:.{precision}f}".rstrip("0").rstrip(".")
    return "0" if s in ("", "-0") else s


def _angle_cell(v: float, precision: int, latex: bool) -> str:
    text = _degrees(v, precision)
    return "$" + text.replace("°", "^\\circ") + "$" if latex else text


def _signed(v: float, text: str) -> str:
    return "" if v == 0 else (f" - {text.lstrip('-')}" if v < 0 else f" + {text}")


def variable_text(row, var: str, precision: int, latex: bool = False) -> str:
    """``q1``, ``q1 + 90°``, ``2·q1 + 10°``: a row's variable (θ or d) in terms of q."""
    angle = row.type == "revolute"
    def show(v):
        if not angle:
            return _decimal(v, precision)
        return _degrees(v, precision).replace("°", "^\\circ") if latex else _degrees(v, precision)

    if row.mimic is None:
        return var + _signed(row.offset, show(abs(row.offset)))
    _, m, o = row.mimic
    times = "" if m == 1 else ("-" if m == -1 else _decimal(m, precision) + (" " if latex else "·"))
    return times + var + _signed(o, show(abs(o)))


def _transform_text(T: np.ndarray, precision: int) -> str:
    from ..chainfile import xyz_rpy_of
    from ..dh import snap_angle

    if np.array_equal(T, np.eye(4)):
        return "identity"
    xyz, rpy = xyz_rpy_of(T)
    return ("xyz (" + ", ".join(_decimal(v, precision) for v in xyz) + "), rpy ("
            + ", ".join(_degrees(snap_angle(v), precision) for v in rpy) + ")")


CASE_TEXT = {
    "skew": "skew axes {}: the unique common normal",
    "intersecting": "axes {} intersect: a = 0, x along z x z'",
    "parallel": "axes {} parallel: normal placed so that d = 0",
    "nearly parallel": "axes {} nearly parallel: taken as parallel",
    "coincident": "axes {} coincide: a = alpha = 0",
    "tool": "the last frame is the tool frame",
    "tool origin": "the last frame at the tool origin",
    "base": "frame 0 on axis 1: a_0 = alpha_0 = 0",
}


def case_notes(table) -> list[str]:
    """One line per row: the case of the normal whose a, alpha the row holds."""
    shift = 0 if table.convention == "standard" else -1
    out = []
    for k, row in enumerate(table.rows):
        i = k + 1 + shift  # the first of the two axes
        pair = f"{i}-{i + 1}"
        text = CASE_TEXT[row.case].format(pair)
        if row.type == "prismatic":
            text += "; prismatic: d is the variable"
        out.append(f"{row.name}: {text}")
    return out


ILL = 1e-12  # an fk difference above this, where axes are nearly parallel, flags the table ill-conditioned


def ill_conditioned(table, difference: float) -> list[dict]:
    """The nearly parallel pairs of ``table`` when its fk lost digits (``difference`` above
    :data:`ILL`), each with the accuracy reached; [] otherwise."""
    if difference <= ILL:
        return []
    return [{k: v for k, v in p.items() if k != "expected"} | {"accuracy": difference} for p in table.near]


def ill_notes(pairs: list[dict]) -> list[str]:
    """One note per ill-conditioned pair: joints, angle, the normal's distance, accuracy."""
    out = []
    for p in pairs:
        kind = "antiparallel" if p["antiparallel"] else "parallel"
        far = "would lie" if p["taken_as_parallel"] else "lies"
        out.append(f"ill-conditioned: axes {p['axes'][0]}-{p['axes'][1]} ({p['joints'][0]}, {p['joints'][1]}) "
                   f"are {p['from_parallel']:.2g} rad from {kind} (angle {math.degrees(p['angle']):.6g}°); "
                   f"their common normal {far} {p['normal_distance']:.6g} away; fk reproduced to "
                   f"{p['accuracy']:.1e} (a known limit of DH for nearly parallel axes)")
    return out


def renames(table, doc: dict) -> str:
    """'' when the DH file ``doc`` keeps every joint name of ``table``; else the sentence
    that maps each changed one (a DH file's names are identifiers, ``[A-Za-z_][A-Za-z0-9_]*``:
    give -q by position, or by the new name, for that file)."""
    new = [j["name"] for j in doc["joints"]] + [j["name"] for j in doc.get("off_chain", [])]
    old = [r.name for r in table.rows] + [v.name for v in table.off_chain]
    changed = [f"{json.dumps(a)} -> {b}" for a, b in zip(old, new) if a != b]
    return ("joint names made identifiers for this DH file (-q NAME=VALUE takes the new names): "
            + ", ".join(changed)) if changed else ""


def report(table, chain, fmt: str, precision: int, difference: float):
    """The Report of ``table`` (from ``chain``) in ``fmt``; ``difference`` is the fk check."""
    from ..dh import to_document
    from ..output import Block, Report, escape_markup

    ill = ill_conditioned(table, difference)
    if fmt == "yaml":
        doc = to_document(table)
        head = [f"jaccli DH robot file ({table.convention}) of {table.source}: "
                f"fk equal to the source's to {difference:.1e}"]
        renamed = renames(table, doc)
        if renamed:  # a DH file's joint names are identifiers: say which changed, in the file too
            doc["description"] = renamed
        return Report(doc, header=head + [f"note: {n}" for n in table.notes + ill_notes(ill)]
                      + ([f"note: {renamed}"] if renamed else []))
    variables = {name: k + 1 for k, name in enumerate(chain.variables)}
    mod = table.convention == "modified"
    latex = fmt == "latex"
    sub = "{i-1}" if mod else "i"
    if latex:
        cols = [f"$a_{sub}$", f"$\\alpha_{sub}$", "$d_i$", "$\\theta_i$"]
    else:
        cols = ["type", "a_{i-1}" if mod else "a", "alpha_{i-1}" if mod else "alpha", "d", "theta"]
    cells = []
    for row in table.rows:
        var_name = row.mimic[0] if row.mimic else row.name
        k = variables[var_name]
        var = f"q_{{{k}}}" if latex else f"q{k}"
        value = variable_text(row, var, precision, latex)
        if latex:
            value = f"${value}$"
        rev = row.type == "revolute"
        entries = [_decimal(row.a, precision), _angle_cell(row.alpha, precision, latex),
                   _decimal(row.d, precision) if rev else value,
                   value if rev else _angle_cell(row.theta, precision, latex)]
        cells.append(entries if latex else [row.type[0].upper()] + entries)
    names = [r.name.replace("_", "\\_") if latex else r.name for r in table.rows]
    formula = MODIFIED if mod else STANDARD
    title = f"{table.convention} DH: {formula}; q_k: variable k"
    block = Block(title, "joint" if latex else "", cells, names, cols, kind="tabular")
    data = {"robot": chain.name, "source": chain.source, "convention": table.convention,
            "joints": chain.variables,
            "table": [_row_json(r) for r in table.rows],
            "base": table.base, "tool": table.tool, "notes": case_notes(table) + table.notes + ill_notes(ill),
            "exact": not table.approximate, "fk_difference": difference, "ill_conditioned": ill}
    kind = f"{chain.table[0]['parent']} -> {chain.table[-1]['tip']} of " if (
        chain.table and chain.table[0].get("parent") and chain.table[-1].get("tip")) else ""
    header = [f"[bold]{escape_markup(chain.name)}[/bold]: {table.convention} DH table of "
              f"{escape_markup(kind + chain.source)}"]
    if latex:
        from ..output import T_COLS, T_ROWS

        constants = [Block(f"{key} (constant)", key, T, T_ROWS, T_COLS)
                     for key, T in (("base", table.base), ("tool", table.tool)) if not np.array_equal(T, np.eye(4))]
        return Report(data, [block] + constants)
    footer = [f"base: {_transform_text(table.base, precision)}",
              f"tool: {_transform_text(table.tool, precision)}"]
    footer += [escape_markup(line) for line in case_notes(table) + table.notes + ill_notes(ill)]
    check = (f"fk equals the robot's to {difference:.1e} at 64 configurations"
             + ("" if not table.approximate else " (not exact: axes taken as parallel)")
             + ("" if not ill else " (ill-conditioned: nearly parallel axes, see the notes)"))
    return Report(data, [block], header=header, footer=footer + [check])


def _row_json(row) -> dict:
    out = row.as_dict()
    if row.mimic is not None:
        out["mimic"] = dict(zip(("joint", "multiplier", "offset"), row.mimic))
    out["limits"] = None if row.limits is None else list(row.limits)
    return out


@click.command(help=HELP)
@robot_options
@click.option("--convention", type=click.Choice(["standard", "modified"]), default="standard", show_default=True,
              help="standard: A_i = Rz Tz Tx Rx; modified (Craig): A_i = Rx Tx Rz Tz.")
@click.option("--format", "fmt", type=click.Choice(FORMATS), default="table", show_default=True,
              help="Output format (yaml: a jaccli DH robot file).")
@click.option("--json", "as_json", is_flag=True, help="Shorthand for --format json.")
@click.option("--precision", type=click.IntRange(0, 17), default=6, show_default=True,
              help="Decimals in table and latex output.")
def dh(chain, convention, fmt, as_json, precision):
    from .. import dh as core
    from ..output import write

    table = core.extract(chain, convention)
    difference = core.fk_difference(chain, core.to_chain(table))
    fmt = "json" if as_json else fmt
    write(report(table, chain, fmt, precision, difference), fmt, precision)
    if difference > max(CHECK, 1e3 * core.expected_error(table)):
        raise click.exceptions.Exit(_mismatch(difference))


CHECK = 1e-9
"""A table whose fk differs by more than this, and by more than a thousand times what its
nearly parallel axes explain (:func:`jaccli.dh.expected_error`), is a failure (exit 1)."""


def _mismatch(difference: float) -> int:
    click.echo(f"Error: the DH table's fk differs from the robot's by {difference:.2g}; "
               "please report this robot", err=True)
    return 1
