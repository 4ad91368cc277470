"""The native stroke integrator: Dormand–Prince 8(5,3) in C around a system's generated functions, built and called.

The integrator's C source is :mod:`liecontrol._dop853` (HNW II.10 with the step control and starting step of
II.4). It runs around the C code CasADi generates for four functions of a system:

- the fields ``(x, p, q) -> (G(x), validity values)``, from which the C code forms the right-hand side ``T·G(x)u``
  of a segment on its normalised time ``s ∈ [0, 1]`` (so a segment starts from the fields of the step that ended
  the previous one), with the validity values (min over each condition's expressions) computed from the same
  subexpressions (a swimmer's resistance matrix serves both): every state where a step evaluates the field is
  checked, and only a step where one fails has its watch points checked (by dense output; all watch points when
  the trajectory is asked for);
- the validity function ``(x, p, q) -> validity values`` (the watch points);
- the turning ``(x, u, τ, p, q) -> τκ`` of :func:`liecontrol._simulate.turning_function` (the up-front work
  estimate; a segment whose control is a multiple of an earlier one's scales that one's, κ being homogeneous in
  ``u``);
- ``(p) -> q``, the subexpressions of the three in the parameters alone (:mod:`liecontrol._hoist`), once per
  stroke.

A stroke's first segment starts with one step over the whole segment when it turns by less than
:data:`WHOLE_TURN`, else with the starting step of HNW II.4; later segments start with the step the previous one
ended with.

One library per model and machine (cached on disk by :mod:`liecontrol._jit` under the model's structure digest,
:data:`VERSION` and, where it is built for this CPU, the CPU's digest); tolerances, watch points and the step
budget are runtime arguments. The library is re-entrant (the work arrays of a call are its own), and ctypes
releases the GIL during a call, so batches are split over :func:`~liecontrol._threads.map_threads` Python threads.
"""

from __future__ import annotations

import ctypes
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from . import _jit
from ._dop853 import WHOLE_TURN, c_source, coefficients
from ._hoist import Hoisted, hoist
from ._system import DriftlessSystem
from ._threads import SYMBOLIC_LOCK, casadi_name, map_threads

__all__ = ["VERSION", "NativeIntegrator", "native_integrator", "coefficients", "c_source", "WHOLE_TURN", "Outcome",
           "OK", "INVALID", "NONFINITE", "STEPS", "SMALL", "BUDGET", "INTERPOLATE", "STEP_TO_WATCH"]

VERSION = "dop853-c-10"
"""Version of the generated integrator code (part of the cache key)."""

OK, INVALID, NONFINITE, STEPS, SMALL, BUDGET = 0, 1, 2, 3, 4, 5
"""Status of a run: done; a validity condition fails at a watch point (or at the start); the state or the fields
are not finite; more than ``max_steps`` steps between two watch points; the step size fell below roundoff; a
segment's estimated work is above the budget (nothing integrated)."""

INTERPOLATE, STEP_TO_WATCH = 0, 1
"""How the watch points are reached: by the dense output of order 7 (the steps ignore them), or by steps that
end on every watch point."""

COMPILE_SECONDS = 3.0
"""Estimated compile time of a model's library (its three generated functions compile in parallel with the
integrator, at ``-O2`` up to :data:`liecontrol._compile.OPTIMISE_LIMIT` instructions): about 3 s for
``purcell-wall`` on an idle core (8-12 s measured with the machine's two cores shared by four jobs). Automatic mode
starts the background build once the virtual machine has spent a tenth of it (:class:`liecontrol._jit.Heat`)."""

BATCH_PER_THREAD = 8
"""Runs per thread below which a batch is not split over threads (a thread costs about 0.1 ms)."""


@dataclass
class Outcome:
    """What one batch call of :meth:`NativeIntegrator.run` returns.

    Attributes
    ----------
    ends : numpy.ndarray, shape (N, K, n)
        The state at the end of every segment (up to the failing one of a failed run).
    grid : numpy.ndarray or None, shape (N, K, G, n)
        The states at the watch points (``dense`` asked), else None.
    turn : numpy.ndarray, shape (N, K)
        Radians by which each segment's velocity turns (:func:`liecontrol._simulate.turning_function`).
    status : numpy.ndarray of int, shape (N,)
        :data:`OK`, :data:`INVALID`, :data:`NONFINITE`, :data:`STEPS`, :data:`SMALL` per run.
    where : numpy.ndarray of int, shape (N,)
        The failing segment of a failed run (-1: its start state).
    counts : numpy.ndarray of int, shape (3,)
        Right-hand side evaluations, accepted and rejected steps of the whole call.
    refused : bool
        A segment turns by more than the limit: nothing was integrated (:data:`BUDGET`).
    """

    ends: np.ndarray
    grid: np.ndarray | None
    turn: np.ndarray
    status: np.ndarray
    where: np.ndarray
    counts: np.ndarray
    refused: bool = False


_P = ctypes.c_void_p
_I, _D = ctypes.c_int, ctypes.c_double
_FROM_BUFFER, _ADDRESS = ctypes.c_char.from_buffer, ctypes.addressof


def _pointer(a: np.ndarray) -> int:
    """The address of a C-contiguous array's data (a third of the cost of ``a.ctypes.data`` for writable ones)."""
    return _ADDRESS(_FROM_BUFFER(a)) if a.flags.writeable and a.size else a.ctypes.data


class _Addresses:
    """Addresses of read-only arrays seen recently (a stroke's controls and durations), each held while cached."""

    def __init__(self, size: int = 64) -> None:
        self._size = size
        self._seen: dict[int, tuple[np.ndarray, int]] = {}

    def __call__(self, a: np.ndarray) -> int:
        hit = self._seen.get(id(a))
        if hit is not None and hit[0] is a:
            return hit[1]
        if a.flags.writeable:
            return _pointer(a)
        if len(self._seen) >= self._size:
            self._seen.clear()
        ptr = a.ctypes.data
        self._seen[id(a)] = (a, ptr)
        return ptr


class NativeIntegrator:
    """Compiled DOP853 integration of one system's strokes, called through ctypes (re-entrant, thread-safe).

    Parameters
    ----------
    path : pathlib.Path
        The shared library.
    prefix : str
        The C prefix of its functions.
    sizes : tuple of int
        ``(n, m, p, c)``: states, inputs, parameters, validity conditions.
    """

    def __init__(self, path: Path, prefix: str, sizes: tuple[int, int, int, int]) -> None:
        lib = ctypes.CDLL(str(path))
        self.path = path
        self.n, self.m, self.np, self.nc = sizes
        self._run = getattr(lib, f"{prefix}_strokes")
        self._run.restype = _I
        self._run.argtypes = [_I] * 7 + [_P] * 4 + [_D] * 4 + [_I] + [_P] * 6
        self._seg = getattr(lib, f"{prefix}_segment")
        self._seg.restype = _I
        self._seg.argtypes = [_I] * 5 + [_P, _P, _D, _P, _D, _D, _D, _I, _P, _P, _P, _P]
        self._lib = lib
        self._address = _Addresses()  # read-only arrays keep their data: a stroke's controls and durations

    def run(
        self, X0: np.ndarray, U: np.ndarray, T: np.ndarray, P: np.ndarray, *, rtol: float, atol: float,
        points: int, max_steps: int, limit: float, dense: bool, mode: int = INTERPOLATE,
        threads: int | None = None,
    ) -> Outcome:
        """Integrate ``N`` strokes of ``K`` segments, watching validity at ``points`` points per segment.

        Parameters
        ----------
        X0 : numpy.ndarray, shape (N, n)
            Start states.
        U : numpy.ndarray, shape (N, K, m)
            Controls (``(K, m)`` for one stroke).
        T : numpy.ndarray, shape (N, K)
            Durations (``(K,)`` for one stroke).
        P : numpy.ndarray, shape (N, p)
            Parameters.
        rtol, atol : float
            Tolerances of the step-size control (the error norm of HNW II.4, componentwise
            ``atol + rtol·max(|y|, |y_new|)``).
        points : int
            Watch points per segment.
        max_steps : int
            Steps allowed between two watch points.
        limit : float
            Radians of turning above which a segment is refused before integrating (see :class:`Outcome`).
        dense : bool
            Return the states at the watch points.
        mode : int, default INTERPOLATE
            :data:`INTERPOLATE` or :data:`STEP_TO_WATCH`.
        threads : int, optional
            Threads to split the batch over (default :func:`~liecontrol._threads.map_threads`).

        Returns
        -------
        Outcome
        """
        N, K = (1, T.shape[0]) if T.ndim == 1 else T.shape
        n, m, q, G = self.n, self.m, self.np, int(points)
        if not (X0.flags.c_contiguous and U.flags.c_contiguous and T.flags.c_contiguous and P.flags.c_contiguous
                and X0.dtype == U.dtype == T.dtype == P.dtype == float):
            X0, U, T, P = (np.ascontiguousarray(a, dtype=float) for a in (X0, U, T, P))
        if threads is None:  # a batch too small to split does not ask how many threads there are
            threads = 1 if N < 2 * BATCH_PER_THREAD else map_threads()
        threads = max(1, min(threads, N // BATCH_PER_THREAD))
        size = N * K * (n + 1)
        # one zeroed buffer: the segment ends (N, K, n), the turning (N, K), then as int64 the status (N), where (N)
        # and the counts (threads, 3); 0.0 and the int64 0 are the same bytes
        buf = np.zeros(size + 2 * N + 3 * threads)
        info = buf[size:].view(np.int64)
        grid = np.full((N, K, G, n), np.nan) if dense else None
        address = self._address
        x0, u, t, p = _pointer(X0), address(U), address(T), _pointer(P)
        e, g = _pointer(buf), None if grid is None else _pointer(grid)
        r, io = e + 8 * N * K * n, e + 8 * size
        wh, co = io + 8 * N, io + 16 * N
        if threads == 1:
            codes = [self._run(N, K, G, n, m, q, self.nc, x0, u, t, p, rtol, atol, float(max_steps), limit, mode, e,
                               g, r, io, wh, co)]
        else:
            codes = [0] * threads

            def chunk(i: int, a: int, b: int) -> None:
                codes[i] = self._run(
                    b - a, K, G, n, m, q, self.nc, x0 + 8 * a * n, u + 8 * a * K * m, t + 8 * a * K,
                    p + 8 * a * q, rtol, atol, float(max_steps), limit, mode, e + 8 * a * K * n,
                    None if g is None else g + 8 * a * K * G * n, r + 8 * a * K, io + 8 * a, wh + 8 * a, co + 24 * i,
                )

            bounds = [N * i // threads for i in range(threads + 1)]
            workers = [threading.Thread(target=chunk, args=(i, bounds[i], bounds[i + 1])) for i in range(1, threads)]
            for w in workers:
                w.start()
            chunk(0, 0, bounds[1])
            for w in workers:
                w.join()
        if min(codes) < 0:
            raise MemoryError("the native stroke integrator could not allocate its work arrays")
        ends, turn = buf[: N * K * n].reshape(N, K, n), buf[N * K * n : size].reshape(N, K)
        counts = info[2 * N :].reshape(threads, 3).sum(axis=0) if threads > 1 else info[2 * N :]
        return Outcome(ends, grid, turn, info[:N], info[N : 2 * N], counts, refused=BUDGET in codes)

    def segment(
        self, x: np.ndarray, u: np.ndarray, tau: float, p: np.ndarray, *, rtol: float, atol: float, points: int,
        max_steps: int, mode: int = INTERPOLATE,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        """One segment integrated through, with the validity values at its watch points.

        Parameters
        ----------
        x : numpy.ndarray, shape (n,)
        u : numpy.ndarray, shape (m,)
        tau : float
            Duration.
        p : numpy.ndarray, shape (p,)
        rtol, atol, points, max_steps, mode
            As in :meth:`run`.

        Returns
        -------
        end : numpy.ndarray, shape (n,)
        grid : numpy.ndarray, shape (n, G)
            The states at the watch points (NaN past a failure).
        valid : numpy.ndarray, shape (c, G)
            The validity values there.
        status : int
            :data:`OK`, :data:`NONFINITE`, :data:`STEPS` or :data:`SMALL`.
        """
        G = int(points)
        x, u, p = (np.ascontiguousarray(np.ravel(a), dtype=float) for a in (x, u, p))
        end = np.empty(self.n)
        grid = np.full((G, self.n), np.nan)
        valid = np.full((G, self.nc), np.nan)
        counts = np.zeros(3, np.int64)
        code = self._seg(G, self.n, self.m, self.np, self.nc, x.ctypes.data, u.ctypes.data, float(tau),
                         p.ctypes.data, rtol, atol, float(max_steps), mode, end.ctypes.data, grid.ctypes.data,
                         valid.ctypes.data, counts.ctypes.data)
        if code < 0:
            raise MemoryError("the native stroke integrator could not allocate its work arrays")
        return end, grid.T, valid.T, int(code)


def _functions(system: DriftlessSystem, prefix: str) -> tuple[ca.Function, ...]:
    """``<prefix>_rhs (x, p, q) -> (G(x) by columns, validity)``, ``<prefix>_valid (x, p, q) -> validity``,
    ``<prefix>_turn (x, u, τ, p, q) -> τκ``, ``<prefix>_params (p) -> q``; the validity values (min over each
    condition's expressions) are computed with the field in ``_rhs`` (their common subexpressions shared, e.g. the
    resistance matrix of a swimmer), and the subexpressions of the three in the parameters alone are ``q``,
    computed once per stroke by ``_params`` (:func:`liecontrol._hoist.hoist`; the same values to the last bit)."""
    from ._simulate import turning_function

    x, p = system.state, system.params
    u, tau = ca.SX.sym("u", system.n_inputs), ca.SX.sym("tau")
    G = ca.horzcat(*[system.fields[k] for k in system.field_names])
    conds = [ca.mmin(e) for e in system.validity_expressions.values()]
    cond = ca.vertcat(*conds) if conds else ca.SX(0, 1)
    ng, nc = system.dimension * system.n_inputs, cond.numel()
    every = ca.cse(ca.vertcat(ca.vec(G), cond, turning_function(system)(x, u, tau, p)))
    hoisted = hoist(every, p)  # one q for the three functions: each uses its part
    if hoisted is None:  # a call node: nothing hoisted
        hoisted = Hoisted(every, ca.SX.sym("q", 0), ca.SX(0, 1))
    every, q = ca.cse(hoisted.expression), hoisted.q
    rhs = ca.Function(f"{prefix}_rhs", [x, p, q], [ca.densify(every[:ng]), ca.densify(every[ng : ng + nc])])
    params = ca.Function(f"{prefix}_params", [p], [ca.densify(ca.cse(hoisted.values))])
    valid = ca.Function(f"{prefix}_valid", [x, p, q], [ca.densify(every[ng : ng + nc])])
    turn = ca.Function(f"{prefix}_turn", [x, u, tau, p, q], [ca.densify(every[ng + nc :])])
    return rhs, valid, turn, params


def library_key(system: DriftlessSystem) -> tuple[str, str, str]:
    """The library's name, its cache key (the model's structure digest, :data:`VERSION` and, where the code is built
    for this CPU, :func:`liecontrol._compile.host_cpu`) and C prefix.

    Parameters
    ----------
    system : DriftlessSystem

    Returns
    -------
    tuple of str
        ``(name, key, prefix)``.
    """
    from ._compile import host_cpu

    digest = system.evaluator.structure()[1]
    cpu = host_cpu()
    key = f"native_ode|{digest}|{VERSION}" + (f"|cpu={cpu}" if cpu else "")
    return f"{casadi_name(system.name)}_ode", key, f"lc{digest[:16]}"


def writer(system: DriftlessSystem) -> Callable[[Path], list[tuple[Path, str]]]:
    """The writer of the library's C sources (:data:`liecontrol._jit.Writer`): the generated functions, each at the
    optimisation level its size allows, and the integrator at ``-O2`` (with ``-march=native`` where
    :func:`liecontrol._compile.host_cpu` names the CPU).

    Parameters
    ----------
    system : DriftlessSystem

    Returns
    -------
    callable
    """
    from ._compile import casadi_sources, flag_for, host_cpu

    _, _, prefix = library_key(system)
    with SYMBOLIC_LOCK:
        fns = _functions(system, prefix)
    parts = casadi_sources([(f, flag_for(f)) for f in fns])
    nq = fns[-1].nnz_out(0)

    arch = " -march=native" if host_cpu() else ""  # built for this CPU (the cache key names it)

    def write(directory: Path) -> list[tuple[Path, str]]:
        sources = [(src, opt + arch) for src, opt in parts(directory)]
        ode = Path(directory, "ode.c")
        ode.write_text(c_source(prefix, nq))
        return sources + [(ode, "-O2" + arch)]

    return write


def _sizes(system: DriftlessSystem) -> tuple[int, int, int, int]:
    return system.dimension, system.n_inputs, int(system.params.numel()), len(system.validity_expressions)


def native_integrator(system: DriftlessSystem, jit: bool | None, work: int = 0) -> NativeIntegrator | None:
    """The native integrator of ``system`` under the ``jit`` policy, or None (CVODES on the virtual machine).

    ``True``: built now (None if there is no C compiler or the build fails). ``None`` (automatic): a library in
    memory or in the disk cache at once; otherwise the work is recorded (a :class:`liecontrol._jit.Slot`: the
    right-hand side's instructions times ``work`` against :data:`COMPILE_SECONDS`) and a background build is
    started once it is worth it; without a C compiler, cached libraries only. ``False``, or ``$LIECONTROL_JIT = 0``
    in automatic mode: None.

    Parameters
    ----------
    system : DriftlessSystem
    jit : bool or None
    work : int, default 0
        Right-hand side evaluations the caller is about to do on the virtual machine (a lower bound).

    Returns
    -------
    NativeIntegrator or None
    """
    if jit is False:
        return None
    memo = system.evaluator.memo("simulators", dict)
    found = memo.get("native")
    if found is not None and (jit or _jit.mode() != "off"):
        return found
    if jit is None and (memo.get("native failed") or _jit.mode() == "off"):
        return None
    name, key, prefix = library_key(system)
    if jit:
        path = _jit.library(name, key, _deferred_writer(system), wait=True)
    elif not _jit.automatic():  # no compiler: a library already in the cache only
        path = _jit.cached(name, key)
    else:
        slot = memo.get("native slot")
        if slot is None:
            heat = _jit.Heat(_instructions(system), compile_seconds=COMPILE_SECONDS)
            slot = memo["native slot"] = _jit.Slot(name, key, heat)
        path = slot.ready(lambda: _deferred_writer(system)) if slot.due(work) else None
    if path is None:
        return None
    try:
        native = memo["native"] = NativeIntegrator(path, prefix, _sizes(system))
    except (OSError, AttributeError):  # a damaged file in the cache: CVODES on the virtual machine
        memo["native failed"] = True
        return None
    return native


def _instructions(system: DriftlessSystem) -> int:
    """Instructions of the right-hand side ``T·G(x)u`` that CVODES evaluates on the virtual machine meanwhile (the
    measure of :class:`liecontrol._jit.Heat`; the fields' expressions are shared already, so no ``cse``: 0.5 ms
    on ``purcell-wall``, where building the library's functions takes 0.14 s)."""
    with SYMBOLIC_LOCK:
        u, T = ca.SX.sym("u", system.n_inputs), ca.SX.sym("T")
        G = ca.horzcat(*[system.fields[k] for k in system.field_names])
        return int(ca.Function("rhs", [system.state, u, T, system.params], [T * (G @ u)]).n_instructions())


def _deferred_writer(system: DriftlessSystem) -> Callable[[Path], list[tuple[Path, str]]]:
    """:func:`writer`, whose functions are built only when it writes (in a background build: in the child)."""

    def write(directory: Path) -> list[tuple[Path, str]]:
        return writer(system)(directory)

    return write
