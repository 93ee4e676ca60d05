"""Joint values from the command line: ``-q 30,45`` or ``-q q1=30,q2=45``.

Each value is an expression (:mod:`jaccli.expr`): ``pi/2``, ``90deg``, ``0.1 + 0.05``.
With ``deg`` set, revolute values are degrees; prismatic values are always lengths. The
result is in radians and length units, in the chain's variable order.
"""

from __future__ import annotations

import json
import math

import numpy as np

from .chain import REVOLUTE, Chain
from .errors import InputError
from .expr import ExprError, shown, value


def split_values(text: str, where: str) -> list[str]:
    """Split on commas outside parentheses: ``atan2(1,2), 3`` → 2 items.

    A blank text is no items; an empty item (``1,,2``, ``0,0,``) is an error naming
    ``where``, not a value silently dropped (the values after it would shift joints).
    """
    items, depth, cur = [], 0, ""
    for ch in text:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        if depth <= 0 and ch == ",":  # a stray ")" is the expression parser's to name
            items.append(cur.strip())
            cur = ""
            continue
        cur += ch
    items.append(cur.strip())
    if depth > 0:  # "(,0" would be one value
        raise InputError(f"{where}: a parenthesis is not closed in {text.strip()!r}")
    if items == [""]:
        return []
    if "" in items:
        k = items.index("")
        raise InputError(f"{where}: value {k + 1} of {len(items)} is empty (two commas in a row, "
                         f"or a comma at the start or end?)")
    return items


def expected(chain: Chain) -> str:
    return f"{chain.dof} joint value{'s' if chain.dof != 1 else ''} ({', '.join(chain.variables)})"


def parse_q(text: str | None, chain: Chain, deg: bool, where: str = "-q") -> np.ndarray:
    """Parse one configuration into an (n,) array in radians/length units."""
    if text is None:
        raise InputError(f"{chain.name} needs {expected(chain)}: give them with -q, "
                         f"e.g. -q {','.join('0' for _ in chain.variables)}")
    items = split_values(text, where)
    names = chain.variables
    if items and all("=" in it for it in items):
        given = {}
        for it in items:
            key, _, val = it.partition("=")
            key = key.strip()
            if key not in names:
                raise InputError(f"{where}: no joint named {key!r} (joints: {', '.join(names)})")
            if key in given:
                raise InputError(f"{where}: joint {key!r} given twice")
            given[key] = val.strip()
        missing = [n for n in names if n not in given]
        if missing:
            raise InputError(f"{where}: missing value for {', '.join(missing)} "
                             f"({chain.name} needs {expected(chain)})")
        items = [given[n] for n in names]
    elif any("=" in it for it in items):
        raise InputError(f"{where}: give all values by position or all as NAME=VALUE, not a mix")
    if len(items) != chain.dof:
        raise InputError(f"{where}: got {len(items)} value{'s' if len(items) != 1 else ''}, "
                         f"but {chain.name} needs {expected(chain)}")
    out = np.empty(chain.dof)
    for k, (item, joint) in enumerate(zip(items, chain.variable_joints)):
        angle = joint.type == REVOLUTE
        unit = ("deg" if deg else "rad") if angle else None
        try:
            v = value(item, {}, unit)
        except ExprError as exc:
            raise InputError(f"{where}: value {k + 1} ({joint.name}) {shown(item)}: {exc}") from None
        out[k] = math.radians(v) if angle and deg else v
    return out


def limit_warnings(chain: Chain, q: np.ndarray) -> list[str]:
    """Warnings for values outside the joints' limits (not errors: the math still holds)."""
    out = []
    for joint, v in zip(chain.variable_joints, q):
        if joint.limits and not joint.limits[0] - 1e-12 <= v <= joint.limits[1] + 1e-12:
            lo, hi = joint.limits
            unit = "rad" if joint.type == REVOLUTE else ""
            out.append(f"{joint.name} = {v:.6g} {unit} is outside its limits [{lo:.6g}, {hi:.6g}]".replace("  ", " "))
    return out


def parse_vector(text: str, where: str, length: int | None = None, labels: list[str] | None = None,
                 angle_unit: str | None = None) -> np.ndarray:
    """A comma-separated vector of expressions (``--wrench 0,-10,0,0,0,0``).

    ``length`` fixes the count (the message lists ``labels`` when given); ``angle_unit``
    allows ``deg``/``rad`` suffixes (converted to that unit), None for plain numbers.
    """
    items = split_values(text, where)
    if length is not None and len(items) != length:
        what = f" ({', '.join(labels)})" if labels else ""
        raise InputError(f"{where}: expected {length} values{what}, got {len(items)}")
    out = np.empty(len(items))
    for k, item in enumerate(items):
        try:
            out[k] = value(item, {}, angle_unit)
        except ExprError as exc:
            label = f" ({labels[k]})" if labels and k < len(labels) else ""
            raise InputError(f"{where}: value {k + 1}{label} {shown(item)}: {exc}") from None
    return out


class _Refused(ValueError):
    pass


def _json_number(text: str):
    """A JSON number as a float; refused when it is no finite float (1e999, a 5 000-digit integer)."""
    out = float(text)  # float() has no digit limit, unlike int()
    if not math.isfinite(out):
        short = text if len(text) <= 24 else f"{text[:12]}…{text[-4:]} ({len(text)} characters)"
        raise _Refused(f"the number {short} is beyond the largest float (1.8e308)")
    return out


def _json_constant(name: str):
    raise _Refused(f"{name} is not a finite number (and not JSON)")


def parse_json(text, where: str, hint: str = ""):
    """Untrusted JSON text (or UTF-8 bytes): numbers (integers too) become floats, and a
    number beyond the float range, ``NaN``/``Infinity``, or nesting deeper than the
    decoder recurses are :class:`InputError` naming ``where`` (then ``hint``), never an
    exception from the decoder.
    """
    tail = f"; {hint}" if hint else ""
    try:
        return json.loads(text, parse_int=_json_number, parse_float=_json_number,
                          parse_constant=_json_constant)
    except json.JSONDecodeError as exc:
        raise InputError(f"{where}: not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno}){tail}") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{where}: not UTF-8 text (byte {exc.start + 1}){tail}") from None
    except _Refused as exc:
        raise InputError(f"{where}: {exc}{tail}") from None
    except RecursionError:
        raise InputError(f"{where}: JSON nested too deeply{tail}") from None
