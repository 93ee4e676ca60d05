"""IK of one target: the float helpers of jaccli.ik's single-target path against the
array functions they stand for, and one target alone against the same target in a batch."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from conftest import random_q

from jaccli import ik
from jaccli.kinematics import fk, forward
from jaccli.robotfile import load
from jaccli.transforms import rot_axis

CHAINS = ["puma560", "panda", "stanford", "planar-3r", "scara", "ur5"]


@pytest.mark.parametrize("name", CHAINS)
@pytest.mark.parametrize("limits", [True, False])
def test_project_and_representative_on_floats_equal_the_array_versions(name, limits):
    chain = load(name)
    bounds = ik.Bounds(chain, limits)
    rng = np.random.default_rng(3)
    Q = bounds.random(500, rng) * rng.choice([0.5, 1.0, 3.0], size=(500, 1))  # some far outside the limits
    Q[0] = -0.0
    joints = ik._joint_bounds(bounds)
    projected = bounds.project(Q)
    got = np.array([ik._project_one(joints, q.tolist()) for q in Q])
    assert np.array_equal(got, projected)  # (-0.0 at a limit 0.0 may keep its sign: equal values)
    guess = bounds.project(bounds.random(1, rng))[0]
    want = ik.representative(projected, bounds, guess)
    got = np.array([ik._representative_one(q.tolist(), joints, guess.tolist()) for q in projected])
    assert np.array_equal(got, want) and np.array_equal(np.signbit(got), np.signbit(want))


def test_rotation_log_on_floats_equals_the_batched_one():
    rng = np.random.default_rng(4)
    axes = rng.normal(size=(400, 3))
    angles = np.concatenate([rng.uniform(0, np.pi, 300), np.pi - 10.0 ** -rng.uniform(1, 12, 80), [np.pi] * 10,
                             [0.0] * 5, 10.0 ** -rng.uniform(8, 14, 5)])
    R = np.array([rot_axis(a / np.linalg.norm(a), t) for a, t in zip(axes, angles)])
    want = ik._log_soa(R.transpose(1, 2, 0)).T
    got = np.array([ik._log_one(r.tolist()) for r in R])
    assert np.abs(got - want).max() <= 1e-15 * np.pi


@pytest.mark.parametrize("m, n", [(6, 6), (6, 7), (3, 7), (3, 2), (6, 3), (1, 1)])
def test_the_damped_step_on_floats_solves_the_same_system(m, n):
    rng = np.random.default_rng(m * 10 + n)
    for _ in range(20):
        J, e, lam = rng.normal(size=(m, n)), rng.normal(size=m), 10.0 ** rng.uniform(-12, 0)
        want = ik.damped_step(J[..., None], e[:, None], np.array([lam]))[:, 0]
        got = np.array(ik._step_one(J.ravel().tolist(), e.tolist(), lam))
        cond = np.linalg.cond(J @ J.T + lam * np.eye(m) if m <= n else J.T @ J + lam * np.eye(n))
        assert np.abs(got - want).max() <= 1e-14 * cond * (1 + np.abs(want).max())
    J[0, 0] = np.nan
    assert np.isnan(ik._step_one(J.ravel().tolist(), e.tolist(), 1e-3)).all()


@pytest.mark.parametrize("name, rows", [("puma560", range(6)), ("panda", [0, 1, 2, 4]), ("planar-3r", [0, 1, 5])])
def test_residual_of_one_configuration_on_floats(name, rows):
    chain = load(name)
    rng = np.random.default_rng(5)
    Q = random_q(chain, rng, N=50)
    Td = fk(chain, random_q(chain, rng, N=50))
    want = ik.residual(forward(chain, Q).T, Td, list(rows))
    got = np.concatenate([ik._residual(chain, Q[k:k + 1], Td[k:k + 1], list(rows)) for k in range(50)])
    assert np.allclose(got, want, rtol=1e-14, atol=1e-15, equal_nan=True)


@pytest.mark.parametrize("name, rows", [("puma560", range(6)), ("panda", range(6)), ("stanford", [0, 1, 2]),
                                        ("planar-3r", [0, 1, 5]), ("planar-2r", [0, 1, 5])])
def test_one_target_alone_finds_what_it_finds_in_a_batch(name, rows):
    """search on one target (its first attempt on floats) against the same target among
    others (the batched working set): the same attempt, the same iterations, the same
    configuration up to rounding."""
    chain = load(name)
    bounds = ik.Bounds(chain)
    T = fk(chain, bounds.random(40, np.random.default_rng(6)))  # planar-2r: m = 3 rows > n = 2, the other step
    rows = list(rows)
    whole = ik.solve(chain, T, rows=rows)
    for k in range(len(T)):
        one = ik.solve(chain, T[k], rows=rows)
        assert one.success[0] == whole.success[k]
        assert one.attempts[0] == whole.attempts[k] and one.iterations[0] == whole.iterations[k]
        assert np.abs(one.q[0] - whole.q[k]).max() < 1e-9
        assert one.reason[0] == whole.reason[k] or (one.reason[0] and whole.reason[k])
    assert whole.success.all() and (whole.attempts == 1).any()
    if name in ("puma560", "panda"):
        assert (whole.attempts > 1).any()  # the first attempt fails: the batched search takes over


def test_a_chain_pickles_after_a_solve():
    chain = load("puma560")
    T = fk(chain, np.array([0.1, -0.5, 0.3, 0.2, 0.4, 0.5]))
    sol = ik.solve(chain, T)
    assert "_ik_cache" in chain.__dict__
    copy = pickle.loads(pickle.dumps(chain))
    assert "_ik_cache" not in copy.__dict__
    again = ik.solve(copy, T)
    assert np.array_equal(again.q, sol.q) and again.attempts[0] == sol.attempts[0]
