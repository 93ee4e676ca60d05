"""The grading report's data, the CSV rows and the exit status.

In: the :class:`Assignment` and the :class:`Graded` submissions. Out: a
:class:`jaccli.output.Report` (``schemas/grade.schema.json``), CSV rows (name, file, each
question's points, total, max_points, status), Gradescope's results.json, and the exit status (0 all correct, 1 otherwise, 2 a file
that could not be graded). The tables are the command's (:mod:`jaccli.commands.grade`).
"""

from __future__ import annotations

import numpy as np

from .files import Assignment
from .submissions import Graded


def report(assignment: Assignment, graded: list[Graded], seed: int):
    """The :class:`jaccli.output.Report` of a grading run: its ``data``
    (``schemas/grade.schema.json``); the table's footer is the command's
    (:mod:`jaccli.commands.grade`)."""
    from ..output import Report

    data = {"assignment": assignment.path, "seed": seed,
            "questions": [{"id": q.id, "quantity": q.quantity, "robot": q.robot, "points": q.points,
                           "rtol": q.rtol, "atol": q.atol} for q in assignment.questions],
            "submissions": [g.as_dict(assignment) for g in graded],
            "summary": {"submissions": len(graded), "all_correct": sum(g.all_correct for g in graded),
                        "graded": sum(g.error is None for g in graded),
                        "not_graded": sum(g.error is not None for g in graded),
                        "errors": sum(g.error is not None for g in graded),
                        "max_points": sum(q.points for q in assignment.questions)}}
    return Report(data)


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


def points_text(x: float) -> str:
    """Points as written in the tables and the CSV: ``3``, ``1.5``."""
    return f"{x:g}"


def summary_line(graded: list[Graded]) -> str:
    """``5 submissions: 4 graded, 1 not graded``."""
    bad = sum(g.error is not None for g in graded)
    return f"{len(graded)} submissions: {len(graded) - bad} graded, {bad} not graded"


def scores(assignment: Assignment, g: Graded) -> list[str]:
    """Each question's points and the total (empty cells for a submission not graded)."""
    if g.error:
        return [""] * (len(assignment.questions) + 1)
    return [points_text(c.points) for c in g.checks] + [points_text(g.points)]


def csv_rows(assignment: Assignment, graded: list[Graded]) -> list[list[str]]:
    """Header and one row per submission, graded or not: name (the file's ``student``,
    else the file's stem, as JSON's ``name``), file, each question's points, total,
    max_points, status (``graded`` or ``not graded: reason``)."""
    rows = [["name", "file"] + [q.id for q in assignment.questions] + ["total", "max_points", "status"]]
    maximum = points_text(sum(q.points for q in assignment.questions))
    for g in graded:
        status = f"{g.status}: {g.error}" if g.error else g.status
        rows.append([g.label, g.name] + scores(assignment, g) + [maximum, status])
    return rows


def gradescope(assignment: Assignment, g: Graded) -> dict:
    """Gradescope's autograder ``results.json`` for one submission: ``score``, ``output``
    (who, the points, or why not graded) and ``tests``, one per question: ``name`` (the
    question id), ``score``, ``max_score``, ``output`` (the verdict and its message)."""
    maximum = sum(q.points for q in assignment.questions)
    if g.error:
        return {"score": 0.0, "output": f"{g.label}: {g.status}: {g.error}", "tests": []}
    tests = [{"name": c.id, "score": c.points, "max_score": c.max_points,
              "output": f"{c.verdict}: {c.message}" if c.message else c.verdict} for c in g.checks]
    return {"score": g.points, "output": f"{g.label}: {points_text(g.points)} / {points_text(maximum)} points",
            "tests": tests}


def exit_status(graded: list[Graded]) -> int:
    """0 every answer correct, 1 some answer wrong, 2 a submission could not be read."""
    if any(g.error for g in graded):
        return 2
    return 0 if all(g.all_correct for g in graded) else 1
