"""Where a closed form vanishes along one variable: :func:`closed_form_locus`, :class:`Locus`, :class:`LocusRoot`.

Symbolic factorisation (and an optional symbolic solve in a monomial such as
``ell**2*y**2``), then numeric roots whose existence is certified by interval
arithmetic (a strict sign change of the factor over a small interval, see
:mod:`liecontrol.symbolic._interval`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import mpmath
import sympy as sp

from .._checks import check_int
from .._errors import SymbolicError
from ._algorithm import exact_rational
from ._closed_form import ClosedForm
from ._interval import interval_ends, interval_precision, sympy_interval
from ._spec import parse_value

__all__ = ["Locus", "LocusRoot", "closed_form_locus"]


@dataclass(frozen=True)
class LocusRoot:
    """One zero of a closed form along a variable.

    Attributes
    ----------
    value : mpmath.mpf
        The root (to the working precision).
    bracket : tuple of mpmath.mpf
        An interval ``[a, b]`` containing a root.
    certified : bool
        True when interval arithmetic shows a strict sign change of the factor
        over ``bracket`` (so a root lies in it, by continuity).
    factor : sympy.Expr
        The irreducible factor of the numerator that vanishes there.
    branch : sympy.Expr
        The equation solved numerically (the factor itself, or one branch of
        its symbolic solution in ``solve_for``).
    """

    value: Any
    bracket: tuple[Any, Any]
    certified: bool
    factor: sp.Expr
    branch: sp.Expr

    def __float__(self) -> float:
        return float(self.value)


@dataclass(frozen=True)
class Locus:
    """Zeros of a closed form along one variable (from :func:`closed_form_locus`).

    Attributes
    ----------
    variable : str
    interval : tuple of float
        The interval searched.
    roots : tuple of LocusRoot
        In increasing order.
    factors : tuple of sympy.Expr
        The irreducible factors of the numerator that depend on the variable.
    branches : tuple of sympy.Expr
        The equations solved numerically (with the definitions substituted).
    solutions : tuple of sympy.Expr
        Symbolic solutions for ``solve_for`` (empty without it).
    seconds : float
    """

    variable: str
    interval: tuple[float, float]
    roots: tuple[LocusRoot, ...]
    factors: tuple[sp.Expr, ...]
    branches: tuple[sp.Expr, ...]
    solutions: tuple[sp.Expr, ...]
    seconds: float

    @property
    def values(self) -> list[float]:
        """The roots as floats."""
        return [float(r.value) for r in self.roots]

    @property
    def certified(self) -> bool:
        """Every root is certified."""
        return all(r.certified for r in self.roots)


def _monomial_substitute(poly_expr: sp.Expr, gens: Sequence[sp.Symbol], target: sp.Expr, z: sp.Symbol) -> sp.Expr:
    """Rewrite a polynomial with every monomial ``m`` as ``z^k m / target^k`` (greedy, ``target`` a monomial)."""
    powers = target.as_powers_dict()
    exps = [int(powers.get(g, 0)) for g in gens]
    if not any(exps) or any(e < 0 for e in exps) or set(powers) - set(gens) - {sp.Integer(1)}:
        raise SymbolicError(f"`solve_for` must be a monomial in {', '.join(map(str, gens))} such as ell**2*y**2, "
                            f"got {target}")
    poly = sp.Poly(poly_expr, *gens)
    out = sp.Integer(0)
    for monom, coeff in poly.terms():
        k = min(m // e for m, e in zip(monom, exps) if e > 0)
        rest = sp.Mul(*[g ** (m - k * e) for g, m, e in zip(gens, monom, exps)])
        out += coeff * z**k * rest
    return sp.expand(out)


def closed_form_locus(
    form: ClosedForm | sp.Expr,
    variable: str,
    interval: tuple[float, float],
    *,
    values: Mapping[str, Any] | None = None,
    definitions: Mapping[Any, Any] | None = None,
    solve_for: str | sp.Expr | None = None,
    samples: int = 2000,
    dps: int = 40,
) -> Locus:
    """Where a closed form vanishes along ``variable`` in ``interval``: symbolic factors, certified roots.

    Parameters
    ----------
    form : ClosedForm or sympy.Expr
        A scalar closed form: the determinant of a :class:`ClosedForm`
        computed with ``det=True``, its only entry, or a SymPy expression.
    variable : str
        The name of the variable along which to search (e.g. ``"y"``).
    interval : (float, float)
        The search interval ``a < b``.
    values : mapping of str to number, optional
        Numbers for the other symbols (e.g. ``{"lam": 1, "L": 1}``), read exactly.
    definitions : mapping, optional
        Named sub-expressions (symbol or name -> expression); by default those
        of the :class:`ClosedForm`, e.g. ``ell = log(200*y)``.
    solve_for : str or sympy.Expr, optional
        A monomial of the variable and the defined symbols, e.g.
        ``"ell**2*y**2"``: each factor is rewritten as a polynomial in
        ``z = solve_for`` and solved for ``z`` symbolically (radicals); each
        real branch ``solve_for = z_i`` is then solved numerically.
    samples : int, default 2000
        Grid points of the sign-change scan of each branch.
    dps : int, default 40
        Decimal digits of the numeric root finding.

    Returns
    -------
    Locus
        Roots certified by interval arithmetic: the factor (a continuous
        function of the variable once the definitions are substituted) has
        strictly opposite signs at the two ends of a small interval.
    """
    t0 = time.perf_counter()
    if isinstance(form, ClosedForm):
        defs = dict(form.definitions)
        if form.det is not None:
            expr = form.det
        elif form.expr.shape == (1, 1):
            expr = form.expr[0, 0]
        else:
            raise SymbolicError("`form` must be scalar: compute it with det=True or give a single entry")
    elif isinstance(form, sp.Basic):
        expr, defs = sp.sympify(form), {}
    else:
        raise SymbolicError(f"`form` must be a ClosedForm or a SymPy expression, got {type(form).__name__}")
    if definitions is not None:
        defs = {}
        for key, value in definitions.items():
            k = key if isinstance(key, sp.Symbol) else sp.Symbol(str(key), real=True)
            defs[k] = parse_value(value, f"`definitions`[{key!r}]", {s.name: s for s in expr.free_symbols})
    try:
        a, b = (float(interval[0]), float(interval[1]))
    except (TypeError, ValueError, IndexError):
        raise SymbolicError(f"`interval` must be two numbers (a, b), got {interval!r}") from None
    if not (math.isfinite(a) and math.isfinite(b) and a < b):
        raise SymbolicError(f"`interval` must satisfy a < b (finite), got {interval!r}")
    samples = check_int(samples, "samples", minimum=10, error=SymbolicError)

    free = {s.name: s for s in expr.free_symbols}
    for d in defs.values():
        free.update({s.name: s for s in d.free_symbols})
    if variable not in free:
        raise SymbolicError(f"`variable` {variable!r} does not occur in the closed form (symbols: {', '.join(sorted(free))})")
    var = free[variable]
    subs = {}
    for key, value in (values or {}).items():
        if key not in free:
            raise SymbolicError(f"`values` names {key!r}, which does not occur; the symbols are {', '.join(sorted(free))}")
        subs[free[key]] = sp.Rational(*exact_rational(value, f"`values`[{key!r}]").as_integer_ratio())
    expr = expr.xreplace(subs)
    defs = {k: v.xreplace(subs) for k, v in defs.items()}
    num, _ = sp.fraction(sp.factor(sp.together(expr)))
    dependent = {var} | {k for k, v in defs.items() if var in v.free_symbols}
    gens = sorted((s for s in num.free_symbols), key=lambda s: s.name)
    leftover = set(gens) - dependent
    if leftover:
        raise SymbolicError(
            f"the closed form still depends on {', '.join(sorted(s.name for s in leftover))}; give them in `values`"
        )
    _, factor_list = sp.factor_list(num, *gens) if gens else (None, [])
    factors = [f for f, _ in factor_list if f.free_symbols & dependent]

    z = sp.Dummy("z")
    target = None if solve_for is None else parse_value(solve_for, "`solve_for`", {s.name: s for s in gens})
    branches: list[tuple[sp.Expr, sp.Expr]] = []  # (factor, equation in the variable and the defined symbols)
    solutions: list[sp.Expr] = []
    for f in factors:
        if target is not None:
            g = _monomial_substitute(sp.expand(f), gens, target, z)
            if z in g.free_symbols and var not in g.free_symbols:  # a polynomial in z over the defined symbols
                for sol in sp.solve(g, z):
                    solutions.append(sol)
                    branches.append((f, target - sol))
                continue
        branches.append((f, f))

    mp = mpmath.mp
    roots: list[LocusRoot] = []
    with mpmath.workdps(dps):
        for f, eq in branches:
            h_expr = eq.xreplace(defs) if defs else eq
            f_expr = f.xreplace(defs) if defs else f
            try:
                h = sp.lambdify(var, h_expr, modules="mpmath")
            except Exception as exc:  # noqa: BLE001
                raise SymbolicError(f"cannot evaluate {h_expr} numerically ({exc})") from None
            grid = [mp.mpf(a) + (mp.mpf(b) - mp.mpf(a)) * k / (samples - 1) for k in range(samples)]
            vals = []
            real = _real_valued(h)
            vals = [real(x) for x in grid]
            for x0, x1, v0, v1 in zip(grid, grid[1:], vals, vals[1:]):
                if v0 is None or v1 is None:
                    continue
                if v0 == 0:
                    r = x0
                elif v0 * v1 < 0:
                    r = _bracketed_root(h, real, x0, x1, v0)
                else:
                    continue
                roots.append(_certify_root(r, f_expr, h_expr, var))
    roots.sort(key=lambda r: r.value)
    unique: list[LocusRoot] = []
    for r in roots:
        if unique and abs(r.value - unique[-1].value) <= mpmath.mpf(10) ** (-dps // 2) * max(1, abs(r.value)):
            if r.certified and not unique[-1].certified:
                unique[-1] = r
            continue
        unique.append(r)
    return Locus(variable, (a, b), tuple(unique), tuple(factors),
                 tuple((eq.xreplace(defs) if defs else eq) for _, eq in branches), tuple(solutions),
                 time.perf_counter() - t0)


def _real_valued(h: Callable[[Any], Any]) -> Callable[[Any], Any]:
    """``h`` returning an ``mpf``, or None where it is undefined or not real."""

    def real(x: Any) -> Any:
        try:
            v = h(x)
        except (ValueError, ZeroDivisionError, TypeError, OverflowError):
            return None
        if isinstance(v, mpmath.mpc):
            return mpmath.mp.re(v) if mpmath.mp.im(v) == 0 else None
        try:
            return mpmath.mpf(v)
        except (TypeError, ValueError):
            return None

    return real


def _bracketed_root(h: Callable[[Any], Any], real: Callable[[Any], Any], x0: Any, x1: Any, v0: Any) -> Any:
    """A root of ``h`` in ``[x0, x1]`` (a sign change): a bracketing solver, bisection if it fails."""
    try:
        r = mpmath.mp.findroot(h, (x0, x1), solver="anderson")
        r = mpmath.mp.re(r) if isinstance(r, mpmath.mpc) else r
        if x0 <= r <= x1:
            return r
    except (ValueError, ZeroDivisionError, TypeError):
        pass
    lo, hi, vlo = x0, x1, v0
    for _ in range(4 * mpmath.mp.prec):
        mid = (lo + hi) / 2
        vm = real(mid)
        if vm is None or vm == 0:
            return mid
        if (vm < 0) == (vlo < 0):
            lo, vlo = mid, vm
        else:
            hi = mid
        if hi - lo <= mpmath.mpf(2) ** (-mpmath.mp.prec) * max(1, abs(mid)):
            break
    return (lo + hi) / 2


def _certify_root(r: Any, f_expr: sp.Expr, h_expr: sp.Expr, var: sp.Symbol) -> LocusRoot:
    """A small interval around ``r`` with a strict sign change of the factor (or the branch), by intervals."""
    certified = False
    lo = hi = r
    for exponent in (-25, -20, -15, -10):
        delta = mpmath.mpf(10) ** exponent * max(mpmath.mpf(1), abs(r))
        lo, hi = r - delta, r + delta
        for candidate in (f_expr, h_expr):
            for prec in (200, 400):
                try:
                    with interval_precision(prec):
                        fa = sympy_interval(candidate, {var: mpmath.iv.mpf(lo)})
                        fb = sympy_interval(candidate, {var: mpmath.iv.mpf(hi)})
                except (SymbolicError, ValueError, ZeroDivisionError, TypeError):
                    continue
                (a0, a1), (b0, b1) = interval_ends(fa), interval_ends(fb)
                if (a1 < 0 and b0 > 0) or (a0 > 0 and b1 < 0):
                    certified = True
                    break
            if certified:
                break
        if certified:
            break
    return LocusRoot(r, (lo, hi), certified, f_expr, h_expr)
