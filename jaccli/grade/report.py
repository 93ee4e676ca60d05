"""The grading report (table or JSON), the CSV rows and the exit status.

In: the :class:`Assignment` and the :class:`Graded` submissions. Out: a
:class:`jaccli.output.Report` (``schemas/grade.schema.json``), CSV rows (name, file, each
question's points, total, status), and the exit status (0 all correct, 1 otherwise, 2 a file
that could not be graded).
"""

from __future__ import annotations

import numpy as np

from .files import Assignment
from .submissions import Graded


def report(assignment: Assignment, graded: list[Graded], seed: int, precision: int = 4):
    """The :class:`jaccli.output.Report` of a grading run (``schemas/grade.schema.json``)."""
    from ..output import Report, escape_markup

    data = {"assignment": assignment.path, "seed": seed,
            "questions": [{"id": q.id, "quantity": q.quantity, "robot": q.robot, "points": q.points,
                           "rtol": q.rtol, "atol": q.atol} for q in assignment.questions],
            "submissions": [g.as_dict(assignment) for g in graded],
            "summary": {"submissions": len(graded), "all_correct": sum(g.all_correct for g in graded),
                        "graded": sum(g.error is None for g in graded),
                        "not_graded": sum(g.error is not None for g in graded),
                        "errors": sum(g.error is not None for g in graded),
                        "max_points": sum(q.points for q in assignment.questions)}}
    out = Report(data)
    for g in graded:
        if g.error:
            out.footer.append(f"[bold]{escape_markup(g.name)}[/bold]: not graded: {escape_markup(g.error)}")
        else:
            out.footer.append(lambda g=g: _submission_table(assignment, g, precision))
    if len(graded) > 1:
        out.footer.append(lambda: _summary_table(assignment, graded))
    return out


def _num(x: float, precision: int) -> str:
    return f"{x:.{precision}g}"


def compact(x, precision: int = 4) -> str:
    """A value in a table cell: ``[[0.866, -0.5], [0.5, 0.866]]``."""
    if x is None:
        return ""
    if isinstance(x, (bool, np.bool_, str)):
        return str(x).lower() if isinstance(x, (bool, np.bool_)) else x
    if isinstance(x, list) and all(isinstance(v, str) for v in x):
        return "; ".join(x)
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        return _num(0.0 if abs(float(a)) < 1e-12 else float(a), precision)
    return "[" + ", ".join(compact(v, precision) for v in a) + "]"


_STYLE = {"correct": "green", "wrong": "red", "missing": "yellow", "invalid": "red"}


def _points(x: float) -> str:
    return f"{x:g}"


def _submission_table(assignment: Assignment, g: Graded, precision: int):
    from rich.console import Group
    from rich.markup import escape
    from rich.table import Table

    who = f" ({g.student})" if g.student else ""
    total = sum(q.points for q in assignment.questions)
    table = Table(title=escape(f"{g.name}{who}: {_points(g.points)} / {_points(total)} points"),
                  title_justify="left")
    for col, just in (("id", "left"), ("verdict", "left"), ("points", "right"), ("max error", "right"),
                      ("detail", "left")):
        table.add_column(col, justify=just)  # type: ignore[arg-type]  # the literals just above
    for c in g.checks:
        detail = c.message
        if c.verdict == "wrong" and c.expected is not None:
            detail += f"\nexpected {compact(c.expected, precision)}\ngiven    {compact(c.given, precision)}"
        err = "" if c.max_error is None else f"{c.max_error:.2g}"
        table.add_row(escape(c.id), f"[{_STYLE[c.verdict]}]{c.verdict}[/]",
                      f"{_points(c.points)}/{_points(c.max_points)}", err, escape(detail))
    parts: list = [table]
    if g.unknown:
        more = f" and {len(g.unknown) - 10} more" if len(g.unknown) > 10 else ""
        parts.append(f"answers to no question: {escape(', '.join(k[:40] for k in g.unknown[:10]))}{more}")
    return Group(*parts)


def _summary_table(assignment: Assignment, graded: list[Graded]):
    from rich.markup import escape
    from rich.table import Table

    table = Table(title=f"Summary: {summary_line(graded)}", title_justify="left")
    table.add_column("file")
    for q in assignment.questions:
        table.add_column(escape(q.id), justify="right")
    table.add_column("total", justify="right")
    for g in graded:
        table.add_row(*map(escape, [g.name] + _scores(assignment, g)))
    return table


def summary_line(graded: list[Graded]) -> str:
    """``5 submissions: 4 graded, 1 not graded``."""
    bad = sum(g.error is not None for g in graded)
    return f"{len(graded)} submissions: {len(graded) - bad} graded, {bad} not graded"


def _scores(assignment: Assignment, g: Graded) -> list[str]:
    """Each question's points and the total (empty cells for a submission not graded)."""
    if g.error:
        return [""] * (len(assignment.questions) + 1)
    return [_points(c.points) for c in g.checks] + [_points(g.points)]


def csv_rows(assignment: Assignment, graded: list[Graded]) -> list[list[str]]:
    """Header and one row per submission, graded or not: name (the file's ``student``,
    else the file), file, each question's points, total, status (``graded`` or
    ``not graded: reason``)."""
    rows = [["name", "file"] + [q.id for q in assignment.questions] + ["total", "status"]]
    for g in graded:
        status = f"not graded: {g.error}" if g.error else "graded"
        rows.append([g.student or g.name, g.name] + _scores(assignment, g) + [status])
    return rows


def exit_status(graded: list[Graded]) -> int:
    """0 every answer correct, 1 some answer wrong, 2 a submission could not be read."""
    if any(g.error for g in graded):
        return 2
    return 0 if all(g.all_correct for g in graded) else 1
