"""Rigorous interval arithmetic (``mpmath.iv``): the one place the subpackage computes with intervals.

- :func:`interval_precision`: the precision of ``mpmath.iv`` (a global of
  mpmath) for a block, serialised between threads;
- :func:`interval_ends`, :func:`hull`, :func:`interval_number`,
  :func:`contains_zero`, :func:`interval_sign`: end points, hulls, the
  interval of a double and of the simple number it stands for, decisions;
- :func:`enclose_det`: the determinant of an SX matrix enclosed (the
  rigorous semantics of the CasADi operations, then interval Gaussian
  elimination), or why it cannot be (the certified rank test);
- :func:`sympy_interval`: a SymPy expression enclosed (the certified roots of
  :func:`~liecontrol.symbolic.closed_form_locus`).

An operation whose enclosure cannot be computed rigorously stops the
enclosure (an internal signal: :func:`enclose_det` returns the reason).
"""

from __future__ import annotations

import contextlib
import math
import threading
from collections.abc import Iterator, Mapping
from fractions import Fraction
from typing import Any

import casadi as ca
import mpmath
import sympy as sp

from .._errors import SymbolicError
from ._algorithm import algorithm, op_name, recognise_constant, run_algorithm

__all__ = [
    "contains_zero",
    "enclose_det",
    "hull",
    "interval_ends",
    "interval_number",
    "interval_precision",
    "interval_sign",
    "sympy_interval",
]


_IV_LOCK = threading.RLock()


@contextlib.contextmanager
def interval_precision(bits: int) -> Iterator[None]:
    """Set the precision of ``mpmath.iv`` (a global of mpmath) for the block; serialised between threads.

    Parameters
    ----------
    bits : int
        Working precision of the interval arithmetic inside the ``with`` block.

    Returns
    -------
    contextlib.AbstractContextManager
        Restores the previous precision on exit.
    """
    with _IV_LOCK:
        old = mpmath.iv.prec
        mpmath.iv.prec = bits
        try:
            yield
        finally:
            mpmath.iv.prec = old


def interval_ends(x: Any) -> tuple[Any, Any]:
    """The end points of an ``mpmath.iv`` interval as ``mpmath.mpf``, exactly (not rounded to a precision).

    Parameters
    ----------
    x : mpmath.iv.mpf
        An interval.

    Returns
    -------
    (mpmath.mpf, mpmath.mpf)
        Its lower and upper end points.
    """
    lo, hi = x._mpi_  # mpmath's raw end points: x.a and x.b are intervals, mpmath.mpf(x.a) would round
    return mpmath.mp.make_mpf(lo), mpmath.mp.make_mpf(hi)


def hull(a: Any, b: Any) -> Any:
    """The smallest interval containing two intervals.

    Parameters
    ----------
    a, b : mpmath.iv.mpf
        Intervals.

    Returns
    -------
    mpmath.iv.mpf
    """
    (a0, a1), (b0, b1) = interval_ends(a), interval_ends(b)
    return mpmath.iv.mpf([min(a0, b0), max(a1, b1)])


def interval_number(value: float, exact: Fraction | None = None, pi_multiple: Fraction | None = None) -> Any:
    """An interval containing a double and the simple number it stands for (so a certificate holds for both).

    Parameters
    ----------
    value : float
        The double.
    exact : fractions.Fraction, optional
        The rational it stands for (e.g. its shortest decimal).
    pi_multiple : fractions.Fraction, optional
        The rational ``q`` when it stands for ``q·π``.

    Returns
    -------
    mpmath.iv.mpf
        The hull of ``value`` and of the numbers given, at the current precision.
    """
    iv = mpmath.iv
    x = iv.mpf(value)
    if exact is not None:
        x = hull(x, iv.mpf(exact.numerator) / exact.denominator)
    if pi_multiple is not None:
        x = hull(x, iv.pi * pi_multiple.numerator / pi_multiple.denominator)
    return x


class _Uncertifiable(Exception):
    """An operation has no rigorous enclosure at its argument intervals (e.g. a division by one containing 0)."""


def contains_zero(x: Any) -> bool:
    """Whether an interval contains 0 (NaN end points count as containing 0).

    Parameters
    ----------
    x : mpmath.iv.mpf
        An interval.

    Returns
    -------
    bool
    """
    lo, hi = interval_ends(x)
    return not (lo > 0 or hi < 0)  # NaN end points count as containing 0


def interval_sign(x: Any) -> int | None:
    """The sign of an interval, or None if it contains 0 (and is not exactly 0).

    Parameters
    ----------
    x : mpmath.iv.mpf
        An interval.

    Returns
    -------
    int or None
        1, -1, 0 (the degenerate interval [0, 0]) or None.
    """
    lo, hi = interval_ends(x)
    if lo > 0:
        return 1
    if hi < 0:
        return -1
    if lo == 0 and hi == 0:
        return 0
    return None


def sympy_interval(expr: sp.Expr, env: Mapping[sp.Symbol, Any]) -> Any:
    """Rigorous interval evaluation (``mpmath.iv`` at its current precision) of a SymPy expression.

    Parameters
    ----------
    expr : sympy.Expr
        Built from rationals, Floats, π, symbols, ``+``, ``*``, powers and
        ``log``, ``exp``, ``sin``, ``cos``, ``tan``, ``atan``, ``Abs``.
    env : mapping of sympy.Symbol to mpmath.iv.mpf
        An interval for every free symbol.

    Returns
    -------
    mpmath.iv.mpf
        An interval containing every value of ``expr`` over ``env``.

    Raises
    ------
    SymbolicError
        A function without an interval version here.
    """
    iv = mpmath.iv
    if expr.is_Symbol:
        return env[expr]
    if expr.is_Integer:
        return iv.mpf(int(expr))
    if expr.is_Rational:
        return iv.mpf(int(expr.p)) / int(expr.q)
    if expr.is_Float:
        return iv.mpf(str(expr))
    if expr is sp.pi:
        return iv.pi
    if expr.is_Add:
        out = iv.mpf(0)
        for a in expr.args:
            out = out + sympy_interval(a, env)
        return out
    if expr.is_Mul:
        out = iv.mpf(1)
        for a in expr.args:
            out = out * sympy_interval(a, env)
        return out
    if expr.is_Pow:
        base = sympy_interval(expr.base, env)
        if expr.exp.is_Integer:
            k = int(expr.exp)
            return base**k if k >= 0 else 1 / base ** (-k)
        if expr.exp == sp.Rational(1, 2):
            return iv.sqrt(base)
        return base ** sympy_interval(expr.exp, env)
    funcs = {sp.log: iv.log, sp.exp: iv.exp, sp.sin: iv.sin, sp.cos: iv.cos, sp.tan: iv.tan,
             sp.atan: lambda x: iv.atan2(x, iv.mpf(1)), sp.Abs: abs}
    if type(expr) in funcs:
        return funcs[type(expr)](sympy_interval(expr.args[0], env))
    raise SymbolicError(f"cannot evaluate {type(expr).__name__} in interval arithmetic")


class _IntervalBackend:
    """Rigorous interval semantics of the CasADi operations (``mpmath.iv`` at its current precision).

    A backend of :func:`~liecontrol.symbolic._algorithm.run_algorithm`: a
    constant is the hull of the double and of the simple number it stands for
    (:func:`~liecontrol.symbolic.recognise_constant`); an operation without a
    rigorous enclosure raises :class:`_Uncertifiable`.
    """

    def const(self, c: float) -> Any:
        """The interval of a constant of the algorithm.

        Parameters
        ----------
        c : float
            The constant.

        Returns
        -------
        mpmath.iv.mpf
        """
        if not math.isfinite(c):
            raise _Uncertifiable(f"non-finite constant {c}")
        rec = recognise_constant(c)
        if rec is None:
            return interval_number(c)
        kind, q = rec
        return interval_number(c, exact=q) if kind == "q" else interval_number(c, pi_multiple=q)

    def apply(self, op: int, a: list[Any]) -> Any:
        """An enclosure of the CasADi operation ``op`` over the argument intervals.

        Parameters
        ----------
        op : int
            A CasADi operation code (``casadi.OP_*``).
        a : list of mpmath.iv.mpf
            Its arguments.

        Returns
        -------
        mpmath.iv.mpf
        """
        iv = mpmath.iv
        x = a[0]
        if op == ca.OP_ADD:
            return x + a[1]
        if op == ca.OP_SUB:
            return x - a[1]
        if op == ca.OP_MUL:
            return x * a[1]
        if op == ca.OP_DIV:
            if contains_zero(a[1]):
                raise _Uncertifiable("division by an interval containing 0")
            return x / a[1]
        if op == ca.OP_NEG:
            return -x
        if op == ca.OP_SQ:
            return x**2
        if op == ca.OP_TWICE:
            return 2 * x
        if op == ca.OP_INV:
            if contains_zero(x):
                raise _Uncertifiable("division by an interval containing 0")
            return 1 / x
        if op in (ca.OP_POW, ca.OP_CONSTPOW):
            e = a[1]
            e0, e1 = interval_ends(e)
            if e0 == e1 and e0 == int(e0):
                k = int(e0)
                if k < 0 and contains_zero(x):
                    raise _Uncertifiable("negative power of an interval containing 0")
                return x**k if k >= 0 else 1 / x ** (-k)
            if interval_ends(x)[0] <= 0:
                raise _Uncertifiable("non-integer power of an interval reaching 0 or below")
            return iv.exp(e * iv.log(x))
        if op == ca.OP_SQRT:
            if interval_ends(x)[0] < 0:
                raise _Uncertifiable("square root of an interval reaching below 0")
            return iv.sqrt(x)
        if op == ca.OP_EXP:
            return iv.exp(x)
        if op == ca.OP_LOG:
            if interval_ends(x)[0] <= 0:
                raise _Uncertifiable("logarithm of an interval reaching 0 or below")
            return iv.log(x)
        if op == ca.OP_LOG1P:
            return self.apply(ca.OP_LOG, [1 + x])
        if op == ca.OP_EXPM1:
            return iv.exp(x) - 1
        if op == ca.OP_SIN:
            return iv.sin(x)
        if op == ca.OP_COS:
            return iv.cos(x)
        if op == ca.OP_TAN:
            return iv.tan(x)
        if op == ca.OP_ATAN:
            return iv.atan(x)
        if op == ca.OP_ATAN2:
            if contains_zero(a[1]) and contains_zero(x):
                raise _Uncertifiable("atan2 at an interval containing the origin")
            return iv.atan2(x, a[1])
        if op in (ca.OP_ASIN, ca.OP_ACOS):
            s = 1 - x**2
            if interval_ends(s)[0] <= 0:
                raise _Uncertifiable("asin/acos of an interval reaching ±1")
            r = iv.sqrt(s)
            return iv.atan2(x, r) if op == ca.OP_ASIN else iv.atan2(r, x)
        if op in (ca.OP_SINH, ca.OP_COSH, ca.OP_TANH):
            ep, em = iv.exp(x), iv.exp(-x)
            if op == ca.OP_SINH:
                return (ep - em) / 2
            if op == ca.OP_COSH:
                return (ep + em) / 2
            return (ep - em) / (ep + em)
        if op == ca.OP_HYPOT:
            return iv.sqrt(x**2 + a[1] ** 2)
        if op == ca.OP_FABS:
            return abs(x)
        if op == ca.OP_SIGN:
            s = interval_sign(x)
            return iv.mpf([-1, 1]) if s is None else iv.mpf(s)
        if op in (ca.OP_FMIN, ca.OP_FMAX):
            (x0, x1), (y0, y1) = interval_ends(x), interval_ends(a[1])
            f = min if op == ca.OP_FMIN else max
            return iv.mpf([f(x0, y0), f(x1, y1)])
        if op == ca.OP_IF_ELSE_ZERO:
            s = interval_sign(x)
            if s == 0:
                return iv.mpf(0)
            if s is not None:
                return a[1]
            return hull(a[1], iv.mpf(0))
        if op in (ca.OP_LT, ca.OP_LE, ca.OP_EQ, ca.OP_NE):
            d = x - a[1]
            s = interval_sign(d)
            if s is None:
                return iv.mpf([0, 1])
            truth = {ca.OP_LT: s < 0, ca.OP_LE: s <= 0, ca.OP_EQ: s == 0, ca.OP_NE: s != 0}[op]
            return iv.mpf(1 if truth else 0)
        if op in (ca.OP_NOT, ca.OP_AND, ca.OP_OR):
            ss = [interval_sign(v) for v in a]
            if any(s is None for s in ss):
                return iv.mpf([0, 1])
            bits = [s != 0 for s in ss]
            truth = {ca.OP_NOT: lambda: not bits[0], ca.OP_AND: lambda: bits[0] and bits[1],
                     ca.OP_OR: lambda: bits[0] or bits[1]}[op]()
            return iv.mpf(1 if truth else 0)
        if op in (ca.OP_FLOOR, ca.OP_CEIL):
            f = mpmath.floor if op == ca.OP_FLOOR else mpmath.ceil
            lo, hi = interval_ends(x)
            return iv.mpf([f(lo), f(hi)])
        if op == ca.OP_LIFT:
            return x
        raise _Uncertifiable(f"operation {op_name(op)!r} has no rigorous interval version here")


def _interval_matrix(expr: ca.SX, leaves: Mapping[int, Any]) -> list[list[Any]]:
    """An SX matrix enclosed entry by entry (its algorithm run over :class:`_IntervalBackend`).

    Parameters
    ----------
    expr : casadi.SX
        The matrix.
    leaves : mapping of int to mpmath.iv.mpf
        An interval for every free symbol, by element hash.

    Returns
    -------
    list of list of mpmath.iv.mpf
        Rows of the enclosure (structural zeros as the interval [0, 0]).
    """
    alg = algorithm(expr)
    vals = run_algorithm(alg, [leaves[s.element_hash()] for s in alg.inputs], _IntervalBackend())
    rows, cols = alg.shape
    mat = [[mpmath.iv.mpf(0)] * cols for _ in range(rows)]
    for (r, c), v in zip(alg.positions, vals):
        mat[r][c] = v
    return mat


def _interval_det(mat: list[list[Any]]) -> Any:
    """Determinant of a square interval matrix by Gaussian elimination, pivots by largest midpoint.

    Parameters
    ----------
    mat : list of list of mpmath.iv.mpf
        The rows.

    Returns
    -------
    mpmath.iv.mpf
        An enclosure of the determinant.

    Raises
    ------
    _Uncertifiable
        A pivot interval contains 0.
    """
    a = [row[:] for row in mat]
    n = len(a)
    det = mpmath.iv.mpf(1)
    for k in range(n):
        piv = max(range(k, n), key=lambda i: abs(sum(interval_ends(a[i][k]))))
        if contains_zero(a[piv][k]):
            raise _Uncertifiable("a pivot interval contains 0")
        if piv != k:
            a[k], a[piv] = a[piv], a[k]
            det = -det
        p = a[k][k]
        det = det * p
        for i in range(k + 1, n):
            f = a[i][k] / p
            for j in range(k + 1, n):
                a[i][j] = a[i][j] - f * a[k][j]
    return det


def enclose_det(expr: ca.SX, leaves: Mapping[int, Any]) -> tuple[Any | None, str]:
    """An enclosure of the determinant of a square SX matrix at interval inputs, or why there is none.

    Parameters
    ----------
    expr : casadi.SX
        A square matrix (e.g. a minor of the bracket matrix).
    leaves : mapping of int to mpmath.iv.mpf
        An interval for every free symbol, by element hash.

    Returns
    -------
    det : mpmath.iv.mpf or None
        The enclosure (at the current precision), None when an operation has
        no rigorous enclosure there (a division by an interval containing 0, a
        pivot containing 0, ...) or the interval evaluation failed.
    reason : str
        Why ``det`` is None (empty otherwise).
    """
    try:
        return _interval_det(_interval_matrix(expr, leaves)), ""
    except _Uncertifiable as exc:
        return None, str(exc)
    except (ValueError, ZeroDivisionError, TypeError) as exc:
        return None, f"interval evaluation failed ({exc})"
