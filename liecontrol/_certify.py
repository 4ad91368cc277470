"""Exact and certified rank decisions: ``rank_test(..., exact=True)``.

Two ways to turn the floating-point rank of :func:`liecontrol.rank_test` into
a decision that does not depend on a tolerance:

- **exact**: when the brackets at the point are rational numbers — fields
  rational in the state, the point and the parameters read as exact
  rationals (``1e-9`` → 1/10⁹), every constant of the expressions the double
  of a simple rational — the brackets are evaluated in exact rational
  arithmetic (the CasADi algorithm run on :class:`fractions.Fraction`-like
  rationals) and the rank of every depth is exact;
- **certified**: otherwise (trigonometric, logarithmic fields, π, …) the
  brackets are evaluated in rigorous interval arithmetic (``mpmath.iv``) at
  increasing precision, and a minor chosen by the numeric pivoting is shown
  to exclude zero. A nonzero ``r × r`` minor proves ``rank ≥ r``; for
  ``r = n`` that is the rank. A rank *deficit* cannot be certified by
  intervals (the interval of a zero minor always contains 0): such a
  decision is reported ``"uncertified"``.

Inputs of the interval evaluation are the hulls of the doubles and of the
simple numbers they stand for (the shortest decimal of a coordinate, the
rational or multiple of π of a constant), so the certificate holds for both
readings.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import casadi as ca
import mpmath
import numpy as np

from ._symbolic import _algorithm, _iv_precision, _op_name, _run, rational_values, recognise_constant
from ._system import DriftlessSystem
from ._threads import SYMBOLIC_LOCK

__all__ = ["Decision", "exact_ranks", "certify_minor", "PRECISIONS", "DECISIONS"]

PRECISIONS = (53, 106, 212, 424)
"""Bits of the interval evaluations tried, in order."""

DECISIONS = ("numeric", "exact", "certified", "uncertified")
"""The values of :attr:`liecontrol.RankReport.decision`."""


@dataclass(frozen=True)
class Decision:
    """What the exact or certified computation established.

    Attributes
    ----------
    decision : str
        ``"exact"``, ``"certified"`` or ``"uncertified"``.
    certificate : str
        One or two sentences: what was computed and what it proves.
    growth_vector : tuple of int or None
        Exact growth vector (``"exact"`` only).
    spanning : tuple of str or None
        Exactly independent spanning words, lowest depth first (``"exact"`` only).
    depth : int or None
        The depth the exact computation reached (``"exact"`` only).
    """

    decision: str
    certificate: str
    growth_vector: tuple[int, ...] | None = None
    spanning: tuple[str, ...] | None = None
    depth: int | None = None


def _leaf_rationals(system: DriftlessSystem, point: np.ndarray, params: Mapping[str, float]) -> dict[int, Fraction]:
    leaves = {system.state[i].element_hash(): Fraction(repr(float(v))) for i, v in enumerate(point)}
    for i, nm in enumerate(system.param_names):
        leaves[system.params[i].element_hash()] = Fraction(repr(float(params[nm])))
    return leaves


def _exact_rank(rows: list[list[Fraction]]) -> int:
    """Rank of a matrix of rationals (fraction-exact Gaussian elimination)."""
    a = [r[:] for r in rows]
    rank = 0
    ncols = len(a[0]) if a else 0
    for c in range(ncols):
        piv = next((i for i in range(rank, len(a)) if a[i][c] != 0), None)
        if piv is None:
            continue
        a[rank], a[piv] = a[piv], a[rank]
        for i in range(rank + 1, len(a)):
            if a[i][c] != 0:
                f = a[i][c] / a[rank][c]
                a[i] = [x - f * y for x, y in zip(a[i], a[rank])]
        rank += 1
    return rank


def exact_ranks(
    system: DriftlessSystem,
    point: np.ndarray,
    params: Mapping[str, float],
    by_depth: Mapping[int, Sequence[str]],
    top: int,
    adaptive: bool,
    preferred: Sequence[str] = (),
) -> Decision | None:
    """The growth vector in exact rational arithmetic, or None when the brackets are not rational there.

    Words are taken depth by depth, ``preferred`` ones (the numeric choice)
    first, each kept when it raises the exact rank.
    """
    n = system.dimension
    leaves = _leaf_rationals(system, point, params)
    basis: list[list[Fraction]] = []
    spanning: list[str] = []
    growth: list[int] = []
    order = {w: i for i, w in enumerate(preferred)}
    reached = 0
    for k in range(1, top + 1):
        level = list(by_depth.get(k, []))
        reached = k
        if level:
            with SYMBOLIC_LOCK:
                expr = ca.horzcat(*[system.bracket(w) for w in level])
            mat = rational_values(expr, leaves)
            if mat is None:
                return None
            columns = {w: [mat[i][j] for i in range(n)] for j, w in enumerate(level)}
            for w in sorted(level, key=lambda w: (order.get(w, len(order)), level.index(w))):
                if len(basis) == n:
                    break
                if _exact_rank([*basis, columns[w]]) > len(basis):
                    basis.append(columns[w])
                    spanning.append(w)
        growth.append(len(basis))
        if adaptive and len(basis) == n:
            break
    text = (
        f"the brackets at the point are rational (point and parameters read as exact decimals); "
        f"ranks computed in exact rational arithmetic: growth vector ({', '.join(map(str, growth))})"
    )
    return Decision("exact", text, tuple(growth), tuple(spanning), reached)


# ------------------------------------------------------------------ intervals
def _ends(x: Any) -> tuple[Any, Any]:
    """The end points of an ``mpmath.iv`` interval as ``mpmath.mpf``."""
    lo, hi = x._mpi_
    return mpmath.mp.make_mpf(lo), mpmath.mp.make_mpf(hi)


def _hull(a: Any, b: Any) -> Any:
    (a0, a1), (b0, b1) = _ends(a), _ends(b)
    return mpmath.iv.mpf([min(a0, b0), max(a1, b1)])


def _iv_number(value: float, exact: Fraction | None = None, pi_multiple: Fraction | None = None) -> Any:
    iv = mpmath.iv
    x = iv.mpf(value)
    if exact is not None:
        x = _hull(x, iv.mpf(exact.numerator) / exact.denominator)
    if pi_multiple is not None:
        x = _hull(x, iv.pi * pi_multiple.numerator / pi_multiple.denominator)
    return x


class _Uncertifiable(Exception):
    pass


def _contains_zero(x: Any) -> bool:
    lo, hi = _ends(x)
    return not (lo > 0 or hi < 0)  # NaN end points count as containing 0


def _decide(x: Any) -> int | None:
    """Sign of an interval, or None if it contains 0 (and is not exactly 0)."""
    lo, hi = _ends(x)
    if lo > 0:
        return 1
    if hi < 0:
        return -1
    if lo == 0 and hi == 0:
        return 0
    return None


class _IntervalBackend:
    """Rigorous interval semantics of the CasADi operations (mpmath.iv at its current precision)."""

    def const(self, c: float) -> Any:
        if not math.isfinite(c):
            raise _Uncertifiable(f"non-finite constant {c}")
        rec = recognise_constant(c)
        if rec is None:
            return _iv_number(c)
        kind, q = rec
        return _iv_number(c, exact=q) if kind == "q" else _iv_number(c, pi_multiple=q)

    def apply(self, op: int, a: list[Any]) -> Any:
        iv = mpmath.iv
        x = a[0]
        if op == ca.OP_ADD:
            return x + a[1]
        if op == ca.OP_SUB:
            return x - a[1]
        if op == ca.OP_MUL:
            return x * a[1]
        if op == ca.OP_DIV:
            if _contains_zero(a[1]):
                raise _Uncertifiable("division by an interval containing 0")
            return x / a[1]
        if op == ca.OP_NEG:
            return -x
        if op == ca.OP_SQ:
            return x**2
        if op == ca.OP_TWICE:
            return 2 * x
        if op == ca.OP_INV:
            if _contains_zero(x):
                raise _Uncertifiable("division by an interval containing 0")
            return 1 / x
        if op in (ca.OP_POW, ca.OP_CONSTPOW):
            e = a[1]
            e0, e1 = _ends(e)
            if e0 == e1 and e0 == int(e0):
                k = int(e0)
                if k < 0 and _contains_zero(x):
                    raise _Uncertifiable("negative power of an interval containing 0")
                return x**k if k >= 0 else 1 / x ** (-k)
            if _ends(x)[0] <= 0:
                raise _Uncertifiable("non-integer power of an interval reaching 0 or below")
            return iv.exp(e * iv.log(x))
        if op == ca.OP_SQRT:
            if _ends(x)[0] < 0:
                raise _Uncertifiable("square root of an interval reaching below 0")
            return iv.sqrt(x)
        if op == ca.OP_EXP:
            return iv.exp(x)
        if op == ca.OP_LOG:
            if _ends(x)[0] <= 0:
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
            if _contains_zero(a[1]) and _contains_zero(x):
                raise _Uncertifiable("atan2 at an interval containing the origin")
            return iv.atan2(x, a[1])
        if op in (ca.OP_ASIN, ca.OP_ACOS):
            s = 1 - x**2
            if _ends(s)[0] <= 0:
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
            s = _decide(x)
            return iv.mpf([-1, 1]) if s is None else iv.mpf(s)
        if op in (ca.OP_FMIN, ca.OP_FMAX):
            (x0, x1), (y0, y1) = _ends(x), _ends(a[1])
            f = min if op == ca.OP_FMIN else max
            return iv.mpf([f(x0, y0), f(x1, y1)])
        if op == ca.OP_IF_ELSE_ZERO:
            s = _decide(x)
            if s == 0:
                return iv.mpf(0)
            if s is not None:
                return a[1]
            return _hull(a[1], iv.mpf(0))
        if op in (ca.OP_LT, ca.OP_LE, ca.OP_EQ, ca.OP_NE):
            d = x - a[1]
            s = _decide(d)
            if s is None:
                return iv.mpf([0, 1])
            truth = {ca.OP_LT: s < 0, ca.OP_LE: s <= 0, ca.OP_EQ: s == 0, ca.OP_NE: s != 0}[op]
            return iv.mpf(1 if truth else 0)
        if op in (ca.OP_NOT, ca.OP_AND, ca.OP_OR):
            ss = [_decide(v) for v in a]
            if any(s is None for s in ss):
                return iv.mpf([0, 1])
            bits = [s != 0 for s in ss]
            truth = {ca.OP_NOT: lambda: not bits[0], ca.OP_AND: lambda: bits[0] and bits[1],
                     ca.OP_OR: lambda: bits[0] or bits[1]}[op]()
            return iv.mpf(1 if truth else 0)
        if op in (ca.OP_FLOOR, ca.OP_CEIL):
            f = mpmath.floor if op == ca.OP_FLOOR else mpmath.ceil
            lo, hi = _ends(x)
            return iv.mpf([f(lo), f(hi)])
        if op == ca.OP_LIFT:
            return x
        raise _Uncertifiable(f"operation {_op_name(op)!r} has no rigorous interval version here")


def _interval_matrix(expr: ca.SX, leaves: Mapping[int, Any]) -> list[list[Any]]:
    alg = _algorithm(expr)
    vals = _run(alg, [leaves[s.element_hash()] for s in alg.inputs], _IntervalBackend())
    rows, cols = alg.shape
    mat = [[mpmath.iv.mpf(0)] * cols for _ in range(rows)]
    for (r, c), v in zip(alg.positions, vals):
        mat[r][c] = v
    return mat


def _interval_det(mat: list[list[Any]]) -> Any:
    """Determinant of an interval matrix by Gaussian elimination, pivots by largest midpoint."""
    a = [row[:] for row in mat]
    n = len(a)
    det = mpmath.iv.mpf(1)
    for k in range(n):
        piv = max(range(k, n), key=lambda i: abs(sum(_ends(a[i][k]))))
        if _contains_zero(a[piv][k]):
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


def certify_minor(
    system: DriftlessSystem,
    words: Sequence[str],
    rows: Sequence[int],
    point: np.ndarray,
    params: Mapping[str, float],
    precisions: Sequence[int] = PRECISIONS,
) -> tuple[bool, str]:
    """Whether the minor (``rows`` × ``words``) of the bracket matrix provably excludes 0.

    Returns
    -------
    certified : bool
    text : str
        The enclosure of the minor and the precision, or why it failed.
    """
    words, rows = list(words), list(rows)
    if len(words) != len(rows) or not words:
        raise ValueError("a minor needs as many rows as words (at least one)")
    with SYMBOLIC_LOCK:
        expr = ca.horzcat(*[system.bracket(w) for w in words])
        expr = expr[rows, :]
    reason = ""
    for prec in precisions:
        with _iv_precision(prec):
            leaves = {}
            for i, v in enumerate(point):
                leaves[system.state[i].element_hash()] = _iv_number(float(v), exact=Fraction(repr(float(v))))
            for i, nm in enumerate(system.param_names):
                v = float(params[nm])
                leaves[system.params[i].element_hash()] = _iv_number(v, exact=Fraction(repr(v)))
            try:
                det = _interval_det(_interval_matrix(expr, leaves))
            except _Uncertifiable as exc:
                reason = str(exc)
                continue
            except (ValueError, ZeroDivisionError, TypeError) as exc:
                reason = f"interval evaluation failed ({exc})"
                continue
            lo, hi = _ends(det)
            if not _contains_zero(det):
                return True, (
                    f"the {len(words)}×{len(words)} minor (rows {', '.join(system.state_names[r] for r in rows)}; "
                    f"words {', '.join(words)}) lies in [{mpmath.nstr(lo, 8)}, {mpmath.nstr(hi, 8)}] ∌ 0 "
                    f"(interval arithmetic, {prec} bits)"
                )
            reason = f"its enclosure [{mpmath.nstr(lo, 8)}, {mpmath.nstr(hi, 8)}] contains 0"
    return False, f"the minor could not be certified up to {max(precisions)} bits: {reason}"


def choose_rows(values: np.ndarray) -> list[int]:
    """Coordinates of a well-conditioned minor of the spanning values ``(r, n)`` (pivoted QR)."""
    from scipy.linalg import qr

    r = values.shape[0]
    if r == 0:
        return []
    norms = np.linalg.norm(values, axis=1)
    scaled = values / np.where(norms > 0, norms, 1.0)[:, None]
    _, _, piv = qr(scaled, pivoting=True, mode="economic")
    return sorted(int(p) for p in piv[:r])


def certify_rank(
    system: DriftlessSystem,
    point: np.ndarray,
    params: Mapping[str, float],
    spanning: Sequence[str],
    span_values: np.ndarray,
    precisions: Sequence[int] = PRECISIONS,
) -> Decision:
    """Certify the numeric rank ``r = len(spanning)`` from below by an ``r × r`` interval minor."""
    n = system.dimension
    r = len(spanning)
    if r == 0:
        return Decision("uncertified", "the numeric rank is 0; there is no nonzero minor to certify")
    rows = list(range(n)) if r == n else choose_rows(span_values)
    ok, text = certify_minor(system, spanning, rows, point, params, precisions)
    if ok and r == n:
        return Decision("certified", f"rank {n} = n is proved: {text}")
    if ok:
        return Decision(
            "uncertified",
            f"rank ≥ {r} is certified ({text}), but a rank deficit (rank ≤ {r}) cannot be certified by "
            f"interval arithmetic; the rank {r} < {n} is the numeric decision",
        )
    return Decision("uncertified", f"the numeric rank {r} could not be certified: {text}")
