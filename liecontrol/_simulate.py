"""Simulation of piecewise-constant strokes, segment by segment.

Two integrators, chosen by the ``jit`` policy (:mod:`liecontrol._jit`): the native Dormand–Prince 8(5,3)
integrator of :mod:`liecontrol._native_ode` (C compiled once per model and machine; the default once its library
is in the disk cache), and CVODES (Adams, functional iteration) on CasADi's virtual machine, chained with
``Function.mapaccum`` and mapped over batches (``jit=False``, and the fallback without a C compiler).

Validity: CVODES checks the conditions at the :data:`WATCH_POINTS` watch points of every segment. The native
integrator computes them with the field, so it checks them at every state where it evaluates the field (the 12
stages and the end of every step: 13 states a step, at the nodes of DOP853, 0, 0.053, 0.079, 0.12, 0.25, 0.28,
0.31, 0.33, 0.6, 0.65, 0.86 and 1 of the step), and at the watch points of a step where one of those fails, or of
every step when the trajectory is asked for (``dense``). Both locate a crossing by bisection from the first failing
watch point and report it with the same messages.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from ._budget import check as check_budget
from ._budget import current as budget_now
from ._errors import BudgetError, InvalidInputError, SimulationError, ValidityError
from ._stroke import Stroke
from ._checks import check_int, check_system, unit_interval
from ._compile import native
from ._jit import check_jit
from ._native_ode import NONFINITE, OK, STEPS, NativeIntegrator, native_integrator
from ._system import DriftlessSystem
from ._quiet import quiet_native_stderr
from ._threads import SYMBOLIC_LOCK, BufferedCall, casadi_name, map_function, map_threads

__all__ = [
    "simulate",
    "SimulationResult",
    "SimulationError",
    "WATCH_POINTS",
    "RTOL_MIN",
    "DEFAULT_MAX_STEPS",
    "STEPS_PER_RADIAN",
    "GRID_COPIES",
]

WATCH_POINTS = 8
"""Points per segment at which validity conditions are checked (and dense output is given)."""

RTOL_MIN = 1e-14
"""Smallest relative tolerance accepted (``rtol``).

CVODES cannot deliver a relative accuracy near the unit roundoff ``2.2e-16``: measured on ``purcell-wall`` and
the unicycle, ``rtol = 1e-20`` (or ``1e-17``) with ``atol ≤ 1e-16`` stops at the first step with
``CV_TOO_MUCH_ACC`` ("too much accuracy requested"), and ``rtol = atol = 1e-16`` fails mid-stroke at
``y = 100``; every ``rtol ≥ 2e-16`` tested ran, with any ``atol`` down to ``1e-300``. ``1e-14`` keeps a
factor 50 from the roundoff.
"""

DEFAULT_MAX_STEPS = 10000
"""Default step budget ``max_steps``: steps allowed per watch interval (``1/G`` of a segment).

For CVODES it is its ``max_num_steps``, the most steps between two output times; the native integrator counts
the steps it tries (accepted or rejected) since it last passed a watch point.
"""

STEPS_PER_RADIAN = 1.0
"""Steps per radian of turning in the up-front estimate of the work of a segment (a lower bound).

The velocity ``v = G(x)u`` of a segment turns (or grows) at the rate ``κ = |Dv·v|/|v|`` (per unit time);
a multistep method needs at least about one step per radian of it, ``τκ`` over a segment of duration ``τ``
(measured with this integrator on the unicycle's circle, ``κ = 1/√2``: 4 steps per radian of ``κ`` at
``rtol = 1e-4``, 8 at ``1e-10``, 23 at ``1e-14``; the Purcell swimmer bending one link, ``κ ≈ 0.1``, takes about
80 at ``1e-10``). A segment whose estimate ``τκ/G`` is above ``max_steps`` is refused before integrating
(:class:`BudgetError`): a duration of ``1e9`` is refused at once instead of failing after 20 s. ``κ`` is taken
at the stroke's start state; the estimate being a lower bound, a run can still exhaust the budget, which is
then a :class:`SimulationError` naming ``max_steps`` (after at most a few integrations of the failing segment).
"""

GRID_COPIES = 3
"""Copies of the watch grid a call holds at once (CasADi's output, its NumPy reshaping, the dense trajectory)."""

_CACHE_SIZE = 16

_WORK_BISECTIONS = 8
"""Integrations that run out of steps tried while bisecting one segment (the failure located to about 1/256)."""


@dataclass(frozen=True)
class SimulationResult:
    """Result of :func:`simulate`.

    Attributes
    ----------
    final : numpy.ndarray, shape (n,) or (N, n)
        End state(s).
    initial : numpy.ndarray, shape (n,) or (N, n)
        Start state(s).
    segment_states : numpy.ndarray, shape (K + 1, n) or (N, K + 1, n)
        The state at the start and at the end of every segment.
    times : numpy.ndarray or None, shape (K·G + 1,) or (N, K·G + 1)
        Times of the dense trajectory (``dense`` requested), else None.
    trajectory : numpy.ndarray or None, shape (K·G + 1, n) or (N, K·G + 1, n)
        Dense trajectory, else None.
    """

    final: np.ndarray
    initial: np.ndarray
    segment_states: np.ndarray
    times: np.ndarray | None = None
    trajectory: np.ndarray | None = None

    @property
    def displacement(self) -> np.ndarray:
        """``final − initial``."""
        return self.final - self.initial

    def animate(self, system: DriftlessSystem, path: Any = None, **options: Any) -> bytes | str:
        """Animate this simulation in the physical plane (:func:`liecontrol.report.animate`).

        The result holds arrays only: give it the system that was simulated. It needs the dense
        trajectory (``simulate(..., dense=True)``).

        Parameters
        ----------
        system : DriftlessSystem
            The system that was simulated (its ``"draw"``, ``"plane"`` and ``"wall"`` metadata).
        path : str or path-like, optional
            Where to write the animation (``.gif`` or ``.html``).
        **options
            ``fmt``, ``fps``, ``frames``, ``params``, ``dpi``, ``stroke`` of :func:`liecontrol.report.animate`.

        Returns
        -------
        bytes or str
            The GIF's bytes or the HTML page.
        """
        from .report import animate  # deferred: matplotlib is loaded by the report layer only

        return animate(system, self, path, **options)

    def _repr_html_(self) -> str:
        """Initial, final state and displacement as an HTML table, for Jupyter (:func:`liecontrol.report.html_fragment`)."""
        from .report import html_fragment  # rendering lives in report/

        return html_fragment(self)


class _Simulator:
    """Compiled integration functions of one system at one tolerance and watch grid (cached per system)."""

    def __init__(
        self, system: DriftlessSystem, rtol: float, atol: float, points: int, jit: bool,
        max_steps: int = DEFAULT_MAX_STEPS,
    ) -> None:
        self.system = system
        self.points = points
        self.max_steps = max_steps
        n, m = system.dimension, system.n_inputs
        x, p = system.state, system.params
        u, T = ca.SX.sym("u", m), ca.SX.sym("T")
        G = ca.horzcat(*[system.fields[k] for k in system.field_names])
        ode = ca.cse(T * (G @ u))
        self.jit = False
        dae = {"x": x, "p": ca.vertcat(u, T, p), "ode": ode}
        if jit:
            rhs = native(ca.Function(f"{casadi_name(system.name)}_rhs", [x, dae["p"]], [ode]))
            if rhs is not None:
                xm, pm = ca.MX.sym("x", n), ca.MX.sym("p", dae["p"].numel())
                dae = {"x": xm, "p": pm, "ode": rhs(xm, pm)}
                self.jit = True
        grid = list(np.linspace(0.0, 1.0, points + 1)[1:])
        # Driftless strokes are not stiff: Adams with functional iteration needs no Jacobian (4x faster than BDF).
        opts = {
            "abstol": atol,
            "reltol": rtol,
            "max_num_steps": int(max_steps),
            "linear_multistep_method": "adams",
            "nonlinear_solver_iteration": "functional",
            "disable_internal_warnings": True,
            "show_eval_warnings": False,
        }
        integ = ca.integrator("segment", "cvodes", dae, 0.0, grid, opts)
        conds = [ca.mmin(e) for e in system.validity_expressions.values()]
        valid = ca.Function(f"{casadi_name(system.name)}_valid", [x, p], [ca.vertcat(*conds) if conds else ca.SX(0, 1)])
        if self.jit and conds:
            valid = native(valid) or valid
        X0, U, TT, P = ca.MX.sym("x0", n), ca.MX.sym("u", m), ca.MX.sym("T"), ca.MX.sym("p", p.numel())
        Xg = integ(x0=X0, p=ca.vertcat(U, TT, P))["xf"]
        V = valid.map(points)(Xg, ca.repmat(P, 1, points))
        self.segment = ca.Function("segment", [X0, U, TT, P], [Xg[:, -1], Xg, V])
        self.valid = valid
        self._strokes: OrderedDict[tuple[int, int, int], ca.Function] = OrderedDict()
        self._calls = threading.local()
        self._turning = turning_function(system)

    def steps_estimate(self, X: np.ndarray, U: np.ndarray, T: np.ndarray, P: np.ndarray) -> np.ndarray:
        """Lower bound of the CVODES steps per watch interval of every segment: ``STEPS_PER_RADIAN·τκ/G``, ``(M,)``.

        Columns of ``X (n, M)`` (the segment's start state, or an estimate of it), ``U (m, M)``, ``T (1, M)``,
        ``P (p, M)``; ``κ = |Dv·v|/|v|``, ``v = G(x)u`` (0 where ``v = 0``; NaN where it cannot be evaluated,
        which the run's own checks report).
        """
        cols = X.shape[1]
        calls = getattr(self._calls, "turning", None)
        if calls is None:
            calls = self._calls.turning = OrderedDict()
        call = calls.get(cols)
        if call is None:
            call = calls[cols] = BufferedCall(self._turning.map(cols, "serial"))
            if len(calls) > _CACHE_SIZE:
                calls.popitem(last=False)
        calls.move_to_end(cols)
        radians, = call(X, U, T, P)
        return STEPS_PER_RADIAN * radians / self.points

    def stroke_function(self, k: int, n: int) -> ca.Function:
        """``(x0 (n,1), U (m,K), T (1,K), P (p,K))`` → states, grid, validity; mapped over ``n`` strokes.

        Batches run on :func:`~liecontrol._threads.map_threads` threads.
        """
        key = (k, n, map_threads())
        if key not in self._strokes:
            fn = self.segment.mapaccum("stroke", k)
            self._strokes[key] = fn if n == 1 else map_function(fn, n)
            if len(self._strokes) > _CACHE_SIZE:
                self._strokes.popitem(last=False)
        self._strokes.move_to_end(key)
        return self._strokes[key]

    def stroke_call(self, k: int, n: int) -> BufferedCall:
        """:meth:`stroke_function` behind a copy-free caller private to the calling thread."""
        calls = getattr(self._calls, "calls", None)
        if calls is None:
            calls = self._calls.calls = OrderedDict()
        fn = self.stroke_function(k, n)
        key = (k, n, map_threads())
        call = calls.get(key)
        if call is None or call.function is not fn:
            call = calls[key] = BufferedCall(fn)
            if len(calls) > _CACHE_SIZE:
                calls.popitem(last=False)
        calls.move_to_end(key)
        return call


def turning_function(system: DriftlessSystem) -> ca.Function:
    """``(x (n,1), u (m,1), τ, p) -> τκ``: the radians by which the velocity ``v = G(x)u`` turns over a segment.

    ``κ = |Dv·v|/|v|`` (0 where ``v = 0``) is the rate at which the velocity changes along itself. Cached per
    system (memo slot ``"simulators"``, key ``"turning"``).
    """
    cache = system.evaluator.memo("simulators", dict)
    if "turning" not in cache:
        x, p = system.state, system.params
        u, tau = ca.SX.sym("u", system.n_inputs), ca.SX.sym("tau")
        v = ca.horzcat(*[system.fields[k] for k in system.field_names]) @ u
        speed = ca.norm_2(v)
        turn = tau * ca.norm_2(ca.jtimes(v, x, v)) / ca.if_else(speed > 0, speed, 1)
        cache["turning"] = ca.Function("turning", [x, u, tau, p], [ca.cse(turn)])
    return cache["turning"]


def simulator(
    system: DriftlessSystem, rtol: float, atol: float, points: int, jit: bool | None = None,
    max_steps: int = DEFAULT_MAX_STEPS,
) -> _Simulator:
    """The compiled simulation functions of ``system`` at these tolerances, watch points and step budget (cached).

    Parameters
    ----------
    system : DriftlessSystem
    rtol, atol : float
        Checked tolerances.
    points : int
        Watch points per segment.
    jit : bool or None
        Native right-hand side (None: automatic).
    max_steps : int
        CVODES steps per watch interval.

    Returns
    -------
    _Simulator
    """
    cache = system.evaluator.memo("simulators", dict)
    key = (rtol, atol, points, bool(jit), int(max_steps))  # automatic (None): the virtual machine for now
    if key not in cache:
        cache[key] = _Simulator(system, rtol, atol, points, bool(jit), int(max_steps))
    return cache[key]


def _strokes(system: DriftlessSystem, stroke: Stroke | Sequence[Stroke]) -> list[Stroke]:
    if isinstance(stroke, Stroke):
        return [stroke.for_system(system)]
    items = [stroke] if isinstance(stroke, Stroke) else list(stroke) if isinstance(stroke, (Sequence, np.ndarray)) else []
    if not items or not all(isinstance(s, Stroke) for s in items):
        raise InvalidInputError("`stroke` must be a Stroke or a non-empty sequence of Strokes")
    k = items[0].n_segments
    for s in items:
        s.for_system(system)
        if s.n_segments != k:
            raise InvalidInputError(
                "strokes of one batch must have the same number of segments "
                f"(got {k} and {s.n_segments}); simulate them in separate calls"
            )
    return items


def simulate(
    system: DriftlessSystem,
    stroke: Stroke | Sequence[Stroke],
    x0: Any = None,
    *,
    params: Mapping[str, Any] | None = None,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    dense: bool | int = False,
    jit: bool | None = None,
    max_steps: int = DEFAULT_MAX_STEPS,
) -> SimulationResult:
    """Integrate ``x' = Σ_i u_i(t) g_i(x)`` along a piecewise-constant stroke.

    Each segment is integrated on its own, at the given tolerances, so that
    no step crosses a control switch. The integrator is native code where
    the ``jit`` policy allows it: Dormand–Prince 8(5,3) with its error
    estimator, step-size control and dense output of order 7
    (:mod:`liecontrol._native_ode`), a batch split over threads; otherwise
    CVODES (Adams with functional iteration) on CasADi's virtual machine,
    the segments chained with ``Function.mapaccum`` and batches run through
    ``Function.map``. Either way no Python loop runs over strokes or steps.

    Parameters
    ----------
    system : DriftlessSystem
    stroke : Stroke or sequence of Stroke
        One stroke, or ``N`` strokes with the same number of segments (a
        batch: different amplitudes, durations or shapes).
    x0 : array_like (n,) or (N, n), or mapping, optional
        Initial state(s); a mapping names coordinates of the default point.
    params : mapping, optional
        Parameter values, scalars or arrays ``(N,)``.
    rtol : float
        Relative tolerance of the integrator, in ``[RTOL_MIN, 1)``
        (:data:`RTOL_MIN` ``= 1e-14``: CVODES cannot reach a relative
        accuracy near the unit roundoff).
    atol : float
        Absolute tolerance, in ``(0, 1)``.
    dense : bool or int
        Return the trajectory at ``G`` points per segment (``True``:
        :data:`WATCH_POINTS`; an int: that many). The watch grid
        (``N·(K·G + 1)·n`` numbers, :data:`GRID_COPIES` copies) is held to
        the ``bytes`` budget of :func:`liecontrol.budget`.
    jit : bool or None, default None
        The integrator (:mod:`liecontrol._jit`): ``True``, the native
        integrator now (its library compiled on the first call, a few
        seconds once per model and machine, cached on disk); ``False``,
        CVODES on CasADi's virtual machine; ``None``, automatic: the native
        integrator when its library is in the disk cache, else CVODES while
        the library is compiled in the background once the calls have done
        enough work (``$LIECONTROL_JIT = 0``: never). Without a C compiler
        it silently keeps CVODES on the virtual machine.
    max_steps : int, default :data:`DEFAULT_MAX_STEPS`
        Step budget: integrator steps allowed per watch interval (``1/G``
        of a segment; CVODES's ``max_num_steps``; the native integrator
        counts the steps it tries since the last watch point), an integer
        ``>= 1``. Before integrating, the work of every segment is estimated
        from its duration and controls (:data:`STEPS_PER_RADIAN`); a stroke
        above the budget is refused.

    Returns
    -------
    SimulationResult
        Arrays with a leading batch axis when more than one simulation ran.

    Raises
    ------
    InvalidInputError
        On bad arguments: ``rtol`` below :data:`RTOL_MIN`, tolerances
        outside ``(0, 1)``, ``max_steps`` not an integer ``>= 1``.
    BudgetError
        When a segment's estimated work is above ``max_steps`` steps per
        watch interval, or the watch grid above the ``bytes`` budget (before
        any integration; raise ``max_steps``, shorten the segments, ask for
        fewer dense points, or raise the budget).
    ValidityError
        When the start state, or the state along the way, violates a validity
        condition of the system (checked at ``G`` points per segment by
        CVODES, at every stage and step end by the native integrator, the
        crossing located by bisection): the message says which condition,
        when and where.
    SimulationError
        When the integrator fails: the state or the fields are not finite
        (a blow-up), or it needs more than ``max_steps`` steps in a watch
        interval although the estimate allowed it (a stiff or singular
        region; the message names ``max_steps``).
    """
    check_system(system)
    rtol, atol = _tolerances(rtol, atol)
    max_steps = check_int(max_steps, "max_steps", 1, what="integrator steps per watch interval")
    points = WATCH_POINTS if dense is True or dense is False else dense
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 1:
        raise InvalidInputError(f"`dense` must be True, False or a number of points >= 1, got {dense!r}")
    strokes = _strokes(system, stroke)
    n = system.dimension
    pts, single_point = system.points(x0)
    sizes = {len(strokes), pts.shape[0]}
    pmat, pbatch = system.param_matrix(params)
    if pbatch is not None:
        sizes.add(pbatch)
    sizes.discard(1)
    if len(sizes) > 1:
        raise InvalidInputError(
            f"batch sizes disagree: {len(strokes)} strokes, {pts.shape[0]} initial states"
            + (f", {pbatch} parameter values" if pbatch else "")
            + "; give one or N of each"
        )
    N = sizes.pop() if sizes else 1
    batched = N > 1 or not single_point or len(strokes) > 1 or (pbatch is not None and pbatch > 1)
    if N > 1:
        if len(strokes) == 1:
            strokes = strokes * N
        if pts.shape[0] == 1:
            pts = np.repeat(pts, N, axis=0)
        if pmat.shape[1] == 1:
            pmat = np.repeat(pmat, N, axis=1)
    K = strokes[0].n_segments
    grid_bytes = GRID_COPIES * 8.0 * N * (K * int(points) + 1) * n
    if grid_bytes > budget_now().bytes:  # the message is built only when it is needed
        check_budget(
            "bytes", grid_bytes,
            f"the watch grid of {N} run(s) × {K} segment(s) × {points} point(s) per segment × {n} coordinates",
            "ask for fewer `dense` points or fewer runs per call",
        )

    jit = check_jit(jit)
    fast = native_integrator(system, jit, 4 * N * K * int(points))  # CVODES: ~4 evaluations per watch interval
    if fast is not None:
        ends, grid = _run_native(fast, system, strokes, pts, pmat, rtol, atol, int(points), max_steps, bool(dense))
        return _result(strokes, pts, ends, grid, int(points), bool(dense), batched)
    sim = simulator(system, rtol, atol, int(points), False, max_steps)
    system.evaluator.values(system.field_names, pts, pmat)  # the initial states must be valid (raises ValidityError)
    U = np.hstack([s.controls.T for s in strokes])  # (m, N·K)
    T = np.hstack([s.durations[None, :] for s in strokes])  # (1, N·K)
    P = np.repeat(pmat, K, axis=1)  # (p, N·K)
    _check_work(sim, strokes, np.repeat(pts.T, K, axis=1), U, T, P)
    fn = sim.stroke_call(K, N)
    try:
        with quiet_native_stderr():
            ends, grid, valid = fn(pts.T, U, T, P)
        failed = False
    except RuntimeError:
        failed = True
    if failed:
        for j in range(N):
            _locate_failure(sim, strokes[j], pts[j], pmat[:, j], None)
        raise SimulationError("the integrator failed, but no failing segment could be located")  # pragma: no cover
    # map concatenates the per-stroke blocks horizontally: column = j·K + k for stroke j, segment k
    ends = np.asarray(ends).reshape(n, K, N, order="F").transpose(2, 1, 0)  # (N, K, n)
    grid = np.asarray(grid).reshape(n, K * points, N, order="F").transpose(2, 1, 0)  # (N, K·G, n)
    valid = np.asarray(valid).reshape(-1, K * points, N, order="F").transpose(2, 1, 0)  # (N, K·G, c)
    bad = ~np.isfinite(grid).all(axis=2)
    if valid.size:
        bad |= ~(valid > 0).all(axis=2)
    for j in np.flatnonzero(bad.any(axis=1)):
        _locate_failure(sim, strokes[j], pts[j], pmat[:, j], grid[j])
    return _result(strokes, pts, ends, grid, points, bool(dense), batched)


def _result(strokes: list[Stroke], pts: np.ndarray, ends: np.ndarray, grid: np.ndarray | None, points: int,
            dense: bool, batched: bool) -> SimulationResult:
    """The result from the segment ends ``(N, K, n)`` and the watch grid ``(N, K·G, n)``."""
    seg_states = np.empty((ends.shape[0], ends.shape[1] + 1, ends.shape[2]))
    seg_states[:, 0] = pts
    seg_states[:, 1:] = ends
    times = trajectory = None
    if dense:
        local = np.linspace(0.0, 1.0, points + 1)[1:]
        t = np.stack(
            [np.concatenate([[0.0], (s.switch_times[:-1, None] + s.durations[:, None] * local).ravel()]) for s in strokes]
        )
        times, trajectory = t, np.concatenate([pts[:, None, :], grid], axis=1)
    if batched:
        return SimulationResult(ends[:, -1, :], pts, seg_states, times, trajectory)
    return SimulationResult(
        ends[0, -1, :],
        pts[0],
        seg_states[0],
        None if times is None else times[0],
        None if trajectory is None else trajectory[0],
    )


def _tolerances(rtol: Any, atol: Any) -> tuple[float, float]:
    """Checked ``rtol`` in ``[RTOL_MIN, 1)`` and ``atol`` in ``(0, 1)``."""
    if type(rtol) is float and type(atol) is float and RTOL_MIN <= rtol < 1.0 and 0.0 < atol < 1.0:
        return rtol, atol  # the common case, without building the messages
    rtol = unit_interval(rtol, "rtol", f" (a relative tolerance >= {RTOL_MIN:g}, e.g. 1e-10)")
    if rtol < RTOL_MIN:
        raise InvalidInputError(
            f"`rtol` must be in [{RTOL_MIN:g}, 1), got {rtol!r}: CVODES cannot reach a relative accuracy near the "
            f"unit roundoff {np.finfo(float).eps:.2g} (it stops with 'too much accuracy requested'); give "
            f"rtol >= {RTOL_MIN:g}"
        )
    return rtol, unit_interval(atol, "atol", " (an absolute tolerance, e.g. 1e-12)")


def _check_work(sim: _Simulator, strokes: list[Stroke], X: np.ndarray, U: np.ndarray, T: np.ndarray,
                P: np.ndarray) -> None:
    """Refuse a batch whose estimated steps per watch interval exceed the budget (:data:`STEPS_PER_RADIAN`).

    Columns ``j·K + k`` are segment ``k`` of stroke ``j``, each taken at its stroke's start state.
    """
    _refuse_work(sim.steps_estimate(X, U, T, P), sim.max_steps, sim.points, strokes, U, T.ravel())


def _refuse_work(steps: np.ndarray, max_steps: int, points: int, strokes: list[Stroke], U: np.ndarray,
                 T: np.ndarray) -> None:
    """Raise :class:`BudgetError` for the segment of most estimated steps ``(N·K,)`` if it is above the budget.

    ``U (m, N·K)`` and ``T (N·K,)`` are the controls and durations of the columns ``j·K + k``.
    """
    worst = int(np.argmax(np.where(np.isnan(steps), -np.inf, steps)))
    if not steps[worst] > max_steps:
        return
    radians = steps[worst] * points / STEPS_PER_RADIAN
    K = strokes[0].n_segments
    j, k = divmod(worst, K)
    which = f"segment {k + 1} of {K}" + (f" of stroke {j + 1} of {len(strokes)}" if len(strokes) > 1 else "")
    raise BudgetError(
        f"the step budget max_steps = {max_steps} (integrator steps per watch interval, 1/{points} of a segment) "
        f"is too small for {which}: its duration {T[worst]:.6g} with controls "
        f"{np.array2string(U[:, worst], precision=4)} turns the velocity by about {radians:.3g} radians, an "
        f"estimated {steps[worst]:.3g} steps per interval at least; raise `max_steps` or shorten the segment",
        estimate=float(steps[worst]), budget=float(max_steps),
    )


def _run_native(
    fast: NativeIntegrator, system: DriftlessSystem, strokes: list[Stroke], pts: np.ndarray, pmat: np.ndarray,
    rtol: float, atol: float, points: int, max_steps: int, dense: bool,
) -> tuple[np.ndarray, np.ndarray | None]:
    """The batch on the native integrator: segment ends ``(N, K, n)`` and the watch grid ``(N, K·G, n)``.

    The work estimate, the start states' validity and the watch run in C; a failed run is located and reported
    as on the CVODES path (the start state by :meth:`Evaluator.values`, the rest by :func:`_locate_failure`).
    """
    N, K, n = len(strokes), strokes[0].n_segments, system.dimension
    if N == 1:  # the stroke's own (read-only, C-contiguous) arrays: (K, m) and (K,) are laid out as (1, K, m), (1, K)
        U, T = strokes[0].controls, strokes[0].durations
    else:
        U = np.stack([s.controls for s in strokes])  # (N, K, m)
        T = np.stack([s.durations for s in strokes])  # (N, K)
    out = fast.run(pts, U, T, pmat.T, rtol=rtol, atol=atol, points=points, max_steps=max_steps,
                   limit=max_steps * points / STEPS_PER_RADIAN, dense=dense)
    if out.refused:
        system.evaluator.values(system.field_names, pts, pmat)  # an invalid start is reported first, as on CVODES
        cols = U.reshape(N * K, -1).T
        _refuse_work(STEPS_PER_RADIAN * out.turn.ravel() / points, max_steps, points, strokes, cols, T.ravel())
    failed = np.flatnonzero(out.status != OK) if (out.status[0] if N == 1 else out.status.any()) else ()
    if len(failed):
        start = failed[(out.where[failed] < 0) | ((out.where[failed] == 0) & (out.status[failed] == NONFINITE))]
        if start.size:
            system.evaluator.values(system.field_names, pts[start], pmat[:, start])
        steps = _NativeSegments(fast, system, rtol, atol, points, max_steps)
        for j in failed:
            _locate_failure(steps, strokes[j], pts[j], pmat[:, j], None)
        raise SimulationError("the integrator failed, but no failing segment could be located")  # pragma: no cover
    grid = None if out.grid is None else out.grid.reshape(N, K * points, n)
    return out.ends, grid


class _NativeSegments:
    """The native integrator behind the interface of :class:`_Simulator` that :func:`_locate_failure` uses."""

    def __init__(self, fast: NativeIntegrator, system: DriftlessSystem, rtol: float, atol: float, points: int,
                 max_steps: int) -> None:
        self.system, self.points, self.max_steps = system, points, max_steps
        self._fast, self._tol = fast, (rtol, atol)
        x, p = system.state, system.params
        conds = [ca.mmin(e) for e in system.validity_expressions.values()]
        with SYMBOLIC_LOCK:  # a function of this call only (never shared between threads)
            self.valid = ca.Function("valid", [x, p], [ca.vertcat(*conds) if conds else ca.SX(0, 1)])

    def segment(self, x: np.ndarray, u: np.ndarray, tau: float, p: np.ndarray) -> tuple[np.ndarray, ...]:
        """``(end (n,), grid (n, G), validity (c, G))`` of one segment; RuntimeError where the integrator fails."""
        end, grid, valid, status = self._fast.segment(x, u, tau, p, rtol=self._tol[0], atol=self._tol[1],
                                                      points=self.points, max_steps=self.max_steps)
        if status == STEPS:
            raise RuntimeError("the native integrator needs more than max_steps steps in a watch interval "
                               "(too much work)")
        if status != OK:
            raise RuntimeError("the native integrator failed: the state or the fields are not finite, or the "
                               "step size fell below roundoff")
        return end, grid, valid


def _failure_kind(exc: RuntimeError) -> str:
    """``"work"`` when CVODES ran out of steps (``CV_TOO_MUCH_WORK``), ``"accuracy"`` (``CV_TOO_MUCH_ACC``), else ``""``."""
    text = str(exc)
    if "CV_TOO_MUCH_WORK" in text or "too much work" in text:
        return "work"
    if "CV_TOO_MUCH_ACC" in text:
        return "accuracy"
    return ""


def _locate_failure(sim: _Simulator | _NativeSegments, stroke: Stroke, x0: np.ndarray, p: np.ndarray, grid: np.ndarray | None) -> None:
    """Integrate segment by segment, find the first time a condition fails or the state is not finite; raise.

    At most :data:`_WORK_BISECTIONS` integrations that run out of steps are tried per segment (each costs up
    to ``max_steps`` steps per watch interval); the others are cheap.
    """
    system = sim.system
    names = list(system.validity_conditions)
    x = np.asarray(x0, float)
    t0 = 0.0
    kinds: list[str] = []

    def state_ok(xs: np.ndarray) -> tuple[bool, str, float]:
        if not np.all(np.isfinite(xs)):
            return False, "", float("nan")
        if not names:
            return True, "", 0.0
        v = np.asarray(sim.valid(xs, p)).ravel()
        j = int(np.argmin(np.where(np.isnan(v), -np.inf, v)))
        return bool(np.all(v > 0)), names[j], float(v[j])

    def advance(xs: np.ndarray, u: np.ndarray, tau: float) -> np.ndarray | None:
        try:
            with quiet_native_stderr():
                out = np.asarray(sim.segment(xs, u, tau, p)[0]).ravel()
        except RuntimeError as exc:
            kinds.append(_failure_kind(exc))
            return None
        return out if np.all(np.isfinite(out)) else None

    for k, (dur, u) in enumerate(zip(stroke.durations, stroke.controls)):
        kinds.clear()
        end = advance(x, u, dur)
        grid_ok = end is not None
        lo, hi = 0.0, float(dur)  # ok at lo, failing at (or before) hi
        if grid_ok:
            with quiet_native_stderr():
                _, g, v = sim.segment(x, u, dur, p)
            g, v = np.asarray(g), np.asarray(v)
            bad = ~np.isfinite(g).all(axis=0)
            if v.size:
                bad |= ~(v > 0).all(axis=0)
            grid_ok = not bad.any()
            if not grid_ok:  # the first failing watch point, and the one before it (a band may be left again)
                j = int(np.argmax(bad))
                lo, hi = float(dur) * j / bad.size, float(dur) * (j + 1) / bad.size
        if grid_ok and state_ok(end)[0]:
            x, t0 = end, t0 + dur
            continue
        where_k = f"segment {k + 1} of {stroke.n_segments}"
        if "accuracy" in kinds:
            raise InvalidInputError(
                f"the integration of {system.name!r} failed in {where_k}: CVODES cannot reach the tolerances "
                "rtol/atol at the magnitude of this state ('too much accuracy requested'); loosen `rtol` or `atol`"
            )
        for _ in range(40):
            if kinds.count("work") > _WORK_BISECTIONS:
                break
            mid = 0.5 * (lo + hi)
            xm = advance(x, u, mid) if mid > 0 else x
            if xm is not None and state_ok(xm)[0]:
                lo = mid
            else:
                hi = mid
            if hi - lo <= 1e-10 * max(1.0, dur):
                break
        xl = advance(x, u, lo) if lo > 0 else x
        xh = advance(x, u, hi)
        where = system.format_point(xl)
        if xh is not None and not state_ok(xh)[0] and state_ok(xh)[1]:
            _, cond, value = state_ok(xh)
            raise ValidityError(
                f"the simulation of {system.name!r} left the model's validity at t = {t0 + hi:.9g} "
                f"({where_k}): condition {cond!r} "
                f"({system.validity_conditions[cond]}) reaches {value:.3g} ≤ 0 near the state {where}"
            )
        if "work" in kinds:
            raise SimulationError(
                f"the integration of {system.name!r} ran out of steps near t = {t0 + hi:.6g} ({where_k}, near the "
                f"state {where}): more than max_steps = {sim.max_steps} steps in a watch interval; the "
                "fields change fast there (a blow-up, a singular or stiff region) or the segment is long for "
                "them; raise `max_steps` or shorten the segment"
            )
        raise SimulationError(
            f"the integration of {system.name!r} failed at t = {t0 + hi:.9g} ({where_k}) "
            f"near the state {where}: the state or the fields are not finite there"
        )
