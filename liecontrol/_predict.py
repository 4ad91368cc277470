"""Series prediction of the end state of a stroke: the Chen–Fliess series of the coordinates.

The iterated Lie derivatives are built letter by letter within the budgets of :mod:`liecontrol._budget`
(their growth per letter measured on the short words; ``purcell-wall`` at order 8 is refused before it is
built), and the predicted path is checked against the model's validity conditions: the start, and the
predicted state at the middle and the end of every segment.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from typing import Any

import casadi as ca
import numpy as np

from ._budget import Budget, build_in_stages, check, explained, series_count, using
from ._checks import positive_int
from ._errors import InvalidInputError, ValidityError
from ._stroke import Stroke
from ._system import DriftlessSystem

__all__ = ["predict", "signature", "lie_derivative_function", "PATH_FRACTIONS", "SIGNATURE_BYTES_PER_WORD"]

PATH_FRACTIONS = (0.5, 1.0)
"""Where in every segment :func:`predict` checks the validity of the predicted state (middle and end)."""

SIGNATURE_BYTES_PER_WORD = 200
"""Memory of one entry of a signature (measured 188–205 bytes for orders 8–12 over two inputs)."""


def lie_derivative_function(system: DriftlessSystem, order: int) -> tuple[ca.Function, list[tuple[int, ...]]]:
    """Compiled ``(x, p) -> [L_w x]`` for all words ``w`` of length 1 … ``order`` in the field indices.

    ``L_w x = L_{g_{w1}} L_{g_{w2}} … L_{g_{wk}} x`` (the last letter acts
    first on the coordinate functions ``x``), so ``L_{(a,)} x = g_a`` and
    ``L_{(a, b)} x = Dg_b · g_a``. Cached per system and order; the expressions
    are shared between orders and built letter by letter within the budget.

    Parameters
    ----------
    system : DriftlessSystem
        The system.
    order : int
        The longest word.

    Returns
    -------
    fn : casadi.Function
        ``(x, p) -> (n, W)``, a column per word.
    words : list of tuple of int
        The ``W`` words, by length then lexicographically.

    Raises
    ------
    BudgetError
        If the words or the SX instructions of their Lie derivatives are estimated above the budget.
    """
    cache = system.evaluator.memo("lie_derivatives", dict)
    if order in cache:
        return cache[order]
    m = system.n_inputs
    what = f"Chen–Fliess series of {system.name!r} to order {order}"
    check("words", series_count(m, order), what, "lower the order")
    x = system.state
    fields = [system.fields[k] for k in system.field_names]
    memo: dict[tuple[int, ...], ca.SX] = cache.setdefault("expressions", {})
    sizes: dict[tuple[int, ...], int] = cache.setdefault("sizes", {})
    growth: dict[int, float] = cache.setdefault("growth", {})
    for a in range(m):
        if (a,) not in memo:
            memo[(a,)] = fields[a]
            sizes[(a,)] = int(ca.n_nodes(fields[a]))
    words = [w for k in range(1, order + 1) for w in itertools.product(range(m), repeat=k)]
    pending: dict[int, list[tuple[int, ...]]] = {}
    for w in words:
        if w not in memo:
            pending.setdefault(len(w), []).append(w)

    def build(word: tuple[int, ...]) -> ca.SX:
        expr = memo[word] = ca.jtimes(memo[word[1:]], x, fields[word[0]])
        return expr

    if pending:
        build_in_stages(pending, lambda w: (w[1:], w[:1]), sizes, growth, build, what, "lower the order")
    out = ca.horzcat(*[memo[w] for w in words])
    check("instructions", ca.n_nodes(out), f"compiling the {what}", "lower the order")
    fn = ca.Function(f"lie_{order}", [x, system.params], [ca.cse(out)])
    cache[order] = (fn, words)
    return cache[order]


def _chen(total: list[np.ndarray], v: np.ndarray, order: int) -> list[np.ndarray]:
    """The signature ``total`` (levels 0 … order) followed by a segment of increment ``v`` (Chen's identity)."""
    seg = [np.ones(())]
    for k in range(1, order + 1):
        seg.append(np.multiply.outer(seg[-1], v) / k)
    new = []
    for k in range(order + 1):
        acc = np.zeros((v.size,) * k)
        for j in range(k + 1):
            acc = acc + np.multiply.outer(total[j], seg[k - j])
        new.append(acc)
    return new


def _check_signature(m: int, order: int, what: str) -> None:
    words = series_count(m, order)
    check("words", words, what, "lower the order")
    check("bytes", words * SIGNATURE_BYTES_PER_WORD, what, "lower the order")


def signature(
    stroke: Stroke, order: int, *, budget: Budget | Mapping[str, float] | None = None
) -> dict[tuple[int, ...], float]:
    """Iterated integrals ``S_w`` of a piecewise-constant control, words up to length ``order``.

    ``S_{(i1, …, ik)} = ∫_{0<t1<…<tk<T} u_{i1}(t1) … u_{ik}(tk) dt``, computed
    exactly as the product, in chronological order, of the truncated tensor
    exponentials ``exp(τ_j u_j)`` of the segments (Chen's identity).

    Parameters
    ----------
    stroke : Stroke
        The piecewise-constant control.
    order : int
        Longest word.
    budget : Budget or mapping, optional
        Raises the budgets of this call (``words``: the ``m + m² + … + m^order``
        entries, default 20 000; ``bytes``: about 200 bytes an entry); see
        :func:`liecontrol.budget`.

    Returns
    -------
    dict of tuple of int to float
        ``S_w`` by word (tuples of input indices), lengths 1 … ``order``.

    Raises
    ------
    BudgetError
        If the signature has more entries than the budget admits (checked before any is computed).
    """
    order = positive_int(order, "order")
    if not isinstance(stroke, Stroke):
        raise InvalidInputError(f"`stroke` must be a Stroke, got {type(stroke).__name__}")
    m = stroke.n_inputs
    with using(budget):
        _check_signature(m, order, f"signature of a stroke with {m} inputs to order {order}")
    # levels[k] has shape (m,)*k ; level 0 is the scalar 1
    total = [np.ones(())] + [np.zeros((m,) * k) for k in range(1, order + 1)]
    for tau, u in zip(stroke.durations, stroke.controls):
        total = _chen(total, tau * u, order)
    return {w: float(total[len(w)][w]) for k in range(1, order + 1) for w in itertools.product(range(m), repeat=k)}


def _path_coefficients(stroke: Stroke, order: int, words: list[tuple[int, ...]]) -> tuple[np.ndarray, list[str]]:
    """The series coefficients ``S_w`` at the checkpoints of the path (:data:`PATH_FRACTIONS` of every segment).

    Returns the coefficients ``(C, W)``, the last row the whole stroke's, and a label of each checkpoint.
    """
    m = stroke.n_inputs
    total = [np.ones(())] + [np.zeros((m,) * k) for k in range(1, order + 1)]
    rows, labels = [], []
    times = stroke.switch_times
    for j, (tau, u) in enumerate(zip(stroke.durations, stroke.controls)):
        for f in PATH_FRACTIONS:
            part = _chen(total, f * tau * u, order)
            rows.append([part[len(w)][w] for w in words])
            where = "end" if f == 1.0 else "middle" if f == 0.5 else f"{f:g} of the way through"
            labels.append(f"{where} of segment {j + 1} of {stroke.n_segments} (t = {times[j] + f * tau:.6g})")
        total = part if PATH_FRACTIONS[-1] == 1.0 else _chen(total, tau * u, order)
    return np.array(rows, dtype=float), labels


def predict(
    system: DriftlessSystem,
    stroke: Stroke,
    x0: Any = None,
    *,
    order: int = 2,
    params: Mapping[str, float] | None = None,
    budget: Budget | Mapping[str, float] | None = None,
) -> np.ndarray:
    """The end state of ``stroke`` predicted to order ``order`` in the amplitude.

    Built as the Chen–Fliess series of the coordinate functions: for
    ``x' = Σ u_i g_i(x)``,

    ``x(T) = x0 + Σ_{1 ≤ |w| ≤ order} S_w(u) (L_{g_{w1}} … L_{g_{wk}} x)(x0)``,

    with the iterated integrals ``S_w`` of the piecewise-constant control
    computed exactly (:func:`signature`) and the iterated Lie derivatives by
    automatic differentiation at ``x0``. The error is
    ``O(amplitude^(order+1))``.

    Parameters
    ----------
    system : DriftlessSystem
        The system.
    stroke : Stroke
        The piecewise-constant control (one column per field of ``system``).
    x0 : array_like (n,) or mapping, optional
        The start (a mapping names some coordinates of the default point).
    order : int, default 2
        The longest word of the series.
    params : mapping, optional
        Parameter values; the others take their defaults.
    budget : Budget or mapping, optional
        Raises the budgets of this call (default 20 000 words, 1e7 SX
        instructions; see :func:`liecontrol.budget`).

    Returns
    -------
    numpy.ndarray, shape (n,)
        Same shape as ``simulate(...).final``.

    Raises
    ------
    ValidityError
        If ``x0``, or the predicted state at the middle or the end of a
        segment (the same series for the stroke stopped there), is outside
        the model's validity (a declared condition fails, e.g. a swimmer
        through its wall), or the series is not finite: a prediction is
        never returned for a path the model does not cover.
    BudgetError
        If the ``m + m² + … + m^order`` words or their Lie derivatives (SX
        instructions, estimated from the growth measured on the short words)
        are above the budget; ``purcell-wall`` is refused at order 8.
    """
    order = positive_int(order, "order")
    if not isinstance(stroke, Stroke):
        raise InvalidInputError(f"`stroke` must be a Stroke, got {type(stroke).__name__}")
    stroke.for_system(system)
    pts, single = system.points(x0)
    if not single:
        raise InvalidInputError(f"`x0` must be one point of shape ({system.dimension},)")
    point = pts[0]
    system.check_validity(point, params)
    pmat, _ = system.param_matrix(params)
    with using(budget), explained(f"predict (order {order})"):
        fn, words = lie_derivative_function(system, int(order))
        _check_signature(system.n_inputs, order, f"signature of the stroke to order {order}")
    lie = np.asarray(fn(point, pmat[:, 0]))  # (n, W)
    if not np.all(np.isfinite(lie)):
        raise ValidityError(
            f"predict: the Lie derivatives of order ≤ {order} of {system.name!r} are not finite at "
            f"{system.format_point(point)}; the series is meaningless there"
        )
    coeffs, labels = _path_coefficients(stroke, int(order), words)
    path = point + coeffs @ lie.T  # (C, n): the predicted state at each checkpoint
    for state, label in zip(path, labels):
        try:
            if not np.all(np.isfinite(state)):
                raise ValidityError(f"the predicted state {system.format_point(state)} is not finite")
            system.check_validity(state, params)
        except ValidityError as exc:
            raise ValidityError(
                f"predict: the order-{order} series prediction of the stroke leaves the validity of "
                f"{system.name!r} at the {label}: {exc}; the series is not valid there (simulate the stroke "
                "with liecontrol.simulate, which stops at the boundary, or use a smaller amplitude)"
            ) from None
    return path[-1].copy()
