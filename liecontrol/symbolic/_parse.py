"""A restricted parser of user expressions: numbers, names, ``+ - * / ** ^ ( )`` and a whitelist of functions.

User text (``--keep ell=log(2*y/r)``, ``--at y=2``, closed-form definitions) is
never handed to :func:`sympy.parse_expr` or :func:`sympy.sympify`: both evaluate
Python (``__import__("os").system(...)`` runs). This module reads the grammar

.. code-block:: text

    expr   := term (("+" | "-") term)*
    term   := unary (("*" | "/") unary)*
    unary  := ("+" | "-") unary | power
    power  := atom (("**" | "^") unary)?        (right-associative; -x**2 = -(x**2))
    atom   := NUMBER | NAME | NAME "(" expr ("," expr)* ")" | "(" expr ")"

with decimal numbers read exactly (``0.1`` is 1/10), names that are letters,
digits and single underscores (no leading underscore, so no dunder names), the
functions of :data:`FUNCTIONS` and the constants of :data:`CONSTANTS`. Nothing
else is accepted: no attribute access, calls of arbitrary names, strings,
lambdas, indexing or keywords. Work is bounded: at most :data:`MAX_LENGTH`
characters, :data:`MAX_DEPTH` levels of nesting, :data:`MAX_DIGITS` digits per
number and integer powers of numbers up to :data:`MAX_EXPONENT`.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

import sympy as sp

from .._errors import SymbolicError

__all__ = ["parse_expression", "FUNCTIONS", "CONSTANTS", "MAX_LENGTH", "MAX_DEPTH", "MAX_DIGITS", "MAX_EXPONENT"]

FUNCTIONS = {
    "sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "asin": sp.asin, "acos": sp.acos, "atan": sp.atan,
    "atan2": sp.atan2, "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh, "asinh": sp.asinh, "acosh": sp.acosh,
    "atanh": sp.atanh, "exp": sp.exp, "log": sp.log, "ln": sp.log, "sqrt": sp.sqrt, "abs": sp.Abs, "Abs": sp.Abs,
    "sign": sp.sign,
}
"""The functions an expression may call, by name (one argument each, two for ``atan2``)."""

_ARITY = {"atan2": 2}

CONSTANTS = {"pi": sp.pi, "E": sp.E}
"""Names that stand for constants (unless the caller's names define them)."""

MAX_LENGTH = 10_000
"""Longest expression text, in characters."""

MAX_DEPTH = 100
"""Deepest nesting of parentheses, unary signs and powers."""

MAX_DIGITS = 400
"""Most digits of one number."""

MAX_EXPONENT = 10_000
"""Largest integer exponent of a number (``2**10**10`` would allocate gigabytes)."""

_TOKEN = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<name>[A-Za-z][A-Za-z0-9_]*)"
    r"|(?P<op>\*\*|[-+*/^(),]))"
)


class _Parser:
    def __init__(self, text: str, what: str, names: Mapping[str, sp.Basic], real: bool) -> None:
        self.text, self.what, self.names, self.real = text, what, names, real
        self.tokens = self._tokenize(text)
        self.pos = 0
        self.depth = 0

    def error(self, why: str) -> SymbolicError:
        return SymbolicError(f"{self.what}: cannot parse {self.text!r} as an expression: {why} (allowed: numbers, "
                             "names, + - * / ** ^ ( ) and the functions " + ", ".join(sorted(FUNCTIONS)) + ")")

    def _tokenize(self, text: str) -> list[tuple[str, str, int]]:
        out, i = [], 0
        while i < len(text):
            if text[i:].strip() == "":
                break
            m = _TOKEN.match(text, i)
            if m is None or m.end() == i:
                j = i + len(text[i:]) - len(text[i:].lstrip())
                raise self.error(f"unexpected character {text[j]!r} at position {j}")
            kind = m.lastgroup
            value = m.group(kind)
            if kind == "name" and ("__" in value or value.endswith("_")):
                raise self.error(f"the name {value!r} is not allowed (no double or trailing underscores)")
            out.append((kind, value, m.start(kind)))
            i = m.end()
        return out

    # ------------------------------------------------------------------ helpers
    def peek(self) -> tuple[str, str, int] | None:
        return self.tokens[self.pos] if self.pos < len(self.tokens) else None

    def take(self, value: str | None = None) -> tuple[str, str, int]:
        tok = self.peek()
        if tok is None:
            raise self.error("it ends too early" if value is None else f"expected {value!r} at the end")
        if value is not None and tok[1] != value:
            raise self.error(f"expected {value!r} at position {tok[2]}, found {tok[1]!r}")
        self.pos += 1
        return tok

    def nest(self) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise self.error(f"it nests deeper than {MAX_DEPTH} levels")

    # ------------------------------------------------------------------ grammar
    def parse(self) -> sp.Expr:
        if not self.tokens:
            raise self.error("it is empty")
        expr = self.expr()
        tok = self.peek()
        if tok is not None:
            raise self.error(f"unexpected {tok[1]!r} at position {tok[2]}")
        return expr

    def expr(self) -> sp.Expr:
        terms = [self.term()]
        while (tok := self.peek()) is not None and tok[1] in "+-" and tok[0] == "op":
            self.take()
            t = self.term()
            terms.append(t if tok[1] == "+" else -t)
        return sp.Add(*terms)

    def term(self) -> sp.Expr:
        value = self.unary()
        while (tok := self.peek()) is not None and tok[0] == "op" and tok[1] in ("*", "/"):
            self.take()
            rhs = self.unary()
            if tok[1] == "*":
                value = value * rhs
            else:
                if rhs == 0:
                    raise self.error("division by zero")
                value = value / rhs
        return value

    def unary(self) -> sp.Expr:
        tok = self.peek()
        if tok is not None and tok[0] == "op" and tok[1] in "+-":
            self.take()
            self.nest()
            inner = self.unary()
            self.depth -= 1
            return inner if tok[1] == "+" else -inner
        return self.power()

    def power(self) -> sp.Expr:
        base = self.atom()
        tok = self.peek()
        if tok is not None and tok[0] == "op" and tok[1] in ("**", "^"):
            self.take()
            self.nest()
            exponent = self.unary()
            self.depth -= 1
            if base.is_number and exponent.is_Integer and abs(int(exponent)) > MAX_EXPONENT:
                raise self.error(f"the integer power {exponent} of a number exceeds {MAX_EXPONENT}")
            if base == 0 and exponent.is_number and bool(exponent.is_negative):
                raise self.error("division by zero")
            return sp.Pow(base, exponent)
        return base

    def atom(self) -> sp.Expr:
        kind, value, at = self.take()
        if kind == "num":
            digits = sum(c.isdigit() for c in value.split("e")[0].split("E")[0])
            if digits > MAX_DIGITS:
                raise self.error(f"the number at position {at} has more than {MAX_DIGITS} digits")
            mantissa, _, exp10 = value.lower().partition("e")
            if exp10 and abs(int(exp10)) > MAX_EXPONENT:
                raise self.error(f"the exponent of the number at position {at} exceeds {MAX_EXPONENT}")
            return sp.Rational(mantissa) * (sp.Integer(10) ** int(exp10 or 0))
        if kind == "name":
            nxt = self.peek()
            if nxt is not None and nxt[1] == "(":
                fn = FUNCTIONS.get(value)
                if fn is None:
                    raise self.error(f"{value!r} at position {at} is not a known function")
                self.take("(")
                self.nest()
                args = [self.expr()]
                while (t := self.peek()) is not None and t[1] == ",":
                    self.take()
                    args.append(self.expr())
                self.take(")")
                self.depth -= 1
                if len(args) != _ARITY.get(value, 1):
                    raise self.error(f"{value}() takes {_ARITY.get(value, 1)} argument(s), got {len(args)}")
                try:
                    return fn(*args)
                except (TypeError, ValueError) as exc:
                    raise self.error(f"{value}() with {len(args)} argument(s): {exc}") from None
            if value in self.names:
                return self.names[value]
            if value in CONSTANTS:
                return CONSTANTS[value]
            if value in FUNCTIONS:
                raise self.error(f"the function {value!r} at position {at} needs arguments in parentheses")
            return sp.Symbol(value, real=True) if self.real else sp.Symbol(value)
        if value == "(":
            self.nest()
            inner = self.expr()
            self.take(")")
            self.depth -= 1
            return inner
        raise self.error(f"unexpected {value!r} at position {at}")


def parse_expression(text: str, what: str = "expression", names: Mapping[str, sp.Basic] | None = None, *,
                     real: bool = True) -> sp.Expr:
    """Read user text as a SymPy expression, safely (no Python is evaluated; see the module notes).

    Parameters
    ----------
    text : str
        The expression, e.g. ``"log(2*y/r)"``.
    what : str, default "expression"
        Its name in error messages (e.g. ``"`keep`['ell']"``).
    names : mapping of str to sympy.Basic, optional
        What names stand for; other names become new symbols.
    real : bool, default True
        New symbols are real.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    SymbolicError
        Text outside the grammar or over a limit; the message names ``what`` and the problem.
    """
    if not isinstance(text, str):
        raise SymbolicError(f"{what}: expected a string, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise SymbolicError(f"{what}: the expression has {len(text)} characters, more than {MAX_LENGTH}")
    return _Parser(text, what, dict(names or {}), real).parse()
