"""Evaluating answers and comparing them with the expected values.

In: a :class:`Question`, an answer as read (a number, nested lists, expression strings,
true/false) and the expected values (at the question's ``q`` or at :class:`Sample`
points). Out: the verdict written into a :class:`Check` (given, expected, max error,
the point where it fails, a message). Numbers agree when
``|given − expected| ≤ atol + rtol·|expected|`` elementwise; euler_zyz answers are
compared as rotations; expressions are evaluated by :mod:`jaccli.expr`, never ``eval``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..chain import REVOLUTE
from ..expr import CONSTANTS, FUNCTIONS, ExprError, evaluate
from .files import Question
from .points import Sample


_NAME = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")


@dataclass
class Check:
    """The verdict on one answer."""

    id: str
    quantity: str
    verdict: str
    points: float
    max_points: float
    message: str = ""
    max_error: float | None = None
    expected: object = None
    given: object = None
    point: dict | None = None  # where an expression answer fails: {"q": {...}, "parameters": {...}}
    hint: str | None = None  # the slip under which a wrong answer would be right (:func:`slip_hint`)

    def as_dict(self) -> dict:
        return {"id": self.id, "quantity": self.quantity, "verdict": self.verdict, "points": self.points,
                "max_points": self.max_points, "max_error": self.max_error, "message": self.message,
                "expected": self.expected, "given": self.given, "point": self.point, "hint": self.hint}


class Invalid(Exception):
    """An answer that cannot be read (wrong type, an expression that does not parse)."""


def names_in(answer) -> set[str]:
    """The names an answer's strings use, other than functions, constants and deg/rad."""
    if isinstance(answer, list):
        return set().union(*map(names_in, answer)) if answer else set()
    if isinstance(answer, str):
        return set(_NAME.findall(answer)) - set(FUNCTIONS) - set(CONSTANTS) - {"deg", "rad"}
    return set()


def _shape_of(answer) -> tuple:
    """The shape of a nested list; Invalid if ragged."""
    if not isinstance(answer, list):
        return ()
    shapes = {_shape_of(a) for a in answer}
    if len(shapes) > 1:
        raise Invalid("rows of different lengths")
    return (len(answer),) + (shapes.pop() if shapes else ())


def evaluate_answer(answer, names: dict, M: int, angle_unit: str = "rad") -> np.ndarray:
    """A (nested) answer as an array (M, *shape): numbers as they are, strings through
    :func:`jaccli.expr.evaluate` with ``names`` (arrays of M values or scalars)."""
    shape = _shape_of(answer)
    flat = np.array(answer, dtype=object).reshape(-1) if shape else [answer]
    out = np.empty((M, len(flat)))
    for k, entry in enumerate(flat):
        where = "" if not shape else "[" + "][".join(map(str, np.unravel_index(k, shape))) + "] "
        if isinstance(entry, bool) or not isinstance(entry, (int, float, str)):
            raise Invalid(f"{where}expected a number or an expression, got {entry!r}")
        if isinstance(entry, str):
            try:
                v = evaluate(entry, names, angle_unit)
            except ExprError as exc:
                raise Invalid(f"{where}{entry!r}: {exc}") from None
        else:
            v = float(entry)
        out[:, k] = np.broadcast_to(np.asarray(v, dtype=float), (M,))
    return out.reshape((M,) + shape)


def _fmt_shape(shape) -> str:
    return "a single number" if not shape else "×".join(map(str, shape))


def _close(given, expected, rtol, atol):
    err = np.abs(given - expected)
    bad = ~(err <= atol + rtol * np.abs(expected))
    return np.where(np.isfinite(err), err, np.inf), bad


def _compare(q: Question, given: np.ndarray, expected: np.ndarray):
    """(error (M, ...), bad mask (M, ...)) of given vs expected in the question's kind."""
    if q.kind == "ik":  # joint values against the target pose: residuals and limits
        from .quantities import ik_errors

        err = ik_errors(q.chain(), given, expected, q.opts["rows"])
        return err, ~(err <= np.array([q.atol, q.atol, 1e-9]))
    if q.kind == "rotation":
        from ..euler import zyz_to_matrix

        given = zyz_to_matrix(given)
    return _close(given, expected, q.rtol, q.atol)


def _expected_shape(q: Question):
    chain = q.chain()
    n, r = chain.dof, len(q.opts["rows"])
    return {"fk": (4, 4), "jacobian": (r, n), "det": (), "euler_zyz": (3,), "tau": (n,),
            "qdot": (n,), "twist": (6,), "ik": (n,), "jdot": (r, n), "acceleration": (6,)}[q.quantity]


def _needs_q(q: Question):
    if q.q is None and "target" not in q.opts:
        names = ", ".join(q.chain().variables)
        raise Invalid(f"this question gives no q: answer with an expression in {names}")


def grade_numbers(q: Question, answer, check: Check) -> bool:
    _needs_q(q)
    unit = q.unit if q.kind == "rotation" else "rad"
    if q.kind == "ik":
        unit = q.unit
    as_given = evaluate_answer(answer, {}, 1, unit)[0]
    given = as_given
    if q.kind == "rotation" and unit == "deg":
        given = np.radians(given)
    if q.kind == "ik" and unit == "deg" and given.shape == (q.chain().dof,):
        revolute = np.array([j.type == "revolute" for j in q.chain().variable_joints])
        given = np.where(revolute, np.radians(given), given)
    ok = _judge(q, given, q.expected_at_q(), check)
    check.given = as_given  # shown in the question's unit, as the student wrote it
    if not ok:
        check.hint = slip_hint(q, as_given[None], given[None], q.expected_at_q()[None])
        if check.hint:
            check.message += f"; hint: {check.hint}"
    return ok


def _revolute(q: Question) -> np.ndarray:
    return np.array([j.type == REVOLUTE for j in q.chain().variable_joints])


def slip_hint(q: Question, written: np.ndarray, given: np.ndarray, expected, chain=None, Q=None) -> str | None:
    """The known slip under which a wrong answer would be right, or None.

    ``written`` is the answer as written (the question's unit), ``given`` as compared,
    ``expected`` the expected value, each for M points (M, *shape) (the configurations Q
    of ``chain``, for the other frame). Tried in order: angles in the other unit (radians
    for degrees or back: euler_zyz, ik), the matrix transposed, the whole answer's sign, one
    row's or one column's sign, the rows in another order, J in the other frame (base ↔
    tool). None of these changes the verdict."""
    expected = np.asarray(expected)
    want = _expected_shape(q)

    def right(candidate) -> bool:
        candidate = np.asarray(candidate, dtype=float)
        return candidate.shape[1:] == want and not _compare(q, candidate, expected)[1].any()

    if q.kind == "rotation" and given.shape[1:] == want:
        for k, part in ((1, "−θ"), (0, "φ + π"), (2, "ψ + π")):
            candidate = given.copy()
            if k == 1:
                candidate[:, 1] *= -1
            else:
                candidate[:, k] += np.pi
            if right(candidate):
                return f"the other solution (φ + π, −θ, ψ + π) written without its {part}"
    if q.kind == "numeric" and given.ndim == 3 and len(want) == 2:
        for axis, what in ((1, "row"), (2, "column")):
            if given.shape[axis] == want[axis - 1] - 1 and given.shape[3 - axis] == want[2 - axis]:
                for i in range(want[axis - 1]):
                    if not _close(given, np.delete(expected, i, axis=axis), q.rtol, q.atol)[1].any():
                        return f"{what} {i} is missing (the rest is right)"
    if q.kind in ("rotation", "ik") and written.shape == given.shape:
        if q.kind == "rotation":
            candidate = written if q.unit == "deg" else np.radians(written)
        else:
            candidate = np.where(_revolute(q), written if q.unit == "deg" else np.radians(written), written)
        if right(candidate):
            other, unit = ("radians", "degrees") if q.unit == "deg" else ("degrees", "radians")
            return f"right if read in {other}: the question's angles are in {unit}"
    if q.kind != "numeric" or given.shape[1:] != want:
        return None
    if given.ndim == 3 and want[0] == want[1] and right(np.swapaxes(given, 1, 2)):
        return "right when transposed (rows and columns swapped)"
    if right(-given):
        return "right with the opposite sign"
    if given.ndim == 3:
        for axis, what in ((1, "row"), (2, "column")):
            for i in range(given.shape[axis]):
                flipped = given.copy()
                (flipped[:, i] if axis == 1 else flipped[:, :, i])[...] *= -1
                if right(flipped):
                    return f"right with the sign of {what} {i} changed"
        if want[0] <= 6:
            import itertools

            for order in itertools.permutations(range(want[0])):
                if list(order) != sorted(order) and right(given[:, list(order)]):
                    return f"right with the rows in another order: given rows {list(order)} are the expected rows in order"
    if q.quantity == "fk" and q.q is not None:
        other_dh = _other_dh(q)
        if other_dh is not None:
            from .quantities import expected_fk

            chain, convention = other_dh
            if not _close(given, expected_fk(chain, q.q[None], q.opts), q.rtol, q.atol)[1].any():
                mine = "modified" if convention == "standard" else "standard"
                return f"right with {convention} DH: the robot's table is {mine} DH"
    if q.quantity == "jacobian":
        from .quantities import expected_jacobian

        other = "tool" if q.opts["frame"] == "base" else "base"
        if chain is None:
            chain, Q = q.chain(), (q.q[None] if q.q is not None else None)
        if Q is not None and not _close(given, expected_jacobian(chain, Q, {**q.opts, "frame": other}),
                                        q.rtol, q.atol)[1].any():
            return f"right in {other} axes: the question asks for J in {q.opts['frame']} axes"
    return None


def _other_dh(q: Question):
    """The question's robot read with the other DH convention (standard ↔ modified) and
    that convention, or None (a URDF, a chain-form file, a file that does not load so)."""
    import yaml

    from ..errors import InputError
    from ..robotfile import is_urdf, load_text, parse_yaml, resolve

    try:
        text, label = resolve(q.robot)
        if is_urdf(label, text):
            return None
        data = parse_yaml(text, label)
        mine = data.get("convention", "standard")
        if mine not in ("standard", "modified"):
            return None
        data["convention"] = "modified" if mine == "standard" else "standard"
        return load_text(yaml.safe_dump(data), label, q.parameters), data["convention"]
    except (InputError, ValueError, TypeError, AttributeError):
        return None


def _shape_ok(q: Question, given, check: Check) -> bool:
    want = _expected_shape(q)
    if given.shape != want:
        check.message = f"wrong shape: expected {_fmt_shape(want)}, got {_fmt_shape(given.shape)}"
        return False
    return True


def _judge(q: Question, given, expected, check: Check) -> bool:
    check.given = given
    check.expected = _shown_expected(q, expected)
    if not _shape_ok(q, given, check):
        return False
    if q.kind == "ik" and not np.all(np.isfinite(given)):  # nan, or a number that overflowed (2^2^…)
        check.max_error = float("inf")
        check.message = "the answer has a joint value that is not a finite number"
        return False
    err, bad = _compare(q, given[None], expected[None])
    check.max_error = float(err.max()) if err.size else 0.0
    if bad.any():
        check.message = _where_bad(q, bad[0]) or "the value differs"
        return False
    return True


def _shown_expected(q: Question, expected):
    """What the report shows as expected: the value, or for euler_zyz the first ZYZ
    solution of the rotation (:func:`jaccli.euler.matrix_to_zyz`) in the question's unit."""
    if q.kind != "rotation":
        return expected
    from ..euler import matrix_to_zyz

    first = matrix_to_zyz(expected)[0][0]
    return np.degrees(first) if q.unit == "deg" else first


def _where_bad(q: Question, bad) -> str:
    if q.kind == "ik":
        parts = [what for what, b in zip(("misses the target position", "misses the target orientation"), bad[:2]) if b]
        text = f"fk of the answer {' and '.join(parts)} (by more than atol = {q.atol:g})" if parts else ""
        if bad[2]:
            text += ("; " if text else "") + "a joint is outside its limits"
        return text
    if q.kind == "rotation":
        return "the rotation Rz(φ) Ry(θ) Rz(ψ) differs from the tool's"
    if bad.ndim == 0:
        return ""
    idx = [tuple(map(int, i)) for i in np.argwhere(bad)]
    shown = ", ".join("[" + "][".join(map(str, i)) + "]" for i in idx[:4])
    return f"entr{'y' if len(idx) == 1 else 'ies'} {shown}{' …' if len(idx) > 4 else ''}"


def grade_bool(q: Question, answer, check: Check) -> bool:
    _needs_q(q)
    if not isinstance(answer, bool):
        raise Invalid(f"expected true or false, got {answer!r}")
    expected = bool(q.expected_at_q())
    check.given, check.expected = answer, expected
    if answer != expected:
        from ..singular import measures

        assert q.q is not None  # _needs_q: a singular question has a q (it takes no target)
        m = measures(q.chain(), q.q[None], q.opts["rows"])
        ratio = m.sigma[0, -1] / m.sigma[0, 0] if m.sigma[0, 0] > 0 else 0.0
        check.message = (f"σ_min/σ_max of J_rows is {ratio:.3g} "
                         f"(singular at or below {m.relative_tolerance:g})")
        return False
    return True


def report_point(s: Sample, q) -> dict:
    """A point of the report: joint values (radians, lengths) and the parameters there."""
    return {"q": dict(zip(s.chain.variables, np.asarray(q, dtype=float).tolist())), "parameters": dict(s.parameters)}


def point_text(point: dict, parameters: bool = True, q: Question | None = None) -> str:
    """``q1 = 0.5236, q2 = 0.7854 (L1 = 1, L2 = 0.5)``; for a question in degrees
    (``unit: deg``) revolute joints in degrees: ``q1 = 30°, q2 = 45°``."""
    degrees = set()
    if q is not None and q.unit == "deg":
        chain = q.chain()
        degrees = {v for v, j in zip(chain.variables, chain.variable_joints) if j.type == REVOLUTE}
    text = ", ".join(f"{k} = {np.degrees(v):.4g}°" if k in degrees else f"{k} = {v:.4g}"
                     for k, v in point["q"].items())
    if parameters and point["parameters"]:
        text += " (" + ", ".join(f"{k} = {v:.4g}" for k, v in point["parameters"].items()) + ")"
    return text


def _rates(q: Question, chain) -> dict:
    """The question's joint rates by name, for expression answers: ``qd1`` (``qdd1``) for
    joint ``q1`` of ``qdot`` (``qddot``), ``NAME_dot`` (``NAME_ddot``) for other names, as
    ``jacobian --symbolic --dot`` names them."""
    out = {}
    for key, short, suffix in (("qdot", "qd", "_dot"), ("qddot", "qdd", "_ddot")):
        if key in q.opts:
            for name, v in zip(chain.variables, q.opts[key]):
                digits = name[1:]
                out[short + digits if name[:1] == "q" and digits.isdigit() else name + suffix] = float(v)
    return out


def grade_expression(q: Question, answer, points: list[Sample], check: Check) -> bool:
    """Evaluate the answer at every sample point and compare with the quantity there."""
    max_error = 0.0
    n = sum(len(s.Q) for s in points)
    for s in points:
        names = dict(s.parameters)
        names.update({v: s.Q[:, k] for k, v in enumerate(s.chain.variables)})
        names.update(_rates(q, s.chain))
        given = evaluate_answer(answer, names, len(s.Q))
        if not _shape_ok(q, given[0], check):
            check.hint = _hint_everywhere(q, answer, points)
            if check.hint:
                check.message += f"; hint: {check.hint}"
            return False
        assert s.expected is not None  # sampled with compute=True
        err, bad = _compare(q, given, s.expected)
        max_error = max(max_error, float(err.max()) if err.size else 0.0)
        bad_points = np.flatnonzero(bad.reshape(len(s.Q), -1).any(axis=1))
        if bad_points.size:
            i = int(bad_points[0])
            check.max_error = max_error
            check.point = report_point(s, s.Q[i])
            shown = np.degrees(given[i]) if q.kind == "rotation" and q.unit == "deg" else given[i]
            check.given, check.expected = shown, _shown_expected(q, s.expected[i])
            where = _where_bad(q, bad[i])
            check.message = f"wrong at {point_text(check.point, q=q)}" + (f": {where}" if where else "")
            check.hint = _hint_everywhere(q, answer, points)
            if check.hint:
                check.message += f"; hint: {check.hint}"
            return False
    check.max_error = max_error
    check.message = f"agrees at {n} random points"
    return True


def _hint_everywhere(q: Question, answer, points: list[Sample]) -> str | None:
    """:func:`slip_hint` of an expression answer: the slip that makes it right at every
    sample point."""
    hints = set()
    for s in points:
        names = {**s.parameters, **{v: s.Q[:, k] for k, v in enumerate(s.chain.variables)}}
        given = evaluate_answer(answer, names, len(s.Q))
        hints.add(slip_hint(q, given, given, s.expected, s.chain, s.Q))
    return hints.pop() if len(hints) == 1 else None
