"""Exact evaluation of CasADi algorithms in a field of rational functions: :class:`ExactField`, :func:`rational_values`.

The algorithm of an SX expression is *evaluated* (not translated and then
simplified) in ``QQ(generators)``: SymPy's sparse polynomials over the
rationals, a gcd at every operation, so that a value is canonical as soon as
it is computed. Generators are the kept symbols and *atoms*: a
transcendental function of a non-constant argument becomes a new generator
(e.g. ``log(2*y/r)``), as does π; a named sub-expression of a closed form's
``keep`` is such an atom under the caller's name (:meth:`ExactField.define`).

Constants that are not recognised as simple numbers (see
:mod:`liecontrol.symbolic._algorithm`, e.g. the nodes and weights of a
Gauss–Legendre rule) are taken at their exact binary value and marked
*inexact*; with ``snap=True`` a value computed from inexact ones is *snapped*
when every coefficient of its reduced form (denominator made monic) lies
within :data:`SNAP_TOLERANCE` (relative) of a rational with denominator at
most :data:`SNAP_DENOMINATOR`, coefficients below ``SNAP_TOLERANCE`` times
the largest one counting as 0. That is how a quadrature that is exact in
exact arithmetic (the moments ``Σ w_j s_j^m`` of a Gauss rule with enough
nodes) yields exact rationals. :func:`rational_values` (the exact rank
decisions) uses the field without atoms and without snapping: every constant
must be recognised as a rational there.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from fractions import Fraction
from typing import Any

import casadi as ca
import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.orderings import lex
from sympy.polys.rings import PolyElement, PolyRing

from .._errors import SimplificationTimeout, SymbolicError, UnsupportedOperationError
from ._algorithm import Algorithm, algorithm, op_name, recognise_constant, run_algorithm
from ._sympy import FUNCTION_NAMES, SYMPY_FUNCTIONS

__all__ = [
    "ExactField",
    "exact_det",
    "exact_values",
    "qq",
    "rational_values",
    "SNAP_DENOMINATOR",
    "SNAP_TOLERANCE",
]

SNAP_DENOMINATOR = 100_000
"""Largest denominator a coefficient computed from inexact constants is snapped to."""

SNAP_TOLERANCE = 1e-13
"""Relative distance within which a coefficient computed from inexact constants is snapped."""


class _NotRational(Exception):
    """An exact evaluation met a value outside the rationals (or an inexact constant)."""


_UNARY_FUNCS = {
    ca.OP_EXP: "exp",
    ca.OP_LOG: "log",
    ca.OP_SIN: "sin",
    ca.OP_COS: "cos",
    ca.OP_TAN: "tan",
    ca.OP_ASIN: "asin",
    ca.OP_ACOS: "acos",
    ca.OP_ATAN: "atan",
    ca.OP_SINH: "sinh",
    ca.OP_COSH: "cosh",
    ca.OP_TANH: "tanh",
    ca.OP_ASINH: "asinh",
    ca.OP_ACOSH: "acosh",
    ca.OP_ATANH: "atanh",
    ca.OP_ERF: "erf",
    ca.OP_ERFINV: "erfinv",
    ca.OP_LOG1P: "log1p",
    ca.OP_EXPM1: "expm1",
}

_PIECEWISE_OPS = {
    ca.OP_FABS: "abs",
    ca.OP_SIGN: "sign",
    ca.OP_FLOOR: "floor",
    ca.OP_CEIL: "ceil",
    ca.OP_FMIN: "min",
    ca.OP_FMAX: "max",
    ca.OP_ATAN2: "atan2",
    ca.OP_FMOD: "fmod",
    ca.OP_COPYSIGN: "copysign",
    ca.OP_IF_ELSE_ZERO: "if_else_zero",
    ca.OP_LT: "lt",
    ca.OP_LE: "le",
    ca.OP_EQ: "eq",
    ca.OP_NE: "ne",
    ca.OP_NOT: "not",
    ca.OP_AND: "and",
    ca.OP_OR: "or",
}


def qq(f: Fraction) -> Any:
    """A rational as an element of SymPy's ``QQ`` (a ground value of the field).

    Parameters
    ----------
    f : fractions.Fraction
        The rational.

    Returns
    -------
    sympy.polys.domains.QQ element
    """
    return QQ(f.numerator, f.denominator)


def _qf(q: Any) -> Fraction:
    return Fraction(int(q.numerator), int(q.denominator))


class _RF:
    """A reduced rational function ``n / d``: ``gcd(n, d) = 1``, ``d`` monic, not a constant."""

    __slots__ = ("n", "d")

    def __init__(self, n: PolyElement, d: PolyElement) -> None:
        self.n = n
        self.d = d

    @property
    def ring(self) -> PolyRing:
        return self.n.ring


def _is_const(v: Any) -> bool:
    return not isinstance(v, _RF)


def _monomial_gcd(p: PolyElement, q: PolyElement) -> PolyElement:
    """gcd of two polynomials one of which is a monomial (monic result)."""
    ring = p.ring
    mono = None
    for poly in (p, q):
        for m in poly.itermonoms():
            mono = m if mono is None else tuple(min(a, b) for a, b in zip(mono, m))
    return ring.from_dict({mono: ring.domain.one})


def _cofactors(p: PolyElement, q: PolyElement) -> tuple[PolyElement, PolyElement, PolyElement] | None:
    """``(g, p/g, q/g)`` with ``g`` the monic gcd of two nonzero polynomials, or None when ``g = 1``."""
    if p.is_ground or q.is_ground:
        return None
    if len(p) == 1 or len(q) == 1:
        g = _monomial_gcd(p, q)
        if g.is_ground:
            return None
        return g, p.exquo(g), q.exquo(g)
    g, cp, cq = p.cofactors(q)
    if g.is_ground:
        return None
    lc = g.LC
    if lc != 1:
        g, cp, cq = g.quo_ground(lc), cp.mul_ground(lc), cq.mul_ground(lc)
    return g, cp, cq


def _make(n: PolyElement, d: PolyElement, reduce: bool = True) -> Any:
    """``n / d`` reduced (when ``reduce``), ``d`` made monic; a ground value becomes a QQ constant."""
    if not n:
        return QQ(0)
    if reduce and not d.is_ground:
        c = _cofactors(n, d)
        if c is not None:
            _, n, d = c
    lc = d.LC
    if lc != 1:
        n, d = n.quo_ground(lc), d.quo_ground(lc)
    if d.is_ground and n.is_ground:
        return n.LC
    return _RF(n, d)


def _rf_add(a: Any, b: Any, cheap: bool = False) -> Any:
    """``a + b``; ``cheap`` skips the gcds that only find cancellations of numerators (inexact values)."""
    if _is_const(a):
        a, b = b, a
    if _is_const(a):
        return a + b
    if _is_const(b):
        if b == 0:
            return a
        return _make(a.n + a.d.mul_ground(b), a.d, reduce=False)
    if a.d == b.d:
        return _make(a.n + b.n, a.d, reduce=not (cheap or a.d.is_ground))
    c = _cofactors(a.d, b.d)
    if c is None:
        return _make(a.n * b.d + b.n * a.d, a.d * b.d, reduce=False)
    g, ad, bd = c
    t = a.n * bd + b.n * ad
    if not t:
        return QQ(0)
    den = a.d * bd
    if not cheap or len(g) == 1:
        c2 = _cofactors(t, g)
        if c2 is not None:
            g2, t, _ = c2
            den = den.exquo(g2)
    return _make(t, den, reduce=False)


def _rf_neg(a: Any) -> Any:
    return -a if _is_const(a) else _RF(-a.n, a.d)


def _rf_mul(a: Any, b: Any, cheap: bool = False) -> Any:
    """``a · b`` (Henrici: cross gcds only); ``cheap`` keeps only the cross gcds with monomial denominators."""
    if _is_const(a):
        a, b = b, a
    if _is_const(a):
        return a * b
    if _is_const(b):
        if b == 0:
            return QQ(0)
        return _RF(a.n.mul_ground(b), a.d)
    n1, d1, n2, d2 = a.n, a.d, b.n, b.d
    if not d2.is_ground and (not cheap or len(d2) == 1):
        c = _cofactors(n1, d2)
        if c is not None:
            _, n1, d2 = c
    if not d1.is_ground and (not cheap or len(d1) == 1):
        c = _cofactors(n2, d1)
        if c is not None:
            _, n2, d1 = c
    return _make(n1 * n2, d1 * d2, reduce=False)


def _rf_inv(a: Any) -> Any:
    if _is_const(a):
        return QQ(1) / a
    return _make(a.d, a.n, reduce=False)


def _rf_is_zero(v: Any) -> bool:
    return _is_const(v) and v == 0


class ExactField:
    """Exact evaluation in ``QQ(generators)``: the backend's values are ``(value, inexact)`` pairs.

    A value is a ground rational (``QQ``) or a reduced rational function of
    the current polynomial ring; the ring grows when a new atom appears and
    older values are carried over lazily (:meth:`lift`). As a backend of
    :func:`~liecontrol.symbolic._algorithm.run_algorithm` it has ``const``
    and ``apply``.

    Parameters
    ----------
    atoms : bool, default True
        Transcendental functions of non-constant arguments (and π) become
        new generators; otherwise they stop the evaluation (not rational).
    snap : bool, default False
        Unrecognised constants are taken at their binary value and values
        computed from them snapped (see the module notes); otherwise they
        stop the evaluation.
    deadline : float, optional
        A ``time.monotonic()`` after which the evaluation raises
        :class:`~liecontrol.SimplificationTimeout`.
    recognise : bool, default True
        Read constants as the simple numbers they stand for
        (:func:`~liecontrol.symbolic.recognise_constant`).
    """

    def __init__(self, *, atoms: bool = True, snap: bool = False, deadline: float | None = None,
                 recognise: bool = True) -> None:
        self.allow_atoms = atoms
        self.snap = snap
        self.recognise = recognise
        self.deadline = deadline
        self.gens: list[sp.Symbol] = []
        self.ring: PolyRing | None = None
        self._rings: dict[tuple[sp.Symbol, ...], PolyRing] = {}
        self.atom_expr: dict[sp.Symbol, sp.Expr] = {}  # atom generator -> expression it stands for
        self.atom_key: dict[Any, sp.Symbol] = {}
        self.atom_args: dict[sp.Symbol, tuple[str, tuple[Any, ...]]] = {}
        self.definitions: dict[sp.Symbol, sp.Expr] = {}  # keep symbols standing for a sub-expression
        self.pi: sp.Symbol | None = None
        self.n_ops = 0

    # ----------------------------------------------------------- generators
    def gen(self, sym: sp.Symbol) -> _RF:
        if sym not in self.gens:
            self.gens.append(sym)
            key = tuple(self.gens)
            if key not in self._rings:
                self._rings[key] = PolyRing(key, QQ, lex)
            self.ring = self._rings[key]
        return _RF(self.ring.gens[self.gens.index(sym)], self.ring.one)

    def lift(self, v: Any) -> Any:
        if isinstance(v, _RF) and v.n.ring is not self.ring:
            return _RF(v.n.set_ring(self.ring), v.d.set_ring(self.ring))
        return v

    def pi_value(self) -> Any:
        if not self.allow_atoms:
            raise _NotRational("pi")
        if self.pi is None:
            self.pi = sp.Dummy("pi")
            self.atom_expr[self.pi] = sp.pi
        return self.gen(self.pi)

    # ------------------------------------------------------------ arithmetic
    def add(self, a: Any, b: Any) -> Any:
        return _rf_add(self.lift(a), self.lift(b))

    def sub(self, a: Any, b: Any) -> Any:
        return _rf_add(self.lift(a), _rf_neg(self.lift(b)))

    def mul(self, a: Any, b: Any) -> Any:
        return _rf_mul(self.lift(a), self.lift(b))

    def div(self, a: Any, b: Any) -> Any:
        if _rf_is_zero(b):
            raise SymbolicError(
                "the expression is singular at the chosen configuration: division by zero in the exact evaluation "
                "(e.g. a singular resistance matrix); change `at`, `params` or `keep`"
            )
        return _rf_mul(self.lift(a), _rf_inv(self.lift(b)))

    # ------------------------------------------------------------ constants
    def const(self, c: float) -> tuple[Any, bool]:
        if not math.isfinite(c):
            raise SymbolicError(
                f"the expression is singular at the chosen configuration: it contains the non-finite constant {c} "
                "(e.g. a division by zero once `at` is substituted); change `at`, `params` or `keep`"
            )
        rec = recognise_constant(c) if self.recognise else None
        if rec is None:
            if not self.snap:
                raise _NotRational(f"constant {c!r}")
            return (qq(Fraction(c)), True)
        kind, q = rec
        return (qq(q), False) if kind == "q" else (self.mul(self.pi_value(), qq(q)), False)

    # ------------------------------------------------------------- snapping
    @staticmethod
    def _snap_q(q: Any) -> Any | None:
        """The rational of denominator ≤ SNAP_DENOMINATOR within SNAP_TOLERANCE of ``q`` (relative), or None."""
        if q.denominator <= SNAP_DENOMINATOR:
            return q
        f = _qf(q)
        try:
            r = Fraction(float(f)).limit_denominator(SNAP_DENOMINATOR)
        except OverflowError:
            return None
        if abs(r - f) <= SNAP_TOLERANCE * abs(f):
            return qq(r)
        return None

    def _snap(self, v: Any) -> tuple[Any, bool]:
        """Snap the coefficients of an inexact value to simple rationals (negligible ones to 0), if all do."""
        if _is_const(v):
            s = self._snap_q(v)
            return (v, True) if s is None else (s, False)
        ring = v.n.ring
        scale = None
        parts = []
        for poly in (v.n, v.d):
            out = {}
            for monom, coeff in poly.iterterms():
                s = self._snap_q(coeff)
                if s is None:
                    if scale is None:
                        scale = max(abs(float(_qf(c))) for p in (v.n, v.d) for c in p.itercoeffs())
                    if abs(float(_qf(coeff))) <= SNAP_TOLERANCE * scale:
                        continue
                    return (v, True)
                if s:
                    out[monom] = s
            parts.append(ring.from_dict(out) if out else ring.zero)
        if not parts[1]:
            return (v, True)
        return (_make(parts[0], parts[1]), False)

    # ---------------------------------------------------------- evaluation
    def apply(self, op: int, args: list[tuple[Any, bool]]) -> tuple[Any, bool]:
        self.n_ops += 1
        if self.deadline is not None and (self.n_ops & 63) == 0 and time.monotonic() > self.deadline:
            raise SimplificationTimeout("time budget exhausted")
        vals = [self.lift(a[0]) for a in args]
        inexact = any(a[1] for a in args)
        value = self._op(op, vals, inexact)
        if inexact:
            if not self.snap:
                raise _NotRational("inexact constant")
            if not (_is_const(value) and all(_is_const(v) for v in vals)):
                return self._snap(value)
        return (value, inexact)

    def _op(self, op: int, v: list[Any], cheap: bool = False) -> Any:
        if op == ca.OP_ADD:
            return _rf_add(v[0], v[1], cheap)
        if op == ca.OP_SUB:
            return _rf_add(v[0], _rf_neg(v[1]), cheap)
        if op == ca.OP_MUL:
            return _rf_mul(v[0], v[1], cheap)
        if op == ca.OP_DIV:
            return self.div(v[0], v[1])
        if op == ca.OP_NEG:
            return _rf_neg(v[0])
        if op == ca.OP_SQ:
            return self.power(v[0], QQ(2))
        if op == ca.OP_TWICE:
            return _rf_mul(v[0], QQ(2))
        if op == ca.OP_INV:
            return self.div(QQ(1), v[0])
        if op in (ca.OP_POW, ca.OP_CONSTPOW):
            return self.power(v[0], v[1])
        if op == ca.OP_SQRT:
            return self.power(v[0], QQ(1, 2))
        if op == ca.OP_HYPOT:
            return self.power(_rf_add(self.power(v[0], QQ(2)), self.power(v[1], QQ(2))), QQ(1, 2))
        if op == ca.OP_LIFT:
            return v[0]
        if op in _UNARY_FUNCS:
            return self.func(_UNARY_FUNCS[op], v)
        if op in _PIECEWISE_OPS:
            return self.func(_PIECEWISE_OPS[op], v)
        raise UnsupportedOperationError(
            f"CasADi operation {op_name(op)!r} has no exact counterpart; rewrite the expression without it"
        )

    def power(self, a: Any, b: Any) -> Any:
        a, b = self.lift(a), self.lift(b)
        if _is_const(b) and b.denominator == 1:
            k = int(b.numerator)
            if k == 0:
                return QQ(1)
            if k < 0:
                return self.div(QQ(1), self.power(a, QQ(-k)))
            if _is_const(a):
                return a**k
            return _RF(a.n**k, a.d**k)  # gcd(n, d) = 1 => gcd(n^k, d^k) = 1
        return self.func("pow", [a, b])

    def func(self, name: str, args: list[Any]) -> Any:
        """``name(*args)``: exact when SymPy evaluates it to a rational (or a rational multiple of π), else an atom."""
        args = [self.lift(a) for a in args]
        if all(_is_const(a) for a in args):
            res = SYMPY_FUNCTIONS[name](*[sp.Rational(int(a.numerator), int(a.denominator)) for a in args])
            if res.is_Rational:
                return QQ(int(res.p), int(res.q))
            if res.is_Number and not res.is_finite or res is sp.zoo or res is sp.nan:
                raise SymbolicError(f"{name} of {args} is not finite: the expression is singular at that configuration")
            coeff, rest = res.as_coeff_Mul()
            if rest == sp.pi and coeff.is_Rational:
                return self.mul(self.pi_value(), QQ(int(coeff.p), int(coeff.q)))
        if name == "exp" and not _is_const(args[0]):
            inner = self._atom_of(args[0])
            if inner is not None and inner[0] == "log":
                return self.lift(inner[1][0])
        if name == "log" and not _is_const(args[0]):
            inner = self._atom_of(args[0])
            if inner is not None and inner[0] == "exp":
                return self.lift(inner[1][0])
        return self.atom(name, args)

    def _atom_of(self, v: Any) -> tuple[str, tuple[Any, ...]] | None:
        """``(name, args)`` if ``v`` is exactly one atom generator."""
        if v.d != 1 or len(v.n) != 1:
            return None
        ((monom, coeff),) = v.n.terms()
        if coeff != 1 or sum(monom) != 1:
            return None
        sym = self.gens[monom.index(1)]
        return self.atom_args.get(sym)

    def key(self, v: Any) -> Any:
        v = self.lift(v)
        if _is_const(v):
            return ("c", v)
        return (v.n.as_expr(), v.d.as_expr())

    def atom(self, name: str, args: list[Any]) -> Any:
        key = (name, *[self.key(a) for a in args])
        if key in self.atom_key:
            return self.gen(self.atom_key[key])
        if not self.allow_atoms:
            raise _NotRational(name)
        sym = sp.Dummy(name)
        self.atom_expr[sym] = SYMPY_FUNCTIONS[name](*[self.to_expr(a) for a in args])
        self.atom_key[key] = sym
        self.atom_args[sym] = (name, tuple(args))
        return self.gen(sym)

    def define(self, sym: sp.Symbol, name: str, args: list[Any], expr: sp.Expr) -> None:
        """Make ``sym`` the generator standing for ``name(*args)`` (a named sub-expression of ``keep``)."""
        key = (name, *[self.key(a) for a in args])
        if key in self.atom_key:
            raise SymbolicError(f"`keep`: {sym} and {self.atom_key[key]} stand for the same sub-expression {expr}")
        self.atom_key[key] = sym
        self.atom_args[sym] = (name, tuple(args))
        self.definitions[sym] = expr
        self.gen(sym)

    # ----------------------------------------------------------- conversion
    def to_expr(self, v: Any, factor: bool = False) -> sp.Expr:
        v = self.lift(v)
        if _is_const(v):
            return sp.Rational(int(v.numerator), int(v.denominator))
        if factor:
            out = self._factored(v.n) / self._factored(v.d)
        else:
            out = v.n.as_expr() / v.d.as_expr()
        return out.xreplace(self.atom_expr) if self.atom_expr else out

    @staticmethod
    def _factored(p: PolyElement) -> sp.Expr:
        coeff, factors = p.factor_list()
        return sp.Mul(sp.Rational(int(coeff.numerator), int(coeff.denominator)),
                      *[f.as_expr() ** k for f, k in factors])

    def from_expr(self, e: Any, resolve: Callable[[sp.Symbol], Any]) -> Any:
        """A SymPy expression (of symbols resolved by ``resolve``) as an exact value."""
        if not isinstance(e, sp.Basic):  # numbers only: sympify would evaluate a string as Python
            if isinstance(e, str) or isinstance(e, bool) or not isinstance(e, (int, float)):
                raise SymbolicError(f"expected a SymPy expression or a number, got {type(e).__name__}")
            e = sp.Integer(e) if isinstance(e, int) else sp.Float(e)
        if e.is_Rational:
            return QQ(int(e.p), int(e.q))
        if e.is_Float:
            return qq(Fraction(repr(float(e))))
        if e is sp.pi:
            return self.pi_value()
        if e is sp.E:
            return self.func("exp", [QQ(1)])
        if e.is_Symbol:
            return self.lift(resolve(e))
        if e.is_Add:
            out: Any = QQ(0)
            for a in e.args:
                out = self.add(out, self.from_expr(a, resolve))
            return out
        if e.is_Mul:
            out = QQ(1)
            for a in e.args:
                out = self.mul(out, self.from_expr(a, resolve))
            return out
        if e.is_Pow:
            base = self.from_expr(e.base, resolve)
            exp = self.from_expr(e.exp, resolve)
            return self.power(base, exp)
        if isinstance(e, sp.Function):
            name = FUNCTION_NAMES.get(type(e))
            if name is None:
                raise SymbolicError(f"function {type(e).__name__} is not supported in an exact expression ({e})")
            args = [self.from_expr(a, resolve) for a in e.args]
            return self.func(name, args)
        raise SymbolicError(f"cannot read {e} as an exact expression")


def exact_values(alg: Algorithm, leaves: Sequence[Any], evaluator: ExactField) -> list[Any]:
    """Run ``alg`` exactly; the values (not the inexact flags) of the output nonzeros.

    Parameters
    ----------
    alg : Algorithm
        The instructions.
    leaves : sequence
        A field value for every input symbol (order of ``alg.inputs``).
    evaluator : ExactField
        The field.

    Returns
    -------
    list
        Field values, in the order of ``alg.positions``.
    """
    return [v for v, _ in run_algorithm(alg, [(evaluator.lift(x), False) for x in leaves], evaluator)]


def rational_values(expr: ca.SX, leaves_by_hash: Mapping[int, Fraction]) -> list[list[Fraction]] | None:
    """``expr`` evaluated in exact rational arithmetic, or None when a value is not rational.

    Constants must be doubles of simple rationals (see the module notes); a
    transcendental value, π or an unrecognised constant gives None.

    Parameters
    ----------
    expr : casadi.SX
        A matrix.
    leaves_by_hash : mapping of int to fractions.Fraction
        A rational for every free symbol, by element hash.

    Returns
    -------
    list of list of fractions.Fraction or None
        The rows of the value.
    """
    alg = algorithm(expr)
    ev = ExactField(atoms=False, snap=False)
    try:
        leaves = [qq(leaves_by_hash[s.element_hash()]) for s in alg.inputs]
        vals = exact_values(alg, leaves, ev)
    except _NotRational:
        return None
    rows, cols = alg.shape
    mat = [[Fraction(0)] * cols for _ in range(rows)]
    for (r, c), v in zip(alg.positions, vals):
        mat[r][c] = _qf(v)
    return mat


def exact_det(mat: list[list[Any]], ev: ExactField) -> Any:
    """The determinant of a square matrix of field values, by Gaussian elimination in the field (exact).

    Parameters
    ----------
    mat : list of list
        The rows: values of ``ev``.
    ev : ExactField
        The field (its time budget is checked between rows).

    Returns
    -------
    object
        The determinant, a value of ``ev``.

    Raises
    ------
    SimplificationTimeout
        The field's deadline passed.
    """
    n = len(mat)
    a = [[ev.lift(v) for v in row] for row in mat]
    result: Any = QQ(1)
    for k in range(n):
        piv = next((i for i in range(k, n) if not _rf_is_zero(a[i][k])), None)
        if piv is None:
            return QQ(0)
        if piv != k:
            a[k], a[piv] = a[piv], a[k]
            result = _rf_neg(result)
        p = a[k][k]
        result = ev.mul(result, p)
        for i in range(k + 1, n):
            if _rf_is_zero(a[i][k]):
                continue
            f = ev.div(a[i][k], p)
            for j in range(k + 1, n):
                a[i][j] = ev.sub(a[i][j], ev.mul(f, a[k][j]))
            if ev.deadline is not None and time.monotonic() > ev.deadline:
                raise SimplificationTimeout("time budget exhausted")
    return result
