"""Singular loci: where the rank of the brackets up to a depth drops, on a 1-D or 2-D slice."""

from __future__ import annotations

import json
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ._bases import hall_basis
from ._checks import check_system, positive_int, unit_interval
from ._errors import InvalidInputError, ValidityError
from ._grid import evaluate_masked, parse_grid
from ._rank import DEFAULT_TOL, RankReport, rank_test
from ._system import DriftlessSystem
from ._words import parse_word, word_depth

__all__ = ["singular_locus", "LocusResult", "LocusPoint"]

SCHEMA = "liecontrol.singular-locus/1"

MEASURES = ("auto", "det", "svd")

_MARGIN = 1e-6  # a sampled minimum must be this much (relatively) below a neighbour: not rounding noise


@dataclass(frozen=True)
class LocusPoint:
    """One located point of a singular locus.

    Attributes
    ----------
    coordinates : dict of str to float
        The values of the axes at the point.
    state : numpy.ndarray, shape (n,)
        The state there.
    params : dict of str to float
        The parameter values there.
    value : float
        The measure (determinant or relative smallest singular value) at the point.
    rank : int
        Rank of the brackets of length ≤ ``depth`` there (:func:`rank_test` at that depth).
    growth : tuple of int
        Growth vector there, from :func:`rank_test` with ``max_depth = depth + extra_depth``.
    step : int or None
        Depth at which the rank becomes ``n`` (None: not within ``depth + extra_depth``).
    restoring : tuple of str
        Spanning words longer than ``depth``: the higher brackets that restore the rank.
    report : RankReport
        The rank test with ``max_depth = depth + extra_depth``.
    """

    coordinates: dict[str, float]
    state: np.ndarray
    params: dict[str, float]
    value: float
    rank: int
    growth: tuple[int, ...]
    step: int | None
    restoring: tuple[str, ...]
    report: RankReport = field(repr=False)

    @property
    def restored(self) -> bool:
        """True when higher brackets restore the full rank."""
        return self.report.bracket_generating

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dictionary.

        Returns
        -------
        dict
            ``coordinates``, ``state`` (by state name), ``params``,
            ``value``, ``rank``, ``growth_vector``, ``step``, ``restoring``
            and ``restored``.
        """
        return {
            "coordinates": dict(self.coordinates),
            "state": dict(zip(self.report.state_names, map(float, self.state))),
            "params": dict(self.params),
            "value": float(self.value),
            "rank": self.rank,
            "growth_vector": list(self.growth),
            "step": self.step,
            "restoring": list(self.restoring),
            "restored": self.restored,
        }


@dataclass(frozen=True, repr=False)
class LocusResult:
    """Result of :func:`singular_locus`.

    Attributes
    ----------
    system : str
        Name of the system.
    axes : OrderedDict of str to numpy.ndarray
        The sampled axes (the first one is scanned for roots).
    axis_kinds : dict of str to str
        ``"state"`` or ``"param"`` per axis.
    depth : int
        The depth whose rank drop is located.
    dimension : int
        ``n``.
    measure : str
        ``"det"``: determinant of the ``n × n`` matrix of ``words``, whose
        sign changes are refined by :func:`scipy.optimize.brentq` (and the
        minima of ``|det| / s^n``, ``s`` the largest column norm, away from
        sign changes — zeros of even order — by bounded minimisation);
        ``"svd"``: smallest singular value of the matrix of all words of
        length ≤ ``depth`` divided by its largest column norm, whose minima
        are refined by bounded minimisation.
    words : tuple of str
        The words whose matrix is measured.
    values : numpy.ndarray
        The measure at the sampled grid points (grid shape; NaN outside the model's validity).
    points : tuple of LocusPoint
        The located points, ordered along each line of the first axis.
    reference : dict of str to float
        Axis values of the reference grid point (the one of largest
        relative smallest singular value) where ``words`` were chosen.
    invalid_points : int
        Sampled grid points outside the model's validity.
    discarded : int
        Candidates (sign changes, minima) where the rank test at ``depth``
        still gave rank ``n``, or where the refinement left the model's
        validity.
    tol : float
        The rank tolerance.
    point, params : dict of str to float
        The base point (coordinates that are not axes) and parameter values.
    """

    system: str
    axes: OrderedDict[str, np.ndarray]
    axis_kinds: dict[str, str]
    depth: int
    dimension: int
    measure: str
    words: tuple[str, ...]
    values: np.ndarray
    points: tuple[LocusPoint, ...]
    reference: dict[str, float]
    invalid_points: int
    discarded: int
    tol: float
    point: dict[str, float]
    params: dict[str, float]

    @property
    def roots(self) -> np.ndarray:
        """Axis values of the located points, shape ``(M, d)`` (columns in the order of ``axes``)."""
        return np.array([[p.coordinates[a] for a in self.axes] for p in self.points]).reshape(-1, len(self.axes))

    def __len__(self) -> int:
        return len(self.points)

    def __iter__(self):  # type: ignore[no-untyped-def]
        return iter(self.points)

    def __repr__(self) -> str:
        grid = " × ".join(f"{nm}[{v.size}]" for nm, v in self.axes.items())
        text = (
            f"LocusResult({self.system!r}, depth {self.depth}, measure {self.measure!r}, over {grid}: "
            f"{len(self.points)} point(s)"
        )
        if self.invalid_points:
            text += f"; {self.invalid_points} sampled point(s) outside the model's validity"
        return text + ")"

    def __str__(self) -> str:
        """The located points as text, one line each (:func:`liecontrol.report.locus_text`)."""
        from .report import locus_text  # rendering lives in report/

        return locus_text(self)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dictionary (schema ``liecontrol.singular-locus/1``); NaN becomes ``None``.

        Returns
        -------
        dict
            The fields of the result (``values`` as nested lists) and
            ``points``, each as :meth:`LocusPoint.to_dict`.
        """
        vals = np.where(np.isfinite(self.values), self.values, None).tolist()
        return json.loads(
            json.dumps(
                {
                    "schema": SCHEMA,
                    "system": self.system,
                    "axes": {nm: v.tolist() for nm, v in self.axes.items()},
                    "axis_kinds": dict(self.axis_kinds),
                    "depth": self.depth,
                    "dimension": self.dimension,
                    "measure": self.measure,
                    "words": list(self.words),
                    "point": dict(self.point),
                    "params": dict(self.params),
                    "reference": dict(self.reference),
                    "tol": self.tol,
                    "values": vals,
                    "invalid_points": self.invalid_points,
                    "discarded": self.discarded,
                    "points": [p.to_dict() for p in self.points],
                }
            )
        )


def _relative_sigma(mats: np.ndarray) -> np.ndarray:
    """Smallest singular value of each ``(K, n)`` matrix over its largest row norm (0 for a zero matrix)."""
    norms = np.linalg.norm(mats, axis=-1).max(axis=-1)
    sv = np.linalg.svd(mats, compute_uv=False).min(axis=-1)
    return np.where(norms > 0, sv / np.where(norms > 0, norms, 1.0), 0.0)


def singular_locus(
    system: DriftlessSystem,
    over: Mapping[str, Any],
    *,
    at: Mapping[str, float] | Sequence[float] | np.ndarray | None = None,
    params: Mapping[str, float] | None = None,
    depth: int,
    tol: float | None = None,
    measure: str = "auto",
    xtol: float = 1e-14,
    extra_depth: int = 3,
) -> LocusResult:
    """Locate where the rank of the brackets of length ≤ ``depth`` drops, on a 1-D or 2-D slice.

    Parameters
    ----------
    system : DriftlessSystem
        The system.
    over : mapping of str to array_like (n_a,)
        One or two axes (state variables or parameters) and their sample
        values. Roots are searched along the first axis — on each grid line
        of the first axis for a 2-D slice — between consecutive samples.
    at : mapping or array_like (n,), optional
        The base point (coordinates that are not axes).
    params : mapping of str to float, optional
        Values of the parameters that are not axes.
    depth : int
        The depth ``k`` whose rank drop is located.
    tol : float, optional
        Rank tolerance of :func:`rank_test` (default 1e-8).
    measure : {"auto", "det", "svd"}
        ``"det"``: the determinant of the ``n × n`` matrix of the spanning
        brackets of length ≤ ``k`` at the reference grid point (the sampled
        point of largest relative smallest singular value); its sign changes
        between samples are refined by :func:`scipy.optimize.brentq`, and
        sampled minima of ``|det| / s^n`` (``s`` the largest column norm)
        that are not next to a sign change — zeros of even order — by
        bounded minimisation.
        ``"svd"``: the smallest singular value of the matrix of all Hall
        words of length ≤ ``k``, relative to its largest column norm; its
        minima along the first axis are refined by bounded minimisation.
        ``"auto"``: ``"det"`` when the Hall basis up to ``k`` has exactly
        ``n`` words, else ``"svd"``.
    xtol : float, default 1e-14
        Absolute tolerance of the refinement on the first axis.
    extra_depth : int, default 3
        At each located point, :func:`rank_test` with ``max_depth = depth +
        extra_depth`` finds the higher brackets that restore the rank.

    Returns
    -------
    LocusResult
        The sampled measure, the located points (with, at each, the rank at
        ``depth``, the growth vector and the restoring words).

    Raises
    ------
    InvalidInputError
        For bad axes (unknown names are listed with the valid ones), fewer
        than ``n`` Hall words up to ``depth``, or a slice where the brackets
        of length ≤ ``depth`` span at no valid sampled point.

    Notes
    -----
    A candidate is kept only where :func:`rank_test` at ``depth`` gives a
    rank below ``n``; others are counted in ``discarded``. A sampled minimum
    of the magnitude is a candidate when it is below half the largest
    magnitude on its line and clearly (relatively ``1e-6``) below a
    neighbour, so that the rounding noise of a constant measure is not
    refined. With more Hall
    words than ``n`` the rank generically drops on a set of codimension
    greater than one, which a 1-D slice misses; the ``"svd"`` measure still
    finds the points the slice meets. Sampled points outside the model's
    validity are skipped (NaN in ``values``).
    """
    check_system(system)
    grid = parse_grid(system, over, at, params, max_axes=2)
    k = positive_int(depth, "depth")
    extra = positive_int(extra_depth, "extra_depth")
    tol_v = DEFAULT_TOL if tol is None else unit_interval(tol, "tol", " (a relative tolerance, e.g. 1e-8)")
    try:
        xtol_v = float(xtol)
    except (TypeError, ValueError):
        raise InvalidInputError(f"`xtol` must be a positive number, got {xtol!r}") from None
    if not (np.isfinite(xtol_v) and xtol_v > 0):
        raise InvalidInputError(f"`xtol` must be a positive number, got {xtol!r}")
    if measure not in MEASURES:
        raise InvalidInputError(f"`measure` must be one of {', '.join(map(repr, MEASURES))}, got {measure!r}")
    n = system.dimension
    words = system.canonical_words(hall_basis(list(system.field_names), k))[0]
    if len(words) < n:
        raise InvalidInputError(
            f"`depth` = {k} gives {len(words)} Hall word(s) for {n} state variables: the brackets of length ≤ {k} "
            "can never span; raise the depth"
        )
    kind = ("det" if len(words) == n else "svd") if measure == "auto" else measure

    vals, ok = evaluate_masked(system, words, grid.points, grid.pmat)  # (N, K, n)
    if not ok.any():
        raise InvalidInputError(
            f"every sampled point of `over` lies outside the validity of {system.name!r}; choose another slice"
        )
    sigma = np.full(grid.size, np.nan)
    sigma[ok] = _relative_sigma(vals[ok])
    ref = int(np.nanargmax(sigma))
    names = list(grid.axes)
    mesh = [m.ravel() for m in np.meshgrid(*grid.axes.values(), indexing="ij")]
    reference = {nm: float(mesh[i][ref]) for i, nm in enumerate(names)}
    ref_params = {nm: float(v) for nm, v in zip(system.param_names, grid.pmat[:, ref])}
    ref_report = rank_test(system, grid.points[ref], depth=k, params=ref_params, tol=tol_v)
    if ref_report.rank < n:
        raise InvalidInputError(
            f"the brackets of length ≤ {k} of {system.name!r} do not span at any valid sampled point (best: rank "
            f"{ref_report.rank} of {n} at {', '.join(f'{a}={v:.6g}' for a, v in reference.items())}): there is no "
            "rank drop to locate on this slice at this depth; raise `depth`"
        )
    if kind == "det":
        chosen = set(ref_report.spanning)
        det_words = tuple(w for w in words if w in chosen)  # Hall order: the sign convention of the determinant
        cols = [words.index(w) for w in det_words]
        values = np.full(grid.size, np.nan)
        values[ok] = np.linalg.det(vals[ok][:, cols, :])
    else:
        det_words = tuple(words)
        values = sigma
    values = values.reshape(grid.shape)

    first = grid.axes[names[0]]
    order = np.argsort(first, kind="stable")
    t_sorted = first[order]
    lines = [()] if len(names) == 1 else [(j,) for j in range(grid.shape[1])]

    def state_and_params(t: float, line: tuple[int, ...]) -> tuple[np.ndarray, dict[str, float]]:
        flat = np.ravel_multi_index((int(order[0]),) + line, grid.shape)
        x = grid.points[flat].copy()
        p = {nm: float(v) for nm, v in zip(system.param_names, grid.pmat[:, flat])}
        if grid.kinds[names[0]] == "state":
            x[system.state_names.index(names[0])] = t
        else:
            p[names[0]] = float(t)
        return x, p

    def measure_at(t: float, line: tuple[int, ...]) -> float:
        x, p = state_and_params(t, line)
        mat = system.evaluate(list(det_words), x, p)  # (K, n); raises ValidityError outside the model
        return float(np.linalg.det(mat)) if kind == "det" else float(_relative_sigma(mat[None])[0])

    def magnitude_at(t: float, line: tuple[int, ...]) -> float:
        """|det| / s^n (s the largest column norm), or the relative smallest singular value: ≥ 0, 0 on the locus."""
        x, p = state_and_params(t, line)
        mat = system.evaluate(list(det_words), x, p)
        if kind == "svd":
            return float(_relative_sigma(mat[None])[0])
        s = float(np.linalg.norm(mat, axis=1).max())
        return abs(float(np.linalg.det(mat))) / s**n if s > 0 else 0.0

    if kind == "det":
        sel = vals[:, [words.index(w) for w in det_words], :]
        scales = np.linalg.norm(sel, axis=2).max(axis=1)
        mags = np.full(grid.size, np.nan)
        mags[ok] = np.abs(values.ravel()[ok]) / np.where(scales[ok] > 0, scales[ok], 1.0) ** n
        mags = mags.reshape(grid.shape)
    else:
        mags = values

    candidates: list[tuple[float, tuple[int, ...]]] = []
    discarded = 0
    for line in lines:
        v = values[(slice(None),) + line][order]
        m = mags[(slice(None),) + line][order]
        good = np.isfinite(v)
        top = float(np.max(m[good])) if good.any() else 0.0
        for i in range(len(v)):
            if not good[i]:
                continue
            if v[i] == 0.0:
                candidates.append((float(t_sorted[i]), line))
                continue
            has_left, has_right = i > 0 and good[i - 1], i + 1 < len(v) and good[i + 1]
            if kind == "det":
                if has_right and v[i] * v[i + 1] < 0:
                    try:
                        root = brentq(measure_at, t_sorted[i], t_sorted[i + 1], args=(line,), xtol=xtol_v,
                                      rtol=4 * np.finfo(float).eps, maxiter=500)
                    except (ValidityError, ValueError):
                        discarded += 1
                        continue
                    candidates.append((float(root), line))
                    continue
                if (has_left and v[i - 1] * v[i] < 0) or (has_right and v[i] * v[i + 1] <= 0):
                    continue  # next to a sign change: that root is found by brentq
            # a minimum of the magnitude: a zero without sign change (svd measure, or a double root of det)
            left = m[i - 1] if has_left else np.inf
            right = m[i + 1] if has_right else np.inf
            others = [u for u in (left, right) if np.isfinite(u)]
            if not others or m[i] > min(others) or m[i] >= (1 - _MARGIN) * max(others) or m[i] > 0.5 * top:
                continue  # not a significant minimum (rounding noise on a plateau, or far from zero)
            lo = t_sorted[i - 1] if has_left else t_sorted[i]
            hi = t_sorted[i + 1] if has_right else t_sorted[i]
            best = float(t_sorted[i])
            if hi > lo:
                try:
                    res = minimize_scalar(magnitude_at, bounds=(lo, hi), args=(line,), method="bounded",
                                          options={"xatol": xtol_v, "maxiter": 500})
                except ValidityError:
                    discarded += 1
                    continue
                if res.fun <= m[i]:
                    best = float(res.x)
            candidates.append((best, line))

    points: list[LocusPoint] = []
    kept: list[tuple[float, tuple[int, ...]]] = []
    for t, line in candidates:
        if any(ln == line and abs(t - u) <= 100 * xtol_v + 1e-12 * abs(t) for u, ln in kept):
            continue
        kept.append((t, line))
        x, p = state_and_params(t, line)
        try:
            at_depth = rank_test(system, x, depth=k, params=p, tol=tol_v)
            restore = rank_test(system, x, max_depth=k + extra, params=p, tol=tol_v)
            value = measure_at(t, line)
        except ValidityError:
            discarded += 1
            continue
        if at_depth.rank >= n:
            discarded += 1
            continue
        coords = {names[0]: float(t)}
        if len(names) == 2:
            coords[names[1]] = float(grid.axes[names[1]][line[0]])
        points.append(
            LocusPoint(
                coordinates=coords,
                state=x,
                params=p,
                value=value,
                rank=at_depth.rank,
                growth=restore.growth_vector,
                step=restore.step,
                restoring=tuple(w for w in restore.spanning if word_depth(parse_word(w)) > k),
                report=restore,
            )
        )
    values.setflags(write=False)
    return LocusResult(
        system=system.name,
        axes=grid.axes,
        axis_kinds=dict(grid.kinds),
        depth=k,
        dimension=n,
        measure=kind,
        words=det_words,
        values=values,
        points=tuple(points),
        reference=reference,
        invalid_points=int((~ok).sum()),
        discarded=discarded,
        tol=tol_v,
        point={nm: float(v) for nm, v in zip(system.state_names, grid.base_point) if nm not in grid.axes},
        params={nm: v for nm, v in grid.base_params.items() if nm not in grid.axes},
    )
