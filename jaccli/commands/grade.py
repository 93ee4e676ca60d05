"""jaccli grade: check homework answers against computed values.

In: an assignment file and submissions; out: the report (table or JSON), an optional
CSV, and the exit status. The grading itself is :mod:`jaccli.grade`.
"""

from __future__ import annotations

import sys

import click

from .options import SEED, Number, stderr


@click.command()
@click.argument("assignment")
@click.argument("submissions", nargs=-1)
@click.option("--rtol", type=Number(min=0), default=None,
              help="Relative tolerance for every question, overriding the files' "
                   "(default: the question's rtol, else the file's, else 1e-3).")
@click.option("--atol", type=Number(min=0), default=None,
              help="Absolute tolerance for every question, overriding the files' "
                   "(default: the question's atol, else the file's, else 1e-3).")
@click.option("--seed", type=SEED, default=0, show_default=True,
              help="Seed of the random points where expression answers are checked.")
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False), default=None,
              help="Also write one row per submission, graded or not, to FILE: name (the "
                   "file's student, else the file's stem), file, each question's points, total, "
                   "max_points, status (graded, or not graded: reason).")
@click.option("--gradescope", "gradescope_path", type=click.Path(dir_okay=False), default=None,
              help="Also write Gradescope's autograder results.json for the one submission to "
                   "FILE: score, output, and per question a test (name, score, max_score, output).")
@click.option("--sheet", "sheet_id", default=None, metavar="ID",
              help="Print student ID's problem sheet (each question with that student's values) "
                   "instead of grading.")
@click.option("--roster", type=click.Path(exists=True, dir_okay=False), default=None,
              help="With no --sheet: write one problem sheet per student id in FILE (one a line) "
                   "to sheet-ID.txt (.tex, .json) in the current folder.")
@click.option("--format", "sheet_format", type=click.Choice(["text", "latex"]), default="text", show_default=True,
              help="Of the problem sheets: plain text or a LaTeX document.")
@click.option("--json", "as_json", is_flag=True, help="The report as JSON (schemas/grade.schema.json).")
@click.option("--precision", type=click.IntRange(1, 17), default=4, show_default=True,
              help="Significant digits of expected and given values in the table.")
@click.option("--within-limits", is_flag=True,
              help="singularities questions: grade only the configurations within the joint "
                   "limits, as a question's limits: true.")
@click.option("--allow-paths", is_flag=True,
              help="Let the assignment's robot paths leave its folder (absolute paths, ../); "
                   "refused by default.")
def grade(assignment, submissions, rtol, atol, seed, csv_path, gradescope_path, sheet_id, roster, sheet_format,
          as_json, precision, within_limits, allow_paths):
    """Check homework answers against computed values: one file or a whole class.

    ASSIGNMENT lists questions (robot, q, quantity: fk, jacobian, det, singular,
    singularities, euler_zyz, tau, qdot, twist, ik, jdot, acceleration); each SUBMISSION gives
    `answers: {id: value}`. Without SUBMISSIONS the assignment's own answers
    are checked. Numbers agree when |given - expected| <= atol + rtol*|expected|
    elementwise; Euler angles are compared as rotations; expression answers
    (`-L1*sin(q1) - L2*sin(q1+q2)`) are evaluated at random joint and parameter
    values, never by eval. The file format: schemas/assignment.schema.json.
    A question's robot is a built-in name or a file in the assignment's folder
    (paths are relative to it; --allow-paths for others).

    Exit status: 0 every answer correct, 1 some answer wrong or missing,
    2 bad input (a malformed submission is reported by name; the others are
    still graded).

    \b
    Examples:
      jaccli grade examples/grade/assignment.yaml
      jaccli grade examples/grade/assignment.yaml examples/grade/student.yaml
      jaccli grade hw3.yaml submissions/*.yaml --csv grades.csv
      jaccli grade hw3.yaml alice.yaml --rtol 1e-2 --json
      jaccli grade hw3.yaml answers.yaml --gradescope results.json
      jaccli grade hw3.yaml --sheet s1234567 --format latex
    """
    from .. import grade as grading
    from ..output import write

    from ..errors import InputError

    if gradescope_path and len(submissions) > 1:
        raise InputError(f"--gradescope writes one submission's results; {len(submissions)} submissions given")
    if sheet_id is not None or roster:
        _sheets(assignment, sheet_id, roster, sheet_format, as_json, allow_paths)
        return
    task = grading.load_assignment(assignment, rtol, atol, allow_paths, within_limits)
    graded = grading.grade_files(task, list(submissions), seed)
    report = grading.report(task, graded, seed)
    if not as_json:
        report.footer = _tables(task, graded, precision)
    write(report, "json" if as_json else "table")
    for g in graded:
        if g.error:
            stderr(f"Error: {g.error} (not graded)")
    if csv_path:
        import csv

        from ..atomic import replacing

        with replacing(csv_path, f"--csv {csv_path}") as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
            csv.writer(fh).writerows(grading.csv_rows(task, graded))
    if gradescope_path:
        import json

        from ..atomic import replacing

        with replacing(gradescope_path, f"--gradescope {gradescope_path}") as tmp, \
                open(tmp, "w", encoding="utf-8") as fh:
            json.dump(grading.gradescope(task, graded[0]), fh, indent=2)
    sys.exit(grading.exit_status(graded))


def _sheets(assignment, sheet_id, roster, sheet_format, as_json, allow_paths) -> None:
    """--sheet ID: print one student's problem sheet; --roster FILE: write one per student."""
    import json
    import re

    from ..errors import InputError
    from ..grade import load_assignment
    from ..grade.sheets import sheet, sheet_latex, sheet_text

    def render(student: str) -> str:
        data = sheet(load_assignment(assignment, allow_paths=allow_paths, student=student))
        if as_json:
            return json.dumps(data, indent=2) + "\n"
        return sheet_latex(data) if sheet_format == "latex" else sheet_text(data)

    if sheet_id is not None:
        click.echo(render(str(sheet_id)), nl=False)
        return
    with open(roster, encoding="utf-8") as fh:
        ids = [line.strip() for line in fh if line.strip()]
    if not ids:
        raise InputError(f"--roster {roster}: no student ids (one a line)")
    ext = "json" if as_json else "tex" if sheet_format == "latex" else "txt"
    for student in ids:
        name = f"sheet-{re.sub(r'[^A-Za-z0-9_.-]', '_', student)}.{ext}"
        try:
            with open(name, "w", encoding="utf-8") as out:
                out.write(render(student))
        except OSError as exc:
            raise InputError(f"--roster: cannot write {name}: {exc.strerror or exc}") from None
        click.echo(name)


def _tables(task, graded, precision: int) -> list:
    """The table report: a table per submission (a line for one not graded), then a
    summary table when there are several."""
    from ..output import escape_markup

    out: list = []
    for g in graded:
        if g.error:
            out.append(f"[bold]{escape_markup(g.name)}[/bold]: not graded: {escape_markup(g.error)}")
        else:
            out.append(lambda g=g: _submission_table(task, g, precision))
    if len(graded) > 1:
        out.append(lambda: _summary_table(task, graded))
    return out


_STYLE = {"correct": "green", "wrong": "red", "missing": "yellow", "invalid": "red"}


def _submission_table(task, g, precision: int):
    from rich.console import Group
    from rich.markup import escape
    from rich.table import Table

    from ..grade.report import compact, points_text

    who = f" ({g.student})" if g.student else ""
    total = sum(q.points for q in task.questions)
    table = Table(title=escape(f"{g.name}{who}: {points_text(g.points)} / {points_text(total)} points"),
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
                      f"{points_text(c.points)}/{points_text(c.max_points)}", err, escape(detail))
    parts: list = [table]
    if g.unknown:
        more = f" and {len(g.unknown) - 10} more" if len(g.unknown) > 10 else ""
        parts.append(f"answers to no question: {escape(', '.join(k[:40] for k in g.unknown[:10]))}{more}")
    return Group(*parts)


def _summary_table(task, graded):
    from rich.markup import escape
    from rich.table import Table

    from ..grade.report import scores, summary_line

    table = Table(title=f"Summary: {summary_line(graded)}", title_justify="left")
    table.add_column("file")
    for q in task.questions:
        table.add_column(escape(q.id), justify="right")
    table.add_column("total", justify="right")
    for g in graded:
        table.add_row(*map(escape, [g.name] + scores(task, g)))
    return table
