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
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .chain import PRISMATIC, REVOLUTE
from .errors import InputError
from .expr import CONSTANTS, FUNCTIONS, ExprError, evaluate, value
from .kinematics import forward, jacobian_from_pose

DEFAULT_RTOL = 1e-3  # three significant figures, what hand-worked homework carries
DEFAULT_ATOL = 1e-3
PARAMETER_DRAWS = 4  # parameter sets for expression answers (the first is the question's own)
Q_DRAWS = 32  # random configurations per parameter set
PARAMETER_SPREAD = (0.5, 1.5)  # random parameter = nominal × uniform(0.5, 1.5)
MAX_DEPTH = 10  # nesting of a parsed file: a matrix answer sits at depth 4 (answers → id → row → entry)

_NAME = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")


# ---------------------------------------------------------------- the quantities


def _J(chain, Q, frame="base"):
    return jacobian_from_pose(chain, forward(chain, Q), frame)


def expected_fk(chain, Q, opts):
    """T(q) = base · A_1 ⋯ A_n · tool: (N, 4, 4)."""
    return forward(chain, Q).T


def expected_jacobian(chain, Q, opts):
    """The geometric Jacobian [J_v; J_ω] in ``frame`` axes, the selected rows: (N, r, n)."""
    return _J(chain, Q, opts["frame"])[:, opts["rows"]]


def expected_det(chain, Q, opts):
    """det J_rows, the selected rows of J in ``frame`` axes (square): (N,)."""
    return np.linalg.det(expected_jacobian(chain, Q, opts))


def expected_singular(chain, Q, opts):
    """True where J_rows loses rank (σ_min ≤ tol · σ_max): :func:`jaccli.singular.measures`, (N,)."""
    from .singular import measures

    return measures(chain, Q, opts["rows"]).singular


def expected_euler_zyz(chain, Q, opts):
    """The tool rotation R (N, 3, 3); answers (φ, θ, ψ) are compared as Rz(φ) Ry(θ) Rz(ψ)."""
    return forward(chain, Q).T[:, :3, :3]


def expected_tau(chain, Q, opts):
    """τ = Jᵀ F (the lecture's virtual work), F = [f; n] exerted by the tool at its origin,
    in ``wrench_frame`` axes: :func:`jaccli.statics.joint_torques`, (N, n)."""
    from .statics import joint_torques

    return joint_torques(chain, Q, opts["wrench"], opts["wrench_frame"])


def expected_twist(chain, Q, opts):
    """ξ = J q̇ in ``frame`` axes, [v; ω] of the tool origin or of ``point`` (tool axes,
    v_P = v_O + ω × r): :func:`jaccli.velocity.twist`, (N, 6)."""
    from .velocity import twist

    return twist(chain, Q, opts["qdot"], opts["frame"], opts.get("point"))


def expected_qdot(chain, Q, opts):
    """q̇ for the wanted twist on the selected rows: J_rows⁻¹ ξ (square, regular), else
    pinv(J_rows) ξ, or damped least squares with ``damping``: :func:`jaccli.velocity.joint_rates`,
    (N, n)."""
    from .velocity import joint_rates

    return joint_rates(chain, Q, opts["twist"], opts["rows"], opts.get("damping"), opts["frame"],
                       opts.get("point")).qdot


@dataclass(frozen=True)
class Quantity:
    compute: object  # expected_<name>(chain, Q, opts) -> (N, ...)
    kind: str  # numeric | rotation | bool | set
    options: tuple[str, ...]  # question keys this quantity takes


QUANTITIES = {
    "fk": Quantity(expected_fk, "numeric", ()),
    "jacobian": Quantity(expected_jacobian, "numeric", ("frame", "rows", "task")),
    "det": Quantity(expected_det, "numeric", ("frame", "rows", "task")),
    "singular": Quantity(expected_singular, "bool", ("rows", "task")),
    "singularities": Quantity(None, "set", ("rows", "task")),
    "euler_zyz": Quantity(expected_euler_zyz, "rotation", ()),
    "tau": Quantity(expected_tau, "numeric", ("wrench", "wrench_frame")),
    "qdot": Quantity(expected_qdot, "numeric", ("twist", "rows", "task", "frame", "point", "damping")),
    "twist": Quantity(expected_twist, "numeric", ("qdot", "frame", "point")),
}
OPTION_KEYS = set().union(*(spec.options for spec in QUANTITIES.values()))  # every question option


# ---------------------------------------------------------------- reading files


def read_document(path: str, what: str) -> tuple[dict, str]:
    """Parse and validate an assignment or submission file; InputError names every problem."""
    from .robotfile import parse_yaml, read_text

    text, label = read_text(path, what)
    try:
        data = parse_yaml(text, label)
    except RecursionError:
        raise InputError(f"{label}: nested too deeply to be {_a(what)} file") from None
    if not isinstance(data, dict):
        keys = "'questions' (and 'answers')" if what == "assignment" else "'answers'"
        raise InputError(f"{label}: not {_a(what)} (expected a mapping with {keys})")
    answers, unreadable = data.get("answers"), {}
    if isinstance(answers, dict):
        # one answer's problem spoils that question only; a blank answer is a missing one
        answers = data["answers"] = {str(k): v for k, v in answers.items() if v is not None}
        for key, v in answers.items():
            if _depth(v, 2) > MAX_DEPTH:
                unreadable[key] = (f"nested more than {MAX_DEPTH} levels deep; answers are numbers, lists "
                                   "and matrices")
        for key in unreadable:
            answers[key] = 0
    if _depth(data) > MAX_DEPTH:
        raise InputError(f"{label}: nested more than {MAX_DEPTH} levels deep; answers are numbers, lists and matrices")
    problems = []
    for p, m in schema_problems(data):
        if isinstance(answers, dict) and len(p) >= 2 and p[0] == "answers" and p[1] in answers:
            from .robotfile import problem

            unreadable.setdefault(p[1], problem(label, text, p, _number_hint(m)))
        else:
            problems.append((p, m))
    for key, message in unreadable.items():
        answers[key] = Unreadable(message)
    if problems:
        from .robotfile import problem

        shown = [problem(label, text, p, _number_hint(m)) for p, m in problems[:5]]
        more = f" (and {len(problems) - 5} more)" if len(problems) > 5 else ""
        raise InputError("; ".join(shown) + more)
    return data, label


class Unreadable(str):
    """An answer the file gives but that cannot be read: graded "invalid" with this message."""


_YAML11_FLOAT = re.compile(r"'[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+'")


def _number_hint(message: str) -> str:
    """A schema message about a string such as '1e3', which YAML 1.1 reads as text."""
    m = _YAML11_FLOAT.search(message)
    if m and "not of type" in message:
        text = m.group()[1:-1]
        mantissa, _, exponent = text.lower().partition("e")
        fixed = f"{mantissa if '.' in mantissa else mantissa + '.0'}e{exponent}"
        return f"{message} (YAML reads {text} as text: write {fixed})"
    return message


def _a(noun: str) -> str:
    return f"{'an' if noun[0] in 'aeiou' else 'a'} {noun}"


def _depth(obj, level: int = 0) -> int:
    """How deeply lists and mappings nest in ``obj`` (stops counting past MAX_DEPTH)."""
    if level > MAX_DEPTH or not isinstance(obj, (list, dict)):
        return level
    items = obj.values() if isinstance(obj, dict) else obj
    return max((_depth(v, level + 1) for v in items), default=level + 1)


def schema_problems(data) -> list[tuple[list, str]]:
    """Every schema problem of a parsed file as (path, message), through jsonschema."""
    import jsonschema

    from ._assignment_schema import SCHEMA

    out = []
    for err in sorted(jsonschema.Draft7Validator(SCHEMA).iter_errors(data), key=lambda e: list(map(str, e.path))):
        best = jsonschema.exceptions.best_match([err])
        out.append((list(best.absolute_path), best.message))
    return out


@dataclass
class Question:
    id: str
    robot: str  # resolved: a path or a built-in name
    parameters: dict
    q: np.ndarray | None  # radians and lengths
    unit: str
    quantity: str
    opts: dict
    points: float
    rtol: float
    atol: float
    links: dict = field(default_factory=dict)  # URDF: {"base": link, "tip": link}
    _chain: object = None
    _cache: dict = field(default_factory=dict)  # robot parameters, random points, singular sets

    @property
    def kind(self) -> str:
        return QUANTITIES[self.quantity].kind

    def chain(self):
        from .robotfile import load

        if self._chain is None:
            self._chain = load(self.robot, self.parameters, **self.links)
        return self._chain

    def robot_parameters(self) -> tuple[dict[str, float], set[str]]:
        """:func:`robot_parameters` of the question's robot (read once)."""
        if "parameters" not in self._cache:
            self._cache["parameters"] = robot_parameters(self.robot)
        values, varied = self._cache["parameters"]
        return dict(values), set(varied)

    def expected_at_q(self):
        """The expected value at the question's own configuration."""
        return QUANTITIES[self.quantity].compute(self.chain(), self.q[None], self.opts)[0]


@dataclass
class Assignment:
    path: str
    questions: list[Question]
    answers: dict | None  # the file's own answers (self-check), or None


def load_assignment(path: str, rtol: float | None = None, atol: float | None = None,
                    allow_paths: bool = False) -> Assignment:
    """Read an assignment; ``rtol``/``atol`` (the command line) override every question's.

    A question's ``robot`` is a built-in name or a path relative to the assignment's
    folder; one that leaves that folder (``../``, an absolute path, a symbolic link out)
    is refused unless ``allow_paths`` (``--allow-paths``): an assignment from elsewhere
    must not make jaccli read, say, /etc/shadow."""
    data, label = read_document(path, "assignment")
    if "questions" not in data:
        raise InputError(f"{label}: no 'questions' (an assignment lists questions; answers alone are a submission)")
    base = Path(path).parent
    questions, seen = [], set()
    for k, raw in enumerate(data["questions"]):
        where = f"{label}: questions[{k}] ({raw['id']})"
        qid = str(raw["id"])
        if qid in seen:
            raise InputError(f"{where}: id {qid!r} is used twice")
        seen.add(qid)
        questions.append(_question(raw, where, base, data, rtol, atol, allow_paths))
    return Assignment(label, questions, data.get("answers"))


def _robot_path(robot: str, base: Path, allow_paths: bool, where: str) -> str:
    """A question's robot: a built-in name, or the path ``base / robot`` (see load_assignment)."""
    import os.path

    from . import robots

    candidate = base / robot
    if not candidate.exists() and robots.path(robot) is not None:
        return robot
    if not candidate.exists() and "/" not in robot and "." not in robot:
        raise InputError(f"{where}: robot {robot!r}: no such file or built-in robot (built-ins: "
                         f"{', '.join(robots.names())}; files are read relative to the assignment)")
    if robot == "-":
        raise InputError(f"{where}: robot '-': an assignment names robot files or built-ins, not standard input")
    folder = os.path.realpath(base)
    real = os.path.realpath(candidate)
    if not allow_paths and os.path.commonpath([real, folder]) != folder:
        raise InputError(f"{where}: robot {robot!r} is outside the assignment's folder ({folder}); robot files "
                         "are read relative to the assignment, and --allow-paths allows others")
    return os.path.normpath(candidate)


def _question(raw: dict, where: str, base: Path, doc: dict, rtol, atol, allow_paths: bool = False) -> Question:
    quantity = raw["quantity"]
    spec = QUANTITIES[quantity]
    extra = sorted((set(raw) & OPTION_KEYS) - set(spec.options))
    if extra:
        takes = ", ".join(spec.options) or "no options"
        raise InputError(f"{where}: {quantity} does not take {', '.join(extra)} (it takes {takes})")
    robot = _robot_path(raw["robot"], base, allow_paths, where)
    params = {str(k): v for k, v in (raw.get("parameters") or {}).items()}
    links = {k: raw[k] for k in ("base", "tip") if k in raw}
    try:
        from .robotfile import load

        chain = load(robot, params, **links)
    except InputError as exc:
        raise InputError(f"{where}: robot {raw['robot']!r}: {exc.message}") from None
    unit = raw.get("unit", "rad")
    q = None
    if "q" in raw:
        q = _configuration(raw["q"], chain, unit, where)
    opts = _options(raw, chain, where)
    if quantity == "det" and len(opts["rows"]) != chain.dof:
        raise InputError(f"{where}: {quantity} needs a square J_rows: {len(opts['rows'])} rows for "
                         f"{chain.dof} joints (give rows or task, e.g. rows: vx,vy for a planar 2R)")
    return Question(
        id=str(raw["id"]), robot=robot, parameters=params, links=links, q=q, unit=unit, quantity=quantity, opts=opts,
        points=_points_of(raw.get("points", 1), where),
        rtol=_tolerance(where, "rtol", rtol, raw.get("rtol"), doc.get("rtol"), DEFAULT_RTOL),
        atol=_tolerance(where, "atol", atol, raw.get("atol"), doc.get("atol"), DEFAULT_ATOL),
        _chain=chain)


def _points_of(entry, where) -> float:
    """A question's points: a finite number >= 0 (``.nan`` passes the schema's minimum)."""
    import math

    points = float(entry)
    if not math.isfinite(points):
        raise InputError(f"{where}: points must be a finite number, got {entry!r}")
    return points


def _tolerance(where, key, *candidates) -> float:
    """The first tolerance given: command line, question, file, default."""
    entry = next(v for v in candidates if v is not None)
    try:
        tol = value(entry, {}, None)
    except ExprError as exc:
        raise InputError(f"{where}: {key}: {exc}") from None
    if tol < 0:
        raise InputError(f"{where}: {key} must be >= 0, got {tol:g}")
    return tol


def _configuration(entries, chain, unit, where) -> np.ndarray:
    """q from the file, read as ``-q`` is (:func:`jaccli.inputs.parse_q`)."""
    from .inputs import parse_q

    return parse_q(",".join(map(str, entries)), chain, unit == "deg", f"{where}: q")


def _vector(entries, length, where, key) -> np.ndarray:
    if length is not None and len(entries) != length:
        raise InputError(f"{where}: {key} needs {length} values, got {len(entries)}")
    try:
        return np.array([value(e, {}, "rad") for e in entries])
    except ExprError as exc:
        raise InputError(f"{where}: {key}: {exc}") from None


def _options(raw: dict, chain, where: str) -> dict:
    from .rows import select

    rows = raw.get("rows")
    if isinstance(rows, list):
        rows = ",".join(rows)
    try:
        rows = select(rows, raw.get("task"))
    except InputError as exc:
        raise InputError(f"{where}: {exc.message.replace('--', '')}") from None
    opts = {"frame": raw.get("frame", "base"), "rows": rows, "wrench_frame": raw.get("wrench_frame", "base")}
    if "wrench" in raw:
        opts["wrench"] = _vector(raw["wrench"], 6, where, "wrench")
    if "qdot" in raw:
        opts["qdot"] = _vector(raw["qdot"], chain.dof, where, "qdot")
    if "point" in raw:
        opts["point"] = _vector(raw["point"], 3, where, "point")
    if "damping" in raw:
        opts["damping"] = _vector([raw["damping"]], 1, where, "damping")[0]
        if not opts["damping"] > 0:
            raise InputError(f"{where}: damping must be > 0, got {opts['damping']:g}")
    if "twist" in raw:
        xi = _vector(raw["twist"], None, where, "twist")
        if len(xi) == 6:
            xi = xi[rows]
        elif len(xi) != len(rows):
            raise InputError(f"{where}: twist needs 6 values or one per row ({len(rows)}), got {len(xi)}")
        opts["twist"] = xi
    return opts


def load_answers(path: str) -> tuple[dict, str | None]:
    """The ``answers`` of a submission file (and its ``student``); InputError if malformed."""
    data, label = read_document(path, "submission")
    if "answers" not in data:
        raise InputError(f"{label}: no 'answers' (a submission maps question ids to answers)")
    return data["answers"], data.get("student")


# ---------------------------------------------------------------- robot parameters and random points


def robot_parameters(spec: str) -> tuple[dict[str, float], set[str]]:
    """The robot file's parameters with their values, and the names given as plain numbers
    (the ones random draws vary; a parameter defined by an expression is held at its value,
    as ``-p`` overrides leave it)."""
    from .robotfile import is_urdf, parse_yaml, resolve

    text, label = resolve(spec)
    if is_urdf(label, text):
        return {}, set()  # a URDF has no parameters
    entries = (parse_yaml(text, label) or {}).get("parameters") or {}
    values: dict[str, float] = {}
    for k, v in entries.items():
        values[k] = value(v, dict(values), None)
    return values, {k for k, v in entries.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}


@dataclass
class Sample:
    """One parameter draw: the chain, the parameter values, random configurations Q (M, n)
    and the expected quantity there (M, ...)."""

    parameters: dict
    chain: object
    Q: np.ndarray
    expected: np.ndarray | None


def random_q(chain, rng, M) -> np.ndarray:
    """Revolute joints uniform in (−π, π); prismatic in their limits, else (0, 1)."""
    Q = rng.uniform(-np.pi, np.pi, size=(M, chain.dof))
    for k, j in enumerate(chain.variable_joints):
        if j.type == PRISMATIC:
            lo, hi = j.limits or (0.0, 1.0)
            Q[:, k] = rng.uniform(lo, hi, size=M)
    return Q


def samples(question: Question, seed: int, vary: bool = True, M: int = Q_DRAWS,
            compute: bool = True) -> list[Sample]:
    """Random points for expression answers: PARAMETER_DRAWS parameter sets, each with M
    random configurations (the question's q first, when it has one). The first set is the
    question's own parameters; with ``vary`` (the answer names a parameter) the others
    scale every numeric parameter by uniform(0.5, 1.5), else they repeat the first."""
    key = ("samples", seed, vary, M, compute)
    if key in question._cache:
        return question._cache[key]
    from .robotfile import load

    import zlib

    rng = np.random.default_rng([seed, zlib.crc32(question.id.encode())])  # per question, reproducible
    base, varied = question.robot_parameters()
    for k, v in question.parameters.items():  # as robotfile applies -p overrides
        base[k] = value(v, dict(base), None)
        varied.add(k)
    out = []
    for d in range(PARAMETER_DRAWS):
        params = dict(base)
        if d and vary:
            params.update({k: base[k] * rng.uniform(*PARAMETER_SPREAD) for k in sorted(varied)})
        chain = (question.chain() if d == 0 or not vary
                 else load(question.robot, {k: params[k] for k in varied}, **question.links))
        Q = random_q(chain, rng, M)
        if d == 0 and question.q is not None:
            Q[0] = question.q
        expected = QUANTITIES[question.quantity].compute(chain, Q, question.opts) if compute else None
        out.append(Sample(params, chain, Q, expected))
    question._cache[key] = out
    return out


# ---------------------------------------------------------------- answers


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

    def as_dict(self) -> dict:
        return {"id": self.id, "quantity": self.quantity, "verdict": self.verdict, "points": self.points,
                "max_points": self.max_points, "max_error": self.max_error, "message": self.message,
                "expected": self.expected, "given": self.given, "point": self.point}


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
    if q.kind == "rotation":
        from .euler import zyz_to_matrix

        given = zyz_to_matrix(given)
    return _close(given, expected, q.rtol, q.atol)


def grade_answer(q: Question, answer, seed: int) -> Check:
    """Grade one answer to question ``q``."""
    check = Check(q.id, q.quantity, "wrong", 0.0, q.points)
    if answer is None:
        check.verdict, check.message = "missing", "no answer"
        return check
    if isinstance(answer, Unreadable):
        check.verdict, check.message = "invalid", str(answer)
        return check
    try:
        if q.kind == "set":
            ok = grade_singularities(q, answer, seed, check)
        elif q.kind == "bool":
            ok = _grade_bool(q, answer, check)
        else:
            used = names_in(answer)
            params = set(q.robot_parameters()[0])
            if used & (set(q.chain().variables) | params):
                ok = _grade_expression(q, answer, samples(q, seed, vary=bool(used & params)), check)
            else:
                ok = _grade_numbers(q, answer, check)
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
    return check


def _expected_shape(q: Question):
    chain = q.chain()
    n, r = chain.dof, len(q.opts["rows"])
    return {"fk": (4, 4), "jacobian": (r, n), "det": (), "euler_zyz": (3,), "tau": (n,),
            "qdot": (n,), "twist": (6,)}[q.quantity]


def _needs_q(q: Question):
    if q.q is None:
        names = ", ".join(q.chain().variables)
        raise Invalid(f"this question gives no q: answer with an expression in {names}")


def _grade_numbers(q: Question, answer, check: Check) -> bool:
    _needs_q(q)
    unit = q.unit if q.kind == "rotation" else "rad"
    given = evaluate_answer(answer, {}, 1, unit)[0]
    if q.kind == "rotation" and unit == "deg":
        given = np.radians(given)
    return _judge(q, given, q.expected_at_q(), check)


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
    from .euler import matrix_to_zyz

    first = matrix_to_zyz(expected)[0][0]
    return np.degrees(first) if q.unit == "deg" else first


def _where_bad(q: Question, bad) -> str:
    if q.kind == "rotation":
        return "the rotation Rz(φ) Ry(θ) Rz(ψ) differs from the tool's"
    if bad.ndim == 0:
        return ""
    idx = [tuple(map(int, i)) for i in np.argwhere(bad)]
    shown = ", ".join("[" + "][".join(map(str, i)) + "]" for i in idx[:4])
    return f"entr{'y' if len(idx) == 1 else 'ies'} {shown}{' …' if len(idx) > 4 else ''}"


def _grade_bool(q: Question, answer, check: Check) -> bool:
    _needs_q(q)
    if not isinstance(answer, bool):
        raise Invalid(f"expected true or false, got {answer!r}")
    expected = bool(q.expected_at_q())
    check.given, check.expected = answer, expected
    if answer != expected:
        from .singular import measures

        m = measures(q.chain(), q.q[None], q.opts["rows"])
        ratio = m.sigma[0, -1] / m.sigma[0, 0] if m.sigma[0, 0] > 0 else 0.0
        check.message = (f"σ_min/σ_max of J_rows is {ratio:.3g} "
                         f"(singular at or below {m.relative_tolerance:g})")
        return False
    return True


def _point(s: Sample, q) -> dict:
    """A point of the report: joint values (radians, lengths) and the parameters there."""
    return {"q": dict(zip(s.chain.variables, np.asarray(q, dtype=float).tolist())), "parameters": dict(s.parameters)}


def _at(point: dict, parameters: bool = True) -> str:
    """``q1 = 0.5236, q2 = 0.7854 (L1 = 1, L2 = 0.5)``."""
    text = ", ".join(f"{k} = {v:.4g}" for k, v in point["q"].items())
    if parameters and point["parameters"]:
        text += " (" + ", ".join(f"{k} = {v:.4g}" for k, v in point["parameters"].items()) + ")"
    return text


def _grade_expression(q: Question, answer, points: list[Sample], check: Check) -> bool:
    """Evaluate the answer at every sample point and compare with the quantity there."""
    max_error = 0.0
    n = sum(len(s.Q) for s in points)
    for s in points:
        names = dict(s.parameters)
        names.update({v: s.Q[:, k] for k, v in enumerate(s.chain.variables)})
        given = evaluate_answer(answer, names, len(s.Q))
        if not _shape_ok(q, given[0], check):
            return False
        err, bad = _compare(q, given, s.expected)
        max_error = max(max_error, float(err.max()) if err.size else 0.0)
        bad_points = np.flatnonzero(bad.reshape(len(s.Q), -1).any(axis=1))
        if bad_points.size:
            i = int(bad_points[0])
            check.max_error = max_error
            check.point = _point(s, s.Q[i])
            check.given, check.expected = given[i], _shown_expected(q, s.expected[i])
            where = _where_bad(q, bad[i])
            check.message = f"wrong at {_at(check.point)}" + (f": {where}" if where else "")
            return False
    check.max_error = max_error
    check.message = f"agrees at {n} random points"
    return True


# ---------------------------------------------------------------- singularities


GRID = 181  # grid along one joint where sign changes of a function are looked for
BISECTIONS = 60
COVER_TOL = 1e-6  # a singular point lies on a condition when its distance (rad) is below this


@dataclass
class Equation:
    """LEFT = RIGHT in the joint variables and parameters."""

    lhs: str
    rhs: str
    wrapped: bool  # `q_i = value` for a revolute joint: the difference is taken modulo 2π
    pinned: int | None = None  # `q_i = constant`: the index of q_i

    @property
    def names(self) -> set[str]:
        return names_in(self.lhs + " " + self.rhs)

    def residual(self, names) -> np.ndarray:
        """LEFT − RIGHT (wrapped to (−π, π] for ``q_i = value``) with ``names`` bound."""
        d = np.asarray(evaluate(self.lhs, names, "rad"), dtype=float) - evaluate(self.rhs, names, "rad")
        return np.arctan2(np.sin(d), np.cos(d)) if self.wrapped else d

    def at(self, s: "Sample", Q: np.ndarray) -> np.ndarray:
        """The residual at configurations Q (M, n) of the sample's chain and parameters: (M,)."""
        names = {**s.parameters, **{v: Q[:, k] for k, v in enumerate(s.chain.variables)}}
        return np.broadcast_to(self.residual(names), (len(Q),))


@dataclass
class Condition:
    """One answered family of singular configurations: equations that all hold ("and")."""

    text: str
    parts: list[Equation]

    @property
    def names(self) -> set[str]:
        return set().union(*(e.names for e in self.parts))

    def distance(self, s: "Sample", P: np.ndarray) -> np.ndarray:
        """How far the points P (R, n) are from the family: the largest part's distance."""
        return np.max([_distance(e, s, P) for e in self.parts], axis=0)

    def points_on(self, s: "Sample") -> np.ndarray:
        """Configurations of the family, from the sample's random ones: pinned joints set to
        their values, or one equation's roots along each joint it names."""
        if all(e.pinned is not None for e in self.parts):
            P = s.Q.copy()
            for e in self.parts:
                P[:, e.pinned] = evaluate(e.rhs, dict(s.parameters), "rad")
            return P
        (e,) = self.parts
        on = np.concatenate([_roots_along(lambda Q: e.at(s, Q), s.Q, k, *_joint_range(j), touching=True)
                             for k, j in enumerate(s.chain.variable_joints) if j.name in e.names])
        return on[np.abs(e.at(s, on)) < 1e-9]


def parse_conditions(answer, chain, parameters) -> list[Condition]:
    """``["q2 = 0", "q2 = pi"]``, ``"sin(q2) = 0"``, ``"q2 = 0 or q2 = pi"`` or
    ``"q2 = 0 and q3 = 0"``: equations in the joint variables (and parameters); each item
    (or each side of an ``or``) is one family of singular configurations. Equations
    joined by ``and`` must each fix a joint (``q_i = value``)."""
    items = answer if isinstance(answer, list) else [answer]
    variables = chain.variables
    revolute = {j.name for j in chain.variable_joints if j.type == REVOLUTE}
    names = {**parameters, **{v: np.zeros(1) for v in variables}}
    out = []
    for item in items:
        if not isinstance(item, str):
            raise Invalid(f"expected conditions such as 'q2 = 0', got {item!r}")
        for text in re.split(r"\bor\b|\|\|", item):
            text = text.strip()
            parts = []
            for eq in re.split(r"\band\b|&&", text):
                lhs, sep, rhs = eq.partition("=")
                lhs, rhs = lhs.strip(), rhs.lstrip("=").strip()
                if not sep or "=" in rhs or not lhs or not rhs:
                    raise Invalid(f"{text!r}: a condition is an equation, LEFT = RIGHT (e.g. q2 = 0)")
                if rhs in variables and lhs not in variables:
                    lhs, rhs = rhs, lhs
                pinned = variables.index(lhs) if lhs in variables and not names_in(rhs) & set(variables) else None
                e = Equation(lhs, rhs, lhs in revolute, pinned)
                try:
                    e.residual(names)
                except ExprError as exc:
                    raise Invalid(f"{text!r}: {exc}") from None
                parts.append(e)
            if len(parts) > 1 and any(e.pinned is None for e in parts):
                raise Invalid(f"{text!r}: equations joined by 'and' must each fix a joint (q2 = 0 and q3 = pi)")
            out.append(Condition(text, parts))
    return out


def _roots_along(f, Q0: np.ndarray, k: int, lo: float, hi: float, touching: bool = False) -> np.ndarray:
    """Points where the scalar function f (batched (M, n) -> (M,)) changes sign along joint k,
    from the points Q0 (M, n): a grid of GRID values, then bisection. (R, n).

    With ``touching``, also the local minima of |f| on the grid, refined by golden-section
    search: the zeros of ``abs(sin(q2))`` or ``sin(q2)^2``, where f touches 0 without
    changing sign (the caller keeps those where f is 0)."""
    M, n = Q0.shape
    grid = np.linspace(lo, hi, GRID)
    Qg = np.repeat(Q0[:, None, :], GRID, axis=1)
    Qg[:, :, k] = grid
    fg = f(Qg.reshape(-1, n)).reshape(M, GRID)
    exact = Qg[fg == 0]
    if touching:
        exact = np.concatenate([exact, _minima_along(f, Q0, k, grid, np.abs(fg))])
    m, g = np.nonzero(np.sign(fg[:, :-1]) * np.sign(fg[:, 1:]) < 0)
    if m.size == 0:
        return exact
    a, b = grid[g].copy(), grid[g + 1].copy()
    fa = fg[m, g]
    Q = Q0[m].copy()
    for _ in range(BISECTIONS):
        Q[:, k] = 0.5 * (a + b)
        fm = f(Q)
        left = np.sign(fm) == np.sign(fa)
        a, fa = np.where(left, Q[:, k], a), np.where(left, fm, fa)
        b = np.where(left, b, Q[:, k])
    Q[:, k] = 0.5 * (a + b)
    return np.concatenate([exact, Q])


def _minima_along(f, Q0, k, grid, af) -> np.ndarray:
    """Local minima of |f| along joint k inside the grid (|f| no larger than both
    neighbours, not already 0), each refined by golden-section search on its two cells."""
    inner = (af[:, 1:-1] <= af[:, :-2]) & (af[:, 1:-1] <= af[:, 2:]) & (af[:, 1:-1] > 0)
    m, g = np.nonzero(inner)
    if m.size == 0:
        return np.zeros((0, Q0.shape[1]))
    a, b = grid[g].copy(), grid[g + 2].copy()
    Q = Q0[m].copy()
    ratio = (np.sqrt(5.0) - 1.0) / 2.0

    def at(x):
        Q[:, k] = x
        return np.abs(f(Q))

    for _ in range(BISECTIONS):
        c, d = b - ratio * (b - a), a + ratio * (b - a)
        left = at(c) < at(d)
        a, b = np.where(left, a, c), np.where(left, d, b)
    Q[:, k] = 0.5 * (a + b)
    return Q


def _joint_range(joint) -> tuple[float, float]:
    if joint.type == PRISMATIC:
        return joint.limits or (0.0, 1.0)
    return (-np.pi - 0.01, np.pi + 0.01)  # past ±π, so roots at ±π are bracketed


def singular_points(chain, rows, Q0) -> np.ndarray:
    """Configurations where det J_rows = 0 (square rows), found along each joint from the
    points Q0 by sign changes and bisection."""
    def det(Q):
        return np.linalg.det(_J(chain, Q)[:, rows])

    return np.concatenate([_roots_along(det, Q0, k, *_joint_range(j)) for k, j in enumerate(chain.variable_joints)])


@dataclass
class SingularSet:
    """What grading a singular-set answer compares with, for one parameter draw: ``points``
    (P, n) singular configurations, the ``generic_rank`` of J_rows, the ``families`` found by
    :func:`jaccli.singular.search`."""

    points: np.ndarray
    generic_rank: int
    families: list

    def singular(self, chain, Q, rows) -> np.ndarray:
        """Rank of J_rows below the generic rank (:func:`jaccli.singular.measures`): (M,)."""
        from .singular import measures

        return measures(chain, Q, rows).rank < self.generic_rank if len(Q) else np.zeros(0, bool)


def singular_set(q: Question, s: Sample, seed: int) -> SingularSet:
    """The singular configurations of the sample's chain (cached per parameter values): the
    family examples of :func:`jaccli.singular.search` and, for square rows, the roots of
    det J_rows along each joint from the sample's configurations, kept where singular."""
    key = ("singular set", seed, tuple(sorted(s.parameters.items())))
    if key in q._cache:
        return q._cache[key]
    from .singular import search

    rows = q.opts["rows"]
    found = search(s.chain, rows, seed=seed)
    P = [f.examples for f in found.families]
    if len(rows) == s.chain.dof:
        P.append(singular_points(s.chain, rows, s.Q))
    out = SingularSet(np.concatenate(P) if P else np.empty((0, s.chain.dof)), found.generic_rank, found.families)
    out.points = out.points[out.singular(s.chain, out.points, rows)]
    q._cache[key] = out
    return out


def _distance(cond: Condition, s: Sample, P) -> np.ndarray:
    """First-order distance of the points P (R, n) from the condition: |r| / |∇r|
    (|r| itself for ``q_i = value``); infinite where r jumps (a one-sided difference
    disagrees with the other), as atan2-like residuals do."""
    r0 = cond.at(s, P)
    if cond.wrapped:
        return np.abs(r0)
    h = 1e-6
    fwd, bwd = np.zeros_like(P), np.zeros_like(P)
    for k in range(P.shape[1]):
        dq = np.zeros(P.shape[1])
        dq[k] = h
        fwd[:, k], bwd[:, k] = (cond.at(s, P + dq) - r0) / h, (r0 - cond.at(s, P - dq)) / h
    g = np.linalg.norm(0.5 * (fwd + bwd), axis=1)
    smooth = np.linalg.norm(fwd - bwd, axis=1) <= 1e-3 * (g + 1.0)
    # a kink, as |sin q2| has at its zeros: both one-sided slopes of the same size
    gf, gb = np.linalg.norm(fwd, axis=1), np.linalg.norm(bwd, axis=1)
    kink = np.abs(gf - gb) <= 1e-3 * (gf + gb + 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(r0 == 0, 0.0, np.where(smooth, np.abs(r0) / g,
                                               np.where(kink, np.abs(r0) / np.maximum(gf, gb), np.inf)))


def grade_singularities(q: Question, answer, seed: int, check: Check) -> bool:
    """Compare the answered conditions with the robot's singular set, as sets.

    For each parameter draw: (1) *complete*: every singular configuration found
    (:func:`singular_set`) lies on some answered condition (distance |r|/|∇r| <
    COVER_TOL); (2) *sound*: the configurations found on each condition (the roots of its
    residual along each joint it names, from random configurations) are singular, the
    rank of J_rows below its generic rank. Revolute joints range over the whole circle.
    Conditions without a joint variable (``L1 = 0``) are about the robot, not a
    configuration, and are not graded.
    """
    rows = q.opts["rows"]
    params = q.robot_parameters()[0]
    variables = set(q.chain().variables)
    conds = parse_conditions(answer, q.chain(), params)
    ignored = [c.text for c in conds if not c.names & variables]
    conds = [c for c in conds if c.names & variables]
    vary = any(c.names & set(params) for c in conds)
    check.given = [c.text for c in conds]
    found = 0
    for d, s in enumerate(samples(q, seed, vary=vary, M=8, compute=False)):
        target = singular_set(q, s, seed)
        if d == 0:
            check.expected = [f.condition or f.equation or ", ".join(f.joints) for f in target.families]
        P = target.points
        found += len(P)
        covered = np.zeros(len(P), dtype=bool)
        for c in conds:
            covered |= c.distance(s, P) < COVER_TOL
        if not covered.all():
            check.point = _point(s, P[np.flatnonzero(~covered)[0]])
            check.message = f"misses singular configurations, e.g. {_at(check.point, vary)}"
            return False
        for c in conds:
            on = c.points_on(s)
            if not len(on):
                check.message = f"{c.text!r}: no configuration satisfies it"
                return False
            regular = ~target.singular(s.chain, on, rows)
            if regular.any():
                check.point = _point(s, on[np.flatnonzero(regular)[0]])
                check.message = f"{c.text!r} is not singular: J_rows has full rank at {_at(check.point, vary)}"
                return False
    check.message = f"matches the {found} singular configurations found"
    if ignored:
        check.message += f"; not graded (no joint variable): {', '.join(ignored)}"
    return True


# ---------------------------------------------------------------- submissions


@dataclass
class Graded:
    """One submission's result: its checks, or the error that kept it from being graded."""

    name: str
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

    def as_dict(self, assignment: Assignment) -> dict:
        return {"name": self.name, "student": self.student, "status": "error" if self.error else "graded",
                "error": self.error, "points": self.points,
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
        result.checks.append(grade_answer(q, answers.get(q.id), seed))
    return result


def grade_files(assignment: Assignment, paths: list[str], seed: int) -> list[Graded]:
    """Grade each submission file; an unreadable or malformed one is reported by name."""
    if not paths:
        if assignment.answers is None:
            raise InputError(f"{assignment.path}: no submissions given and the assignment has no 'answers' "
                             "to self-check")
        return [grade_submission(assignment, assignment.answers, assignment.path, seed)]
    out = []
    for path in paths:
        try:
            answers, student = load_answers(path)
        except InputError as exc:
            out.append(Graded(path, error=exc.message))
            continue
        out.append(grade_submission(assignment, answers, path, seed, student))
    return out


# ---------------------------------------------------------------- the report


def report(assignment: Assignment, graded: list[Graded], seed: int, precision: int = 4):
    """The :class:`jaccli.output.Report` of a grading run (``schemas/grade.schema.json``)."""
    from .output import Report, escape_markup

    data = {"assignment": assignment.path, "seed": seed,
            "questions": [{"id": q.id, "quantity": q.quantity, "robot": q.robot, "points": q.points,
                           "rtol": q.rtol, "atol": q.atol} for q in assignment.questions],
            "submissions": [g.as_dict(assignment) for g in graded],
            "summary": {"submissions": len(graded), "all_correct": sum(g.all_correct for g in graded),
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
        table.add_column(col, justify=just)
    for c in g.checks:
        detail = c.message
        if c.verdict == "wrong" and c.expected is not None:
            detail += f"\nexpected {compact(c.expected, precision)}\ngiven    {compact(c.given, precision)}"
        err = "" if c.max_error is None else f"{c.max_error:.2g}"
        table.add_row(escape(c.id), f"[{_STYLE[c.verdict]}]{c.verdict}[/]",
                      f"{_points(c.points)}/{_points(c.max_points)}", err, escape(detail))
    parts = [table]
    if g.unknown:
        parts.append(f"answers to no question: {escape(', '.join(g.unknown))}")
    return Group(*parts)


def _summary_table(assignment: Assignment, graded: list[Graded]):
    from rich.markup import escape
    from rich.table import Table

    table = Table(title=f"Summary: {len(graded)} submissions", title_justify="left")
    table.add_column("name")
    for q in assignment.questions:
        table.add_column(escape(q.id), justify="right")
    table.add_column("total", justify="right")
    for row in csv_rows(assignment, graded)[1:]:
        table.add_row(*map(escape, row))
    return table


def csv_rows(assignment: Assignment, graded: list[Graded]) -> list[list[str]]:
    """Header and one row per submission: name, each question's points, total
    (empty cells for a submission that could not be graded)."""
    rows = [["name"] + [q.id for q in assignment.questions] + ["total"]]
    for g in graded:
        if g.error:
            rows.append([g.name] + [""] * len(assignment.questions) + [""])
        else:
            rows.append([g.name] + [_points(c.points) for c in g.checks] + [_points(g.points)])
    return rows


def exit_status(graded: list[Graded]) -> int:
    """0 every answer correct, 1 some answer wrong, 2 a submission could not be read."""
    if any(g.error for g in graded):
        return 2
    return 0 if all(g.all_correct for g in graded) else 1
