"""Series prediction of the end state of a stroke: the Chen–Fliess series of the coordinates."""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from typing import Any

import casadi as ca
import numpy as np

from ._checks import positive_int
from ._errors import InvalidInputError
from ._stroke import Stroke
from ._system import DriftlessSystem

__all__ = ["predict", "signature", "lie_derivative_function"]


def lie_derivative_function(system: DriftlessSystem, order: int) -> tuple[ca.Function, list[tuple[int, ...]]]:
    """Compiled ``(x, p) -> [L_w x]`` for all words ``w`` of length 1 … ``order`` in the field indices.

    ``L_w x = L_{g_{w1}} L_{g_{w2}} … L_{g_{wk}} x`` (the last letter acts
    first on the coordinate functions ``x``), so ``L_{(a,)} x = g_a`` and
    ``L_{(a, b)} x = Dg_b · g_a``. Cached per system and order.
    """
    cache = system.evaluator.memo("lie_derivatives", dict)
    if order in cache:
        return cache[order]
    x = system.state
    fields = [system.fields[k] for k in system.field_names]
    memo: dict[tuple[int, ...], ca.SX] = {}

    def lie(word: tuple[int, ...]) -> ca.SX:
        if word not in memo:
            inner = x if len(word) == 1 else lie(word[1:])
            memo[word] = fields[word[0]] if len(word) == 1 else ca.jtimes(inner, x, fields[word[0]])
        return memo[word]

    words = [w for k in range(1, order + 1) for w in itertools.product(range(system.n_inputs), repeat=k)]
    out = ca.cse(ca.horzcat(*[lie(w) for w in words]))
    fn = ca.Function(f"lie_{order}", [x, system.params], [out])
    cache[order] = (fn, words)
    return cache[order]


def signature(stroke: Stroke, order: int) -> dict[tuple[int, ...], float]:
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

    Returns
    -------
    dict of tuple of int to float
        ``S_w`` by word (tuples of input indices), lengths 1 … ``order``.
    """
    m = stroke.n_inputs
    # levels[k] has shape (m,)*k ; level 0 is the scalar 1
    total = [np.ones(())] + [np.zeros((m,) * k) for k in range(1, order + 1)]
    for tau, u in zip(stroke.durations, stroke.controls):
        v = tau * u
        seg = [np.ones(())]
        for k in range(1, order + 1):
            seg.append(np.multiply.outer(seg[-1], v) / k)
        new = []
        for k in range(order + 1):
            acc = np.zeros((m,) * k)
            for j in range(k + 1):
                acc = acc + np.multiply.outer(total[j], seg[k - j])
            new.append(acc)
        total = new
    return {w: float(total[len(w)][w]) for k in range(1, order + 1) for w in itertools.product(range(m), repeat=k)}


def predict(
    system: DriftlessSystem,
    stroke: Stroke,
    x0: Any = None,
    *,
    order: int = 2,
    params: Mapping[str, float] | None = None,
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
    stroke : Stroke
    x0 : array_like (n,) or mapping, optional
    order : int, default 2
    params : mapping, optional

    Returns
    -------
    numpy.ndarray, shape (n,)
        Same shape as ``simulate(...).final``.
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
    fn, words = lie_derivative_function(system, int(order))
    lie = np.asarray(fn(point, pmat[:, 0]))  # (n, W)
    sig = signature(stroke, int(order))
    coeff = np.array([sig[w] for w in words])
    return point + lie @ coeff
