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
                   "file's student, else the file), file, each question's points, total, "
                   "status (graded, or not graded: reason).")
@click.option("--json", "as_json", is_flag=True, help="The report as JSON (schemas/grade.schema.json).")
@click.option("--precision", type=click.IntRange(1, 17), default=4, show_default=True,
              help="Significant digits of expected and given values in the table.")
@click.option("--allow-paths", is_flag=True,
              help="Let the assignment's robot paths leave its folder (absolute paths, ../); "
                   "refused by default.")
def grade(assignment, submissions, rtol, atol, seed, csv_path, as_json, precision, allow_paths):
    """Check homework answers against computed values: one file or a whole class.

    ASSIGNMENT lists questions (robot, q, quantity: fk, jacobian, det, singular,
    singularities, euler_zyz, tau, qdot, twist); each SUBMISSION gives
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
    """
    from .. import grade as grading
    from ..output import write

    task = grading.load_assignment(assignment, rtol, atol, allow_paths)
    graded = grading.grade_files(task, list(submissions), seed)
    write(grading.report(task, graded, seed, precision), "json" if as_json else "table")
    for g in graded:
        if g.error:
            stderr(f"Error: {g.error} (not graded)")
    if csv_path:
        import csv

        try:
            with open(csv_path, "w", newline="", encoding="utf-8") as fh:
                csv.writer(fh).writerows(grading.csv_rows(task, graded))
        except OSError as exc:
            from ..errors import InputError

            raise InputError(f"--csv {csv_path}: cannot write: {exc.strerror or exc}") from None
    sys.exit(grading.exit_status(graded))
