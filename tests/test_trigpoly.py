"""jaccli.trigpoly, the arithmetic behind --symbolic: against sympy itself (expand, diff,
count_ops, TR10i) on generated sums of products of sines, cosines and symbols."""

import importlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

sp = pytest.importorskip("sympy")
tp = pytest.importorskip("jaccli.trigpoly")
TR10i = importlib.import_module("sympy.simplify.fu").TR10i

SOME = settings(max_examples=40, derandomize=True, deadline=None)
q = sp.symbols("q1:5", real=True)
L1, L2, d3 = sp.symbols("L1 L2 d3", real=True)
ANGLES = [q[0], q[1], q[2], q[3], q[0] + q[1], q[1] - q[2], q[2] + sp.pi / 6]
FACTORS = [sp.sin(a) for a in ANGLES] + [sp.cos(a) for a in ANGLES] + [L1, L2, d3, sp.sqrt(2), sp.cos(sp.Rational(3, 10))]
NUMBERS = [sp.Integer(1), sp.Integer(-1), sp.Integer(2), sp.Rational(-2159, 5000), sp.Rational(1, 3), sp.Float("0.25", 30)]


@st.composite
def sums(draw, max_terms=6):
    """A sum of 1..max_terms products of a number and up to four factors (powers up to 3,
    sometimes 1/L1)."""
    e = sp.Integer(0)
    for _ in range(draw(st.integers(1, max_terms))):
        term = draw(st.sampled_from(NUMBERS))
        for _ in range(draw(st.integers(0, 4))):
            term *= draw(st.sampled_from(FACTORS)) ** draw(st.sampled_from([1, 1, 2, 3]))
        if draw(st.integers(0, 9)) == 0:
            term /= L1
        e += term
    return e


def values(e, seed=0):
    """e at a few random points (joints in (-π, π), lengths in (0.5, 2))."""
    rng = np.random.default_rng(seed)
    syms = [*q, L1, L2, d3]
    f = sp.lambdify(syms, e, "numpy")
    return np.array([float(f(*rng.uniform(-np.pi, np.pi, 4), *rng.uniform(0.5, 2, 3))) for _ in range(4)])


@SOME
@given(sums())
def test_a_polynomial_is_the_expanded_expression(e):
    assert tp.to_expr(tp.from_expr(e)) == sp.expand(e)


@SOME
@given(sums())
def test_count_ops_is_sympy_s(e):
    p = tp.from_expr(e)
    assert tp.count_ops(p) == sp.count_ops(tp.to_expr(p))


@SOME
@given(sums(), st.sampled_from([q[0], q[1], q[2], L1, d3]))
def test_diff_is_sympy_s(e, x):
    assert sp.expand(tp.to_expr(tp.diff(tp.from_expr(e), x)) - sp.diff(e, x)) == 0


@SOME
@given(sums(max_terms=8))
def test_simplify_keeps_the_value_and_shortens(e):
    p = tp.from_expr(e)
    s = tp.simplify(p)
    assert np.allclose(values(tp.to_expr(s)), values(e), rtol=1e-12, atol=1e-12)
    assert tp.count_ops(s) <= tp.count_ops(p)


@SOME
@given(st.lists(st.sampled_from(q), min_size=2, max_size=3, unique=True), st.lists(st.sampled_from([1, -1]), min_size=3,
       max_size=3), st.sampled_from([sp.sin, sp.cos]), st.sampled_from([sp.Integer(1), L1, sp.Rational(-3, 7) * L2]))
def test_an_expanded_sum_of_angles_folds_back(joints, signs, f, c):
    """c·f(±q_i ± q_j ± q_k) written out in single angles (expand_trig) folds back to one
    term. (Four angles written out may not: the fold is greedy, as TR10i is, and each of
    them misses one of sin and cos of q1 + q2 + q3 + q4; along a chain each product adds
    one angle to sums already folded, which this covers.)"""
    angle = sum(s * x for s, x in zip(signs, joints))
    e = c * f(angle)
    expanded = sp.expand(sp.expand_trig(e))
    assert len(sp.Add.make_args(expanded)) >= 2
    assert tp.to_expr(tp.fold(tp.from_expr(expanded))) == e


@pytest.mark.parametrize("e", [
    L1 * sp.cos(q[0]) * sp.cos(q[1]) - L1 * sp.sin(q[0]) * sp.sin(q[1]),
    sp.sin(q[0]) * sp.cos(q[1]) - sp.cos(q[0]) * sp.sin(q[1]),
    L2 * sp.cos(q[0]) + L2 * sp.sin(q[0]),
    sp.sqrt(2) / 2 * L1 * sp.cos(q[2]) - sp.sqrt(2) / 2 * L1 * sp.sin(q[2]),
    sp.cos(q[0]) + sp.sqrt(3) * sp.sin(q[0]),
    sp.sqrt(3) * sp.cos(q[0]) - sp.sin(q[0]),
    sp.sin(q[0]) - sp.cos(q[0]),
    sp.cos(q[0]) * sp.cos(q[1]) - sp.sin(q[0]) * sp.sin(q[1]) + sp.cos(q[0]) * sp.sin(q[1]) + sp.sin(q[0]) * sp.cos(q[1]),
])
def test_fold_gives_the_forms_tr10i_gives(e):
    """The forms jaccli printed when it used sympy's TR10i: c12, √2·sin(q + π/4), 2·sin(q + π/6)."""
    assert tp.to_expr(tp.fold(tp.from_expr(e))) == TR10i(e)


def test_squares_use_the_pythagorean_identity():
    e = L1 * sp.sin(q[0]) ** 2 + L1 * sp.cos(q[0]) ** 2 + d3 * sp.sin(q[1]) ** 2
    assert tp.to_expr(tp.simplify(tp.from_expr(e))) in (L1 + d3 * sp.sin(q[1]) ** 2, L1 + d3 - d3 * sp.cos(q[1]) ** 2)
    assert tp.to_expr(tp.simplify(tp.from_expr(e))) == L1 + d3 * sp.sin(q[1]) ** 2  # the shortest, the first of equals
