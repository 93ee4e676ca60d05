"""Grading a submission: each answer dispatched to its comparison.

In: an :class:`Assignment` and a submission's answers (or submission file paths).
Out: a :class:`Graded` per submission (its :class:`Check` s, or the error that kept the
file from being graded).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError
from ..expr import ExprError
from .answers import Check, Invalid, grade_bool, grade_expression, grade_numbers, names_in
from .files import Assignment, Question, Unreadable, edit_distance, load_answers
from .points import samples
from .singular_sets import grade_singularities


#: A quoted value in a message (a repr, 'text' or "text", with backslash escapes).
_QUOTED = re.compile(r"'(?:[^'\\\n]|\\.)*'|\"(?:[^\"\\\n]|\\.)*\"")


def shorten_values(message: str, n: int = 60) -> str:
    """``message`` with each quoted value longer than ``n`` characters cut to its first 40
    and last 8, and its length: ``'xxxx…xx' (1201 characters)``. A hostile answer is
    echoed by its error messages (sometimes twice); the report stays readable."""
    def cut(m):
        text = m.group()
        if len(text) <= n:
            return text
        inner = text[1:-1]
        return f"{text[0]}{inner[:40]}…{inner[-8:]}{text[0]} ({len(inner)} characters)"

    return _QUOTED.sub(cut, message)


def grade_answer(q: Question, answer, seed: int) -> Check:
    """Grade one answer to question ``q``; long values its message quotes are shortened
    (:func:`shorten_values`)."""
    check = _grade_answer(q, answer, seed)
    check.message = shorten_values(check.message)
    return check


def _grade_answer(q: Question, answer, seed: int) -> Check:
    check = Check(q.id, q.quantity, "wrong", 0.0, q.points)
    if answer is None:
        check.verdict, check.message = "missing", "no answer"
        return check
    if isinstance(answer, Unreadable):
        check.verdict, check.message = "invalid", str(answer)
        return check
    try:
        if q.kind == "set":
            ok = grade_singularities(q, answer, seed, check, q.limits)
            if not ok:
                other = replace(q, unit="rad" if q.unit == "deg" else "deg")
                if grade_singularities(other, answer, seed, Check(q.id, q.quantity, "wrong", 0.0, q.points), q.limits):
                    check.hint = (f"right if read in {'radians' if q.unit == 'deg' else 'degrees'}: the question's "
                                  f"angles are in {'degrees' if q.unit == 'deg' else 'radians'}")
                    check.message += f"; hint: {check.hint}"
        elif q.kind == "bool":
            ok = grade_bool(q, answer, check)
        else:
            used = names_in(answer)
            params = set(q.robot_parameters()[0])
            if q.kind == "ik" and used:
                raise Invalid("an ik answer is joint values (numbers or expressions without names)")
            if used & (set(q.chain().variables) | params):
                ok = grade_expression(q, answer, samples(q, seed, vary=bool(used & params)), check)
            else:
                ok = grade_numbers(q, answer, check)
    except Invalid as exc:
        check.verdict, check.message = "invalid", str(exc)
        return check
    except (InputError, ExprError, ValueError, ArithmeticError, RecursionError, TypeError,
            np.linalg.LinAlgError) as exc:
        # a hostile answer (too deep, too large, of a strange shape) spoils only its question
        message = exc.message if isinstance(exc, InputError) else str(exc) or type(exc).__name__
        check.verdict, check.message = "invalid", f"the answer cannot be evaluated: {message}"
        return check
    if ok:
        check.verdict, check.points = "correct", q.points
    elif check.hint:
        check.points = q.slip_points * q.points  # 0 unless the assignment gives slip_points
    return check


@dataclass
class Graded:
    """One submission's result: its checks, or the error that kept it from being graded."""

    name: str  # the file
    student: str | None = None
    checks: list[Check] = field(default_factory=list)
    error: str | None = None
    unknown: list[str] = field(default_factory=list)  # answer ids no question has

    @property
    def points(self) -> float:
        return sum(c.points for c in self.checks)

    @property
    def all_correct(self) -> bool:
        return self.error is None and all(c.verdict == "correct" for c in self.checks)

    @property
    def label(self) -> str:
        """Who the submission is in every report: its ``student:``, else the file's stem."""
        from pathlib import Path

        return self.student or Path(self.name).stem or self.name

    @property
    def status(self) -> str:
        """``graded`` or ``not graded`` (the reason is :attr:`error`), in every report."""
        return "not graded" if self.error else "graded"

    def as_dict(self, assignment: Assignment) -> dict:
        return {"name": self.label, "file": self.name, "student": self.student, "status": self.status,
                "error": self.error, "points": None if self.error else self.points,
                "max_points": sum(q.points for q in assignment.questions),
                "all_correct": self.all_correct, "unknown_answers": self.unknown,
                "questions": [c.as_dict() for c in self.checks]}


def grade_submission(assignment: Assignment, answers: dict, name: str, seed: int,
                     student: str | None = None) -> Graded:
    """Grade every question of the assignment against ``answers`` (id → answer)."""
    result = Graded(name, student)
    ids = {q.id for q in assignment.questions}
    result.unknown = sorted(set(answers) - ids)
    for q in assignment.questions:
        check = grade_answer(q, answers.get(q.id), seed)
        if check.verdict == "missing":
            near = [k for k in result.unknown if edit_distance(k, q.id) <= 2]
            if near:
                if grade_answer(q, answers[near[0]], seed).verdict == "correct":
                    check.hint = f"did you mean {near[0]!r}? it answers no question, and would be right here"
                    check.points = q.slip_points * q.points
                else:
                    check.hint = f"did you mean {near[0]!r}? it answers no question"
                check.message += f"; {check.hint}"
        result.checks.append(check)
    return result



def grade_files(assignment: Assignment, paths: list[str], seed: int) -> list[Graded]:
    """Grade each submission file; an unreadable or malformed one is reported by name."""
    if not paths:
        if assignment.answers is None:
            raise InputError(f"{assignment.path}: no submissions given and the assignment has no 'answers' "
                             "to self-check")
        student = assignment.data.get("student")
        if assignment.variants and student:
            return [grade_submission(assignment.reload(student), assignment.answers, assignment.path, seed, student)]
        return [grade_submission(assignment, assignment.answers, assignment.path, seed, student)]
    out = []
    for path in paths:
        try:
            answers, student = load_answers(path)
        except InputError as exc:
            out.append(Graded(path, error=exc.message))
            continue
        if assignment.variants and not student:
            out.append(Graded(path, error=f"{path}: no 'student': each student has their own values on this "
                                          "assignment, so a submission says whose answers it holds (student: ID)"))
            continue
        task = assignment.reload(student) if assignment.variants else assignment
        out.append(grade_submission(task, answers, path, seed, student))
    return out
