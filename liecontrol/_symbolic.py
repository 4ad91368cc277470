"""SymPy views of CasADi SX expressions: translation, exact closed forms of brackets, singular loci.

Three layers:

1. :func:`to_sympy` translates an SX expression (scalar or matrix) into SymPy
   by walking its algorithm (one SymPy operation per CasADi instruction);
   :func:`system_to_sympy` and :func:`bracket_sympy` do it for a system.
2. :func:`closed_form` gives a bracket (or several, or any SX expression of
   the system) at a configuration as an exact rational function of the kept
   symbols. It does not simplify a translated tree: it *evaluates* the CasADi
   algorithm in the field ``QQ(kept symbols, atoms)`` of rational functions
   (SymPy's sparse polynomials, a gcd at every operation), so that the result
   is canonical as soon as it is computed. Transcendental functions of
   non-constant arguments become *atoms* (new generators), e.g.
   ``log(2*y/r)``; a named sub-expression of ``keep`` is such an atom under
   the name the caller chose (``keep={"ell": "log(2*y/r)"}``).
3. :func:`closed_form_locus` finds where a closed form (e.g. a determinant of
   brackets) vanishes along one variable: symbolic factorisation (and an
   optional symbolic solve in a monomial such as ``ell**2*y**2``), then
   numeric roots whose existence is certified by interval arithmetic (a strict
   sign change of the factor over a small interval).

Floating-point constants
------------------------
CasADi stores numbers as doubles. A constant is read exactly when it is the
double of a simple number (:func:`recognise_constant`): a rational with
denominator at most :data:`RECOGNISE_DENOMINATOR` within
:data:`RECOGNISE_ULPS` units in the last place, a decimal with at most 8
significant digits (``0.01`` → 1/100), or a rational multiple of π with
denominator at most :data:`RECOGNISE_DENOMINATOR` (``12.566370614359172`` →
4π; π is then a generator of the field). Numbers given by the caller (values
in ``at``/``params``, parameter defaults) are read by their shortest decimal
(``0.1`` → 1/10).

Other constants (e.g. the nodes and weights of a Gauss–Legendre rule) are
taken at their exact binary value and marked *inexact*; in
:func:`closed_form` a value computed from inexact ones is *snapped* when every
coefficient of its reduced form (denominator made monic) lies within
:data:`SNAP_TOLERANCE` (relative) of a rational with denominator at most
:data:`SNAP_DENOMINATOR`, coefficients below ``SNAP_TOLERANCE`` times the
largest one counting as 0. That is how a quadrature that is exact in exact
arithmetic (the moments ``Σ w_j s_j^m`` of a Gauss rule with enough nodes)
yields exact rationals — the Purcell models integrate their drag densities
with 24 Gauss–Legendre nodes. A value that never snaps keeps Float
coefficients (:attr:`ClosedForm.exact` is False). Every closed form is
checked against the CasADi evaluation at random points
(:attr:`ClosedForm.verified`) and rejected beyond :data:`VERIFY_TOLERANCE`.

The exact rank decisions of :mod:`liecontrol._certify` use the same
evaluator without atoms and without snapping: every constant must be
recognised as a rational there.
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing
import os
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import casadi as ca
import mpmath
import numpy as np
import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.rings import PolyElement, PolyRing
from sympy.polys.orderings import lex

from ._errors import InvalidInputError, SimplificationTimeout, SymbolicError, UnsupportedOperationError
from ._system import DriftlessSystem
from ._threads import SYMBOLIC_LOCK

__all__ = [
    "to_sympy",
    "system_to_sympy",
    "bracket_sympy",
    "SympySystem",
    "closed_form",
    "ClosedForm",
    "closed_form_locus",
    "Locus",
    "LocusRoot",
    "SymbolicError",
    "UnsupportedOperationError",
    "SimplificationTimeout",
    "recognise_constant",
    "DEFAULT_TIMEOUT",
]

DEFAULT_TIMEOUT = 60.0
"""Default time budget of :func:`closed_form`, in seconds."""

RECOGNISE_DENOMINATOR = 10_000
"""Largest denominator of a constant recognised as a rational (or a rational multiple of π)."""

RECOGNISE_ULPS = 4
"""A double is recognised as a simple number within this many units in the last place."""

SNAP_DENOMINATOR = 100_000
"""Largest denominator a coefficient computed from inexact constants is snapped to."""

SNAP_TOLERANCE = 1e-13
"""Relative distance within which a coefficient computed from inexact constants is snapped."""

VERIFY_TOLERANCE = 1e-9
"""Largest relative deviation of a closed form from the CasADi evaluation before it is rejected."""


# ====================================================================== errors
class _NotRational(Exception):
    """Internal: an exact evaluation met a value outside the rationals (or an inexact constant)."""


# ================================================================= the algorithm
_OP_NAMES = {getattr(ca, k): k[3:].lower() for k in dir(ca) if k.startswith("OP_")}


def _op_name(op: int) -> str:
    return _OP_NAMES.get(op, f"#{op}")


@dataclass
class _Algorithm:
    """The instructions of an SX expression: ``(op, input slots, output slot, constant)``."""

    inputs: list[ca.SX]  # scalar symbols, in the order of the input nonzeros
    steps: list[tuple[int, tuple[int, ...], int, float]]
    shape: tuple[int, int]
    positions: list[tuple[int, int]]  # (row, col) of every output nonzero
    n_work: int


def _as_sx(expr: Any, what: str = "expr") -> ca.SX:
    if isinstance(expr, ca.SX):
        return expr
    if isinstance(expr, (ca.DM, int, float, np.ndarray, np.number)):
        return ca.SX(ca.DM(np.asarray(expr, dtype=float)))
    if isinstance(expr, (list, tuple)):
        try:
            return ca.SX(ca.vertcat(*[_as_sx(e, what) for e in expr]))
        except SymbolicError:
            raise
        except Exception as exc:  # noqa: BLE001
            raise SymbolicError(f"`{what}` must be a CasADi SX expression ({exc})") from None
    raise SymbolicError(f"`{what}` must be a CasADi SX expression (scalar or matrix), got {type(expr).__name__}")


def _algorithm(expr: ca.SX) -> _Algorithm:
    """Walk the algorithm of ``expr`` (a Function of its free symbols)."""
    with SYMBOLIC_LOCK:
        syms = ca.symvar(expr)
        inp = [ca.vertcat(*syms)] if syms else []
        fn = ca.Function("to_sympy", inp, [expr])
        steps = []
        n_work = 0
        for k in range(fn.n_instructions()):
            op = fn.instruction_id(k)
            if op == ca.OP_OUTPUT:
                slot = fn.instruction_input(k)[0]
                nz = fn.instruction_output(k)[1]
                steps.append((op, (slot,), nz, 0.0))
                continue
            out = fn.instruction_output(k)[0]
            n_work = max(n_work, out + 1)
            if op == ca.OP_CONST:
                steps.append((op, (), out, float(fn.instruction_constant(k))))
            elif op == ca.OP_INPUT:
                steps.append((op, (fn.instruction_input(k)[1],), out, 0.0))
            else:
                steps.append((op, tuple(fn.instruction_input(k)), out, 0.0))
        sp_ = expr.sparsity()
        positions = list(zip(sp_.row(), sp_.get_col()))
    return _Algorithm(list(syms), steps, expr.shape, positions, n_work)


def _run(alg: _Algorithm, leaves: Sequence[Any], backend: Any) -> list[Any]:
    """Run ``alg`` with ``backend.const(c)`` and ``backend.apply(op, args)``; values of the output nonzeros."""
    w: list[Any] = [None] * alg.n_work
    out: list[Any] = [None] * len(alg.positions)
    apply, const = backend.apply, backend.const
    for op, ins, o, c in alg.steps:
        if op == ca.OP_CONST:
            w[o] = const(c)
        elif op == ca.OP_INPUT:
            w[o] = leaves[ins[0]]
        elif op == ca.OP_OUTPUT:
            out[o] = w[ins[0]]
        else:
            w[o] = apply(op, [w[i] for i in ins])
    return out


# ============================================================ recognising doubles
def _short_decimal(c: float) -> Fraction | None:
    text = repr(c)
    mantissa = text.split("e")[0].replace("-", "").replace(".", "").lstrip("0")
    if len(mantissa.rstrip("0")) <= 8:
        return Fraction(text)
    return None


_PI = Fraction("3.14159265358979323846264338327950288419716939937510582097494459230781640628620899863")
"""π to 84 digits (no mpmath context involved: thread-safe)."""


def _within(c: float, q: Fraction, ulps: float) -> bool:
    return abs(Fraction(c) - q) <= ulps * math.ulp(c)


def recognise_constant(c: float) -> tuple[str, Fraction] | None:
    """The simple number a double stands for: ``("q", r)`` for the rational r, ``("pi", r)`` for r·π, or None."""
    if not math.isfinite(c):
        return None
    if c == int(c) and abs(c) < 2**53:
        return ("q", Fraction(int(c)))
    r = Fraction(c).limit_denominator(RECOGNISE_DENOMINATOR)
    if _within(c, r, RECOGNISE_ULPS):
        return ("q", r)
    dec = _short_decimal(c)
    if dec is not None and _within(c, dec, 1):
        return ("q", dec)
    rp = (Fraction(c) / _PI).limit_denominator(RECOGNISE_DENOMINATOR)
    if rp != 0 and _within(c, rp * _PI, RECOGNISE_ULPS):
        return ("pi", rp)
    return None


def _rational(value: Any, what: str) -> Fraction:
    """An exact rational from a number given by the caller (floats by their shortest decimal)."""
    if isinstance(value, bool):
        raise SymbolicError(f"{what} must be a number, got {value!r}")
    if isinstance(value, (int, np.integer)):
        return Fraction(int(value))
    if isinstance(value, Fraction):
        return value
    if isinstance(value, sp.Rational):
        return Fraction(int(value.p), int(value.q))
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise SymbolicError(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise SymbolicError(f"{what} must be finite, got {v}")
    return Fraction(repr(v))


# ================================================================ SymPy backend
def _pw(value: sp.Expr, cond: Any) -> sp.Expr:
    return sp.Piecewise((value, cond), (0, True))


def _fmod(a: sp.Expr, b: sp.Expr) -> sp.Expr:
    q = a / b
    return a - b * sp.sign(q) * sp.floor(sp.Abs(q))


_SYMPY_OPS: dict[int, Callable[..., sp.Expr]] = {
    ca.OP_ADD: lambda a, b: a + b,
    ca.OP_SUB: lambda a, b: a - b,
    ca.OP_MUL: lambda a, b: a * b,
    ca.OP_DIV: lambda a, b: a / b,
    ca.OP_NEG: lambda a: -a,
    ca.OP_SQ: lambda a: a**2,
    ca.OP_TWICE: lambda a: 2 * a,
    ca.OP_INV: lambda a: 1 / a,
    ca.OP_POW: lambda a, b: a**b,
    ca.OP_CONSTPOW: lambda a, b: a**b,
    ca.OP_SQRT: sp.sqrt,
    ca.OP_EXP: sp.exp,
    ca.OP_LOG: sp.log,
    ca.OP_SIN: sp.sin,
    ca.OP_COS: sp.cos,
    ca.OP_TAN: sp.tan,
    ca.OP_ASIN: sp.asin,
    ca.OP_ACOS: sp.acos,
    ca.OP_ATAN: sp.atan,
    ca.OP_ATAN2: sp.atan2,
    ca.OP_SINH: sp.sinh,
    ca.OP_COSH: sp.cosh,
    ca.OP_TANH: sp.tanh,
    ca.OP_ASINH: sp.asinh,
    ca.OP_ACOSH: sp.acosh,
    ca.OP_ATANH: sp.atanh,
    ca.OP_FABS: sp.Abs,
    ca.OP_SIGN: sp.sign,
    ca.OP_FMIN: sp.Min,
    ca.OP_FMAX: sp.Max,
    ca.OP_FLOOR: sp.floor,
    ca.OP_CEIL: sp.ceiling,
    ca.OP_ERF: sp.erf,
    ca.OP_ERFINV: sp.erfinv,
    ca.OP_LOG1P: lambda a: sp.log(1 + a),
    ca.OP_EXPM1: lambda a: sp.exp(a) - 1,
    ca.OP_HYPOT: lambda a, b: sp.sqrt(a**2 + b**2),
    ca.OP_FMOD: _fmod,
    ca.OP_COPYSIGN: lambda a, b: sp.Piecewise((-sp.Abs(a), b < 0), (sp.Abs(a), True)),
    ca.OP_IF_ELSE_ZERO: lambda c, x: _pw(x, sp.Ne(c, 0)),
    ca.OP_LT: lambda a, b: _pw(sp.Integer(1), sp.Lt(a, b)),
    ca.OP_LE: lambda a, b: _pw(sp.Integer(1), sp.Le(a, b)),
    ca.OP_EQ: lambda a, b: _pw(sp.Integer(1), sp.Eq(a, b)),
    ca.OP_NE: lambda a, b: _pw(sp.Integer(1), sp.Ne(a, b)),
    ca.OP_NOT: lambda a: _pw(sp.Integer(1), sp.Eq(a, 0)),
    ca.OP_AND: lambda a, b: _pw(sp.Integer(1), sp.And(sp.Ne(a, 0), sp.Ne(b, 0))),
    ca.OP_OR: lambda a, b: _pw(sp.Integer(1), sp.Or(sp.Ne(a, 0), sp.Ne(b, 0))),
    ca.OP_LIFT: lambda a, b: a,
}

def _add(*args: sp.Expr) -> sp.Expr:
    return sp.Add._from_args(args)


def _mul(*args: sp.Expr) -> sp.Expr:
    return sp.Mul._from_args(args)


def _pow(base: sp.Expr, exp: Any) -> sp.Expr:
    obj = sp.Expr.__new__(sp.Pow, base, sp.sympify(exp))
    obj.is_commutative = True
    return obj


def _raw(cls: type) -> Callable[..., sp.Expr]:
    return lambda *args: sp.Expr.__new__(cls, *args)


_MINUS_ONE = sp.Integer(-1)

# structure-preserving constructors: no canonicalisation and no cache (SymPy's cache compares keys with a
# tree-recursive __eq__, exponential on a large shared graph)
_SYMPY_UNEVALUATED: dict[int, Callable[..., sp.Expr]] = {
    ca.OP_ADD: lambda a, b: _add(a, b),
    ca.OP_SUB: lambda a, b: _add(a, _mul(_MINUS_ONE, b)),
    ca.OP_MUL: lambda a, b: _mul(a, b),
    ca.OP_DIV: lambda a, b: _mul(a, _pow(b, _MINUS_ONE)),
    ca.OP_NEG: lambda a: _mul(_MINUS_ONE, a),
    ca.OP_SQ: lambda a: _pow(a, 2),
    ca.OP_TWICE: lambda a: _mul(sp.Integer(2), a),
    ca.OP_INV: lambda a: _pow(a, _MINUS_ONE),
    ca.OP_POW: lambda a, b: _pow(a, b),
    ca.OP_CONSTPOW: lambda a, b: _pow(a, b),
    ca.OP_SQRT: lambda a: _pow(a, sp.Rational(1, 2)),
    **{op: _raw(fn) for op, fn in (
        (ca.OP_EXP, sp.exp), (ca.OP_LOG, sp.log), (ca.OP_SIN, sp.sin), (ca.OP_COS, sp.cos), (ca.OP_TAN, sp.tan),
        (ca.OP_ASIN, sp.asin), (ca.OP_ACOS, sp.acos), (ca.OP_ATAN, sp.atan), (ca.OP_SINH, sp.sinh),
        (ca.OP_COSH, sp.cosh), (ca.OP_TANH, sp.tanh), (ca.OP_ASINH, sp.asinh), (ca.OP_ACOSH, sp.acosh),
        (ca.OP_ATANH, sp.atanh), (ca.OP_ATAN2, sp.atan2), (ca.OP_FABS, sp.Abs), (ca.OP_SIGN, sp.sign),
        (ca.OP_ERF, sp.erf))},
}


class _SympyBackend:
    def __init__(self, constants: str, evaluate: bool) -> None:
        if constants not in ("auto", "float", "exact"):
            raise SymbolicError(f"`constants` must be 'auto', 'float' or 'exact', got {constants!r}")
        self.constants = constants
        self.evaluate = evaluate

    def const(self, c: float) -> sp.Expr:
        if not math.isfinite(c):
            return {math.inf: sp.oo, -math.inf: -sp.oo}.get(c, sp.nan)
        if self.constants == "exact":
            return sp.Rational(Fraction(c).numerator, Fraction(c).denominator)
        if self.constants == "float":
            return sp.Float(c, 17)
        rec = recognise_constant(c)
        if rec is None:
            return sp.Float(c, 17)
        kind, q = rec
        r = sp.Rational(q.numerator, q.denominator)
        return r if kind == "q" else r * sp.pi

    def apply(self, op: int, args: list[sp.Expr]) -> sp.Expr:
        table = _SYMPY_UNEVALUATED if not self.evaluate and op in _SYMPY_UNEVALUATED else _SYMPY_OPS
        fn = table.get(op)
        if fn is None:
            raise UnsupportedOperationError(
                f"CasADi operation {_op_name(op)!r} has no SymPy translation; rewrite the expression without it"
            )
        return fn(*args)


def _symbol_lookup(syms: list[ca.SX], symbols: Mapping[Any, Any] | None) -> list[sp.Expr]:
    by_hash: dict[int, Any] = {}
    by_name: dict[str, Any] = {}
    if symbols is not None:
        if not isinstance(symbols, Mapping):
            raise SymbolicError("`symbols` must be a mapping from SX symbols or their names to SymPy expressions")
        for key, value in symbols.items():
            target = value if isinstance(value, sp.Basic) else sp.sympify(value)
            if isinstance(key, ca.SX):
                if not key.is_symbolic() or key.numel() != 1:
                    raise SymbolicError(f"`symbols` key {key} must be a scalar SX symbol")
                by_hash[key.element_hash()] = target
            elif isinstance(key, str):
                by_name[key] = target
            else:
                raise SymbolicError(f"`symbols` keys must be SX symbols or names, got {type(key).__name__}")
    out = []
    for s in syms:
        h, nm = s.element_hash(), s.name()
        if h in by_hash:
            out.append(by_hash[h])
        elif nm in by_name:
            out.append(by_name[nm])
        else:
            out.append(sp.Symbol(nm, real=True))
    return out


def _assemble(alg: _Algorithm, values: list[Any], zero: Any) -> sp.Matrix:
    rows, cols = alg.shape
    mat = [[zero] * cols for _ in range(rows)]
    for (r, c), v in zip(alg.positions, values):
        mat[r][c] = v
    return sp.Matrix(mat)


def to_sympy(
    expr: Any,
    symbols: Mapping[Any, Any] | None = None,
    *,
    constants: str = "auto",
    evaluate: bool = True,
) -> sp.Expr | sp.Matrix:
    """Translate a CasADi SX expression into SymPy.

    The algorithm of ``expr`` is walked instruction by instruction (one SymPy
    operation per CasADi operation), so shared sub-expressions are built once.

    Parameters
    ----------
    expr : casadi.SX (or DM, number)
        A scalar or a matrix.
    symbols : mapping, optional
        SymPy expressions for the free SX symbols, keyed by the SX symbol or
        by its name. Symbols not given become ``sympy.Symbol(name, real=True)``.
    constants : {'auto', 'float', 'exact'}, default 'auto'
        How numbers are translated: ``'auto'`` reads doubles of simple numbers
        exactly (``0.5`` → 1/2, ``12.566370614359172`` → 4π, see the module
        notes) and keeps the others as Floats; ``'float'`` keeps every number
        a Float; ``'exact'`` takes the exact binary value as a Rational.
    evaluate : bool, default True
        Let SymPy evaluate (flatten, collect) while building. ``False`` keeps
        the structure of the CasADi graph — much faster for large graphs that
        are then only evaluated numerically (e.g. with ``sympy.lambdify``).

    Returns
    -------
    sympy.Expr or sympy.Matrix
        An expression for a 1×1 input, a Matrix of the same shape otherwise.

    Raises
    ------
    UnsupportedOperationError
        If the expression contains an operation without a SymPy counterpart
        (the message names it).
    """
    sx = _as_sx(expr)
    alg = _algorithm(sx)
    leaves = _symbol_lookup(alg.inputs, symbols)
    values = _run(alg, leaves, _SympyBackend(constants, evaluate))
    mat = _assemble(alg, values, sp.Integer(0))
    return mat[0, 0] if mat.shape == (1, 1) else mat


# ================================================================ systems in SymPy
@dataclass(frozen=True)
class SympySystem:
    """A :class:`~liecontrol.DriftlessSystem` in SymPy (from :func:`system_to_sympy`).

    Attributes
    ----------
    name : str
    state : tuple of sympy.Symbol
        One real symbol per state variable, named after ``state_names``.
    params : tuple of sympy.Symbol
        One real symbol per parameter.
    fields : dict of str to sympy.Matrix
        The control fields, columns ``(n, 1)``.
    param_defaults : dict of sympy.Symbol to sympy.Rational
        Defaults, read as exact rationals (shortest decimal of the float).
    """

    name: str
    state: tuple[sp.Symbol, ...]
    params: tuple[sp.Symbol, ...]
    fields: dict[str, sp.Matrix]
    param_defaults: dict[sp.Symbol, sp.Rational]

    @property
    def symbols(self) -> dict[str, sp.Symbol]:
        """Every symbol by name."""
        return {s.name: s for s in (*self.state, *self.params)}

    def bracket(self, word: Any) -> sp.Matrix:
        """A bracket computed in SymPy by Jacobians (``[a, b] = Db·a − Da·b``), independently of CasADi."""
        from ._words import parse_word

        tree = parse_word(word, tuple(self.fields))
        x = sp.Matrix(self.state)

        def rec(t: Any) -> sp.Matrix:
            if isinstance(t, str):
                return self.fields[t]
            a, b = rec(t[0]), rec(t[1])
            return b.jacobian(x) * a - a.jacobian(x) * b

        return rec(tree)


def _system_symbol_map(system: DriftlessSystem) -> tuple[dict[int, sp.Symbol], list[sp.Symbol], list[sp.Symbol]]:
    if not isinstance(system, DriftlessSystem):
        raise SymbolicError(f"`system` must be a DriftlessSystem, got {type(system).__name__}")
    clash = sorted(set(system.state_names) & set(system.param_names))
    if clash:
        raise SymbolicError(
            f"`system`: name(s) {', '.join(clash)} are both a state variable and a parameter; "
            "SymPy symbols are identified by name, rename one of them"
        )
    state = [sp.Symbol(nm, real=True) for nm in system.state_names]
    params = [sp.Symbol(nm, real=True) for nm in system.param_names]
    by_hash = {system.state[i].element_hash(): s for i, s in enumerate(state)}
    by_hash.update({system.params[i].element_hash(): s for i, s in enumerate(params)})
    return by_hash, state, params


def _translate_system_expr(system: DriftlessSystem, expr: ca.SX, **kwargs: Any) -> sp.Matrix:
    by_hash, _, _ = _system_symbol_map(system)
    alg = _algorithm(expr)
    leaves = []
    for s in alg.inputs:
        h = s.element_hash()
        if h not in by_hash:
            raise SymbolicError(f"the expression depends on symbol {s.name()!r}, which is neither state nor parameter")
        leaves.append(by_hash[h])
    values = _run(alg, leaves, _SympyBackend(kwargs.get("constants", "auto"), kwargs.get("evaluate", True)))
    return _assemble(alg, values, sp.Integer(0))


def system_to_sympy(system: DriftlessSystem, *, constants: str = "auto", evaluate: bool = True) -> SympySystem:
    """The state, parameters and fields of ``system`` as SymPy objects.

    Parameters
    ----------
    system : DriftlessSystem
    constants : {'auto', 'float', 'exact'}
        See :func:`to_sympy`.
    evaluate : bool, default True
        See :func:`to_sympy` (``False`` for large fields evaluated numerically).

    Returns
    -------
    SympySystem
    """
    _, state, params = _system_symbol_map(system)
    fields = {
        nm: _translate_system_expr(system, expr, constants=constants, evaluate=evaluate)
        for nm, expr in system.fields.items()
    }
    defaults = {
        s: sp.Rational(*(_rational(system.param_defaults[s.name], s.name).as_integer_ratio())) for s in params
    }
    return SympySystem(system.name, tuple(state), tuple(params), fields, defaults)


def bracket_sympy(system: DriftlessSystem, word: Any, *, constants: str = "auto", evaluate: bool = True) -> sp.Matrix:
    """The bracket ``word`` of ``system`` (computed by CasADi's AD) translated into a SymPy column.

    Symbols are those of :func:`system_to_sympy` (named after the state
    variables and parameters, real).
    """
    if not isinstance(system, DriftlessSystem):
        raise SymbolicError(f"`system` must be a DriftlessSystem, got {type(system).__name__}")
    return _translate_system_expr(system, system.bracket(word), constants=constants, evaluate=evaluate)


# ======================================================== exact rational evaluation
_SP_FUNCS: dict[str, Callable[..., sp.Expr]] = {
    "exp": sp.exp,
    "log": sp.log,
    "sin": sp.sin,
    "cos": sp.cos,
    "tan": sp.tan,
    "asin": sp.asin,
    "acos": sp.acos,
    "atan": sp.atan,
    "sinh": sp.sinh,
    "cosh": sp.cosh,
    "tanh": sp.tanh,
    "asinh": sp.asinh,
    "acosh": sp.acosh,
    "atanh": sp.atanh,
    "erf": sp.erf,
    "erfinv": sp.erfinv,
    "sqrt": sp.sqrt,
    "abs": sp.Abs,
    "sign": sp.sign,
    "floor": sp.floor,
    "ceil": sp.ceiling,
    "atan2": sp.atan2,
    "min": sp.Min,
    "max": sp.Max,
    "pow": lambda a, b: a**b,
    "log1p": lambda a: sp.log(1 + a),
    "expm1": lambda a: sp.exp(a) - 1,
    "fmod": _fmod,
    "copysign": lambda a, b: sp.Piecewise((-sp.Abs(a), b < 0), (sp.Abs(a), True)),
    "if_else_zero": lambda c, x: _pw(x, sp.Ne(c, 0)),
    "lt": lambda a, b: _pw(sp.Integer(1), sp.Lt(a, b)),
    "le": lambda a, b: _pw(sp.Integer(1), sp.Le(a, b)),
    "eq": lambda a, b: _pw(sp.Integer(1), sp.Eq(a, b)),
    "ne": lambda a, b: _pw(sp.Integer(1), sp.Ne(a, b)),
    "not": lambda a: _pw(sp.Integer(1), sp.Eq(a, 0)),
    "and": lambda a, b: _pw(sp.Integer(1), sp.And(sp.Ne(a, 0), sp.Ne(b, 0))),
    "or": lambda a, b: _pw(sp.Integer(1), sp.Or(sp.Ne(a, 0), sp.Ne(b, 0))),
}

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


def _q(f: Fraction) -> Any:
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


class _Exact:
    """Exact evaluation in ``QQ(generators)``: the backend's values are ``(value, inexact)`` pairs.

    A value is a ground rational (``QQ``) or an :class:`_RF` of the current
    polynomial ring; the ring grows when a new atom appears and older values
    are carried over lazily (:meth:`lift`).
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
            return (_q(Fraction(c)), True)
        kind, q = rec
        return (_q(q), False) if kind == "q" else (self.mul(self.pi_value(), _q(q)), False)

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
            return _q(r)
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
            f"CasADi operation {_op_name(op)!r} has no exact counterpart; rewrite the expression without it"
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
            res = _SP_FUNCS[name](*[sp.Rational(int(a.numerator), int(a.denominator)) for a in args])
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
        self.atom_expr[sym] = _SP_FUNCS[name](*[self.to_expr(a) for a in args])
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
        e = sp.sympify(e)
        if e.is_Rational:
            return QQ(int(e.p), int(e.q))
        if e.is_Float:
            return _q(Fraction(repr(float(e))))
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
            name = _FUNC_NAMES.get(type(e))
            if name is None:
                raise SymbolicError(f"function {type(e).__name__} is not supported in an exact expression ({e})")
            args = [self.from_expr(a, resolve) for a in e.args]
            return self.func(name, args)
        raise SymbolicError(f"cannot read {e} as an exact expression")


_FUNC_NAMES = {
    sp.exp: "exp",
    sp.log: "log",
    sp.sin: "sin",
    sp.cos: "cos",
    sp.tan: "tan",
    sp.asin: "asin",
    sp.acos: "acos",
    sp.atan: "atan",
    sp.sinh: "sinh",
    sp.cosh: "cosh",
    sp.tanh: "tanh",
    sp.asinh: "asinh",
    sp.acosh: "acosh",
    sp.atanh: "atanh",
    sp.erf: "erf",
    sp.Abs: "abs",
    sp.sign: "sign",
    sp.floor: "floor",
    sp.ceiling: "ceil",
    sp.atan2: "atan2",
    sp.Min: "min",
    sp.Max: "max",
}


def exact_values(alg: _Algorithm, leaves: Sequence[Any], evaluator: _Exact) -> list[Any]:
    """Run ``alg`` exactly; the values (not the inexact flags) of the output nonzeros."""
    return [v for v, _ in _run(alg, [(evaluator.lift(x), False) for x in leaves], evaluator)]


def rational_values(expr: ca.SX, leaves_by_hash: Mapping[int, Fraction]) -> list[list[Fraction]] | None:
    """``expr`` evaluated in exact rational arithmetic, or None when a value is not rational.

    ``leaves_by_hash`` gives a rational for every free symbol (by element
    hash). Constants must be doubles of simple rationals (see the module
    notes); a transcendental value, π or an unrecognised constant gives None.
    """
    alg = _algorithm(expr)
    ev = _Exact(atoms=False, snap=False)
    try:
        leaves = [_q(leaves_by_hash[s.element_hash()]) for s in alg.inputs]
        vals = exact_values(alg, leaves, ev)
    except _NotRational:
        return None
    rows, cols = alg.shape
    mat = [[Fraction(0)] * cols for _ in range(rows)]
    for (r, c), v in zip(alg.positions, vals):
        mat[r][c] = _qf(v)
    return mat


# ================================================================== closed forms
@dataclass
class ClosedForm:
    """A bracket (or expression) of a system at a configuration, in closed form.

    Attributes
    ----------
    expr : sympy.Matrix
        The value, shape ``(n, K)`` for ``K`` words (a column for one word),
        entries rational functions of :attr:`symbols` (factored numerator and
        denominator when ``simplify=True``).
    det : sympy.Expr or None
        Its determinant, when asked for (``det=True``).
    symbols : dict of str to sympy.Symbol
        The symbols the result is a function of, by name: kept state
        variables and parameters, the named sub-expressions of ``keep``, the
        new symbols of expressions given in ``at``/``params``.
    definitions : dict of sympy.Symbol to sympy.Expr
        What each named sub-expression stands for (e.g. ``ell -> log(200*y)``
        once ``r`` took its default 1/100).
    substitutions : dict of str to sympy.Expr
        The value used for every state variable and parameter not kept.
    seconds : float
        Time taken by the exact evaluation and simplification.
    exact : bool
        False when some coefficients stayed floating-point (constants that
        were not recognised and did not snap, see the module notes).
    verified : float or None
        Largest relative deviation from the CasADi evaluation at random
        points (None when no point could be checked).
    words : tuple of str
        The words (empty for an expression).
    timings : dict of str to float
        Seconds spent in each stage (setup, evaluate, det, simplify, verify).
    """

    expr: sp.Matrix
    det: sp.Expr | None
    symbols: dict[str, sp.Symbol]
    definitions: dict[sp.Symbol, sp.Expr]
    substitutions: dict[str, sp.Expr]
    seconds: float
    exact: bool
    verified: float | None
    words: tuple[str, ...] = ()
    timings: dict[str, float] = field(default_factory=dict)

    def latex(self, which: str = "expr") -> str:
        """LaTeX of :attr:`expr` (``which='expr'``) or of :attr:`det` (``which='det'``)."""
        if which not in ("expr", "det"):
            raise SymbolicError(f"`which` must be 'expr' or 'det', got {which!r}")
        if which == "det":
            if self.det is None:
                raise SymbolicError("no determinant was computed; call closed_form(..., det=True)")
            return sp.latex(self.det)
        return sp.latex(self.expr)

    def column(self, k: int = 0) -> sp.Matrix:
        """Column ``k`` (the closed form of the ``k``-th word)."""
        return self.expr[:, k]

    def numeric(self, values: Mapping[str, float] | None = None, which: str = "expr") -> np.ndarray:
        """Evaluate at numbers for the base symbols (definitions substituted), as floats.

        ``values`` names every symbol that remains once the definitions are
        substituted (e.g. ``y``, ``L``, ``lam``).
        """
        target = self.det if which == "det" else self.expr
        if target is None:
            raise SymbolicError("no determinant was computed; call closed_form(..., det=True)")
        target = target.xreplace(self.definitions) if self.definitions else target
        values = dict(values or {})
        free = {s.name: s for s in target.free_symbols}
        missing = sorted(set(free) - set(values))
        if missing:
            raise SymbolicError(f"`values` lacks a number for {', '.join(missing)}")
        num = target.xreplace({free[k]: sp.Float(v, 30) for k, v in values.items() if k in free}).evalf(30)
        if isinstance(num, sp.MatrixBase):
            return np.array(num.tolist(), dtype=float)
        return np.asarray(float(num))

    def __str__(self) -> str:
        lines = [f"closed form of {', '.join(self.words) or 'an expression'} ({self.seconds:.2f} s, "
                 f"{'exact' if self.exact else 'NOT exact'})"]
        for sym, expr in self.definitions.items():
            lines.append(f"  {sym} = {expr}")
        lines.append(str(self.expr))
        if self.det is not None:
            lines.append(f"det = {self.det}")
        return "\n".join(lines)


def _parse(value: Any, what: str, names: Mapping[str, sp.Symbol]) -> sp.Expr:
    if isinstance(value, sp.Basic):
        expr = value
    elif isinstance(value, str):
        try:
            expr = sp.parse_expr(value, local_dict=dict(names))
        except Exception as exc:  # noqa: BLE001 - any parse failure is bad input
            raise SymbolicError(f"{what}: cannot parse {value!r} as a SymPy expression ({exc})") from None
    else:
        return sp.Rational(*_rational(value, what).as_integer_ratio())
    # every free symbol as a real symbol of the same name
    repl = {s: names.get(s.name, sp.Symbol(s.name, real=True)) for s in expr.free_symbols if isinstance(s, sp.Symbol)}
    return expr.xreplace(repl)


def _normalise_keep(keep: Any) -> list[tuple[str, Any]]:
    if keep is None:
        return []
    if isinstance(keep, str):
        return [(keep, None)]
    if isinstance(keep, Mapping):
        return list(keep.items())
    out: list[tuple[str, Any]] = []
    try:
        items = list(keep)
    except TypeError:
        raise SymbolicError(f"`keep` must be names, a mapping name -> expression, or both, got {keep!r}") from None
    for item in items:
        if isinstance(item, str):
            out.append((item, None))
        elif isinstance(item, Mapping):
            out.extend(item.items())
        elif isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str):
            out.append(item)
        else:
            raise SymbolicError(f"`keep`: {item!r} is neither a name nor a pair (name, expression)")
    return out


def _expression_and_words(system: DriftlessSystem, word: Any) -> tuple[ca.SX, tuple[str, ...]]:
    if isinstance(word, ca.SX):
        allowed = {system.state[i].element_hash() for i in range(system.dimension)}
        allowed |= {system.params[i].element_hash() for i in range(system.params.numel())}
        extra = sorted({s.name() for s in ca.symvar(word) if s.element_hash() not in allowed})
        if extra:
            raise SymbolicError(
                f"`word`: the expression depends on symbol(s) {', '.join(extra)} that are neither the state nor "
                "the parameters of the system"
            )
        return word, ()
    words, _ = system.canonical_words(word)
    with SYMBOLIC_LOCK:
        expr = ca.horzcat(*[system.bracket(w) for w in words])
    return expr, words


@dataclass
class _Setup:
    """The configuration of a closed form, resolved."""

    given: dict[str, sp.Expr]  # state/param name -> value expression
    kept: dict[str, sp.Symbol]  # state/param names kept symbolic
    atoms: list[tuple[sp.Symbol, sp.Expr]]  # named sub-expressions
    names: dict[str, sp.Symbol]  # every symbol by name


def _setup(system: DriftlessSystem, at: Any, params: Any, keep: Any, used: set[str]) -> _Setup:
    state_names, param_names = system.state_names, system.param_names
    known = set(state_names) | set(param_names)
    names: dict[str, sp.Symbol] = {nm: sp.Symbol(nm, real=True) for nm in (*state_names, *param_names)}
    given: dict[str, sp.Expr] = {}
    for what, mapping, allowed in (("`at`", at, known), ("`params`", params, set(param_names))):
        if mapping is None:
            continue
        if not isinstance(mapping, Mapping):
            raise SymbolicError(f"{what} must be a mapping name -> value, got {type(mapping).__name__}")
        for key, value in mapping.items():
            if key not in allowed:
                kind = "state variable or parameter" if what == "`at`" else "parameter"
                raise SymbolicError(
                    f"{what} names unknown {kind} {key!r}; the state variables are {', '.join(state_names)} and "
                    f"the parameters {', '.join(param_names) or '(none)'}"
                )
            if key in given:
                raise SymbolicError(f"{what}: {key!r} is given twice (in `at` and `params`)")
            given[key] = _parse(value, f"{what}[{key!r}]", names)
    kept: dict[str, sp.Symbol] = {}
    atoms: list[tuple[sp.Symbol, sp.Expr]] = []
    for name, value in _normalise_keep(keep):
        if not isinstance(name, str) or not name.isidentifier():
            raise SymbolicError(f"`keep`: {name!r} is not a valid name")
        if value is None:
            if name not in known:
                raise SymbolicError(
                    f"`keep` names unknown state variable or parameter {name!r}; give a named sub-expression as "
                    f"{{{name!r}: 'expression'}}, or one of: {', '.join((*state_names, *param_names))}"
                )
            if name in given:
                raise SymbolicError(f"`keep`: {name!r} is both kept and given a value in `at`/`params`")
            kept[name] = names[name]
            continue
        if name in known:
            raise SymbolicError(f"`keep`: the named sub-expression {name!r} clashes with a state variable or parameter")
        sym = sp.Symbol(name, real=True)
        names[name] = sym
        atoms.append((sym, _parse(value, f"`keep`[{name!r}]", names)))
    # state variables mentioned by keep expressions or values are kept
    mentioned = set()
    for _, e in atoms:
        mentioned |= {s.name for s in e.free_symbols}
    for e in given.values():
        mentioned |= {s.name for s in e.free_symbols}
    for nm in state_names:
        if nm in mentioned and nm not in given:
            kept.setdefault(nm, names[nm])
    missing = [nm for nm in state_names if nm in used and nm not in given and nm not in kept]
    if missing:
        raise SymbolicError(
            f"state variable(s) {', '.join(missing)} are neither given in `at` nor kept in `keep`; "
            f"e.g. at={{{missing[0]!r}: 0}} or keep=[{missing[0]!r}]"
        )
    return _Setup(given, kept, atoms, names)


def _closed_form_work(system: DriftlessSystem, word: Any, at: Any, params: Any, keep: Any, simplify: bool,
                      det: bool, verify: bool, deadline: float | None) -> ClosedForm:
    t0 = time.perf_counter()
    timings: dict[str, float] = {}
    expr, words = _expression_and_words(system, word)
    sym_of = {system.state[i].element_hash(): nm for i, nm in enumerate(system.state_names)}
    sym_of.update({system.params[i].element_hash(): nm for i, nm in enumerate(system.param_names)})
    used = {sym_of[s.element_hash()] for s in ca.symvar(expr)}
    setup = _setup(system, at, params, keep, used)

    # prune in CasADi: state variables and parameters given exactly 0 (0 is exact in double arithmetic)
    zero = [i for i, nm in enumerate(system.state_names) if nm in setup.given and setup.given[nm] == 0]
    zero_p = [i for i, nm in enumerate(system.param_names) if nm in setup.given and setup.given[nm] == 0]
    with SYMBOLIC_LOCK:
        if zero or zero_p:
            old = ca.vertcat(*[system.state[i] for i in zero], *[system.params[i] for i in zero_p])
            expr = ca.substitute(expr, old, ca.SX.zeros(old.numel()))
        alg = _algorithm(expr)

    ev = _Exact(atoms=True, snap=True, deadline=deadline)
    values: dict[str, Any] = {}
    resolving: set[str] = set()
    defaults = system.param_defaults

    def resolve(sym: sp.Symbol) -> Any:
        nm = sym.name
        if nm in values:
            return values[nm]
        if nm in setup.kept or nm not in setup.names or nm not in (*system.state_names, *system.param_names):
            val = ev.gen(setup.names.get(nm, sym))
        elif nm in setup.given:
            if nm in resolving:
                raise SymbolicError(f"`at`/`params`: the value of {nm!r} refers to itself")
            resolving.add(nm)
            val = ev.from_expr(setup.given[nm], resolve)
            resolving.discard(nm)
        elif nm in defaults:
            val = _q(_rational(defaults[nm], f"default of parameter {nm!r}"))
        else:  # a state variable not in the expression
            val = ev.gen(setup.names[nm])
        values[nm] = val
        return val

    for sym, e in setup.atoms:
        e_sub = e
        head = _FUNC_NAMES.get(type(e_sub)) if isinstance(e_sub, sp.Function) else None
        if head is None and e_sub.is_Pow and e_sub.exp == sp.Rational(1, 2):
            head, args = "pow", [ev.from_expr(e_sub.base, resolve), QQ(1, 2)]
        elif head is not None:
            args = [ev.from_expr(a, resolve) for a in e_sub.args]
        else:
            raise SymbolicError(
                f"`keep`[{sym.name!r}] = {e}: a named sub-expression must be a function application such as "
                "'log(2*y/r)', 'sin(theta)' or 'sqrt(...)'; keep plain symbols by name"
            )
        args = [ev.lift(a) for a in args]
        ev.define(sym, head, args, _SP_FUNCS[head](*[ev.to_expr(a) for a in args]))

    leaves = [resolve(setup.names[sym_of[s.element_hash()]]) for s in alg.inputs]
    timings["setup"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    raw = _run(alg, [(ev.lift(x), False) for x in leaves], ev)
    timings["evaluate"] = time.perf_counter() - t1
    rows, cols = alg.shape
    cells: list[list[tuple[Any, bool]]] = [[(QQ(0), False)] * cols for _ in range(rows)]
    for (r, c), v in zip(alg.positions, raw):
        cells[r][c] = v
    exact = not any(flag for row in cells for _, flag in row)

    det_value = None
    t2 = time.perf_counter()
    if det:
        if rows != cols:
            raise SymbolicError(f"`det=True` needs a square matrix; the result has shape ({rows}, {cols})")
        det_value = _det([[ev.lift(v) for v, _ in row] for row in cells], ev)
    timings["det"] = time.perf_counter() - t2

    t3 = time.perf_counter()
    factor = bool(simplify)
    mat = sp.Matrix([[_to_output(ev, v, flag, factor) for v, flag in row] for row in cells])
    det_expr = None if det_value is None else _to_output(ev, det_value, not exact, factor)
    timings["simplify"] = time.perf_counter() - t3

    kept_symbols = {**{nm: setup.names[nm] for nm in setup.kept}}
    free = set(mat.free_symbols) | (det_expr.free_symbols if det_expr is not None else set())
    for sym, _ in setup.atoms:
        kept_symbols[sym.name] = sym
    for e in setup.given.values():
        for s in e.free_symbols:
            kept_symbols.setdefault(s.name, s)
    for s in free:
        kept_symbols.setdefault(s.name, s)
    substitutions = dict(setup.given)
    for nm in system.param_names:
        if nm not in setup.given and nm not in setup.kept:
            substitutions[nm] = sp.Rational(*_rational(defaults[nm], nm).as_integer_ratio())
    seconds = time.perf_counter() - t0
    form = ClosedForm(mat, det_expr, kept_symbols, dict(ev.definitions), substitutions, seconds, exact, None,
                      words, timings)
    if verify:
        t4 = time.perf_counter()
        form.verified = _verify(system, expr, form, setup)
        timings["verify"] = time.perf_counter() - t4
        if form.verified is not None and form.verified > VERIFY_TOLERANCE:
            raise SymbolicError(
                f"the closed form failed its numeric check: it deviates from the CasADi evaluation by "
                f"{form.verified:.3g} (relative) at random points; this is a bug or a constant misread "
                "(see the notes of liecontrol._symbolic on floating-point constants); pass verify=False to get it anyway"
            )
    return form


def _to_output(ev: _Exact, v: Any, inexact: bool, factor: bool) -> sp.Expr:
    out = ev.to_expr(v, factor=factor and not inexact)
    if inexact:
        return out.xreplace({r: sp.Float(r, 17) for r in out.atoms(sp.Rational) if r.q > SNAP_DENOMINATOR})
    return _reduce_trig(out) if factor else out


def _reduce_trig(expr: sp.Expr) -> sp.Expr:
    """Use ``cos(u)² = 1 − sin(u)²`` in each factor of a product where it shortens the factor."""
    trig = expr.atoms(sp.sin, sp.cos)
    args = {t.args[0] for t in trig if isinstance(t, sp.sin)} & {t.args[0] for t in trig if isinstance(t, sp.cos)}
    if not args:
        return expr

    def lower(e: sp.Expr) -> sp.Expr:
        if not e.atoms(sp.cos) or not e.is_Add:
            return e
        new = e
        for u in args:
            c = sp.cos(u)
            new = new.replace(
                lambda t, c=c: t.is_Pow and t.base == c and t.exp.is_Integer and t.exp >= 2,
                lambda t, u=u, c=c: (1 - sp.sin(u) ** 2) ** (int(t.exp) // 2) * c ** (int(t.exp) % 2),
            )
        new = sp.factor(sp.expand(new))
        return new if sp.count_ops(new) < sp.count_ops(e) else e

    factors = sp.Mul.make_args(expr)
    return sp.Mul(*[lower(f.base) ** f.exp if f.is_Pow else lower(f) for f in factors])


def _det(mat: list[list[Any]], ev: _Exact) -> Any:
    """Determinant by Gaussian elimination in the field (exact)."""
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


def _verify(system: DriftlessSystem, expr: ca.SX, form: ClosedForm, setup: _Setup) -> float | None:
    """Largest relative deviation of the closed form from CasADi at a few random points near the defaults."""
    rng = np.random.default_rng(12345)
    target = form.expr.xreplace(form.definitions) if form.definitions else form.expr
    base = {s for s in target.free_symbols}
    for e in setup.given.values():
        base |= e.free_symbols
    base_names = sorted({s.name for s in base})
    state_names, param_names = system.state_names, system.param_names
    defaults = dict(system.param_defaults)
    point0 = dict(zip(state_names, system.default_point))
    worst = None
    fn = ca.Function("verify", [system.state, system.params], [expr])
    checked = 0
    for _ in range(12):
        if checked >= 3:
            break
        vals = {}
        for nm in base_names:
            ref = point0.get(nm, defaults.get(nm, 1.0))
            ref = ref if ref != 0 else 0.3
            vals[nm] = ref * (1 + 0.2 * rng.uniform(-1, 1))
        subs = {sp.Symbol(nm, real=True): sp.Float(v, 30) for nm, v in vals.items()}
        try:
            def value(nm: str, fallback: Mapping[str, float]) -> float:
                if nm in setup.given:
                    return float(setup.given[nm].xreplace(subs).evalf(30))
                return vals[nm] if nm in vals else fallback[nm]

            x = [value(nm, point0) for nm in state_names]
            p = [value(nm, defaults) for nm in param_names]
            system.check_validity(np.array(x), dict(zip(param_names, p)))
            ref_val = np.asarray(fn(x, p), dtype=float)
            got = np.array(target.xreplace(subs).evalf(30).tolist(), dtype=float)
        except (InvalidInputError, TypeError, ValueError, ZeroDivisionError):
            continue
        if not (np.all(np.isfinite(ref_val)) and np.all(np.isfinite(got))):
            continue
        scale = max(float(np.max(np.abs(ref_val))), 1e-300)
        dev = float(np.max(np.abs(got - ref_val))) / scale
        worst = dev if worst is None else max(worst, dev)
        checked += 1
    return worst


def _in_child(conn: Any, func: Callable[..., Any], args: tuple[Any, ...]) -> None:
    try:
        result = ("ok", func(*args))
    except BaseException as exc:  # noqa: BLE001 - every failure goes back to the parent
        result = ("error", exc)
    try:
        conn.send(result)
    except Exception as exc:  # noqa: BLE001 - e.g. an unpicklable exception
        conn.send(("error", SymbolicError(f"the closed-form worker failed: {exc}")))
    finally:
        conn.close()


def _run_limited(func: Callable[..., Any], args: tuple[Any, ...], timeout: float | None, what: str) -> Any:
    """``func(*args)`` in a forked child process killed after ``timeout`` seconds (in-process without fork)."""
    if timeout is None:
        return func(*args, None)
    deadline = time.monotonic() + timeout
    if "fork" not in multiprocessing.get_all_start_methods() or os.environ.get("LIECONTROL_NO_FORK"):
        try:
            return func(*args, deadline)
        except SimplificationTimeout:
            raise SimplificationTimeout(f"could not simplify {what} within {timeout:g} s; raise `timeout`") from None
    ctx = multiprocessing.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_in_child, args=(child, func, (*args, deadline)), daemon=True)
    proc.start()
    child.close()
    try:
        if not parent.poll(timeout + 0.5):
            raise SimplificationTimeout(
                f"could not simplify {what} within {timeout:g} s; raise `timeout` (or pass timeout=None to wait)"
            )
        try:
            status, payload = parent.recv()
        except EOFError:
            raise SymbolicError(f"the worker computing {what} died (exit code {proc.exitcode})") from None
    finally:
        parent.close()
        if proc.is_alive():
            proc.terminate()
            proc.join(2)
            if proc.is_alive():
                proc.kill()
        proc.join()
    if status == "error":
        if isinstance(payload, SimplificationTimeout):
            raise SimplificationTimeout(f"could not simplify {what} within {timeout:g} s; raise `timeout`")
        raise payload
    return payload


def closed_form(
    system: DriftlessSystem,
    word: Any,
    *,
    at: Mapping[str, Any] | None = None,
    params: Mapping[str, Any] | None = None,
    keep: Any = (),
    simplify: bool = True,
    det: bool = False,
    verify: bool = True,
    timeout: float | None = DEFAULT_TIMEOUT,
) -> ClosedForm:
    """A bracket of ``system`` at a configuration, as an exact closed form in the kept symbols.

    Parameters
    ----------
    system : DriftlessSystem
    word : str, tuple, list of words, or casadi.SX
        One word (a column), a list of ``K`` words (an ``(n, K)`` matrix), or
        any SX expression in the system's state and parameter symbols (e.g.
        a resistance matrix).
    at : mapping of str to number or expression, optional
        Values of state variables (and parameters): numbers are read exactly
        (floats by their shortest decimal, ``0.1`` → 1/10); strings or SymPy
        expressions may use new symbols, which are then kept, e.g.
        ``{"theta": 0, "alpha_m": 0, "alpha_p": 0}``.
    params : mapping of str to number or expression, optional
        Values of parameters, e.g. the paper's parametrisation
        ``{"L_m": "L", "L_0": "lam*L", "L_p": "L"}`` in new symbols ``L``,
        ``lam``. Parameters neither given nor kept take their defaults (as
        exact rationals: ``0.01`` → 1/100).
    keep : names and/or mapping of name to expression
        State variables and parameters kept symbolic (``("y", "mu")``), and
        named sub-expressions introduced by substitution
        (``{"ell": "log(2*y/r)"}``): a function application of the state and
        parameters whose every occurrence (after the substitutions) becomes
        the new symbol. State variables a sub-expression mentions are kept;
        parameters it mentions take their defaults unless kept. Several forms
        combine: ``["y", {"ell": "log(2*y/r)"}]``.
    simplify : bool, default True
        Factor numerators and denominators; otherwise expanded canonical form.
    det : bool, default False
        Also compute the determinant of the (square) result, exactly.
    verify : bool, default True
        Compare with the CasADi evaluation at random points near the defaults
        (:attr:`ClosedForm.verified`); a deviation beyond
        :data:`VERIFY_TOLERANCE` raises :class:`SymbolicError`.
    timeout : float or None, default :data:`DEFAULT_TIMEOUT` (60 s)
        Time budget. The work runs in a forked process that is stopped when
        the budget is exhausted (where ``fork`` exists and the environment
        variable ``LIECONTROL_NO_FORK`` is not set; otherwise in-process, the
        budget checked between operations). ``None``: no limit, in-process.

    Returns
    -------
    ClosedForm

    Raises
    ------
    SymbolicError
        A state variable the bracket depends on is neither in ``at`` nor in
        ``keep`` (named), an unknown name, an unparsable expression, or a
        configuration where the expression is singular.
    SimplificationTimeout
        "could not simplify ... within N s".

    Notes
    -----
    The CasADi algorithm is evaluated in exact rational arithmetic over the
    field of rational functions of the kept symbols, with transcendental
    functions of non-constant arguments as new generators (see the module
    notes, also on floating-point constants). Brackets are the CasADi AD
    brackets, so the closed form is that of the model as built.

    Time budget: the default 60 s covers the Purcell swimmer at θ = α = 0
    with the paper's lengths (h1 … h5 and their determinant: about 8 s for
    the linearised law, 6 s for the exact law, 1 s in free space, on a 2024
    laptop-class CPU); the first bracket of the tilted swimmer (θ kept) takes
    about 16 s. Cost grows with the number of kept symbols and atoms.

    Examples
    --------
    >>> lin = liecontrol.load_system("purcell-wall-linearized")          # doctest: +SKIP
    >>> cf = closed_form(lin, "[h_m,h_p]", at={"theta": 0, "alpha_m": 0, "alpha_p": 0},
    ...                  params={"L_m": "L", "L_0": "lam*L", "L_p": "L"},
    ...                  keep={"ell": "log(2*y/r)"})                        # doctest: +SKIP
    >>> cf.expr[0]                                                          # doctest: +SKIP
    L*lam*(2*lam + 3)/(lam + 2)**4
    """
    if not isinstance(system, DriftlessSystem):
        raise SymbolicError(f"`system` must be a DriftlessSystem, got {type(system).__name__}")
    if timeout is not None:
        try:
            timeout = float(timeout)
        except (TypeError, ValueError):
            raise SymbolicError(f"`timeout` must be a number of seconds or None, got {timeout!r}") from None
        if not timeout > 0:
            raise SymbolicError(f"`timeout` must be positive, got {timeout!r}")
    what = f"the closed form of {word!r}" if not isinstance(word, ca.SX) else "the closed form of the expression"
    return _run_limited(_closed_form_work, (system, word, at, params, keep, simplify, det, verify), timeout, what)


# ====================================================================== loci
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


_IV_LOCK = threading.RLock()


@contextlib.contextmanager
def _iv_precision(bits: int) -> Iterator[None]:
    """Set the precision of ``mpmath.iv`` (a global of mpmath) for the block; serialised between threads."""
    with _IV_LOCK:
        old = mpmath.iv.prec
        mpmath.iv.prec = bits
        try:
            yield
        finally:
            mpmath.iv.prec = old


def _iv_ends(x: Any) -> tuple[Any, Any]:
    """The end points of an ``mpmath.iv`` interval as ``mpmath.mpf``."""
    lo, hi = x._mpi_
    return mpmath.mp.make_mpf(lo), mpmath.mp.make_mpf(hi)


def _iv_eval(expr: sp.Expr, env: Mapping[sp.Symbol, Any]) -> Any:
    """Rigorous interval evaluation (mpmath.iv at its current precision) of a SymPy expression."""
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
            out = out + _iv_eval(a, env)
        return out
    if expr.is_Mul:
        out = iv.mpf(1)
        for a in expr.args:
            out = out * _iv_eval(a, env)
        return out
    if expr.is_Pow:
        base = _iv_eval(expr.base, env)
        if expr.exp.is_Integer:
            k = int(expr.exp)
            return base**k if k >= 0 else 1 / base ** (-k)
        if expr.exp == sp.Rational(1, 2):
            return iv.sqrt(base)
        return base ** _iv_eval(expr.exp, env)
    funcs = {sp.log: iv.log, sp.exp: iv.exp, sp.sin: iv.sin, sp.cos: iv.cos, sp.tan: iv.tan,
             sp.atan: lambda x: iv.atan2(x, iv.mpf(1)), sp.Abs: abs}
    if type(expr) in funcs:
        return funcs[type(expr)](_iv_eval(expr.args[0], env))
    raise SymbolicError(f"cannot evaluate {type(expr).__name__} in interval arithmetic")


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
            defs[k] = _parse(value, f"`definitions`[{key!r}]", {s.name: s for s in expr.free_symbols})
    try:
        a, b = (float(interval[0]), float(interval[1]))
    except (TypeError, ValueError, IndexError):
        raise SymbolicError(f"`interval` must be two numbers (a, b), got {interval!r}") from None
    if not (math.isfinite(a) and math.isfinite(b) and a < b):
        raise SymbolicError(f"`interval` must satisfy a < b (finite), got {interval!r}")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 10:
        raise SymbolicError(f"`samples` must be an integer >= 10, got {samples!r}")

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
        subs[free[key]] = sp.Rational(*_rational(value, f"`values`[{key!r}]").as_integer_ratio())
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
    target = None if solve_for is None else _parse(solve_for, "`solve_for`", {s.name: s for s in gens})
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
                    with _iv_precision(prec):
                        fa = _iv_eval(candidate, {var: mpmath.iv.mpf(lo)})
                        fb = _iv_eval(candidate, {var: mpmath.iv.mpf(hi)})
                except (SymbolicError, ValueError, ZeroDivisionError, TypeError):
                    continue
                (a0, a1), (b0, b1) = _iv_ends(fa), _iv_ends(fb)
                if (a1 < 0 and b0 > 0) or (a0 > 0 and b1 < 0):
                    certified = True
                    break
            if certified:
                break
        if certified:
            break
    return LocusRoot(r, (lo, hi), certified, f_expr, h_expr)
