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
from ..expr import ExprError, evaluate
from .answers import Check, Invalid, point_text, report_point, names_in
from .files import Question
from .points import Sample, samples
from .quantities import jacobian_at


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
            check.point = report_point(s, P[np.flatnonzero(~covered)[0]])
            check.message = f"misses singular configurations, e.g. {point_text(check.point, vary, q)}"
            return False
        for c in conds:
            on = c.points_on(s)
            if not len(on):
                check.message = f"{c.text!r}: no configuration satisfies it"
                return False
            regular = ~target.singular(s.chain, on, rows)
            if regular.any():
                check.point = report_point(s, on[np.flatnonzero(regular)[0]])
                check.message = f"{c.text!r} is not singular: J_rows has full rank at {point_text(check.point, vary, q)}"
                return False
    check.message = f"matches the {found} singular configurations found"
    if ignored:
        check.message += f"; not graded (no joint variable): {', '.join(ignored)}"
    return True
