"""Grading homework answers against the values jaccli computes: ``jaccli grade``.

An *assignment* (YAML or JSON, ``schemas/assignment.schema.json``) lists questions: a
robot, optional parameter overrides, a configuration ``q`` and the quantity asked. A
*submission* gives ``answers``: question id → value. One file may hold both.

Each quantity is one small function ``expected_<quantity>(chain, Q, opts)`` that computes
the expected value for a batch ``Q`` of shape (N, n); the same function serves the
question's own configuration and the random points at which expression answers are
checked. Comparisons:

* numbers, elementwise: ``|given − expected| ≤ atol + rtol·|expected|``
  (:data:`DEFAULT_RTOL`, :data:`DEFAULT_ATOL`; per question, per file or ``--rtol/--atol``);
  a wrong shape is a wrong answer that says so;
* ``euler_zyz`` as rotations: ``Rz(φ) Ry(θ) Rz(ψ)`` of the answer against the tool
  rotation from fk, entrywise with the same tolerances, so either regular solution,
  angles ± 2π and, at θ = 0 or π, any φ, ψ with the right sum or difference are right;
* ``singular``: true/false against the rank test of :func:`jaccli.singular.measures`;
* ``singularities``: the answered conditions as a set of configurations (see
  :func:`grade_singularities`);
* expression answers (strings naming joint variables or parameters): evaluated by
  :mod:`jaccli.expr` (never ``eval``) at random joint values and random parameter values,
  and compared with the quantity computed at the same values.

The stages a submission passes through, one module each:

* :mod:`.files`: reading and validating the assignment and submission files;
* :mod:`.quantities`: the expected values, computed through the numeric modules;
* :mod:`.points`: the random points where expression answers are checked;
* :mod:`.answers`: evaluating answers and comparing them with the expected values;
* :mod:`.singular_sets`: ``singularities`` answers against the robot's singular set;
* :mod:`.submissions`: one submission's answers dispatched to their comparisons;
* :mod:`.report`: the report (table, JSON), the CSV rows, Gradescope's results.json and the exit status.
"""

from __future__ import annotations

from .answers import Check
from .files import DEFAULT_ATOL, DEFAULT_RTOL, Assignment, Question, load_answers, load_assignment
from .points import PARAMETER_DRAWS, Q_DRAWS, Sample, samples
from .quantities import QUANTITIES
from .report import csv_rows, exit_status, gradescope, report
from .submissions import Graded, grade_answer, grade_files, grade_submission

__all__ = ["Assignment", "Check", "DEFAULT_ATOL", "DEFAULT_RTOL", "Graded", "PARAMETER_DRAWS", "QUANTITIES",
           "Q_DRAWS", "Question", "Sample", "csv_rows", "exit_status", "grade_answer", "gradescope", "grade_files",
           "grade_submission", "load_answers", "load_assignment", "report", "samples"]
