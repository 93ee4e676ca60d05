r"""Sums of products of sines, cosines and other factors: the fast arithmetic of
:mod:`jaccli.symbolic`'s closed forms.

A closed form of a chain is a polynomial in the sines and cosines of (sums of) joint
angles, the prismatic joint variables and the file's parameters, with exact rational
coefficients. sympy's ``expand`` and its ``Add``/``Mul`` objects cost tens of microseconds
per term, and ``TR10i`` compares every pair of terms; here a polynomial is a plain dict

    ``{monomial: coefficient}``, monomial = ``((atom id, power), …)`` sorted by id,

where an atom is a sympy factor (``sin(q1 + q2)``, ``L1``, ``d3``, ``sqrt(2)``) numbered
in :data:`_ATOMS` and the coefficient a sympy number, so that a product of two
polynomials is a loop over pairs of terms and the simplification is a table look-up:

* :func:`fold`, the angle-sum rules (Fu et al.'s TR10i, term by term):
  :math:`c M \cos A \cos B \mp c M \sin A \sin B = c M \cos(A \pm B)` and
  :math:`c M \sin A \cos B \pm c M \cos A \sin B = c M \sin(A \pm B)`;
* :func:`simplify`: :func:`fold`, and where squares of sines or cosines remain, also
  sin² = 1 − cos² (and cos² = 1 − sin²) folded again, keeping the shortest (by sympy's
  ``count_ops``), as :func:`jaccli.symbolic.simplify` always did;
* :func:`diff`: ∂/∂q, with d sin(A)/dq = cos(A) ∂A/∂q;
* 4×4 matrices as lists of rows of polynomials (:func:`matmul`, :func:`to_matrix`).

Every step is deterministic: terms are kept in the order they arise (from sympy's order of
a sum), pairs of factors are tried in sympy's sort order of the atoms.
"""

from __future__ import annotations

import itertools
from collections import deque

import sympy as sp

# ---------------------------------------------------------------- atoms


class _Atoms:
    """The numbering of atoms: ``id[atom]``; per id the atom, its trigonometric kind
    (``sin``/``cos`` of an argument holding a symbol, else None), its argument, its sort
    rank, its free symbols, and its partner (cos A for sin A and the reverse)."""

    def __init__(self):
        self.id: dict = {}
        self.atom: list = []
        self.trig: list = []
        self.arg: list = []
        self.rank: list = []
        self.free: list = []
        self.shape: list = []  # the atom, or for sin A and cos A alike: A (a term's mate has its shapes)
        self.angles: dict = {}
        self.partner: dict = {}
        self.derivative: dict = {}  # (id, x) -> what diff uses

    def __call__(self, a) -> int:
        i = self.id.get(a)
        if i is None:
            i = len(self.atom)
            self.id[a] = i
            self.atom.append(a)
            trig = a.func in (sp.sin, sp.cos) and bool(a.free_symbols)
            self.trig.append(a.func if trig else None)
            self.arg.append(a.args[0] if trig else None)
            self.rank.append(None)
            self.free.append(a.free_symbols)
            self.shape.append(-1 - self.angles.setdefault(a.args[0], len(self.angles)) if trig else i)
        return i

    def sort_key(self, i):
        if self.rank[i] is None:
            self.rank[i] = sp.default_sort_key(self.atom[i])
        return self.rank[i]

    def mate(self, i):
        """The id of cos A for sin A (and of sin A for cos A), or None when sympy writes
        it otherwise."""
        if i not in self.partner:
            A = self.arg[i]
            other = sp.cos(A) if self.trig[i] == sp.sin else sp.sin(A)
            ok = other.func in (sp.sin, sp.cos) and other.args[0] == A
            self.partner[i] = self(other) if ok else None
        return self.partner[i]


_ATOMS = _Atoms()
ONE = {(): sp.Integer(1)}


def _monomial(d: dict) -> tuple:
    """The monomial of {atom id: power} (no zero powers in ``d``)."""
    return tuple(sorted(d.items()))


def _bump(d: dict, i: int, k: int) -> None:
    """d[i] += k, dropping a zero power."""
    k += d.get(i, 0)
    if k:
        d[i] = k
    else:
        del d[i]


def _times(m1: tuple, m2: tuple) -> tuple:
    if not m1:
        return m2
    if not m2:
        return m1
    d = dict(m1)
    for i, k in m2:
        _bump(d, i, k)
    return _monomial(d)


def _shapes(m: tuple) -> tuple:
    """The monomial with sin A and cos A both counted as A: a term and its mate in a
    fold have the same shapes."""
    d: dict = {}
    shape = _ATOMS.shape
    for i, k in m:
        s = shape[i]
        d[s] = d.get(s, 0) + k
    return tuple(sorted(d.items()))


def _add_term(p: dict, m: tuple, c) -> None:
    old = p.get(m)
    if old is None:
        if c:
            p[m] = c
        return
    total = old + c
    if total:
        p[m] = total
    else:
        del p[m]


def _negative(c) -> bool:
    """c < 0 for a sympy number, without sympy's assumptions on a new Rational."""
    return c.p < 0 if c.is_Rational else bool(c.is_negative)


# ---------------------------------------------------------------- conversion


def from_expr(e) -> dict:
    """The polynomial of a sympy expression (expanded first)."""
    e = sp.expand(sp.sympify(e))
    p: dict = {}
    for term in sp.Add.make_args(e):
        if term == 0:
            continue
        c, rest = term.as_coeff_Mul()
        d: dict = {}
        for f in sp.Mul.make_args(rest):
            if not f.free_symbols:  # sqrt(2), pi, cos(3/10): part of the coefficient
                c *= f
                continue
            base, k = f.as_base_exp()
            if k.is_Integer:
                i, k = _ATOMS(base), int(k)
            else:
                i, k = _ATOMS(f), 1
            _bump(d, i, k)
        _add_term(p, _monomial(d), c)
    return p


def to_expr(p: dict):
    """The sympy expression of a polynomial."""
    atom = _ATOMS.atom
    return sp.Add(*(sp.Mul(c, *(atom[i] ** k for i, k in m)) for m, c in p.items()))


# ---------------------------------------------------------------- arithmetic


def add(*ps: dict) -> dict:
    out: dict = {}
    for p in ps:
        for m, c in p.items():
            _add_term(out, m, c)
    return out


def scale(p: dict, c) -> dict:
    return {m: c * v for m, v in p.items()} if c != 0 else {}


def mul(p: dict, q: dict) -> dict:
    if len(p) < len(q):
        p, q = q, p
    out: dict = {}
    for m2, c2 in q.items():
        for m1, c1 in p.items():
            _add_term(out, _times(m1, m2), c1 * c2)
    return out


def diff(p: dict, x) -> dict:
    """∂p/∂x for a symbol x: d sin(A) = cos(A) dA, d cos(A) = −sin(A) dA, d x^k = k x^(k−1);
    any other atom holding x by sympy's ``diff``."""
    out: dict = {}
    A = _ATOMS
    for m, c in p.items():
        for i, k in m:
            if x not in A.free[i]:
                continue
            rest = dict(m)
            _bump(rest, i, -1)
            if (i, x) not in A.derivative:  # (the atom that replaces one power of atom i, factor)
                a = A.atom[i]
                if A.trig[i] is not None and A.mate(i) is not None:
                    dA = from_expr(A.arg[i].diff(x))
                    A.derivative[i, x] = A.mate(i), scale(dA, -1) if A.trig[i] == sp.cos else dA
                else:
                    A.derivative[i, x] = None, ONE if a == x else from_expr(a.diff(x))
            j, factor = A.derivative[i, x]
            if j is not None:
                _bump(rest, j, 1)
            for m2, c2 in mul({_monomial(rest): c * k}, factor).items():
                _add_term(out, m2, c2)
    return out


# ---------------------------------------------------------------- simplification


def fold(p: dict) -> dict:
    """The angle-sum rules of the module docstring, applied until none applies.

    Each term (``c · M · f(A) · g(B)``, f, g ∈ {sin, cos}) looks up, for each pair of its
    sines and cosines of different arguments, the partner term that completes a sum of
    angles (``−c · M · sin A · sin B`` for ``c · M · cos A cos B``) and replaces both by
    the one term; a new term is looked at again (c1 c2 c3 − s1 s2 c3 − s1 c2 s3 − c1 s2 s3
    folds to c123 in three steps). A sum of N terms with k sines and cosines each costs
    about N k² look-ups."""
    A = _ATOMS
    table = dict(p)
    queue = deque(table)
    groups: dict = {}  # shapes -> the terms of those shapes: only these can fold together
    for m in table:
        groups.setdefault(_shapes(m), set()).add(m)

    def replace(m, mate, rest, folded):
        """The terms ``m`` and ``mate`` replaced by ``rest · folded``."""
        for old in (m, mate):
            del table[old]
            groups[_shapes(old)].discard(old)
        for m2, c2 in mul({_monomial(rest): sp.Integer(1)}, from_expr(folded)).items():
            if m2 not in table:
                queue.append(m2)
                groups.setdefault(_shapes(m2), set()).add(m2)
            _add_term(table, m2, c2)

    def swapped(m, *factors):
        """``m`` (as a dict, with ``rest``) with each of ``factors`` replaced by its mate."""
        rest = dict(m)
        for u in factors:
            _bump(rest, u, -1)
        mate = dict(rest)
        for u in factors:
            _bump(mate, A.mate(u), 1)
        return rest, _monomial(mate)

    while queue:
        m = queue.popleft()
        c = table.get(m)
        if c is None or len(groups[_shapes(m)]) < 2:
            continue
        trig = sorted((i for i, k in m if k > 0 and A.trig[i] is not None and A.mate(i) is not None),
                      key=A.sort_key)
        for u, v in itertools.combinations(trig, 2):
            a, b = A.arg[u], A.arg[v]
            if a == b:
                continue
            rest, mate = swapped(m, u, v)
            d = table.get(mate)
            if d is None or mate == m or (d != c and d != -c):
                continue
            if A.trig[u] == A.trig[v]:  # c cos A cos B + d sin A sin B (or from the sines' side)
                lead = c if A.trig[u] == sp.cos else d
                folded = lead * sp.cos(a + b if d == -c else a - b)
            else:  # c sin A cos B + d cos A sin B, A the sine's argument
                if A.trig[u] == sp.cos:
                    a, b = b, a
                folded = c * sp.sin(a + b if d == c else a - b)
            replace(m, mate, rest, folded)
            break
        else:
            for u in trig:
                rest, mate = swapped(m, u)
                d = table.get(mate)
                if d is None or mate == m:
                    continue
                c_cos, c_sin = (c, d) if A.trig[u] == sp.cos else (d, c)
                form = _ONE_ANGLE.get(c_sin / c_cos)
                if form is not None:
                    func, shift, factor = form
                    replace(m, mate, rest, factor * c_cos * func(A.arg[u] + shift))
                    break
    return table


def _one_angle_forms():
    """c cos A + r c sin A as one term, for the ratios r where TR10i writes it so:
    r: (function, shift, factor), c cos A + r c sin A = factor · c · function(A + shift)."""
    r2, r3 = sp.sqrt(2), sp.sqrt(3)
    return {sp.Integer(1): (sp.sin, sp.pi / 4, r2), sp.Integer(-1): (sp.cos, sp.pi / 4, r2),
            r3: (sp.sin, sp.pi / 6, 2), -r3: (sp.cos, sp.pi / 3, 2),
            r3 / 3: (sp.sin, sp.pi / 3, 2 / r3), -r3 / 3: (sp.cos, sp.pi / 6, 2 / r3)}


_ONE_ANGLE = _one_angle_forms()


def _squares(p: dict, kind) -> dict:
    """``p`` with every sin^k (``kind`` sin) or cos^k, k ≥ 2, written as
    sin^(k mod 2) (1 − cos²)^(k div 2) (or the same with sin and cos swapped)."""
    A = _ATOMS
    out: dict = {}
    for m, c in p.items():
        term = {(): c}
        rest = dict(m)
        for i, k in m:
            if A.trig[i] == kind and k >= 2 and A.mate(i) is not None:
                _bump(rest, i, k % 2 - k)
                one_minus = {(): sp.Integer(1), ((A.mate(i), 2),): sp.Integer(-1)}
                for _ in range(k // 2):
                    term = mul(term, one_minus)
        for m2, c2 in mul(term, {_monomial(rest): sp.Integer(1)}).items():
            _add_term(out, m2, c2)
    return out


def has_squares(p: dict) -> bool:
    A = _ATOMS
    return any(k > 1 and A.trig[i] is not None for m in p for i, k in m)


_ATOM_OPS: dict = {}


def _term_ops(m: tuple, c) -> int:
    """sympy's ``count_ops`` of the term ``c · Π atom^k`` with c > 0, without building it:
    MUL between factors, POW for a power, DIV for a denominator, each atom's own count;
    by sympy's ``count_ops`` itself for a term with negative powers or a float."""
    if not c.is_Rational or any(k < 0 for _, k in m):
        return sp.count_ops(to_expr({m: c}))
    for i, _ in m:
        if i not in _ATOM_OPS:
            _ATOM_OPS[i] = sp.count_ops(_ATOMS.atom[i])
    factors = sum(_ATOM_OPS[i] + (k > 1) for i, k in m)
    numerator = len(m) + (c.p != 1)  # factors of p · Π atom^k
    return factors + max(numerator - 1, 0) + (c.q != 1)


def count_ops(p: dict) -> int:
    """sympy's ``count_ops`` of :func:`to_expr` of ``p``, from the terms' counts: a sum of
    n terms counts n − 1 (ADD or SUB) plus each term without its sign, and NEG when all
    terms are negative."""
    if len(p) == 1 and () in p and not p[()].is_Rational:
        return 0  # a float alone: no NEG
    if not all(c.is_Rational for c in p.values()):
        # sympy takes the sign out of a numeric factor only, not out of a coefficient such
        # as -sqrt(2) - 1: count such rare sums as sympy does, by sympy
        return sp.count_ops(to_expr(p))
    total, negative = 0, 0
    for m, c in p.items():
        total += _term_ops(m, -c if _negative(c) else c)
        negative += _negative(c)
    return total + max(len(p) - 1, 0) + (bool(p) and negative == len(p))


def simplify(p: dict) -> dict:
    """:func:`fold`; where squares of sines or cosines remain, also sin² = 1 − cos² and
    cos² = 1 − sin², each folded again, keeping the shortest by sympy's ``count_ops``
    (the first of equals)."""
    p = fold(p)
    if not has_squares(p):
        return p
    choices = [p] + [fold(_squares(p, kind)) for kind in (sp.sin, sp.cos)]
    return min(choices, key=count_ops)


# ---------------------------------------------------------------- matrices


def from_matrix(M) -> list:
    return [[from_expr(M[i, j]) for j in range(M.cols)] for i in range(M.rows)]


def to_matrix(P: list):
    return sp.Matrix([[to_expr(p) for p in row] for row in P])


def identity(n: int = 4) -> list:
    return [[dict(ONE) if i == j else {} for j in range(n)] for i in range(n)]


def matmul(P: list, Q: list) -> list:
    """The product of two matrices of polynomials (lists of rows)."""
    return [[add(*(mul(P[i][k], Q[k][j]) for k in range(len(Q)) if P[i][k] and Q[k][j]))
             for j in range(len(Q[0]))] for i in range(len(P))]


def simplified(P: list) -> list:
    return [[simplify(p) for p in row] for row in P]
