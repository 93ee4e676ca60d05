"""``singularities`` answers: the answered conditions against the robot's singular set.

In: a :class:`Question`, the answer (a list of conditions such as ``q2 = 0`` or
``sin(q3) = 0 and q5 = 0``) and the sample points. Out: the verdict in a :class:`Check`.
The singular set comes from :func:`jaccli.singular.search` and the roots of det J along
each joint (:func:`singular_points`); the answer is right when it covers every singular
configuration found and every configuration on it is singular.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..chain import PRISMATIC, REVOLUTE
from ..expr import FUNCTIONS, NUMPY, Arithmetic, ExprError, evaluate
from .answers import Check, Invalid, point_text, report_point, names_in
from .files import Question
from .points import Sample, samples
from .quantities import jacobian_at


GRID = 181  # grid along one joint where sign changes of a function are looked for
BISECTIONS = 60
COVER_TOL = 1e-6  # the least tolerance (rad) of a singular-set answer, whatever atol/rtol say
STEP = 1e-6  # finite-difference step (rad or length) of the first-order distances
RANK_TOL = 1e-8  # σ_g / σ_1 at or below which J_rows is singular (the rank test's, singularities -q)
SEGMENT = 21  # grid across an answered condition where the singular set is looked for

DEGREES = Arithmetic(number=float, divide=np.divide, power=NUMPY.power, constants={"pi": 180.0, "e": np.e},
                     functions={**FUNCTIONS, "sin": lambda x: np.sin(np.radians(x)),
                                "cos": lambda x: np.cos(np.radians(x)), "tan": lambda x: np.tan(np.radians(x)),
                                "asin": lambda x: np.degrees(np.arcsin(x)), "acos": lambda x: np.degrees(np.arccos(x)),
                                "atan": lambda x: np.degrees(np.arctan(x)),
                                "atan2": lambda y, x: np.degrees(np.arctan2(y, x))},
                     pi=np.pi)
"""A condition on a question with ``unit: deg``: every angle in degrees, as a calculator in
DEG mode: revolute joint variables and numbers are degrees, sin/cos/tan take degrees,
asin/acos/atan/atan2 give degrees, ``pi`` is 180 (so ``q2 = pi``, ``q2 = 180`` and
``q2 = 180deg`` agree); ``1.2rad`` is converted."""

_PRINTED = {"·": "*", "×": "*", "−": "-", "–": "-", "°": "deg"}  # as `singularities --search` prints


@dataclass
class Equation:
    """LEFT = RIGHT in the joint variables and parameters."""

    lhs: str
    rhs: str
    wrapped: bool  # `q_i = value` for a revolute joint: the difference is taken modulo 2π
    pinned: int | None = None  # `q_i = constant`: the index of q_i
    unit: str = "rad"  # the question's: in degrees every angle is (:data:`DEGREES`)

    @property
    def names(self) -> set[str]:
        return names_in(self.lhs + " " + self.rhs)

    def _value(self, text, names):
        if self.unit == "deg":
            return evaluate(text, names, "deg", DEGREES)
        return evaluate(text, names, "rad")

    def residual(self, names) -> np.ndarray:
        """LEFT − RIGHT (wrapped to (−π, π], or (−180, 180] in degrees, for ``q_i = value``)
        with ``names`` bound (revolute joints in the equation's unit)."""
        d = np.asarray(self._value(self.lhs, names), dtype=float) - self._value(self.rhs, names)
        if not self.wrapped:
            return d
        half = 180.0 if self.unit == "deg" else np.pi
        return half - np.mod(half - d, 2 * half)

    def pinned_value(self, parameters) -> float:
        """The value of ``q_i = value`` in radians (or a length)."""
        v = float(np.asarray(self._value(self.rhs, dict(parameters)), dtype=float))
        return float(np.radians(v)) if self.unit == "deg" and self.wrapped else v

    def at(self, s: "Sample", Q: np.ndarray) -> np.ndarray:
        """The residual at configurations Q (M, n) (radians, lengths) of the sample's chain
        and parameters: (M,)."""
        scale = _unit_scale(s.chain, self.unit)
        names = {**s.parameters, **{v: Q[:, k] * scale[k] for k, v in enumerate(s.chain.variables)}}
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
        """How far the points P (R, n) are from the family, in the question's unit: the
        largest part's distance."""
        return np.max([_distance(e, s, P) for e in self.parts], axis=0)

    def joints(self, chain) -> list[int]:
        """The indices of the joint variables the condition names."""
        return [k for k, v in enumerate(chain.variables) if v in self.names]

    def points_on(self, s: "Sample", limits: bool = False) -> np.ndarray:
        """Configurations of the family, from the sample's random ones: pinned joints set to
        their values, or one equation's roots along each joint it names (within its limits
        with ``limits``)."""
        if all(e.pinned is not None for e in self.parts):
            P = s.Q.copy()
            for e in self.parts:
                P[:, e.pinned] = e.pinned_value(s.parameters)
            return P
        (e,) = self.parts
        on = np.concatenate([_roots_along(lambda Q: e.at(s, Q), s.Q, k, *_joint_range(j, limits), touching=True)
                             for k, j in enumerate(s.chain.variable_joints) if j.name in e.names])
        return on[np.abs(e.at(s, on)) < 1e-9]


def parse_conditions(answer, chain, parameters, unit: str = "rad") -> list[Condition]:
    """``["q2 = 0", "q2 = pi"]``, ``"sin(q2) = 0"``, ``"q2 = 0 or q2 = pi"`` or
    ``"q2 = 0 and q3 = 0"``: equations in the joint variables (and parameters); each item
    (or each side of an ``or``) is one family of singular configurations. Equations
    joined by ``and`` must each fix a joint (``q_i = value``). What ``singularities
    --search`` prints reads as written: ``·``, ``−``, ``°`` (degrees) and ``±`` (both
    signs: two families). With ``unit`` deg every angle is in degrees (:data:`DEGREES`)."""
    items = answer if isinstance(answer, list) else [answer]
    variables = chain.variables
    revolute = {j.name for j in chain.variable_joints if j.type == REVOLUTE}
    names = {**parameters, **{v: np.zeros(1) for v in variables}}
    out = []
    for item in items:
        if not isinstance(item, str):
            raise Invalid(f"expected conditions such as 'q2 = 0', got {item!r}")
        for old, new in _PRINTED.items():
            item = item.replace(old, new)
        for text in [t for part in re.split(r"\bor\b|\|\|", item) for t in _both_signs(part)]:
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
                e = Equation(lhs, rhs, lhs in revolute, pinned, unit)
                try:
                    e.residual(names)
                except ExprError as exc:
                    raise Invalid(f"{text!r}: {exc}") from None
                parts.append(e)
            if len(parts) > 1 and any(e.pinned is None for e in parts):
                raise Invalid(f"{text!r}: equations joined by 'and' must each fix a joint (q2 = 0 and q3 = pi)")
            out.append(Condition(text, parts))
    return out


def _both_signs(text: str) -> list[str]:
    """``q5 = ±180deg`` → ``q5 = 180deg`` and ``q5 = -180deg`` (every ± the same sign)."""
    return [text.replace("±", ""), text.replace("±", "-")] if "±" in text else [text]


def _unit_scale(chain, unit: str) -> np.ndarray:
    """Per joint, the factor from radians (or lengths) to the question's unit: (n,)."""
    deg = unit == "deg"
    return np.array([180 / np.pi if deg and j.type == REVOLUTE else 1.0 for j in chain.variable_joints])


def _in_unit(chain, unit: str, P: np.ndarray) -> np.ndarray:
    """Configurations P (R, n) in the question's unit, revolute joints wrapped to (−π, π]."""
    revolute = np.array([j.type == REVOLUTE for j in chain.variable_joints])
    wrapped = np.where(revolute, np.pi - np.mod(np.pi - P, 2 * np.pi), P)
    return wrapped * _unit_scale(chain, unit)


def within_limits(chain, P: np.ndarray) -> np.ndarray:
    """Which configurations P (R, n) lie within the joint limits (a revolute joint's value
    modulo 2π): (R,)."""
    ok = np.ones(len(P), dtype=bool)
    for k, j in enumerate(chain.variable_joints):
        if not j.limits:
            continue
        lo, hi = j.limits
        v = P[:, k]
        if j.type == REVOLUTE:
            v = v + 2 * np.pi * np.ceil((lo - 1e-9 - v) / (2 * np.pi))
        ok &= (v >= lo - 1e-9) & (v <= hi + 1e-9)
    return ok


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


def _joint_range(joint, limits: bool = False) -> tuple[float, float]:
    if joint.type == PRISMATIC:
        return joint.limits or (0.0, 1.0)
    if limits and joint.limits:
        return joint.limits
    return (-np.pi - 0.01, np.pi + 0.01)  # past ±π, so roots at ±π are bracketed


def singular_points(chain, rows, Q0) -> np.ndarray:
    """Configurations where det J_rows = 0 (square rows), found along each joint from the
    points Q0 by sign changes and bisection."""
    def det(Q):
        return np.linalg.det(jacobian_at(chain, Q)[:, rows])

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
        from ..singular import measures

        return measures(chain, Q, rows).rank < self.generic_rank if len(Q) else np.zeros(0, bool)


def singular_set(q: Question, s: Sample, seed: int) -> SingularSet:
    """The singular configurations of the sample's chain (cached per parameter values): the
    family examples of :func:`jaccli.singular.search` and, for square rows, the roots of
    det J_rows along each joint from the sample's configurations, kept where singular."""
    key = ("singular set", seed, tuple(sorted(s.parameters.items())))
    if key in q._cache:
        return q._cache[key]
    from ..singular import search

    rows = q.opts["rows"]
    found = search(s.chain, rows, seed=seed)
    P = [f.examples for f in found.families]
    if len(rows) == s.chain.dof:
        P.append(singular_points(s.chain, rows, s.Q))
    out = SingularSet(np.concatenate(P) if P else np.empty((0, s.chain.dof)), found.generic_rank, found.families)
    out.points = out.points[out.singular(s.chain, out.points, rows)]
    q._cache[key] = out
    return out


def _distance(cond: Equation, s: Sample, P) -> np.ndarray:
    """First-order distance of the points P (R, n) from the condition, in the question's
    unit (the condition's): |r| / |∇r|, the gradient taken in that unit (|r| itself for
    ``q_i = value``); infinite where r jumps (a one-sided difference disagrees with the
    other), as atan2-like residuals do."""
    r0 = cond.at(s, P)
    if cond.wrapped:
        return np.abs(r0)
    scale = _unit_scale(s.chain, cond.unit)
    fwd, bwd = np.zeros_like(P), np.zeros_like(P)
    for k in range(P.shape[1]):
        dq = np.zeros(P.shape[1])
        dq[k] = STEP
        fwd[:, k] = (cond.at(s, P + dq) - r0) / (STEP * scale[k])
        bwd[:, k] = (r0 - cond.at(s, P - dq)) / (STEP * scale[k])
    return _first_order(r0, fwd, bwd)


def _first_order(r0, fwd, bwd) -> np.ndarray:
    """|r0| / |∇r| from one-sided slopes fwd, bwd (R, n); a kink (|sin q2| at its zeros:
    both slopes of one size) uses the larger; a jump gives infinity."""
    g = np.linalg.norm(0.5 * (fwd + bwd), axis=1)
    smooth = np.linalg.norm(fwd - bwd, axis=1) <= 1e-3 * (g + 1.0)
    gf, gb = np.linalg.norm(fwd, axis=1), np.linalg.norm(bwd, axis=1)
    kink = np.abs(gf - gb) <= 1e-3 * (gf + gb + 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(r0 == 0, 0.0, np.where(smooth, np.abs(r0) / g,
                                               np.where(kink, np.abs(r0) / np.maximum(gf, gb), np.inf)))


def _ratio(chain, rows, generic_rank: int, Q: np.ndarray) -> np.ndarray:
    """σ_g / σ_1 of J_rows at the configurations Q (M, n), g the generic rank: (M,)."""
    S = np.linalg.svd(jacobian_at(chain, Q)[:, rows], compute_uv=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(S[:, 0] > 0, S[:, generic_rank - 1] / S[:, 0], 0.0)


def nearest_singular(chain, rows, generic_rank: int, P: np.ndarray, normals: np.ndarray,
                     reach: np.ndarray, unit: str) -> np.ndarray:
    """The least σ_g / σ_1 of J_rows on the segments P + t·normal, |t| ≤ reach (the
    normal a unit vector and t in the question's unit): a grid of SEGMENT values, then
    golden-section search around the least. Singular within reach when it is at most the
    rank test's tolerance. (R,)."""
    if not len(P):
        return np.zeros(0)
    R, n = P.shape
    step = normals / _unit_scale(chain, unit) * reach[:, None]  # t = ±1 is ±reach, in radians

    def ratio(t):
        return _ratio(chain, rows, generic_rank, P + t[:, None] * step)

    grid = np.linspace(-1.0, 1.0, SEGMENT)
    values = np.stack([ratio(np.full(R, t)) for t in grid], axis=1)
    best = np.argmin(values, axis=1)
    a, b = grid[np.maximum(best - 1, 0)], grid[np.minimum(best + 1, SEGMENT - 1)]
    golden = (np.sqrt(5.0) - 1.0) / 2.0
    for _ in range(BISECTIONS):
        c, d = b - golden * (b - a), a + golden * (b - a)
        left = ratio(c) < ratio(d)
        a, b = np.where(left, a, c), np.where(left, d, b)
    return np.minimum(values.min(axis=1), ratio(0.5 * (a + b)))


def _normals(cond: Condition, s: Sample, P: np.ndarray) -> np.ndarray:
    """Unit normals (R, n) of a one-part condition at its points P, in the question's
    unit: e_i for ``q_i = value``, else the residual's gradient."""
    (e,) = cond.parts
    N = np.zeros_like(P)
    if e.pinned is not None:
        N[:, e.pinned] = 1.0
        return N
    scale = _unit_scale(s.chain, e.unit)
    for k in range(P.shape[1]):
        dq = np.zeros(P.shape[1])
        dq[k] = STEP
        N[:, k] = (e.at(s, P + dq) - e.at(s, P - dq)) / (2 * STEP * scale[k])
    norm = np.linalg.norm(N, axis=1, keepdims=True)
    return np.divide(N, norm, out=np.zeros_like(N), where=norm > 0)


def tolerance(q: Question, chain, joints: list[int], P: np.ndarray) -> np.ndarray:
    """The tolerance on a distance at the points P (R, n), in the question's unit: atol +
    rtol·max|q_k| over the joints the condition names (revolute ones wrapped to (−π, π]
    and in the question's unit), never below COVER_TOL rad: (R,)."""
    U = np.abs(_in_unit(chain, q.unit, P)[:, joints]) if joints else np.zeros((len(P), 1))
    floor = np.degrees(COVER_TOL) if q.unit == "deg" else COVER_TOL
    return np.maximum(q.atol + q.rtol * U.max(axis=1, initial=0.0), floor)


def _angle(q: Question, d: float) -> str:
    return f"{d:.3g}°" if q.unit == "deg" else f"{d:.3g}"


def grade_singularities(q: Question, answer, seed: int, check: Check, limits: bool = False) -> bool:
    """Compare the answered conditions with the robot's singular set, as sets, within the
    question's tolerance.

    For each parameter draw: (1) *complete*: every singular configuration found
    (:func:`singular_set`) lies on some answered condition: its first-order distance
    |r|/|∇r| from the condition (|q_i − value| for ``q_i = value``, so a numeric root is
    compared with the true one) is within :func:`tolerance`; (2) *sound*: at the
    configurations found on each condition (the roots of its residual along each joint it
    names, from random configurations) J_rows is singular (rank below its generic rank),
    or, for a single equation, is so somewhere within :func:`tolerance` across it
    (:func:`nearest_singular`: σ_g / σ_1 ≤ RANK_TOL on the segment along its normal). Revolute joints
    range over the whole circle; with ``limits`` (``limits: true``, ``--within-limits``)
    only the configurations within the joint limits count, and a condition with none there
    is not graded. Conditions without a joint variable (``L1 = 0``) are about the robot,
    not a configuration, and are not graded. Distances and tolerances are in the
    question's unit (degrees for ``unit: deg``).
    """
    rows = q.opts["rows"]
    params = q.robot_parameters()[0]
    variables = set(q.chain().variables)
    conds = parse_conditions(answer, q.chain(), params, q.unit)
    ignored = [c.text for c in conds if not c.names & variables]
    conds = [c for c in conds if c.names & variables]
    vary = any(c.names & set(params) for c in conds)
    check.given = [c.text for c in conds]
    found, outside = 0, set()
    for d, s in enumerate(samples(q, seed, vary=vary, M=8, compute=False)):
        target = singular_set(q, s, seed)
        if limits:
            s = _within_limits_sample(s, seed)
        if d == 0:
            check.expected = [f.condition or f.equation or ", ".join(f.joints) for f in target.families
                              if f.within_limits or not limits]
        P = target.points[within_limits(s.chain, target.points)] if limits else target.points
        found += len(P)
        gap = np.full(len(P), np.inf)  # how far beyond its tolerance each point is from the answer
        for c in conds:
            gap = np.minimum(gap, c.distance(s, P) - tolerance(q, s.chain, c.joints(s.chain), P))
        if (gap > 0).any():
            i = int(np.argmax(gap))
            check.point = report_point(s, P[i])
            near = min((float(c.distance(s, P[i:i + 1])[0]) for c in conds), default=np.inf)
            check.max_error = near
            check.message = (f"misses singular configurations, e.g. {point_text(check.point, vary, q)} "
                             f"(the nearest condition is {_angle(q, near)} away)")
            return False
        for c in conds:
            on = c.points_on(s, limits)
            if limits:
                on = on[within_limits(s.chain, on)]
                if not len(on):
                    outside.add(c.text)
                    continue
            if not len(on):
                check.message = f"{c.text!r}: no configuration satisfies it"
                return False
            reach = tolerance(q, s.chain, c.joints(s.chain), on)
            regular = ~target.singular(s.chain, on, rows)
            if regular.any() and len(c.parts) == 1:
                least = nearest_singular(s.chain, rows, target.generic_rank, on[regular],
                                         _normals(c, s, on[regular]), reach[regular], q.unit)
                regular[regular] = least > RANK_TOL
            if regular.any():
                i = int(np.flatnonzero(regular)[0])
                check.point = report_point(s, on[i])
                check.message = (f"{c.text!r} is not singular: J_rows has full rank at "
                                 f"{point_text(check.point, vary, q)} and within {_angle(q, reach[i])} of it")
                return False
    check.message = f"matches the {found} singular configurations found"
    if limits:
        check.message += " within the joint limits"
    if outside:
        check.message += f"; not graded (outside the joint limits): {', '.join(sorted(outside))}"
    if ignored:
        check.message += f"; not graded (no joint variable): {', '.join(ignored)}"
    return True


def _within_limits_sample(s: Sample, seed: int) -> Sample:
    """The sample with its random configurations drawn within the joint limits (a
    revolute joint without limits over the whole circle)."""
    rng = np.random.default_rng([seed, 29])
    Q = s.Q.copy()
    for k, j in enumerate(s.chain.variable_joints):
        if j.limits:
            Q[:, k] = rng.uniform(*j.limits, size=len(Q))
    return Sample(s.parameters, s.chain, Q, s.expected)
