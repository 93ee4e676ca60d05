"""The random points at which expression answers are checked.

In: a :class:`Question` and the seed. Out: :class:`Sample` s, one per parameter draw
(:data:`PARAMETER_DRAWS`), each with M random configurations (the question's ``q``
first) and the expected quantity there (M, ...). Reproducible: the draws depend only on
the seed and the question id; cached on the question.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..chain import PRISMATIC
from ..expr import value
from .files import Question
from .quantities import QUANTITIES

if TYPE_CHECKING:
    from ..chain import Chain


PARAMETER_DRAWS = 4  # parameter sets for expression answers (the first is the question's own)
Q_DRAWS = 32  # random configurations per parameter set
PARAMETER_SPREAD = (0.5, 1.5)  # random parameter = nominal × uniform(0.5, 1.5)


@dataclass
class Sample:
    """One parameter draw: the chain, the parameter values, random configurations Q (M, n)
    and the expected quantity there (M, ...)."""

    parameters: dict
    chain: Chain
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
    from ..robotfile import load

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
        fn = QUANTITIES[question.quantity].compute  # None for a set of singularities (graded otherwise)
        expected = fn(chain, Q, question.opts) if compute and fn else None
        out.append(Sample(params, chain, Q, expected))
    question._cache[key] = out
    return out
