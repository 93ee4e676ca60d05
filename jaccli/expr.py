"""A small, safe arithmetic expression language (never ``eval``).

Grammar (``^`` and ``**`` are both powers)::

    expr    := term (("+" | "-") term)*
    term    := unary (("*" | "/") unary)*
    unary   := ("+" | "-") unary | power
    power   := postfix (("^" | "**") unary)?
    postfix := atom ("deg" | "rad")?
    atom    := NUMBER | NAME | NAME "(" expr ("," expr)* ")" | "(" expr ")"

Names are ``pi``, ``e`` and whatever the caller binds (robot parameters, joint
variables); functions are the few in :data:`FUNCTIONS`. ``90deg`` means ninety degrees
and ``1.2rad`` 1.2 radians, converted to the caller's angle unit. Values may be numpy
arrays, so one parse evaluates at many points. The arithmetic itself is pluggable
(:class:`Arithmetic`): :data:`NUMPY` by default; :mod:`jaccli.symbolic` evaluates the
same grammar with sympy to get exact expressions.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

MAX_LENGTH = 2000
MAX_DEPTH = 100

FUNCTIONS = {
    "sin": np.sin, "cos": np.cos, "tan": np.tan,
    "asin": np.arcsin, "acos": np.arccos, "atan": np.arctan, "atan2": np.arctan2,
    "sqrt": np.sqrt, "abs": np.abs, "exp": np.exp, "log": np.log,
}
CONSTANTS = {"pi": math.pi, "e": math.e}


def _power(base: Any, exponent: Any) -> Any:
    with np.errstate(over="ignore", invalid="ignore"):
        return np.power(np.asarray(base, dtype=float), exponent)


@dataclass(frozen=True)
class Arithmetic:
    """What the grammar's pieces mean: a number token, ``/``, ``^``, functions, constants."""

    number: Callable[[str], Any]  # token text -> value
    divide: Callable[[Any, Any], Any]  # (a, b) -> a / b
    power: Callable[[Any, Any], Any]  # (base, exponent)
    functions: Mapping[str, Callable[..., Any]]
    constants: Mapping[str, Any]
    pi: Any  # for the deg/rad suffixes


NUMPY = Arithmetic(number=float, divide=np.divide, power=_power, functions=FUNCTIONS,
                   constants=CONSTANTS, pi=math.pi)

_TOKEN = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<name>[A-Za-z_][A-Za-z_0-9]*)"
    r"|(?P<op>\*\*|[-+*/^(),]))"
)


class ExprError(ValueError):
    """An expression that does not parse or evaluate; the message says where."""


def shown(text: object, limit: int = 60) -> str:
    """``repr(text)`` for a message, cut to about ``limit`` characters with its length said,
    so that a hostile 2 000-character expression does not fill the screen."""
    text = str(text)
    if len(text) <= limit:
        return repr(text)
    return f"{text[:limit - 20]!r}… ({len(text)} characters)"


def _tokens(text: str) -> list[tuple[str, str, int]]:
    out, pos, text = [], 0, text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            raise ExprError(f"unexpected character {text[pos:].lstrip()[0]!r} at position {pos + 1}")
        kind = m.lastgroup
        assert kind is not None  # every alternative of _TOKEN is a named group
        out.append((kind, m.group(kind), m.start(kind)))
        pos = m.end()
    return out


class _Parser:
    def __init__(self, text: str, names: dict[str, Any], angle_unit: str | None, ops: Arithmetic = NUMPY):
        if len(text) > MAX_LENGTH:
            raise ExprError(f"expression longer than {MAX_LENGTH} characters")
        self.text = text
        self.toks = _tokens(text)
        self.i = 0
        self.names = names
        self.unit = angle_unit
        self.depth = 0
        self.ops = ops

    def peek(self, k: int = 0) -> tuple[str, str, int]:
        j = self.i + k
        return self.toks[j] if j < len(self.toks) else ("end", "", len(self.text))

    def take(self, value: str | None = None) -> tuple[str, str, int]:
        tok = self.peek()
        if tok[0] == "end" or (value is not None and tok[1] != value):
            want = f"{value!r}" if value else "a value"
            got = "the end" if tok[0] == "end" else repr(tok[1])
            raise ExprError(f"expected {want} at position {tok[2] + 1}, found {got}")
        self.i += 1
        return tok

    def parse(self) -> Any:
        if not self.toks:
            raise ExprError("empty expression")
        value = self.expr()
        if self.peek()[0] != "end":
            tok = self.peek()
            raise ExprError(f"unexpected {tok[1]!r} at position {tok[2] + 1}")
        return value

    def enter(self) -> None:
        """One level deeper: parentheses, a function's arguments, a sign or a power's
        exponent. The bound keeps the recursion far below Python's own limit."""
        self.depth += 1
        if self.depth > MAX_DEPTH:
            pos = self.peek()[2] + 1
            raise ExprError(f"expression nested more than {MAX_DEPTH} levels deep (parentheses, "
                            f"signs and powers such as 2^2^2 count) at position {pos}")

    def expr(self) -> Any:
        self.enter()
        value = self.term()
        while self.peek()[1] in ("+", "-"):
            op = self.take()[1]
            rhs = self.term()
            value = value + rhs if op == "+" else value - rhs
        self.depth -= 1
        return value

    def term(self) -> Any:
        value = self.unary()
        while self.peek()[1] in ("*", "/"):
            op = self.take()[1]
            rhs = self.unary()
            value = value * rhs if op == "*" else self.ops.divide(value, rhs)
        return value

    def unary(self) -> Any:
        self.enter()
        if self.peek()[1] in ("+", "-"):
            op = self.take()[1]
            value = self.unary()
            value = -value if op == "-" else value
        else:
            value = self.power()
        self.depth -= 1
        return value

    def power(self) -> Any:
        base = self.postfix()
        if self.peek()[1] in ("^", "**"):
            self.take()
            return self.ops.power(base, self.unary())
        return base

    def postfix(self) -> Any:
        value = self.atom()
        kind, word, pos = self.peek()
        if kind == "name" and word in ("deg", "rad"):
            self.take()
            if self.unit is None:
                raise ExprError(f"{word!r} at position {pos + 1}: this value is a length, not an angle")
            if word == "deg" and self.unit == "rad":
                value = value * (self.ops.pi / 180)
            elif word == "rad" and self.unit == "deg":
                value = value * (180 / self.ops.pi)
        return value

    def atom(self) -> Any:
        kind, word, pos = self.take()
        if kind == "num":
            return self.ops.number(word)
        if kind == "name":
            if self.peek()[1] == "(":
                if word not in self.ops.functions:
                    raise ExprError(f"unknown function {word!r} at position {pos + 1}"
                                    f" (known: {', '.join(sorted(self.ops.functions))})")
                self.take("(")
                args = [self.expr()]
                while self.peek()[1] == ",":
                    self.take()
                    args.append(self.expr())
                self.take(")")
                try:
                    with np.errstate(all="ignore"):
                        return self.ops.functions[word](*args)
                except TypeError:
                    raise ExprError(f"wrong number of arguments to {word}() at position {pos + 1}") from None
            if word in self.names:
                return self.names[word]
            if word in self.ops.constants:
                return self.ops.constants[word]
            known = sorted(set(self.names) | set(self.ops.constants))
            raise ExprError(f"unknown name {word!r} at position {pos + 1} (known: {', '.join(known)})")
        if word == "(":
            value = self.expr()
            self.take(")")
            return value
        raise ExprError(f"unexpected {word!r} at position {pos + 1}")


def evaluate(text: str, names: dict[str, Any] | None = None, angle_unit: str | None = "rad",
             ops: Arithmetic = NUMPY) -> Any:
    """Evaluate ``text``; ``angle_unit`` is the unit the result is wanted in
    (``"rad"``/``"deg"``), or None for a length, where ``deg``/``rad`` are errors.
    ``ops`` is the arithmetic (numpy floats unless told otherwise)."""
    try:
        with np.errstate(all="ignore"):  # 1/0 gives inf, reported by value() as non-finite
            return _Parser(str(text), names or {}, angle_unit, ops).parse()
    except RecursionError:  # MAX_DEPTH keeps the parser itself shallow; this is the arithmetic's
        raise ExprError("expression nested too deeply to evaluate") from None
    except OverflowError:  # exact arithmetic (sympy) converting a huge number to a float
        raise ExprError("a number in the expression is too large") from None


def value(entry: object, names: dict[str, Any] | None = None, angle_unit: str | None = "rad") -> float:
    """A number from a YAML/CLI entry: a number as it is, a string as an expression.

    Raises :class:`ExprError` for a non-finite or non-numeric result.
    """
    if isinstance(entry, bool):
        raise ExprError(f"expected a number, got {entry!r}")
    if isinstance(entry, (int, float)):
        try:
            number = float(entry)
        except OverflowError:  # an int beyond 1.8e308 (the loaders refuse these first)
            raise ExprError("an integer too large for a float (above 1.8e308)") from None
    elif isinstance(entry, str):
        number = evaluate(entry, names, angle_unit)
    else:
        raise ExprError(f"expected a number or an expression, got {type(entry).__name__}")
    out = np.asarray(number, dtype=float)
    if out.ndim != 0:
        raise ExprError("expected a single number")
    if not np.isfinite(out):
        raise ExprError(f"{shown(entry)} is not a finite number")
    return float(out)
