r"""Closed forms in the lecture's notation: fk, the Jacobian, det J and τ = Jᵀ F with sympy.

The robot's DH table is read again from its YAML document so that every entry is exact:
numbers are rationals (``0.4318`` is 2159/5000), angles in an ``angle_unit: deg`` file are
fractions of π (``90`` is π/2, so cos α = 0 exactly), expression strings are evaluated by
:mod:`jaccli.expr`'s own grammar with sympy arithmetic (never ``eval``). Joint variables
are symbols named after the joints (q1, q2, d3, …); the file's named ``parameters`` are
symbols unless ``-p`` gives them a value (a parameter defined by an expression of other
parameters keeps that expression).

The formulas are the numeric core's (:mod:`jaccli.chain`):

.. math:: T = \text{base}\; \prod_i \text{pre}_i\, M_i(\theta_i)\, \text{post}_i \;\text{tool}

* base frame: :math:`J_v = \partial p / \partial q` (column i equals
  :math:`z_{i-1} \times (O_n - O_{i-1})` for a revolute joint, :math:`z_{i-1}` for a
  prismatic one), :math:`J_\omega` column i = :math:`z_{i-1}` (revolute) or 0.
* tool frame: with :math:`H_i` the tool seen from the frame after joint i's motion,
  column i = :math:`[R_H^T (a \times p_H);\; R_H^T a]` (revolute) or :math:`[R_H^T a; 0]`
  (prismatic), which is :math:`\text{blkdiag}(R^T, R^T)\, J_\text{base}`; built from the
  tool end with inverse motions, so no :math:`R^T R` products need cancelling.
* det J of selected rows, factored (:func:`symbolic_det`, :func:`trig_factors`), and
  τ = Jᵀ F for the symbolic wrench F = (fx, fy, fz, nx, ny, nz) (:func:`symbolic_torques`).

Simplification: each link's transform is simplified once, then every product along
the chain is folded by the rule of sympy's ``TR10i`` (Fu et al.: c1 c2 − s1 s2 →
cos(q1 + q2)), so that sums of joint angles appear as they do in the lecture (c12, s23),
with sin² + cos² = 1 where squares remain. The arithmetic and the folding are
:mod:`jaccli.trigpoly`'s (polynomials as dicts, the fold by table look-up), which gives
the forms ``TR10i`` gives (tests/test_trigpoly.py), in a fraction of sympy's time; the frames are built once per
model and shared by fk and every column of J (see :data:`MAX_JOINTS` for times).
sympy is imported only here, and only when a function is called.

One module, although it is over 600 lines: reading the table exactly, the chain product
and its simplification, the Jacobian, det J and the torques all share the one exact
model (its symbols, rationals and bounded arithmetic), which is what keeps sympy out of
every other module. The text of the closed forms is :mod:`jaccli.commands.closed_forms`.

In: a DH robot file (and ``-q`` values, exactly); out: sympy matrices. Writing them as
text and as a Report (the --symbolic output of fk, jacobian, singularities and statics)
is the commands' part: :mod:`jaccli.commands.closed_forms` and each command's
``*_report``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from .chain import REVOLUTE
from .errors import InputError
from .expr import Arithmetic, ExprError, evaluate

INSTALL = "pip install 'jaccli[symbolic]'"
WRENCH = ("fx", "fy", "fz", "nx", "ny", "nz")  # F = (f; n): force, then moment
MAX_EXPONENT = 1000  # above it, a number's power is taken in floating point
MAX_BITS = 4096
"""An exact rational whose numerator and denominator together would take more bits than
this (about 1 200 decimal digits) is computed in floating point instead, with
:data:`FLOAT_DIGITS` digits: a number token such as ``1e-999`` or a power such as
``(1 + 10^-300)^1000``. Sums and products of bounded rationals stay bounded by the
expression's length, so only these two can make exact arithmetic explode."""
FLOAT_DIGITS = 30


POWER_BITS = 1_000_000
"""A power of two numbers beyond 2^±POWER_BITS (far outside any float) is refused or 0,
without being computed: (1/2)^(99^99) would otherwise take seconds even in floating point."""


def _log2_size(sp, base, exponent) -> float:
    """``exponent · log2 |base|`` for two numbers, without computing the power (±inf
    when it is beyond any float)."""
    import math

    b = abs(base)
    lb = math.log2(int(b.p)) - math.log2(int(b.q)) if b.is_Rational else float(sp.log(b, 2))
    if lb == 0:
        return 0.0
    try:
        e = float(exponent)
    except (OverflowError, TypeError):
        e = math.inf if exponent > 0 else -math.inf
    return e * lb


def _bits(r) -> int:
    """Bits of an exact rational p/q: the size its arithmetic costs."""
    return int(r.p).bit_length() + int(r.q).bit_length()


def sympy():
    """The sympy module, or an InputError that says how to install it."""
    try:
        import sympy as sp
    except ImportError:
        raise InputError(f"--symbolic needs sympy, which is not installed: {INSTALL}") from None
    return sp


def arithmetic() -> Arithmetic:
    """:mod:`jaccli.expr`'s grammar evaluated exactly with sympy."""
    sp = sympy()

    def number(token):
        r = sp.Rational(token)
        return r if _bits(r) <= MAX_BITS else sp.Float(token, FLOAT_DIGITS)  # 1e-99999: no 330 000-bit rational

    def power(base, exponent):
        if base.is_Number and exponent.is_Number and base != 0:
            size = _log2_size(sp, base, exponent)  # log2 |base^exponent|
            if size > POWER_BITS:
                raise ExprError("a power in the expression is beyond the float range")
            if size < -POWER_BITS:
                return sp.Float(0)  # as in floating point; exactly it would have billions of digits
        if base.is_Number and exponent.is_Number and abs(exponent) > MAX_EXPONENT:
            return sp.Pow(sp.Float(base, FLOAT_DIGITS), exponent)  # exact would be a huge rational
        if base.is_Rational and exponent.is_Integer and _bits(base) * abs(int(exponent)) > MAX_BITS:
            # (1 + 10^-300)^1000 would have 300 000 digits, and its 1000th power 300 million
            return sp.Pow(sp.Float(base, FLOAT_DIGITS), exponent)
        return sp.Pow(base, exponent)

    functions = {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "asin": sp.asin, "acos": sp.acos,
                 "atan": sp.atan, "atan2": sp.atan2, "sqrt": sp.sqrt, "abs": sp.Abs,
                 "exp": sp.exp, "log": sp.log}
    return Arithmetic(number=number, divide=lambda a, b: sp.Mul(a, sp.Pow(b, -1)), power=power,
                      functions=functions, constants={"pi": sp.pi, "e": sp.E}, pi=sp.pi)


# ---------------------------------------------------------------- the exact model


@dataclass
class Model:
    """A robot's chain with exact sympy entries.

    ``q``: one symbol per joint variable (chain order); ``parameters``: the file's
    parameters kept as symbols, with their file values; ``links``: per joint
    ``(pre_i, M_i(θ_i), post_i, type)``, each transform a list of elementary motions
    (``[("tz", d), ("tx", a), ("rx", α)]``, see :func:`product`), as are ``base`` and
    ``tool``.
    """

    name: str
    variables: list[str]
    types: list[str]
    q: list
    parameters: dict
    links: list
    base: object
    tool: object
    substituted: dict = field(default_factory=dict)  # joint name -> exact value given with -q
    cache: dict = field(default_factory=dict, repr=False, compare=False)  # the frames, once built

    def symbols(self) -> dict:
        """What each free symbol means, for JSON ``symbols``."""
        out = {}
        for name, kind in zip(self.variables, self.types):
            if name not in self.substituted:
                out[name] = {"kind": "joint", "joint_type": kind,
                             "unit": "rad" if kind == REVOLUTE else "length"}
        for name, val in self.parameters.items():
            out[name] = {"kind": "parameter", "value": val}
        return out


def load(spec: str, overrides: dict[str, str] | None = None) -> Model:
    """The exact model of ROBOT ``spec`` (a file, ``-`` or a built-in), ``-p`` overrides."""
    from .robotfile import parse_yaml, resolve

    text, label = resolve(spec)
    if text.lstrip().startswith("<"):
        raise InputError(f"{label}: --symbolic reads DH robot files (YAML), not URDF")
    return from_document(parse_yaml(text, label), label, text, overrides)


def as_model(robot) -> Model:
    """``robot`` if it is a :class:`Model`, else the model of the ROBOT spec it names."""
    return robot if isinstance(robot, Model) else load(robot)


def from_document(data, label: str, text: str | None = None,
                  overrides: dict[str, str] | None = None) -> Model:
    """Build the exact model from a parsed robot document (validated by the numeric loader)."""
    from .robotfile import compile_document, problem

    chain = compile_document(data, label, text, overrides)  # every check and message
    if chain.convention not in ("standard", "modified"):  # the links below are DH rows
        raise InputError(f"{label}: --symbolic reads DH robot files (convention standard or modified), "
                         f"not {chain.convention} form")
    mimic = next((j.name for j in chain.joints if j.mimic is not None), None)
    if mimic is not None:
        raise InputError(f"{label}: joint {mimic!r} mimics another; --symbolic takes only joints "
                         "with their own variable")
    sp = sympy()
    ops = arithmetic()
    unit = data.get("angle_unit", "rad")

    def exact(entry, names, path, angle):
        if isinstance(entry, str):
            try:
                v = sp.sympify(evaluate(entry, names, unit if angle else None, ops))
            except ExprError as exc:  # the numeric loader accepted it: only exactness limits
                raise InputError(problem(label, text, path, str(exc))) from None
        elif isinstance(entry, int):
            v = sp.Integer(entry)
        else:
            v = sp.Rational(repr(float(entry)))  # the shortest decimal, exactly
        return v * sp.pi / 180 if angle and unit == "deg" else v

    names: dict = {}
    file_values: dict = {}
    for key, entry in (data.get("parameters") or {}).items():
        v = exact(entry, names, ["parameters", key], False)
        names[key] = v if v.free_symbols else sp.Symbol(key, real=True)
        if not v.free_symbols:
            file_values[key] = float(v)
    for key, entry in (overrides or {}).items():
        try:
            names[key] = sp.sympify(evaluate(entry, dict(names), None, ops))
        except ExprError as exc:
            raise InputError(f"-p {key}={entry}: {exc}") from None
        file_values.pop(key, None)
    clash = set(chain.variables) & set(names)
    if clash:
        raise InputError(f"{label}: {', '.join(sorted(clash))} is both a joint and a parameter; "
                         "--symbolic needs distinct names")

    q = [sp.Symbol(name, real=True) for name in chain.variables]
    convention = data.get("convention", "standard")
    links = []
    for k, row in enumerate(data["joints"]):
        path = ["joints", k]
        jtype = row.get("type", REVOLUTE)
        a, alpha, d, theta = (exact(row.get(key, 0), names, path + [key], key in ("alpha", "theta"))
                              for key in ("a", "alpha", "d", "theta"))
        offset = exact(row.get("offset", 0), names, path + ["offset"], jtype == REVOLUTE)
        fixed = ("tz", d) if jtype == REVOLUTE else ("rz", theta)
        if convention == "standard":
            pre, post = [], [fixed, ("tx", a), ("rx", alpha)]
        else:
            pre, post = [("rx", alpha), ("tx", a), fixed], []
        motion = [("rz" if jtype == REVOLUTE else "tz", q[k] + offset)]
        links.append((pre, motion, post, jtype))

    def transform(entry, path):
        if isinstance(entry, dict):
            x, y, z = (exact(v, names, path + ["xyz", i], False) for i, v in enumerate(entry.get("xyz", [0, 0, 0])))
            r, p, w = (exact(v, names, path + ["rpy", i], True) for i, v in enumerate(entry.get("rpy", [0, 0, 0])))
            # URDF: translation, then Rz(yaw) Ry(pitch) Rx(roll)
            return [("tx", x), ("ty", y), ("tz", z), ("rz", w), ("ry", p), ("rx", r)]
        return [("T", sp.Matrix([[exact(v, names, path + [i, j], False) for j, v in enumerate(row)]
                                 for i, row in enumerate(entry)]))]

    base = transform(data["base"], ["base"]) if "base" in data else []
    tool = transform(data["tool"], ["tool"]) if "tool" in data else []
    return Model(name=chain.name, variables=chain.variables, types=chain.variable_types, q=q,
                 parameters=file_values, links=links, base=base, tool=tool)


def _elementary(sp, kind, t, inverse):
    if kind == "T":  # a constant rigid transform: [R p; 0 1]⁻¹ = [Rᵀ −Rᵀp; 0 1]
        if not inverse:
            return t
        Ti = sp.eye(4)
        Ti[:3, :3] = t[:3, :3].T
        Ti[:3, 3] = -t[:3, :3].T * t[:3, 3]
        return Ti
    if kind[0] == "t":
        T = sp.eye(4)
        T["xyz".index(kind[1]), 3] = -t if inverse else t
        return T
    return {"rx": _rx, "ry": _ry, "rz": _rz}[kind](sp, -t if inverse else t)


def product(ops, inverse: bool = False):
    """The 4×4 product of elementary motions ``[("rz", θ), ("tx", a), …]``; with
    ``inverse``, its inverse (reversed, each negated: no cos² + sin² to cancel)."""
    sp = sympy()
    M = sp.eye(4)
    for kind, t in (reversed(ops) if inverse else ops):
        M = M * _elementary(sp, kind, t, inverse)
    return M


def _rz(sp, t):
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def _ry(sp, t):
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]])


def _rx(sp, t):
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def substitute(model: Model, values: dict) -> Model:
    """Fix some joint variables (joint name → exact value): ``-q q2=0`` with --symbolic.

    The values are put in when a result is shown (:func:`fixed`), after J = ∂p/∂q is
    taken, never before."""
    sp = sympy()
    return Model(model.name, model.variables, model.types, model.q, model.parameters, model.links,
                 model.base, model.tool, {**model.substituted, **{k: sp.sympify(v) for k, v in values.items()}},
                 model.cache)


def fixed(model: Model, M):
    """``M`` with the substituted joint values put in, simplified again."""
    if not model.substituted:
        return M
    subs = {model.q[model.variables.index(k)]: v for k, v in model.substituted.items()}
    return M.xreplace(subs).applyfunc(simplify)


# ---------------------------------------------------------------- simplification


def simplify(e):
    """Expand, then fold products of sines and cosines into sums of angles (``TR10i``'s
    rule, c1 c2 − s1 s2 → c12); where squares of sines or cosines remain, also try
    sin² + cos² = 1 and keep the shortest. Sines and cosines of constants (sin(π/9))
    stay as they are. The work is :mod:`jaccli.trigpoly`'s."""
    from . import trigpoly

    sympy()
    return trigpoly.to_expr(trigpoly.simplify(trigpoly.from_expr(e)))


def _link(ops, inverse: bool = False):
    """:func:`product` as a simplified matrix of :mod:`jaccli.trigpoly` polynomials
    (None for no motion at all)."""
    from . import trigpoly

    if not ops:
        return None
    return trigpoly.simplified(trigpoly.from_matrix(product(ops, inverse)))


def _then(P, L):
    """``P · L`` simplified (``P`` when ``L`` is None): one step along the chain. P's
    entries are simplified already, so folding the product takes the new link's angle
    into the sums it completes (c12 · c3 − s12 · s3 → c123)."""
    from . import trigpoly

    return P if L is None else trigpoly.simplified(trigpoly.matmul(P, L))


def _column(J, i, jtype, z, p=None):
    """Column i of J from polynomials: [p × z; z] for a revolute joint (``p`` a function
    giving the 3 entries of v), [z; 0] for a prismatic one."""
    from . import trigpoly

    if jtype == REVOLUTE:
        J[:3, i] = trigpoly.to_matrix([[trigpoly.simplify(e)] for e in p()])
        J[3:, i] = trigpoly.to_matrix([[e] for e in z])
    else:
        J[:3, i] = trigpoly.to_matrix([[e] for e in z])


def _cross(a, b):
    from . import trigpoly as tp

    return [tp.add(tp.mul(a[(k + 1) % 3], b[(k + 2) % 3]), tp.scale(tp.mul(a[(k + 2) % 3], b[(k + 1) % 3]), -1))
            for k in range(3)]


# ---------------------------------------------------------------- kinematics


MAX_JOINTS = 12
"""--symbolic refuses longer chains unless forced: the closed forms grow about twofold
with every joint, and so does the time (by hand, once, on one core of a 2-core Xeon:
12 spatial joints about 2 to 6 s for fk and J, 16 joints half a minute and pages of
output; the built-in arms are timed by ``python benchmarks/run.py --only symbolic``)."""

progress: Callable[[str], None] | None = None
"""While set (a command on a terminal sets it), ``progress(message)`` is called as each
joint's frame is built, so that a long run shows where it is."""


def _tick(what: str, i: int, n: int) -> None:
    if progress is not None:
        progress(f"{what}: joint {i + 1} of {n}")


def check_size(model: Model, force: bool = False) -> None:
    """An InputError for a chain of more than :data:`MAX_JOINTS` joints unless ``force``."""
    n = len(model.links)
    if n > MAX_JOINTS and not force:
        raise InputError(f"--symbolic on {n} joints: closed forms of chains longer than {MAX_JOINTS} "
                         "joints fill pages and take from seconds to minutes (they double with every joint; "
                         "16 joints about half a minute); give --force to run anyway")


def _frames(model: Model) -> tuple[list, list, list]:
    """``(joint_frames, link_frames, T)`` as matrices of :mod:`jaccli.trigpoly`
    polynomials, built once per model (fk and every column of J share them): per joint
    the frame after ``pre_i`` (z is the joint axis, the origin on it: z_{i-1}, O_{i-1}
    in standard DH) and the link frame T_0^i after ``post_i``; and T = base → tool.
    Simplified after every factor: each link's transform once, then each product with
    the frame before it."""
    from . import trigpoly

    if "frames" not in model.cache:
        T = _link(model.base) or trigpoly.identity()
        joint_frames, link_frames = [], []
        for i, (pre, motion, post, _) in enumerate(model.links):
            _tick("frames", i, len(model.links))
            F = _then(T, _link(pre))
            joint_frames.append(F)
            T = _then(F, _link(motion + post))
            link_frames.append(T)
        model.cache["frames"] = joint_frames, link_frames, _then(T, _link(model.tool))
    return model.cache["frames"]


def symbolic_fk(robot, all_frames: bool = False):
    """T = base · A_1 ⋯ A_n · tool, simplified; with ``all_frames`` also every T_0^i.

    ``robot`` is a :class:`Model` or a ROBOT spec (file, built-in name)."""
    from .trigpoly import to_matrix

    model = as_model(robot)
    _, link_frames, T = _frames(model)
    return (to_matrix(T), [to_matrix(F) for F in link_frames]) if all_frames else to_matrix(T)


def symbolic_jacobian(robot, frame: str = "base"):
    r"""The 6×n geometric Jacobian of the tool origin, rows [v; ω] (module docstring).

    Base frame: column i is :math:`[\partial p / \partial q_i;\; z_{i-1}]` (revolute)
    or :math:`[z_{i-1}; 0]`, from the simplified frames.
    Tool frame: :math:`K_i = H_i^{-1}` (frame i's pose seen from the tool) is built from
    the tool end, :math:`K_i = \text{tool}^{-1} L_n^{-1} \cdots L_{i+1}^{-1} \text{post}_i^{-1}`,
    and column i is :math:`[K_p \times K_R a;\; K_R a]` (revolute) or :math:`[K_R a; 0]`,
    which is :math:`[R_H^T (a \times p_H);\; R_H^T a]`.
    """
    from . import trigpoly

    sp = sympy()
    model = as_model(robot)
    n = len(model.links)
    J = sp.zeros(6, n)
    if frame == "base":
        joint_frames, _, T = _frames(model)
        p = [T[k][3] for k in range(3)]
        for i, (F, (_, _, _, jtype)) in enumerate(zip(joint_frames, model.links)):
            _column(J, i, jtype, [F[k][2] for k in range(3)],
                    lambda: [trigpoly.diff(e, model.q[i]) for e in p])
        return J
    K = _link(model.tool, inverse=True) or trigpoly.identity()
    for i in range(n - 1, -1, -1):
        _tick("tool-frame Jacobian", n - 1 - i, n)
        pre, motion, post, jtype = model.links[i]
        K = _then(K, _link(post, inverse=True))
        z = [K[k][2] for k in range(3)]
        _column(J, i, jtype, z, lambda: _cross([K[k][3] for k in range(3)], z))
        K = _then(K, _link(pre + motion, inverse=True))
    return J


def rate_names(model: Model) -> list[str]:
    """The symbols of the joint rates: ``qd1`` for ``q1`` (a name ``q`` + digits), else
    ``NAME_dot``."""
    import re

    return [f"qd{v[1:]}" if re.fullmatch(r"q\d+", v) else f"{v}_dot" for v in model.variables]


def symbolic_jacobian_dot(robot, frame: str = "base"):
    """J̇ = Σ_k (∂J/∂q_k) q̇_k of :func:`symbolic_jacobian` (same ``frame``), the rates
    the real symbols :func:`rate_names`. Each entry is written as a sum over its products
    of sines and cosines, each with its coefficient factored, as the lecture writes it:
    −L1 cos(q1) qd1 − L2 cos(q1 + q2) (qd1 + qd2)."""
    sp = sympy()
    model = as_model(robot)
    J = symbolic_jacobian(model, frame)
    rates = [sp.Symbol(name, real=True) for name in rate_names(model)]
    Jd = sp.zeros(*J.shape)
    for k, (q, qd) in enumerate(zip(model.q, rates)):
        _tick("Jdot", k, len(rates))
        Jd += J.diff(q) * qd
    return Jd.applyfunc(_by_trig)


def _by_trig(e):
    """``e`` expanded, its terms grouped by their product of sines and cosines, each
    group's coefficient factored."""
    sp = sympy()
    groups: dict = {}
    for term in sp.Add.make_args(sp.expand(e)):
        trig = sp.Mul(*[f for f in sp.Mul.make_args(term) if f.has(sp.sin, sp.cos)])
        groups[trig] = groups.get(trig, 0) + term / trig
    out = []
    for trig, c in groups.items():
        c = sp.factor(c)
        out.append(-(sp.factor(-c) * trig) if c.could_extract_minus_sign() else c * trig)
    return sp.Add(*out)


def jacobian_at_joint(model: Model, k: int):
    """J with the reference point at the origin of joint k's frame (the frame after
    ``pre_k``) and both halves in that frame's axes: column i is
    [O_i × z_i; z_i] (revolute) or [z_i; 0] (prismatic) with z_i, O_i seen from there."""
    from . import trigpoly

    sp = sympy()
    n = len(model.links)
    G: list = [None] * n
    F = trigpoly.identity()
    for i in range(k, n):  # joints after the split: forward from frame k
        _tick(f"Jacobian at joint {k + 1}", i - k, n)
        pre, motion, post, _ = model.links[i]
        if i > k:
            F = _then(F, _link(pre))
        G[i] = F
        F = _then(F, _link(motion + post))
    X = _link(model.links[k][0], inverse=True) or trigpoly.identity()  # frame k⁻¹ · T_{i-1}
    for i in range(k - 1, -1, -1):  # joints before it: backwards
        pre, motion, post, _ = model.links[i]
        X = _then(X, _link(pre + motion + post, inverse=True))
        G[i] = _then(X, _link(pre))
    J = sp.zeros(6, n)
    for i, (Gi, (_, _, _, jtype)) in enumerate(zip(G, model.links)):
        z = [Gi[r][2] for r in range(3)]
        _column(J, i, jtype, z, lambda: _cross([Gi[r][3] for r in range(3)], z))
    return J


def symbolic_det(robot, rows: list[int], frame: str = "base"):
    """``(det, factors)``: det of the selected rows of J (as many rows as joints),
    simplified and factored; each factor holding a joint variable, set to 0, is a family
    of singular configurations (the 2-link arm: det J_v = L1 L2 sin q2, family sin q2 = 0).

    With all six rows, J is taken at the origin of a joint frame in its axes (the one
    whose J is shortest): det J does not change when the reference point moves (a shear
    of unit determinant) or both halves rotate (det(R)² = 1), and the entries are shorter.
    """
    sp = sympy()
    model = as_model(robot)
    n = len(model.links)
    if len(rows) != n:
        raise InputError(f"det J needs a square matrix: {len(rows)} rows selected, {n} joints "
                         "(choose rows with --rows or --task)")
    if len(rows) == 6:
        J = min((jacobian_at_joint(model, k) for k in range(n)), key=sp.count_ops)
    else:
        J = symbolic_jacobian(model, frame)[rows, :]
    D = simplify(J.det(method="berkowitz"))
    found = trig_factors(D, model.q)
    if found is None:  # not a polynomial in sines and cosines: sympy's own factoring
        found = [(simplify(f.as_base_exp()[0]), f.as_base_exp()[1]) for f in sp.Mul.make_args(sp.factor(D))]
    qs = set(model.q)
    factors = []
    for f, _ in found:
        if f.free_symbols & qs and f not in factors:
            factors.append(f)
    return sp.Mul(*(f ** k for f, k in found)), factors


def trig_factors(D, qs) -> list | None:
    r"""The factors of a polynomial in the sines and cosines of the angles ``qs``, as
    ``[(factor, power), …]`` (numbers and parameters included), or None if ``D`` is not one.

    sympy's ``factor`` cannot see that sin² + cos² = 1, so the lecture's factors hide in
    an expanded det (the Puma's arm factor). Here each angle goes to the projective
    half-angle circle, :math:`\sin q = 2uw/(u^2+w^2)`, :math:`\cos q = (w^2-u^2)/(u^2+w^2)`
    (u/w = tan(q/2); w = 0 is q = π), where the numerator is an ordinary polynomial that
    factors uniquely; a factor of even degree 2k in (u, w) maps back with
    :math:`u^m w^{2k-m}/(u^2+w^2)^k = \sin^m q\,(1+\cos q)^{k-m}/2^k` (with
    :math:`\sin^2 = (1-\cos)(1+\cos)` when m > k). Factors of odd degree (u and w of
    sin q) are multiplied together per angle first.
    """
    sp = sympy()
    e = sp.expand(sp.expand_trig(D))
    angles = [q for q in qs if e.has(sp.sin(q), sp.cos(q))]
    sc = {q: (sp.Dummy("s"), sp.Dummy("c")) for q in angles}
    e = e.xreplace({f(q): v for q in angles for f, v in zip((sp.sin, sp.cos), sc[q])})
    if not angles or e.has(sp.sin, sp.cos) or not e.is_polynomial(*[v for q in angles for v in sc[q]]):
        return None
    uw = {q: (sp.Dummy("u"), sp.Dummy("w")) for q in angles}
    P = sp.Poly(e, *[v for q in angles for v in sc[q]])
    K = [max(m[2 * k] + m[2 * k + 1] for m in P.monoms()) for k in range(len(angles))]
    N = 0
    for m, coeff in P.terms():
        for k, q in enumerate(angles):
            u, w = uw[q]
            a, b = m[2 * k], m[2 * k + 1]
            coeff *= (2 * u * w) ** a * (w ** 2 - u ** 2) ** b * (u ** 2 + w ** 2) ** (K[k] - a - b)
        N += coeff
    content, parts = sp.factor_list(sp.expand(N))

    def degrees(f):
        poly = sp.Poly(f, *[v for q in angles for v in uw[q]])
        return [max(m[2 * k] + m[2 * k + 1] for m in poly.monoms()) for k in range(len(angles))]

    even: list = []
    odd: dict = {}
    for f, power in parts:
        d = degrees(f)
        if all(x % 2 == 0 for x in d):
            even.append((f, power))
        else:  # group odd factors by the angles they hold
            key = tuple(x > 0 for x in d)
            odd[key] = odd.get(key, 1) * f ** power
    for f in odd.values():
        if any(x % 2 for x in degrees(f)):
            return None
        even.append((f, 1))
    out = [(content, 1)]
    for f, power in even:
        d = degrees(f)
        poly = sp.Poly(f, *[v for q in angles for v in uw[q]])
        g = 0
        for m, coeff in poly.terms():
            for k, q in enumerate(angles):
                half, mu = d[k] // 2, m[2 * k]
                s, c = sp.sin(q), sp.cos(q)
                if mu <= half:
                    coeff *= s ** mu * (1 + c) ** (half - mu) / 2 ** half
                else:
                    coeff *= s ** (mu % 2) * (1 - c) ** (mu // 2) * (1 + c) ** (mu // 2 - mu + half) / 2 ** half
            g += coeff
        number, g = _readable(sp, simplify(g))
        out += [(number ** power, 1), (g, power)]
    numbers = sp.Mul(*(f ** k for f, k in out if f.is_Number))
    return ([(numbers, 1)] if numbers != 1 else []) + [(f, k) for f, k in out if not f.is_Number]


def _readable(sp, g):
    """``(number, factor)`` with ``number · factor = g``: the factor with its first term
    positive and, when its integer coefficients are the file's decimals scaled up
    (4318 sin q3 + 203 cos q3), those decimals again (0.4318 sin q3 + 0.0203 cos q3)."""
    number, g = g.as_content_primitive()
    if g.could_extract_minus_sign():
        number, g = -number, -g
    coeffs = [t.as_coeff_Mul()[0] for t in sp.Add.make_args(g)]
    if all(c.is_Integer for c in coeffs) and max(abs(c) for c in coeffs) >= 100:
        scale = sp.Integer(10) ** len(str(max(abs(int(c)) for c in coeffs)))
        number, g = number * scale, sp.expand(g / scale)
    return number, g


def symbolic_torques(robot, wrench_frame: str = "base"):
    """τ = Jᵀ F for the symbolic wrench F = (fx, fy, fz, nx, ny, nz) given in
    ``wrench_frame`` axes (J in the same axes); the 2-link arm with F in the tool
    frame gives the lecture's τ1 = L1 s2 fx + (L1 c2 + L2) fy, τ2 = L2 fy."""
    sp = sympy()
    model = as_model(robot)
    F = sp.Matrix(sp.symbols(" ".join(WRENCH), real=True))
    J = symbolic_jacobian(model, wrench_frame)
    return (J.T * F).applyfunc(lambda e: sp.collect(simplify(e), list(F))), F


# ---------------------------------------------------------------- exact values from the command line


def parse_q(text: str, model: Model, deg: bool) -> dict:
    """``-q`` with --symbolic: exact values for all joints (by position) or for some
    (``q2=0,q3=90``); revolute values in degrees with ``deg``. Joint name → sympy value."""
    from .inputs import split_values

    sp = sympy()
    items = split_values(text, "-q")
    if items and all("=" in it for it in items):
        pairs = [tuple(part.strip() for part in it.split("=", 1)) for it in items]
    elif any("=" in it for it in items):
        raise InputError("-q: give all values by position or all as NAME=VALUE, not a mix")
    elif len(items) != len(model.variables):
        raise InputError(f"-q: got {len(items)} values, but {model.name} has {len(model.variables)} "
                         f"joints ({', '.join(model.variables)}); with --symbolic, NAME=VALUE fixes some")
    else:
        pairs = list(zip(model.variables, items))
    out = {}
    for name, item in pairs:
        if name not in model.variables:
            raise InputError(f"-q: no joint named {name!r} (joints: {', '.join(model.variables)})")
        if name in out:
            raise InputError(f"-q: joint {name!r} given twice")
        angle = model.types[model.variables.index(name)] == REVOLUTE
        v = exact_number(item, ("deg" if deg else "rad") if angle else None, f"-q: {name}")
        out[name] = v * sp.pi / 180 if angle and deg else v
    return out


def parse_values(text: str, where: str, labels: list[str]) -> list:
    """Exact values of a comma-separated option (``--wrench 0,-10,0,0,0,0``), one per label."""
    from .inputs import split_values

    items = split_values(text, where)
    if len(items) != len(labels):
        raise InputError(f"{where}: expected {len(labels)} values ({', '.join(labels)}), got {len(items)}")
    return [exact_number(item, None, f"{where}: {label}") for item, label in zip(items, labels)]


def exact_number(item: str, unit: str | None, where: str):
    """One value from the command line, exactly (``pi/2``, ``0.1``); ``unit`` as in
    :func:`jaccli.expr.evaluate`."""
    from .expr import shown, value

    sp = sympy()
    try:
        value(item, {}, unit)  # finite in floats first: 10^10^10 must not be tried exactly
        v = sp.sympify(evaluate(item, {}, unit, arithmetic()))
    except ExprError as exc:
        raise InputError(f"{where} {shown(item)}: {exc}") from None
    if v.free_symbols or not v.is_finite:
        raise InputError(f"{where} {item!r} is not a finite number")
    return v
