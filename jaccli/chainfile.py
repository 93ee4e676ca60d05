"""The chain form of a robot (``convention: chain``), shared by URDF files and ``export``.

A chain-form joint is URDF's joint, read along the chain: ``origin`` (the constant
transform from the previous link frame to the joint frame, xyz + fixed-axis rpy), ``axis``
(in the joint frame), ``type`` (revolute, continuous, prismatic or fixed), ``limits``,
``mimic``. :func:`build` turns a list of :class:`JointSpec` (from a URDF, or from a
chain-form YAML document) into the one :class:`~jaccli.chain.Chain`:

* fixed joints fold into the constant transforms: into the next moving joint's ``pre``,
  or into ``tool`` after the last one: ``pre_i = F_1 ⋯ F_k · origin_i``;
* axes are normalised with their sign kept: ``axis / ‖axis‖``;
* a mimic joint follows its source: ``θ = multiplier · θ_source + offset``, resolved
  down to an independent variable (``θ_source`` may itself be a mimic or carry an
  offset), so the chain stores ``θ = m · q[source] + o`` directly;
* link masses: a fixed joint's child link is rigidly part of the moving link before it,
  so its mass adds in and the centre of mass becomes the mass-weighted mean
  ``c = Σ m_k c_k / Σ m_k`` in that link's frame. Links before the first moving joint
  never move and are dropped.

:func:`export_document` goes the other way, from any Chain (DH ones too) to a chain-form
document that loads without yourdfpy and gives the same numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .chain import PRISMATIC, REVOLUTE, Chain, Joint, Variable

CONTINUOUS = "continuous"
FIXED = "fixed"
TYPES = (REVOLUTE, CONTINUOUS, PRISMATIC, FIXED)


@dataclass
class JointSpec:
    """One joint of a chain as a file describes it (numbers already evaluated).

    ``origin``, ``post``: 4×4; the frame after ``origin · M(θ) · post`` is the link frame
    the joint moves (``post`` is I for URDF; a DH export keeps its link frames with it).
    ``mimic``: (source joint name, multiplier, offset). ``mass``/``com``: the link this
    joint moves, ``com`` in its link frame.
    """

    name: str
    type: str
    origin: np.ndarray = field(default_factory=lambda: np.eye(4))
    axis: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    post: np.ndarray = field(default_factory=lambda: np.eye(4))
    offset: float = 0.0
    limits: tuple[float, float] | None = None
    mimic: tuple[str, float, float] | None = None
    mass: float | None = None
    com: np.ndarray | None = None
    parent: str | None = None  # link names, for display
    child: str | None = None
    note: str | None = None


def lump(parts) -> tuple[float | None, np.ndarray | None]:
    """Total mass and mass-weighted centre of mass of ``(mass, com)`` pairs.

    ``m = Σ m_k``, ``c = Σ m_k c_k / m`` (all ``c_k`` in one frame; a missing ``c_k`` is
    the frame origin, unless every one is missing); pairs without a mass are skipped;
    ``c = 0`` when m = 0.
    """
    parts = [(m, c) for m, c in parts if m is not None]
    if not parts:
        return None, None
    m: float = sum(p[0] for p in parts)
    if all(c is None for _, c in parts):  # masses without a centre of mass stay without one
        return m, None
    coms = [np.zeros(3) if c is None else np.asarray(c, dtype=float) for _, c in parts]
    with np.errstate(over="ignore", invalid="ignore"):  # huge masses: the caller checks c is finite
        c = np.asarray(sum(p[0] * ck for p, ck in zip(parts, coms)) / m) if m > 0 else np.zeros(3)
    return m, c


def moved(T: np.ndarray, com) -> np.ndarray | None:
    """A point given in a frame, in the frame ``T`` is expressed in: ``R c + p``."""
    return None if com is None else T[:3, :3] @ np.asarray(com, dtype=float) + T[:3, 3]


def unit_axis(axis, fail) -> np.ndarray:
    """``axis / ‖axis‖`` with its sign kept, computed as ``u = a / max|a_i|`` then
    ``u / ‖u‖`` so that no square overflows (``[1e200, 1e200, 0]`` is ``[1, 1, 0]/√2``)
    or underflows; ``fail(message)`` for an axis without a direction (zero, below 1e-12,
    or not finite)."""
    a = np.asarray(axis, dtype=float)
    scale = float(np.abs(a).max()) if a.size else 0.0
    if not np.all(np.isfinite(a)) or not scale > 0:
        fail(f"joint axis {list(map(float, a))} has no direction")
        return np.full(3, np.nan)  # (fail returned: problems are being collected)
    u = a / scale
    norm = float(np.linalg.norm(u))
    if not norm * scale > 1e-12:
        fail(f"joint axis {list(map(float, a))} has no direction")
    return u / norm


def _finite(values) -> bool:
    return all(v is None or bool(np.all(np.isfinite(v))) for v in values)


def _evaluated(values) -> bool:
    """No nan in ``values`` (nested lists and tuples of arrays, numbers or None)."""
    for v in values:
        if isinstance(v, (list, tuple)):
            if not _evaluated(v):
                return False
        elif v is not None and np.isnan(np.asarray(v, dtype=float)).any():
            return False
    return True


class _Link:
    """A moving joint while the chain is built: its spec, ``pre``, lumped inertia."""

    def __init__(self, k: int, spec: JointSpec, pre: np.ndarray):
        self.k, self.spec, self.pre = k, spec, pre
        self.folded: list = []
        self.parts = [(spec.mass, spec.com)]


def build(specs: list[JointSpec], fail, name: str, base=None, tool=None, source: str = "",
          convention: str = "chain", off_chain: dict[str, Variable] | None = None,
          warnings: tuple[str, ...] = (), collecting: bool = False) -> Chain:
    """Compile joint specs, in chain order, to a :class:`Chain` (see the module docstring).

    ``fail(k, key, message)`` raises the caller's error for spec ``k`` (``k`` None: the
    chain as a whole). ``off_chain``: the joints off the chain that mimic joints may
    follow, by name; each one followed becomes one variable.

    ``collecting`` (``jaccli validate`` listing every problem): ``fail`` records and
    returns, and the build goes on so that the later rules are checked too; the Chain it
    returns is then not to be used. A number the file's reader could not evaluate is nan
    there (already reported), so a check whose inputs hold a nan is skipped rather than
    reported again as a follow-on problem.
    """

    def known(*values) -> bool:  # inputs to check: always, unless collecting and one is nan
        return not collecting or _evaluated(values)

    links: list[_Link] = []
    acc = np.eye(4)  # fixed transforms since the last link frame
    folded: list[str] = []
    seen: set[str] = set()
    for k, s in enumerate(specs):
        if s.name in seen:
            fail(k, "name", f"joint name {s.name!r} is used twice")
        seen.add(s.name)
        if s.type not in TYPES:
            fail(k, "type", f"joint type {s.type!r} is not supported in a serial chain "
                 f"(supported: {', '.join(TYPES)})")
        if s.type == FIXED:
            acc = acc @ s.origin @ s.post
            folded.append(s.name)
            if links:
                links[-1].parts.append((s.mass, moved(acc, s.com if s.com is not None else np.zeros(3))))
            continue
        if known(s.axis):
            s.axis = unit_axis(s.axis, lambda msg: fail(k, "axis", msg))
        if s.mimic is not None and known(s.offset) and s.offset != 0:
            fail(k, "offset", "a mimic joint's offset goes in its mimic entry")
        s.parent = links[-1].spec.child if links else specs[0].parent  # what pre is measured from
        link = _Link(k, s, acc @ s.origin)
        link.folded, folded, acc = folded, [], np.eye(4)
        links.append(link)
    if not links:
        fail(None, "joints", "the chain has no moving joints (only fixed ones)")
    tool_T = acc @ (np.eye(4) if tool is None else tool)
    clean, upto = True, []  # upto[k]: no nan in the origins and posts of specs[:k + 1]
    for s in specs:
        clean = clean and known(s.origin, s.post)
        upto.append(clean)
    for link in links:
        if upto[link.k] and not _finite([link.pre]):
            fail(link.k, "origin", "the transforms up to this joint overflow to infinity (numbers too large)")
    if clean and known(tool) and not _finite([tool_T]):
        fail(None, "joints", "the transform after the last joint overflows to infinity (numbers too large)")

    # mimic joints: resolve θ = m θ_src + o down to an independent variable
    roots, var_of, first = resolve_mimics(
        [link.spec.name for link in links], [link.spec.mimic for link in links],
        [link.spec.offset for link in links], lambda i, msg: fail(links[i].k, "mimic", msg),
        {s.name for s in specs if s.type == FIXED}, off_chain or {})
    off_chain = off_chain or {}

    joints, table = [], []
    for i, link in enumerate(links):
        s = link.spec
        root, mult, off = roots[i]
        mass, com = lump(link.parts)
        if upto[link.k] and known(link.parts) and not _finite([mass, com]):
            fail(link.k, "mass", "the centre of mass of this joint's link overflows (numbers too large)")
        rev = s.type != PRISMATIC
        joints.append(Joint(
            name=s.name, type=REVOLUTE if rev else PRISMATIC, axis=s.axis, pre=link.pre,
            post=s.post, source=var_of[root], multiplier=mult, offset=off,
            limits=s.limits if s.mimic is None else _limits_on_variable(s.limits, mult, off),
            mimic=s.mimic[0] if s.mimic else None, mass=mass, com=com,
            variable=off_chain[root] if root in off_chain and first[root] == i else None))
        xyz, rpy = xyz_rpy_of(link.pre)
        table.append({
            "name": s.name, "type": s.type, "parent": s.parent, "child": s.child,
            "xyz": xyz, "rpy": rpy, "axis": s.axis.tolist(), "offset": s.offset,
            "limits": list(s.limits) if s.limits else None,
            "mimic": None if s.mimic is None else
            {"joint": s.mimic[0], "multiplier": s.mimic[1], "offset": s.mimic[2]},
            "mass": mass, "com": None if com is None else com.tolist(),
            "folded": link.folded, "note": s.note})
    if specs[-1].child:
        table[-1]["tip"] = specs[-1].child  # the link the chain ends at (after any fixed joints)
    warnings = tuple(warnings) + _empty_ranges(joints)
    return Chain(name=name, joints=tuple(joints), base=np.eye(4) if base is None else base,
                 tool=tool_T, source=source, convention=convention, table=tuple(table),
                 warnings=warnings)


def _limits_on_variable(limits, mult: float, off: float) -> tuple[float, float] | None:
    """A mimic joint's limits lo ≤ θ ≤ hi on θ = m q + o as limits on its variable q
    (:attr:`Joint.limits` is on q[source]): [(lo − o)/m, (hi − o)/m], ends swapped for
    m < 0; None without limits or for m = 0 (θ does not move)."""
    if limits is None or not mult:
        return None
    ends = sorted(((limits[0] - off) / mult, (limits[1] - off) / mult))
    return (ends[0], ends[1])


def _empty_ranges(joints: list) -> tuple[str, ...]:
    """Warnings for a variable whose own limits and those its mimic joints put on it leave
    no value: jaccli's IK then finds no configuration within the limits."""
    lo: dict[int, tuple[float, list[str]]] = {}
    hi: dict[int, tuple[float, list[str]]] = {}
    for j in joints:
        owner = j.variable or j
        for name, lim in ((owner.name, owner.limits if j.mimic is None or j.variable else None),
                          (j.name, j.limits if j.mimic is not None else None)):
            if lim is None:
                continue
            if j.source not in lo or lim[0] > lo[j.source][0]:
                lo[j.source] = (lim[0], [name])
            if j.source not in hi or lim[1] < hi[j.source][0]:
                hi[j.source] = (lim[1], [name])
    return tuple(f"the limits of {lo[k][1][0]!r} and {hi[k][1][0]!r} leave no value of their common variable "
                 f"(above {lo[k][0]:g} and below {hi[k][0]:g}); no configuration is within the limits"
                 for k in lo if lo[k][0] > hi[k][0])


def resolve_mimics(names: list[str], mimics: list, offsets: list[float], fail, fixed: set[str],
                   off_chain: dict) -> tuple[list, dict, dict]:
    """Resolve θ_i = m θ_src + o of the moving joints ``names`` down to independent
    variables: a joint of the chain without a mimic, or a joint off the chain.

    ``mimics[i]``: None (θ = q + ``offsets[i]``) or ``(source name, m, o)``. Returns
    ``roots``: per joint (root, multiplier, offset) with θ_i = multiplier · q[root] + offset
    (root: a joint's index, or an off-chain joint's name); ``var_of``: root → variable
    index, in chain order (an off-chain joint's variable at the place of the first joint
    that follows it); ``first``: root → that place. ``fail(i, message)`` raises the
    caller's error for joint i (a fixed, unknown or cyclic source); when it returns
    (``jaccli validate`` collecting problems), that joint counts as independent, or the
    cycle is cut, so that each problem is said once and the resolution ends.
    """
    index = {name: i for i, name in enumerate(names)}
    resolved: dict[int, tuple[object, float, float]] = {}

    def resolve(i: int) -> tuple[object, float, float]:
        path, on, cur = [], set(), i
        root = None
        while cur not in resolved and mimics[cur] is not None:
            src, k = mimics[cur][0], cur
            path.append(cur)
            on.add(cur)
            if src in index:
                cur = index[src]
            elif src in off_chain:
                root = (src, 1.0, 0.0)
                break
            else:
                if src in fixed:
                    fail(k, f"mimics {src!r}, a fixed joint")
                else:
                    fail(k, f"mimics {src!r}, which is not a moving joint of this chain "
                         f"(joints: {', '.join(names)})")
                path.pop()  # (fail returned: problems are being collected) k stands for itself
                break
            if cur in on:
                loop = path[path.index(cur):] + [cur]
                fail(k, "mimic joints follow each other in a cycle: " + " -> ".join(names[t] for t in loop))
                path = path[:path.index(cur)]  # (collecting) the cycle is cut at cur
                break
        if root is None:
            if cur not in resolved:
                resolved[cur] = (cur, 1.0, offsets[cur])
            root = resolved[cur]
        v, mult, off = root
        for p in reversed(path):
            _, m, o = mimics[p]
            mult, off = m * mult, m * off + o
            resolved[p] = (v, mult, off)
        return resolved[i] if i in resolved else root

    roots = [resolve(i) for i in range(len(names))]
    first: dict[object, int] = {}
    for i, (root, _, _) in enumerate(roots):
        first.setdefault(root, root if isinstance(root, int) else i)
    var_of = {root: v for v, root in enumerate(sorted(first, key=first.__getitem__))}
    return roots, var_of, first


def specs_from_document(data: dict, ctx) -> list[JointSpec]:
    """The joints of a validated chain-form document as :class:`JointSpec`.

    ``ctx`` evaluates entries (:class:`jaccli.robotfile._Ctx`: ``number``, ``transform``,
    ``limits``, ``inertial``). Angles (rpy, revolute limits and offsets, a revolute mimic
    offset) are in the file's ``angle_unit``; omitted: type revolute, origin I, axis
    ``1 0 0`` (URDF's default), no limits.
    """
    specs = []
    for k, row in enumerate(data["joints"]):
        path = ["joints", k]
        jtype = row.get("type", REVOLUTE)
        angle = jtype in (REVOLUTE, CONTINUOUS)
        spec = JointSpec(name=row.get("name", f"q{k + 1}"), type=jtype,
                         parent=row.get("parent"), child=row.get("child"))
        if "origin" in row:
            spec.origin = ctx.transform(row["origin"], path + ["origin"])
        if "post" in row:
            spec.post = ctx.transform(row["post"], path + ["post"])
        if "axis" in row:
            spec.axis = np.array([ctx.number(v, path + ["axis", i], False) for i, v in enumerate(row["axis"])])
        spec.offset = ctx.number(row.get("offset", 0), path + ["offset"], angle)
        if jtype == CONTINUOUS and "limits" in row:
            ctx.fail(path + ["limits"], "a continuous joint has no limits (use type: revolute)")
        spec.limits = ctx.limits(row, path, angle)
        if "mimic" in row:
            m = row["mimic"]
            spec.mimic = (m["joint"], ctx.number(m.get("multiplier", 1), path + ["mimic", "multiplier"], False),
                          ctx.number(m.get("offset", 0), path + ["mimic", "offset"], angle))
        spec.mass, spec.com = ctx.inertial(row, path)
        specs.append(spec)
    return specs


def off_chain_from_document(data: dict, ctx) -> dict[str, Variable]:
    """The ``off_chain`` entries of a chain-form document: {name: :class:`Variable`}
    (revolute limits in the file's ``angle_unit``)."""
    out = {}
    for k, row in enumerate(data.get("off_chain") or []):
        path = ["off_chain", k]
        if row["name"] in out:
            ctx.fail(path + ["name"], f"off-chain joint {row['name']!r} is listed twice")
        jtype = row.get("type", REVOLUTE)
        if jtype == CONTINUOUS and "limits" in row:
            ctx.fail(path + ["limits"], "a continuous joint has no limits (use type: revolute)")
        out[row["name"]] = Variable(row["name"], PRISMATIC if jtype == PRISMATIC else REVOLUTE,
                                    ctx.limits(row, path, jtype != PRISMATIC))
    return out


# ---------------------------------------------------------------- export


def rpy_of(R: np.ndarray) -> tuple[float, float, float]:
    """URDF roll, pitch, yaw of a rotation, ``R = Rz(yaw) Ry(pitch) Rx(roll)``.

    ``yaw = atan2(R10, R00)``; then ``R' = Rz(-yaw) R = Ry(pitch) Rx(roll)`` gives
    ``pitch = atan2(-R'20, R'00)`` and ``roll = atan2(-R'12, R'11)``. Taking roll and
    pitch from R' keeps the triple consistent near pitch = ±π/2 (where yaw and roll are
    not separately determined), so ``rpy_matrix(rpy_of(R))`` reproduces R to rounding.
    """
    yaw = math.atan2(R[1, 0], R[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    Rp = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]) @ R
    return math.atan2(-Rp[1, 2], Rp[1, 1]), math.atan2(-Rp[2, 0], Rp[0, 0]), yaw


def _clean(v: float) -> float:
    """Rounding dust (|v| < 1e-15) written as 0."""
    v = float(v)
    return 0.0 if abs(v) < 1e-15 else v


def xyz_rpy_of(T: np.ndarray) -> tuple[list[float], list[float]]:
    """Translation and URDF rpy (radians) of a rigid transform."""
    return [_clean(v) for v in T[:3, 3]], [_clean(v) for v in rpy_of(T[:3, :3])]


def _transform_entry(T: np.ndarray) -> dict:
    xyz, rpy = xyz_rpy_of(T)
    return {"xyz": xyz, "rpy": rpy}


MAX_TEXT = 5000  # characters in a chain-form file's source and description (schemas/robot.schema.json)


def _text(text: str) -> str:
    """Free text cut to what the schema allows (a long path makes a long description)."""
    return text if len(text) <= MAX_TEXT else text[:MAX_TEXT - 3] + "..."


def _is_identity(T: np.ndarray) -> bool:
    return bool(np.array_equal(T, np.eye(4)))


def export_document(chain: Chain) -> dict:
    """The chain-form robot document of ``chain`` (any convention), angles in radians.

    Joint ``i`` is written as ``origin = pre_i``, ``axis``, ``post = post_i`` (each only
    when not I; DH chains have a post), ``offset`` (θ = q + offset), ``limits``; a mimic joint as
    ``mimic: {joint: its variable, multiplier, offset}`` with
    ``offset = o − multiplier · offset_source`` so that ``multiplier · θ_source + offset``
    gives back the chain's ``θ = multiplier · q + o``. ``base`` and ``tool`` are kept.
    """
    rows = {r.get("name"): r for r in chain.table}
    variables = chain.variable_joints
    joints = []
    for j in chain.joints:
        row = rows.get(j.name, {})
        entry: dict[str, Any] = {"name": j.name}
        entry["type"] = CONTINUOUS if row.get("type") == CONTINUOUS else j.type
        if not _is_identity(j.pre):
            entry["origin"] = _transform_entry(j.pre)
        entry["axis"] = [_clean(v) for v in j.axis]
        if not _is_identity(j.post):
            entry["post"] = _transform_entry(j.post)
        if j.mimic is None:
            if j.offset != 0:
                entry["offset"] = float(j.offset)
            if j.limits is not None:
                entry["limits"] = [float(v) for v in j.limits]
        else:
            src = variables[j.source]
            entry["mimic"] = {"joint": src.name, "multiplier": float(j.multiplier),
                              "offset": _clean(j.offset - j.multiplier * getattr(src, "offset", 0.0))}
            if row.get("limits"):
                entry["limits"] = [float(v) for v in row["limits"]]
        if j.mass is not None:
            entry["mass"] = float(j.mass)
        if j.com is not None:
            entry["com"] = [_clean(v) for v in j.com]
        for key in ("parent", "child"):
            if row.get(key):
                entry[key] = row[key]
        joints.append(entry)
    doc: dict[str, Any] = {"name": chain.name, "source": _text(f"jaccli export of {chain.source} ({chain.convention})")}
    if chain.table and chain.table[0].get("parent") and chain.table[-1].get("tip"):
        doc["description"] = _text(f"The chain from link {chain.table[0]['parent']} to link "
                                   f"{chain.table[-1]['tip']} of {chain.source}.")
    doc.update({"convention": "chain", "angle_unit": "rad", "joints": joints})
    off = [{"name": v.name, "type": v.type, **({"limits": [float(x) for x in v.limits]} if v.limits else {})}
           for v in variables if isinstance(v, Variable)]
    if off:
        doc["off_chain"] = off
    if not _is_identity(chain.base):
        doc["base"] = _transform_entry(chain.base)
    if not _is_identity(chain.tool):
        doc["tool"] = _transform_entry(chain.tool)
    return doc


def export_yaml(chain: Chain) -> str:
    """:func:`export_document` as YAML (floats at full precision, so it round-trips)."""
    import yaml

    head = f"# jaccli robot file (chain form), exported from {chain.source}\n"
    return head + yaml.safe_dump(export_document(chain), sort_keys=False, default_flow_style=None,
                                 allow_unicode=True, width=100)
