"""Sweeps over grids of states and parameters: rank-test maps and stroke displacements.

A sweep evaluates, at every point of a grid (the Cartesian product of one to
three axes, each a state variable, a parameter or a keyword of a stroke
builder), either the Chow–Rashevskii rank test or the displacement of a
stroke. The grid is cut into chunks; each chunk is a picklable task run by any
:class:`concurrent.futures.Executor` (in this process when none is given), so
that the same sweep runs serially, on a process pool or on a Dask cluster with
identical results.
"""

from __future__ import annotations

import csv
import inspect
import json
import os
import sys
import threading
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor, Future, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from ._checks import check_system, positive_int, unit_interval
from ._errors import InvalidInputError, LieControlError, OptionalDependencyError, ParameterError, ValidityError
from ._rank import CLOSE_FACTOR, DEFAULT_TOL, rank_plan
from ._simulate import WATCH_POINTS, SimulationError, simulate, simulator
from ._stroke import Stroke
from ._system import DriftlessSystem, rebuild_system
from ._threads import SYMBOLIC_LOCK, single_threaded

__all__ = ["sweep", "SweepResult", "OptionalDependencyError", "DEFAULT_CHUNK_SIZE"]

DEFAULT_CHUNK_SIZE = 500
"""Grid points per task when ``chunk_size`` is not given."""

SCHEMA = "liecontrol.sweep/1"

_MAX_AXES = 3
_RTOL, _ATOL = 1e-10, 1e-12  # the tolerances of :func:`simulate`'s defaults, used by stroke sweeps
_LOCAL_COPIES = 4  # rebuilt systems kept per thread

RANK_ARRAYS = ("rank", "min_singular_value", "step", "bracket_generating", "close", "growth", "depth", "valid")
"""Arrays of a rank-test sweep, in order."""


# ============================================================================ grids


@dataclass(frozen=True)
class _Grid:
    """A parsed grid: axes, what each axis is, the points and parameter values of every grid point (C order)."""

    axes: OrderedDict[str, np.ndarray]
    kinds: dict[str, str]  # "state" | "param" | "stroke"
    points: np.ndarray  # (N, n)
    pmat: np.ndarray  # (p, N)
    base_point: np.ndarray  # (n,)
    base_params: dict[str, float]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(v.size for v in self.axes.values())

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def flat(self, name: str) -> np.ndarray:
        """The value of axis ``name`` at every grid point, shape ``(N,)``."""
        names = list(self.axes)
        mesh = np.meshgrid(*self.axes.values(), indexing="ij")
        return mesh[names.index(name)].ravel()


def _stroke_keywords(stroke: Callable[..., Any]) -> tuple[set[str], bool]:
    """Keyword names accepted by a stroke builder and whether it takes ``**kwargs``."""
    try:
        sig = inspect.signature(stroke)
    except (TypeError, ValueError):
        return set(), True
    names = {
        p.name for p in sig.parameters.values() if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
    }
    return names, any(p.kind == p.VAR_KEYWORD for p in sig.parameters.values())


def _parse_grid(
    system: DriftlessSystem,
    over: Any,
    at: Any,
    params: Any,
    *,
    max_axes: int = _MAX_AXES,
    stroke: Callable[..., Any] | None = None,
) -> _Grid:
    """Check ``over``, ``at`` and ``params`` and build the grid (see :func:`sweep`)."""
    if not isinstance(over, Mapping):
        raise InvalidInputError(
            f"`over` must be a mapping axis name -> 1-D array of values, e.g. {{'y': np.linspace(0.5, 2, 50)}}, "
            f"got {type(over).__name__}"
        )
    if not 1 <= len(over) <= max_axes:
        raise InvalidInputError(f"`over` must have 1 to {max_axes} axes, got {len(over)}")
    keywords, any_keyword = _stroke_keywords(stroke) if stroke is not None else (set(), False)
    axes: OrderedDict[str, np.ndarray] = OrderedDict()
    kinds: dict[str, str] = {}
    for name, raw in over.items():
        if not isinstance(name, str):
            raise InvalidInputError(f"`over`: axis names must be strings, got {name!r}")
        if name in system.state_names:
            kinds[name] = "state"
        elif name in system.param_names:
            kinds[name] = "param"
        elif stroke is not None and (name in keywords or (any_keyword and name.isidentifier())):
            kinds[name] = "stroke"
        else:
            valid = [f"state variables: {', '.join(system.state_names)}",
                     f"parameters: {', '.join(system.param_names) or '(none)'}"]
            if stroke is not None:
                valid.append(f"keywords of `stroke`: {', '.join(sorted(keywords)) or '(none)'}")
            raise InvalidInputError(
                f"`over` names unknown axis {name!r} for {system.name!r}; valid axes are the " + "; the ".join(valid)
            )
        try:
            values = np.array(raw, dtype=float)
        except (TypeError, ValueError):
            raise InvalidInputError(f"`over[{name!r}]` must be a 1-D array of numbers, got {raw!r}") from None
        if values.ndim != 1 or values.size == 0:
            raise InvalidInputError(
                f"`over[{name!r}]` must be a non-empty 1-D array of values, got shape {values.shape}"
            )
        if not np.all(np.isfinite(values)):
            raise InvalidInputError(f"`over[{name!r}]` contains non-finite values; give finite numbers")
        values.setflags(write=False)
        axes[name] = values

    # base point
    if at is None:
        base = np.array(system.default_point, dtype=float)
    elif isinstance(at, Mapping):
        clash = sorted(set(at) & set(axes))
        if clash:
            raise InvalidInputError(
                f"`at` and `over` both give {', '.join(map(repr, clash))}; an axis takes its values from `over`"
            )
        base = system.point(at)
    else:
        pts, single = system.points(at)
        if not single:
            raise InvalidInputError(
                f"`at` must be one point of shape ({system.dimension},) or a mapping name -> value; the grid "
                "points come from `over`"
            )
        base = pts[0].copy()

    # parameters
    if params is not None and not isinstance(params, Mapping):
        raise ParameterError(f"`params` must be a mapping parameter name -> value, got {type(params).__name__}")
    params = dict(params or {})
    clash = sorted(set(params) & set(axes))
    if clash:
        raise ParameterError(
            f"`params` and `over` both give {', '.join(map(repr, clash))}; a swept parameter takes its values "
            "from `over`"
        )
    for key, value in params.items():
        if np.ndim(value) != 0:
            raise ParameterError(
                f"`params[{key!r}]` must be a scalar in a sweep, got shape {np.shape(value)}; to vary a "
                "parameter, make it an axis of `over`"
            )
    pcol, _ = system.param_matrix(params)
    base_params = {nm: float(v) for nm, v in zip(system.param_names, pcol[:, 0])}

    shape = tuple(v.size for v in axes.values())
    npts = int(np.prod(shape))
    mesh = np.meshgrid(*axes.values(), indexing="ij")
    points = np.repeat(base[None, :], npts, axis=0)
    pmat = np.repeat(pcol, npts, axis=1)
    for (name, kind), grid_values in zip(kinds.items(), mesh):
        if kind == "state":
            points[:, system.state_names.index(name)] = grid_values.ravel()
        elif kind == "param":
            pmat[system.param_names.index(name), :] = grid_values.ravel()
    base.setflags(write=False)
    return _Grid(axes, kinds, points, pmat, base, base_params)


# ============================================================================ per-thread systems


_LOCAL = threading.local()


def _local_copy(system: DriftlessSystem) -> DriftlessSystem:
    """This thread's own rebuilt copy of ``system`` (its own CasADi Functions), cached by structure.

    Every chunk of a sweep is computed on such a copy, whichever executor runs
    it, so that results do not depend on the executor and no compiled CasADi
    Function is ever shared between threads.
    """
    _, digest = system.evaluator.structure()
    copies: OrderedDict[str, DriftlessSystem] | None = getattr(_LOCAL, "systems", None)
    if copies is None:
        copies = _LOCAL.systems = OrderedDict()
    if digest in copies:
        copies.move_to_end(digest)
        return copies[digest]
    copy = rebuild_system(system.__reduce__()[1][0])
    copies[digest] = copy
    if len(copies) > _LOCAL_COPIES:
        copies.popitem(last=False)
    return copy


def _evaluate_masked(
    system: DriftlessSystem, key: tuple[str, ...], pts: np.ndarray, pmat: np.ndarray, jit: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Values ``(N, K, n)`` of the canonical words ``key`` at ``pts`` and a mask ``(N,)`` of valid points.

    The same compiled (mapped) function as :meth:`DriftlessSystem.evaluate`,
    but a point outside the model's validity (a failed condition, or a
    non-finite bracket) is flagged instead of raising.
    """
    npts, n, k = pts.shape[0], system.dimension, len(key)
    with SYMBOLIC_LOCK:  # building functions is symbolic work; evaluating them is not
        fn = system.evaluator.compiled(key, jit) if npts == 1 else system.evaluator.mapped(key, npts, jit)
    values, validity = fn(pts.T, pmat)
    values = np.asarray(values).reshape(n, k, npts, order="F").transpose(2, 1, 0)  # (N, K, n)
    validity = np.asarray(validity).reshape(-1, npts)
    ok = np.isfinite(values).all(axis=(1, 2))
    if validity.size:
        ok &= (validity > 0).all(axis=0)
    return values, ok


# ============================================================================ rank tests


def _residuals(u: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """``u − B Bᵀ u`` for candidates ``u`` (M, K, n) and orthonormal bases ``B`` (M, n, n) (zero-padded)."""
    coef = np.einsum("mkn,mnr->mkr", u, basis)
    return u - np.einsum("mkr,mnr->mkn", coef, basis)


def _rank_chunk(
    system: DriftlessSystem, pts: np.ndarray, pmat: np.ndarray, top: int, adaptive: bool, tol: float,
    jit: bool = False,
) -> dict[str, np.ndarray]:
    """The rank test of :func:`rank_test` at every point of ``pts`` (N, n), vectorised over the points.

    The words every point needs (all of them for a fixed depth; up to the
    lowest depth where rank ``n`` is possible when adaptive) are evaluated at
    every point in one call; deeper levels, at the points still in play, one
    call per depth. The greedy pivoted Gram–Schmidt rule runs depth by depth
    on all points at once (a loop over candidates, not over points).
    """
    npts, n = pts.shape
    plan = rank_plan(system, top)
    levels = list(plan.levels)
    first = top if not adaptive else plan.first
    block: np.ndarray | None = None
    valid = np.ones(npts, bool)
    basis = np.zeros((npts, n, n))
    span = np.zeros((npts, n, n))  # normalised spanning columns, in the order they entered
    span_norms = np.zeros((npts, n))
    rank = np.zeros(npts, dtype=np.int64)
    scale = np.zeros(npts)
    rejected = np.zeros(npts)
    kept_min = np.full(npts, np.inf)
    growth = np.zeros((npts, top), dtype=np.int64)
    reached = np.zeros(npts, dtype=np.int64)
    playing = np.ones(npts, bool)
    for k in range(1, top + 1):
        idx = np.flatnonzero(playing & valid)
        if idx.size == 0:
            break
        reached[idx] = k
        level = levels[k - 1]
        if level:
            if k <= first:
                if block is None:  # every valid point is still in play up to `first`
                    block, ok = _evaluate_masked(system, plan.cumulative[first - 1], pts[idx], pmat[:, idx], jit)
                    valid[idx[~ok]] = False
                    block = np.where(ok[:, None, None], block, 0.0)
                    full = np.zeros((npts, *block.shape[1:]))
                    full[idx] = block
                    block = full
                    idx = idx[ok]
                vals = block[idx, plan.bounds[k - 1]: plan.bounds[k]]
            else:
                vals, ok = _evaluate_masked(system, level, pts[idx], pmat[:, idx], jit)
                valid[idx[~ok]] = False
                idx, vals = idx[ok], vals[ok]
            B, r, S, Sn = basis[idx], rank[idx], span[idx], span_norms[idx]
            sc, rej, kmin = scale[idx], rejected[idx], kept_min[idx]
            norms = np.linalg.norm(vals, axis=2)  # (M, K)
            sc = np.maximum(sc, norms.max(axis=1))
            pos = sc > 0
            safe_sc = np.where(pos, sc, 1.0)
            cand = pos[:, None] & (norms > tol * sc[:, None])
            small = np.where(~cand & pos[:, None], norms / safe_sc[:, None], 0.0)
            rej = np.maximum(rej, small.max(axis=1))
            u = np.where(cand[..., None], vals / np.where(cand, norms, 1.0)[..., None], 0.0)
            open_ = cand.copy()
            going = open_.any(axis=1) & (r < n)
            while going.any():
                g = np.flatnonzero(going)
                res = _residuals(u[g], B[g])
                rn = np.where(open_[g], np.linalg.norm(res, axis=2), -np.inf)
                best = rn.argmax(axis=1)  # first largest, as max() over the candidates in Hall order
                rb = rn[np.arange(g.size), best]
                enter = rb > tol
                e, be, col = g[enter], best[enter], r[g[enter]]
                B[e, :, col] = res[enter, be] / rb[enter, None]
                S[e, :, col] = u[e, be]
                Sn[e, col] = norms[e, be]
                kmin[e] = np.minimum(kmin[e], norms[e, be] / sc[e])
                open_[e, be] = False
                r[e] += 1
                going[g[~enter]] = False
                going[e] = open_[e].any(axis=1) & (r[e] < n)
            if open_.any():
                left = np.where(open_, np.linalg.norm(_residuals(u, B), axis=2), 0.0)
                rej = np.maximum(rej, left.max(axis=1))
            basis[idx], rank[idx], span[idx], span_norms[idx] = B, r, S, Sn
            scale[idx], rejected[idx], kept_min[idx] = sc, rej, kmin
        growth[idx, k - 1] = rank[idx]
        if adaptive:
            playing[idx[rank[idx] == n]] = False

    # after the last depth evaluated at a point its growth vector stays saturated
    for j in range(top):
        later = j >= reached
        growth[later, j] = rank[later]

    min_sv = np.zeros(npts)
    keep = span_norms > tol * scale[:, None]
    normed = np.where(keep[:, None, :], span, 0.0)
    for rk in np.unique(rank[valid]):
        if rk == 0:
            continue
        sel = valid & (rank == rk)
        sv = np.linalg.svd(normed[sel][:, :, :rk], compute_uv=False)
        min_sv[sel] = sv.min(axis=1)
    close = ((rank > 0) & (min_sv < CLOSE_FACTOR * tol)) | (kept_min < CLOSE_FACTOR * tol) | (
        rejected > tol / CLOSE_FACTOR
    )
    full = growth == n
    step = np.where(full.any(axis=1), full.argmax(axis=1) + 1, -1)
    bad = ~valid
    rank[bad], step[bad], growth[bad], reached[bad] = -1, -1, -1, -1
    min_sv[bad] = np.nan
    close[bad] = False
    return {
        "rank": rank,
        "min_singular_value": min_sv,
        "step": step.astype(np.int64),
        "bracket_generating": valid & (rank == n),
        "close": close,
        "growth": growth,
        "depth": reached,
        "valid": valid,
    }


# ============================================================================ strokes


def _prepare_simulation(system: DriftlessSystem, n_segments: int, npts: int, jit: bool = False) -> None:
    """Build (under the symbolic lock) every function :func:`simulate` will use for this batch."""
    with SYMBOLIC_LOCK:
        sim = simulator(system, _RTOL, _ATOL, WATCH_POINTS, jit)
        sim.stroke_function(n_segments, npts)
        system.evaluator.function(system.field_names)
        if npts > 1:
            system.evaluator.mapped(system.field_names, npts)


def _simulate_masked(
    system: DriftlessSystem, strokes: list[Stroke], pts: np.ndarray, pmat: np.ndarray, jit: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """End states ``(N, n)`` of one batched simulation and a mask of the runs that stayed valid.

    A batch that fails (a run leaves the model's validity, or the integrator
    fails) is split in halves until the failing runs are isolated; their end
    states are NaN.
    """
    npts, n = pts.shape
    final = np.full((npts, n), np.nan)
    _, ok = _evaluate_masked(system, system.field_names, pts, pmat)

    def run(idx: np.ndarray) -> None:
        if idx.size == 0:
            return
        _prepare_simulation(system, strokes[idx[0]].n_segments, idx.size, jit)
        try:
            res = simulate(
                system,
                [strokes[i] for i in idx],
                pts[idx],
                params={nm: pmat[j, idx] for j, nm in enumerate(system.param_names)},
                rtol=_RTOL,
                atol=_ATOL,
                jit=jit,
            )
        except (ValidityError, SimulationError):
            if idx.size == 1:
                ok[idx] = False
                return
            half = idx.size // 2
            run(idx[:half])
            run(idx[half:])
            return
        final[idx] = np.reshape(res.final, (idx.size, n))

    run(np.flatnonzero(ok))
    ok &= np.isfinite(final).all(axis=1)
    final[~ok] = np.nan
    return final, ok


def _stroke_chunk(
    system: DriftlessSystem, pts: np.ndarray, pmat: np.ndarray, strokes: tuple[Stroke, ...], index: np.ndarray,
    jit: bool = False,
) -> dict[str, np.ndarray]:
    """Simulated displacement of stroke ``strokes[index[i]]`` from ``pts[i]``, batched per segment count."""
    npts, n = pts.shape
    final = np.full((npts, n), np.nan)
    valid = np.zeros(npts, bool)
    per_point = [strokes[i] for i in index]
    counts = np.array([s.n_segments for s in per_point])
    for k in np.unique(counts):
        sel = np.flatnonzero(counts == k)
        f, ok = _simulate_masked(system, [per_point[i] for i in sel], pts[sel], pmat[:, sel], jit)
        final[sel], valid[sel] = f, ok
    out: dict[str, np.ndarray] = {}
    delta = final - pts
    for j, nm in enumerate(system.state_names):
        out[f"delta_{nm}"] = delta[:, j]
    out["final"] = final
    out["valid"] = valid
    return out


# ============================================================================ tasks


@dataclass(frozen=True)
class _Task:
    """One chunk of a sweep: picklable (the system travels as a serialised CasADi Function)."""

    system: DriftlessSystem
    kind: str  # "rank" | "stroke"
    points: np.ndarray  # (N, n)
    pmat: np.ndarray  # (p, N)
    top: int = 1
    adaptive: bool = False
    tol: float = DEFAULT_TOL
    strokes: tuple[Stroke, ...] = ()
    stroke_index: np.ndarray | None = None
    jit: bool = False


def _run_task_on_executor(task: _Task) -> dict[str, np.ndarray]:
    """:func:`_run_task` for an executor: the executor parallelises, so the chunk's batch runs on one thread."""
    with single_threaded():
        return _run_task(task)


def _run_task(task: _Task) -> dict[str, np.ndarray]:
    """Compute one chunk on this thread's own copy of the system."""
    system = _local_copy(task.system)
    if task.kind == "rank":
        return _rank_chunk(system, task.points, task.pmat, task.top, task.adaptive, task.tol, task.jit)
    assert task.stroke_index is not None
    return _stroke_chunk(system, task.points, task.pmat, task.strokes, task.stroke_index, task.jit)


def _progress_disable(progress: Any) -> bool | None:
    if progress is None:
        return None
    if isinstance(progress, (bool, np.bool_)):
        return not bool(progress)
    raise InvalidInputError(f"`progress` must be True, False or None (shown on a terminal), got {progress!r}")


def _execute(tasks: list[_Task], executor: Executor | None, progress: Any, desc: str) -> list[dict[str, np.ndarray]]:
    """Run the tasks (in this process or on ``executor``); results in task order."""
    from tqdm import tqdm

    disable = _progress_disable(progress)
    results: list[dict[str, np.ndarray] | None] = [None] * len(tasks)
    with tqdm(total=len(tasks), desc=desc, unit="chunk", disable=disable, file=sys.stderr) as bar:
        if executor is None:
            for i, task in enumerate(tasks):
                results[i] = _run_task(task)
                bar.update(1)
        else:
            futures: dict[Future, int] = {}
            try:
                for i, task in enumerate(tasks):
                    futures[executor.submit(_run_task_on_executor, task)] = i
                for fut in as_completed(futures):
                    results[futures[fut]] = fut.result()
                    bar.update(1)
            except BaseException:
                for fut in futures:
                    fut.cancel()
                raise
    return results  # type: ignore[return-value]


# ============================================================================ the result


def _jsonable(arr: np.ndarray) -> Any:
    if arr.dtype.kind == "f":
        return np.where(np.isfinite(arr), arr, None).tolist() if arr.size else []
    return arr.tolist()


@dataclass(frozen=True, repr=False)
class SweepResult:
    """Result of :func:`sweep`: arrays over a grid.

    Attributes
    ----------
    kind : str
        ``"rank"`` (rank-test figures) or ``"stroke"`` (simulated displacements).
    system : str
        Name of the system.
    axes : OrderedDict of str to numpy.ndarray
        Axis name -> values ``(n_a,)``, in order; the grid shape is
        ``shape = (n_1, …, n_d)``, point ``[i_1, …, i_d]`` has the values
        ``axes[a][i_a]``.
    axis_kinds : dict of str to str
        ``"state"``, ``"param"`` or ``"stroke"`` (a keyword of the stroke builder) per axis.
    data : dict of str to numpy.ndarray
        Arrays of shape ``shape`` (or ``shape + (extra,)``, see ``dims``).
        Rank tests: ``rank`` (int), ``min_singular_value`` (smallest
        normalised singular value of the spanning set, as
        :attr:`RankReport.min_singular_value`), ``step`` (int, −1 when full
        rank is not reached), ``bracket_generating``, ``close`` (bool),
        ``growth`` (int, ``shape + (D,)``: the growth vector, saturated after
        the last depth evaluated), ``depth`` (int, the largest depth
        evaluated, as :attr:`RankReport.depth`). Strokes: ``delta_<state>``
        (end − start) per state variable and ``final`` (``shape + (n,)``).
        Both: ``valid`` (bool), False at grid points outside the model's
        validity, where float arrays are NaN, int arrays −1 and bool
        arrays False.
    dims : dict of str to tuple of str
        Dimension names of every array: the axis names, then
        ``"bracket_depth"`` (``growth``) or ``"state"`` (``final``).
    coords : dict of str to numpy.ndarray
        Values along the extra dimensions: ``bracket_depth`` = 1…D, ``state`` = the state names.
    invalid_points : int
        Number of grid points outside the model's validity.
    point : dict of str to float
        The base point (coordinates that are not axes).
    params : dict of str to float
        The parameter values that are not axes.
    attrs : dict
        The settings: ``tol``, ``depth``, ``max_depth`` (rank tests), ``stroke`` (strokes), ``chunk_size``.
    """

    kind: str
    system: str
    axes: OrderedDict[str, np.ndarray]
    axis_kinds: dict[str, str]
    data: dict[str, np.ndarray]
    dims: dict[str, tuple[str, ...]]
    coords: dict[str, np.ndarray]
    invalid_points: int
    point: dict[str, float]
    params: dict[str, float]
    attrs: dict[str, Any] = field(default_factory=dict)

    # ------------------------------------------------------------- access
    @property
    def shape(self) -> tuple[int, ...]:
        """The grid shape ``(n_1, …, n_d)``."""
        return tuple(v.size for v in self.axes.values())

    @property
    def size(self) -> int:
        """Number of grid points."""
        return int(np.prod(self.shape))

    def __getitem__(self, name: str) -> np.ndarray:
        """``result["rank"]`` is ``result.data["rank"]``."""
        if name not in self.data:
            raise KeyError(f"{name!r}; the arrays are: {', '.join(self.data)}")
        return self.data[name]

    def __repr__(self) -> str:
        grid = " × ".join(f"{nm}[{v.size}]" for nm, v in self.axes.items())
        what = "rank test" if self.kind == "rank" else "stroke displacement"
        parts = [f"{what} of {self.system!r} over {grid} ({self.size} points)", "arrays: " + ", ".join(self.data)]
        valid = self.data["valid"]
        if self.kind == "rank" and valid.any():
            ranks, counts = np.unique(self.data["rank"][valid], return_counts=True)
            parts.append("rank " + ", ".join(f"{r} at {c}" for r, c in zip(ranks[::-1], counts[::-1])))
            nclose = int(self.data["close"].sum())
            if nclose:
                parts.append(f"{nclose} close decision(s)")
        elif self.kind == "stroke" and valid.any():
            deltas = [k for k in self.data if k.startswith("delta_")]
            parts.append(
                ", ".join(
                    f"{k} in [{np.nanmin(self.data[k]):.3g}, {np.nanmax(self.data[k]):.3g}]" for k in deltas
                )
            )
        if self.invalid_points:
            parts.append(
                f"{self.invalid_points} invalid point(s) outside the model's validity (valid False; NaN in float "
                "arrays, -1 in integer arrays)"
            )
        return "SweepResult(" + "; ".join(parts) + ")"

    # ------------------------------------------------------------- exports
    def _columns(self) -> list[tuple[str, np.ndarray]]:
        """Long-format columns: axes, then data (extra dimensions spread over several columns)."""
        mesh = np.meshgrid(*self.axes.values(), indexing="ij")
        cols = [(nm, m.ravel()) for nm, m in zip(self.axes, mesh)]
        for key, arr in self.data.items():
            dims = self.dims[key]
            if len(dims) == len(self.axes):
                cols.append((key, arr.ravel()))
                continue
            extra = dims[-1]
            flat = arr.reshape(self.size, -1)
            for j, label in enumerate(self.coords[extra]):
                cols.append((f"{key}_{label}", flat[:, j]))
        return cols

    def to_csv(self, path: str | os.PathLike[str] | TextIO) -> None:
        """Write the result in long format: one row per grid point, the axis columns then the data columns.

        Parameters
        ----------
        path : str, path-like or text file
            Where to write. ``growth`` becomes ``growth_1 … growth_D`` and
            ``final`` becomes ``final_<state>``; NaN is written ``nan``,
            booleans ``True``/``False``; floats are written exactly (``repr``).
        """
        cols = self._columns()

        def cell(v: Any) -> str:
            if isinstance(v, (bool, np.bool_)):
                return "True" if v else "False"
            if isinstance(v, (float, np.floating)):
                return repr(float(v))
            return str(v)

        def write(fh: TextIO) -> None:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow([nm for nm, _ in cols])
            for i in range(self.size):
                w.writerow([cell(c[i]) for _, c in cols])

        if hasattr(path, "write"):
            write(path)  # type: ignore[arg-type]
            return
        try:
            with open(path, "w", newline="", encoding="utf-8") as fh:  # type: ignore[arg-type]
                write(fh)
        except OSError as exc:
            raise InvalidInputError(f"`path`: cannot write {str(path)!r}: {exc.strerror or exc}") from None

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dictionary (schema ``liecontrol.sweep/1``); NaN becomes ``None``."""
        return {
            "schema": SCHEMA,
            "kind": self.kind,
            "system": self.system,
            "axes": {nm: v.tolist() for nm, v in self.axes.items()},
            "axis_kinds": dict(self.axis_kinds),
            "shape": list(self.shape),
            "point": dict(self.point),
            "params": dict(self.params),
            "attrs": json.loads(json.dumps(self.attrs, default=str)),
            "invalid_points": self.invalid_points,
            "dims": {k: list(v) for k, v in self.dims.items()},
            "coords": {k: v.tolist() for k, v in self.coords.items()},
            "data": {k: _jsonable(v) for k, v in self.data.items()},
        }

    def to_xarray(self) -> Any:
        """The result as an ``xarray.Dataset`` (axes and extra dimensions as coordinates).

        Raises
        ------
        OptionalDependencyError
            When xarray is not installed.
        """
        try:
            import xarray as xr
        except ImportError:
            raise OptionalDependencyError(
                "SweepResult.to_xarray / to_netcdf need the optional package xarray: pip install xarray"
            ) from None
        clash = sorted(set(self.axes) & set(self.data))
        if clash:
            raise InvalidInputError(
                f"axis name(s) {', '.join(clash)} are also names of result arrays; rename the axis to export to xarray"
            )
        coords: dict[str, Any] = {nm: (nm, np.asarray(v)) for nm, v in self.axes.items()}
        for nm, v in self.coords.items():
            coords[nm] = (nm, np.asarray(v))
        variables = {k: (self.dims[k], v) for k, v in self.data.items()}
        attrs = {
            "schema": SCHEMA,
            "kind": self.kind,
            "system": self.system,
            "invalid_points": self.invalid_points,
            "axis_kinds": json.dumps(self.axis_kinds),
            "point": json.dumps(self.point),
            "params": json.dumps(self.params),
            "settings": json.dumps(self.attrs, default=str),
        }
        return xr.Dataset(variables, coords=coords, attrs=attrs)

    def to_netcdf(self, path: str | os.PathLike[str]) -> None:
        """Write :meth:`to_xarray` to a netCDF file (booleans stored as 0/1 bytes).

        Raises
        ------
        OptionalDependencyError
            When xarray (or every netCDF backend: netCDF4, h5netcdf, scipy) is missing.
        """
        ds = self.to_xarray()
        for k in list(ds.data_vars):
            if ds[k].dtype == bool:
                ds[k] = ds[k].astype(np.int8)
                ds[k].attrs["boolean"] = 1
            elif ds[k].dtype.kind == "i":
                ds[k] = ds[k].astype(np.int32)
        if "state" in ds.coords:
            ds = ds.assign_coords(state=[str(s) for s in ds["state"].values])
        try:
            ds.to_netcdf(path)
        except (ValueError, ImportError) as exc:
            if "engine" in str(exc) or isinstance(exc, ImportError):
                raise OptionalDependencyError(
                    f"no netCDF backend for xarray is installed ({exc}); pip install netCDF4 (or scipy)"
                ) from None
            raise
        except OSError as exc:
            raise InvalidInputError(f"`path`: cannot write {str(path)!r}: {exc.strerror or exc}") from None

    # ------------------------------------------------------------- plot
    def plot(self, path: str | os.PathLike[str], quantity: str | None = None) -> Path:
        """Save a figure of the sweep (matplotlib, Agg; never shown).

        Parameters
        ----------
        path : str or path-like
            The image file (format from the extension, e.g. ``.png``, ``.pdf``).
        quantity : str, optional
            The array to draw. By default: for rank tests the smallest
            normalised singular value (log colour scale) and the rank side by
            side; for strokes the ``delta_<state>`` of largest magnitude.

        Returns
        -------
        pathlib.Path
            The file written.

        Notes
        -----
        A 2-D grid gives heat maps (``pcolormesh``, first axis horizontal); a
        1-D grid gives curves. Invalid grid points are left blank.
        """
        try:
            import matplotlib
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm
            from matplotlib.figure import Figure
        except ImportError:
            raise OptionalDependencyError(
                "SweepResult.plot needs the optional package matplotlib: pip install matplotlib"
            ) from None
        live = [(nm, v) for nm, v in self.axes.items() if v.size > 1] or list(self.axes.items())[:1]
        if len(live) > 2:
            raise InvalidInputError(
                f"`plot` draws 1-D and 2-D grids; this one has {len(live)} axes with more than one value — "
                "sweep a 2-D slice"
            )
        scalars = [k for k, d in self.dims.items() if len(d) == len(self.axes)]
        if quantity is None:
            if self.kind == "rank":
                names = ["min_singular_value", "rank"]
            else:
                deltas = [k for k in scalars if k.startswith("delta_")]
                mags = [float(np.nanmax(np.abs(self.data[k]))) if self.data["valid"].any() else 0.0 for k in deltas]
                names = [deltas[int(np.argmax(mags))]]
        else:
            if quantity not in scalars:
                raise InvalidInputError(
                    f"`quantity` must be one of the scalar arrays {', '.join(scalars)}, got {quantity!r}"
                )
            names = [quantity]
        keep = [list(self.axes).index(nm) for nm, _ in live]
        drop = tuple(i for i in range(len(self.axes)) if i not in keep)
        valid = self.data["valid"].squeeze(axis=drop) if drop else self.data["valid"]

        fig = Figure(figsize=(5.6 * len(names), 4.4), layout="constrained")
        FigureCanvasAgg(fig)
        for i, name in enumerate(names):
            ax = fig.add_subplot(1, len(names), i + 1)
            arr = self.data[name]
            arr = arr.squeeze(axis=drop) if drop else arr
            values = np.where(valid, arr.astype(float), np.nan)
            log = name == "min_singular_value"
            positive = values[np.isfinite(values) & (values > 0)]
            if log and positive.size:
                lo_v, hi_v = float(positive.min()), float(positive.max())
                norm = LogNorm(vmin=lo_v, vmax=hi_v if hi_v > lo_v else lo_v * 1.01)
                shown = np.where(values > 0, values, np.nan) if len(live) == 1 else values
            else:
                norm, shown = None, values
            label = name.replace("_", " ")
            if len(live) == 2:
                (xn, xv), (yn, yv) = live
                masked = np.ma.masked_invalid(shown.T)
                cmap = matplotlib.colormaps["viridis"].with_extremes(bad="white", under="black")
                if name == "rank":
                    finite = values[np.isfinite(values)]
                    lo, hi = (int(finite.min()), int(finite.max())) if finite.size else (0, 1)
                    count = hi - lo + 1
                    colours = matplotlib.colormaps["viridis"](np.linspace(0.0, 1.0, count) if count > 1 else [1.0])
                    cmap = ListedColormap(colours).with_extremes(bad="white")
                    bounds = BoundaryNorm(np.arange(lo - 0.5, hi + 1.0), count)
                    mesh = ax.pcolormesh(xv, yv, masked, shading="nearest", cmap=cmap, norm=bounds)
                    fig.colorbar(mesh, ax=ax, label=label, ticks=range(lo, hi + 1))
                else:
                    mesh = ax.pcolormesh(xv, yv, masked, shading="nearest", cmap=cmap, norm=norm)
                    fig.colorbar(mesh, ax=ax, label=label + (" (log)" if log and norm is not None else ""),
                                 extend="min" if log and norm is not None else "neither")
                ax.set_xlabel(xn)
                ax.set_ylabel(yn)
            else:
                (xn, xv), = live
                if name == "rank":
                    ax.step(xv, shown, where="mid")
                    finite = shown[np.isfinite(shown)]
                    if finite.size:
                        lo, hi = int(finite.min()), int(finite.max())
                        ax.set_yticks(range(lo, hi + 1))
                        ax.set_ylim(lo - 0.5, hi + 0.5)
                else:
                    ax.plot(xv, shown, marker="." if xv.size <= 60 else None)
                if log and norm is not None:
                    ax.set_yscale("log")
                ax.set_xlabel(xn)
                ax.set_ylabel(label)
                ax.grid(True, alpha=0.3)
            ax.set_title(label)
        title = f"{self.system}: {'rank test' if self.kind == 'rank' else 'stroke displacement'}"
        if self.invalid_points:
            title += f" ({self.invalid_points} invalid points blank)"
        fig.suptitle(title)
        out = Path(path)
        try:
            fig.savefig(out, dpi=120)
        except OSError as exc:
            raise InvalidInputError(f"`path`: cannot write {str(path)!r}: {exc.strerror or exc}") from None
        return out


# ============================================================================ sweep


def _chunks(npts: int, chunk_size: int) -> list[slice]:
    return [slice(i, min(i + chunk_size, npts)) for i in range(0, npts, chunk_size)]


def _strokes_for_grid(
    system: DriftlessSystem, stroke: Any, grid: _Grid
) -> tuple[tuple[Stroke, ...], np.ndarray, Any]:
    """The distinct strokes of the grid and, per grid point, the index of its stroke."""
    if isinstance(stroke, Stroke):
        stroke.for_system(system)
        return (stroke,), np.zeros(grid.size, dtype=np.int64), stroke.to_dict()
    if not callable(stroke):
        raise InvalidInputError(
            f"`stroke` must be a Stroke or a callable stroke(**keywords) -> Stroke, got {type(stroke).__name__}"
        )
    names = [nm for nm, kind in grid.kinds.items() if kind == "stroke"]
    columns = [grid.flat(nm) for nm in names]
    built: dict[tuple[float, ...], int] = {}
    strokes: list[Stroke] = []
    index = np.empty(grid.size, dtype=np.int64)
    for i in range(grid.size):
        key = tuple(float(c[i]) for c in columns)
        if key not in built:
            kwargs = dict(zip(names, key))
            try:
                made = stroke(**kwargs)
            except TypeError as exc:
                raise InvalidInputError(
                    f"`stroke`: stroke(**{kwargs!r}) failed ({exc}); the axes of `over` that are not state "
                    "variables or parameters are passed to `stroke` as keywords"
                ) from exc
            if not isinstance(made, Stroke):
                raise InvalidInputError(
                    f"`stroke` must return a Stroke; stroke(**{kwargs!r}) returned {type(made).__name__}"
                )
            made.for_system(system)
            built[key] = len(strokes)
            strokes.append(made)
        index[i] = built[key]
    label = getattr(stroke, "__qualname__", None) or type(stroke).__name__
    return tuple(strokes), index, f"callable {label}({', '.join(names)})"


def sweep(
    system: DriftlessSystem,
    over: Mapping[str, Any],
    *,
    at: Mapping[str, float] | Sequence[float] | np.ndarray | None = None,
    params: Mapping[str, float] | None = None,
    stroke: Stroke | Callable[..., Stroke] | None = None,
    depth: int | None = None,
    max_depth: int = 6,
    tol: float | None = None,
    executor: Executor | str | None = "auto",
    chunk_size: int | None = None,
    progress: bool | None = None,
    jit: bool = False,
) -> SweepResult:
    """Rank tests or stroke displacements at every point of a grid.

    Parameters
    ----------
    system : DriftlessSystem
        The system.
    over : mapping of str to array_like (n_a,)
        One to three axes: name -> 1-D array of values. The grid is their
        Cartesian product (``indexing="ij"``: grid shape ``(n_1, …, n_d)``).
        An axis is a state variable, a parameter, or (when ``stroke`` is a
        callable) a keyword argument of ``stroke``.
    at : mapping or array_like (n,), optional
        The base point: coordinates that are not axes (default: the
        system's default point; a mapping names some coordinates of it).
    params : mapping of str to float, optional
        Values of the parameters that are not axes (scalars); the others take
        their defaults.
    stroke : Stroke or callable, optional
        Without it, the rank test of :func:`rank_test` at every grid point.
        With a :class:`Stroke`, its simulated displacement from every grid
        point; with a callable ``stroke(**keywords) -> Stroke``, the stroke
        built from the grid point's values of the axes that are keywords of
        ``stroke`` (built in this process, so a lambda works with any
        executor).
    depth, max_depth, tol
        As in :func:`rank_test` (rank tests only): exactly the words up to
        ``depth``, or raise the depth until full rank or ``max_depth``;
        relative tolerance ``tol`` (default 1e-8).
    executor : concurrent.futures.Executor, "auto" or None, default "auto"
        Where the chunks run: a process pool, a thread pool, a Dask
        ``Client.get_executor()``, … ``None``: in this process, one after the
        other. ``"auto"``: in this process, each chunk's batch evaluated on
        CasADi threads, one per CPU (``$LIECONTROL_THREADS`` to choose; a
        100 × 100 rank map of the Purcell swimmer is then faster than on a
        process pool, which pays about a second of worker start-up and
        recompilation). Chunks run by an executor use one thread each. The
        results are identical whichever executor runs them.
    chunk_size : int, optional
        Grid points per task (default :data:`DEFAULT_CHUNK_SIZE` = 500).
    progress : bool, optional
        A progress bar (tqdm, on stderr) over the chunks: shown when True,
        hidden when False, and when None only if stderr is a terminal.
    jit : bool, default False
        Natively compiled brackets or right-hand side (see :func:`rank_test`
        and :func:`simulate`); the results agree with the virtual machine's
        to rounding.

    Returns
    -------
    SweepResult
        Arrays with the grid shape. Rank tests: ``rank``,
        ``min_singular_value``, ``step`` (−1: not reached),
        ``bracket_generating``, ``close``, ``growth`` (extra last axis of
        length D, the largest depth evaluated), ``depth``, ``valid``.
        Strokes: ``delta_<state>`` per state variable, ``final`` (extra last
        axis n), ``valid``.

    Raises
    ------
    InvalidInputError
        For an unknown axis (the message lists the valid ones), empty or
        non-finite axis values, more than three axes, a parameter given both
        in ``params`` and ``over``, ``depth``/``tol`` with a stroke, a bad
        ``executor``, ``chunk_size`` or ``progress``.

    Notes
    -----
    Grid points outside the model's validity (a declared validity condition
    fails, or the brackets are not finite; for strokes also a run that leaves
    the validity or fails to integrate) do not stop the sweep: ``valid`` is
    False there, float arrays are NaN, integer arrays −1, boolean arrays
    False; :attr:`SweepResult.invalid_points` counts them. Every other value
    is finite.

    Rank tests are vectorised: for each depth the Hall words of that depth
    are evaluated at all points of a chunk in one call of the compiled
    (mapped) bracket function, and the greedy pivoted Gram–Schmidt rule of
    :func:`rank_test` runs on all points at once. With ``depth=None`` a point
    leaves the computation once it reaches full rank; its growth vector is
    reported saturated at the later depths.

    Each chunk is computed on a copy of the system rebuilt from its pickled
    form (a serialised CasADi Function), one copy per thread: no compiled
    function is shared between threads, and the serial, thread, process and
    Dask runs evaluate the same functions.
    """
    check_system(system)
    if stroke is not None and not isinstance(stroke, Stroke) and not callable(stroke):
        raise InvalidInputError(
            f"`stroke` must be a Stroke or a callable stroke(**keywords) -> Stroke, got {type(stroke).__name__}"
        )
    if not isinstance(jit, (bool, np.bool_)):
        raise InvalidInputError(f"`jit` must be True or False, got {jit!r}")
    jit = bool(jit)
    builder = stroke if stroke is not None and not isinstance(stroke, Stroke) else None
    grid = _parse_grid(system, over, at, params, stroke=builder)
    if isinstance(executor, str):
        if executor != "auto":
            raise InvalidInputError(f"`executor` must be an Executor, 'auto' or None, got {executor!r}")
        executor = None  # this process; batches run on CasADi threads (see _threads.map_threads)
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise InvalidInputError(
            f"`executor` must be a concurrent.futures.Executor (with submit), got {type(executor).__name__}"
        )
    size = DEFAULT_CHUNK_SIZE if chunk_size is None else positive_int(chunk_size, "chunk_size")
    _progress_disable(progress)

    system.evaluator.structure()  # serialise once, in this thread, before tasks are pickled or run elsewhere
    attrs: dict[str, Any] = {"chunk_size": size}
    slices = _chunks(grid.size, size)
    if stroke is None:
        tol_v = DEFAULT_TOL if tol is None else unit_interval(tol, "tol", " (a relative tolerance, e.g. 1e-8)")
        if depth is not None:
            top, adaptive = positive_int(depth, "depth"), False
        else:
            top, adaptive = positive_int(max_depth, "max_depth"), True
        attrs.update(tol=tol_v, depth=depth, max_depth=top if adaptive else None)
        tasks = [_Task(system, "rank", grid.points[s], grid.pmat[:, s], top, adaptive, tol_v, jit=jit) for s in slices]
    else:
        if depth is not None or tol is not None:
            raise InvalidInputError(
                "`depth` and `tol` set the rank test; they cannot be combined with `stroke` (a stroke sweep "
                "simulates the stroke)"
            )
        strokes, index, label = _strokes_for_grid(system, stroke, grid)
        attrs.update(stroke=label, rtol=_RTOL, atol=_ATOL)
        tasks = []
        for s in slices:
            local = index[s]
            used, inverse = np.unique(local, return_inverse=True)
            tasks.append(
                _Task(system, "stroke", grid.points[s], grid.pmat[:, s], strokes=tuple(strokes[i] for i in used),
                      stroke_index=inverse.astype(np.int64), jit=jit)
            )

    results = _execute(tasks, executor, progress, f"sweep {system.name}")
    merged = {k: np.concatenate([r[k] for r in results], axis=0) for k in results[0]}
    names = tuple(grid.axes)
    data: dict[str, np.ndarray] = {}
    dims: dict[str, tuple[str, ...]] = {}
    coords: dict[str, np.ndarray] = {}
    valid = merged["valid"]
    if stroke is None:
        reached = merged["depth"][valid]
        width = int(reached.max()) if reached.size else merged["growth"].shape[1]
        merged["growth"] = merged["growth"][:, :width]
        coords["bracket_depth"] = np.arange(1, width + 1)
        order = RANK_ARRAYS
    else:
        coords["state"] = np.array(system.state_names)
        order = tuple(merged)
    for key in order:
        arr = merged[key]
        data[key] = arr.reshape(grid.shape + arr.shape[1:])
        extra = {"growth": ("bracket_depth",), "final": ("state",)}.get(key, ())
        dims[key] = names + extra
    for arr in data.values():
        arr.setflags(write=False)
    return SweepResult(
        kind="rank" if stroke is None else "stroke",
        system=system.name,
        axes=grid.axes,
        axis_kinds=dict(grid.kinds),
        data=data,
        dims=dims,
        coords=coords,
        invalid_points=int((~valid).sum()),
        point={nm: float(v) for nm, v in zip(system.state_names, grid.base_point) if nm not in grid.axes},
        params={nm: v for nm, v in grid.base_params.items() if nm not in grid.axes},
        attrs=attrs,
    )
