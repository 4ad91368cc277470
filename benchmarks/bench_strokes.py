"""Benchmark: simulating strokes of the Purcell swimmer near a wall, liecontrol against scipy's solve_ivp.

The stroke is the paper's 4-periodic control (``commutator_stroke(system,
"[h_m,h_p]", ξ)``: ξ on h_m for time 1, ξ on h_p, −ξ on h_m, −ξ on h_p) on
``purcell-wall`` (exact Katz–Blake–Paveri-Fontana law, 24 Gauss–Legendre
nodes per link) from ``(0, 2, 0, 0, 0)`` at ξ = 0.1, rtol 1e-10, atol 1e-12.

* liecontrol: ``liecontrol.simulate`` (validity checked along the path: at
  every stage and step end by the native integrator, at 8 points per segment
  by CVODES) by default (``jit=None``, on a warm disk cache: the native
  Dormand–Prince 8(5,3) integrator), with ``jit=True`` (the same, native
  now) and ``jit=False`` (CVODES, Adams, on CasADi's virtual machine), for one
  stroke and for a batch of strokes with different ξ in one call;
* the peers: ``scipy.integrate.solve_ivp`` DOP853 (and RK45) with the same
  tolerances (plus a small tolerance sweep), one call per segment, on (a) the
  same CasADi right-hand side ``T·G(x)u`` compiled to native code and called
  from Python through a buffered caller, and (b) the hand-written, vectorised
  NumPy right-hand side of ``numpy_purcell.py``; batches by a Python loop over
  a subset of the amplitudes;
* a long segment (the unicycle's circle of duration 1000, closed form): the
  native integrator against CVODES, where a multistep method could win.

Accuracy: the end state against a tight reference (solve_ivp DOP853, rtol
1e-13, atol 1e-15, NumPy RHS); liecontrol at rtol 1e-13 is printed as a
cross-check of the reference.

Goals (the issue "speed by default"): one stroke <= 0.25 ms by default, >= 20x
faster than solve_ivp DOP853 on the compiled CasADi right-hand side at the
same tolerances; 1,000 strokes in one call <= 0.15 s.

Run from the repository root: ``python benchmarks/bench_strokes.py``
(``--quick`` for a smoke run, ``--no-jit`` for CasADi's virtual machine
only). A benchmark, not a test: it prints a table and returns 1 only if the
two right-hand sides disagree.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

import liecontrol as lc
from liecontrol._threads import BufferedCall

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402
import numpy_purcell  # noqa: E402
from _common import median_min_time, median_time, timed  # noqa: E402  (timing medians shared by the scripts)

SYSTEM = "purcell-wall"
WORD = "[h_m,h_p]"
X0 = np.array([0.0, 2.0, 0.0, 0.0, 0.0])
XI = 0.1
RTOL, ATOL = 1e-10, 1e-12
REF_RTOL, REF_ATOL = 1e-13, 1e-15
SWEEP = [(1e-8, 1e-10), (1e-6, 1e-8)]  # looser solve_ivp tolerances, for the equal-accuracy comparison
GOAL = 20.0  # x faster than solve_ivp DOP853 on the compiled CasADi right-hand side, same tolerances
GOAL_SINGLE = 0.25e-3  # one stroke, default call
GOAL_BATCH, GOAL_BATCH_STROKES = 0.15, 1000
RHS_TOLERANCE = 1e-12  # sanity limit on |h_numpy − h_liecontrol|
LONG = 1000.0  # the unicycle's circle: duration of the long segment


# --------------------------------------------------------------------------- helpers


RhsFactory = Callable[[np.ndarray], Callable[[float, np.ndarray], np.ndarray]]


def casadi_rhs(system: lc.DriftlessSystem, native: bool) -> RhsFactory:
    """The right-hand side ``T·G(x)u`` of liecontrol's integrators as a CasADi function called from Python through
    a buffered caller (no conversions per call), natively compiled (``native``) or on the virtual machine.

    As in liecontrol's native integrator, its subexpressions in the parameters alone are computed once
    (``liecontrol._hoist``: the same values to the last bit), so both integrators evaluate the same code."""
    from liecontrol._hoist import hoist

    x, u, T = system.state, ca.SX.sym("u", system.n_inputs), ca.SX.sym("T")
    G = ca.horzcat(*[system.fields[k] for k in system.field_names])
    field = ca.cse(T * (G @ u))
    hoisted = hoist(field, system.params)
    q = ca.vertcat(u, T, system.params, hoisted.q)
    fn = ca.Function("peer_rhs", [x, q], [ca.densify(ca.cse(hoisted.expression))])
    if native:
        fn = lc._compile.native(fn, jacobian=False) or fn
    call = BufferedCall(fn)
    pvals = np.array([system.param_defaults[k] for k in system.param_names])
    qvals = np.asarray(ca.Function("peer_q", [system.params], [ca.densify(hoisted.values)])(pvals)).ravel()

    def make(u_seg: np.ndarray) -> Callable[[float, np.ndarray], np.ndarray]:
        qv = np.r_[u_seg, 1.0, pvals, qvals]
        return lambda t, y: call(y, qv)[0]

    return make


def peer_stroke(stroke: lc.Stroke, x0: np.ndarray, method: str, rtol: float, atol: float,
                rhs: RhsFactory | None = None) -> tuple[np.ndarray, int]:
    """The stroke with solve_ivp, one call per segment (NumPy RHS by default); end state and RHS evaluations."""
    x, nfev = np.asarray(x0, dtype=float), 0
    make = rhs or numpy_purcell.make_rhs
    for dur, u in zip(stroke.durations, stroke.controls):
        sol = solve_ivp(make(u), (0.0, float(dur)), x, method=method, rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"solve_ivp {method} failed: {sol.message}")
        x, nfev = sol.y[:, -1], nfev + sol.nfev
    return x, nfev


def err(x: np.ndarray, ref: np.ndarray) -> float:
    """Max-abs error of end states (over components and strokes)."""
    return float(np.max(np.abs(np.asarray(x) - np.asarray(ref))))


@dataclass
class Row:
    method: str
    rtol: float
    time: float  # seconds per stroke
    base: float | None  # liecontrol time per stroke it is compared with (None: no ratio)
    error: float
    nfev: float | None = None  # RHS evaluations per stroke
    note: str = ""
    best: float | None = None  # minimum over the repeats (single-stroke rows)


def format_table(rows: list[Row]) -> str:
    heads = ("method", "rtol", "time/stroke", "(min)", "peer/lc", "end-state err", "RHS evals")
    cells = []
    for r in rows:
        t = f"{r.time * 1e3:.3f} ms" if r.time < 1 else f"{r.time:.2f} s"
        b = "-" if r.best is None else f"{r.best * 1e3:.3f} ms"
        ratio = f"{r.time / r.base:.2f}x" if r.base else "-"
        nf = f"{r.nfev:.0f}" if r.nfev is not None else "-"
        cells.append((r.method + (f" {r.note}" if r.note else ""), f"{r.rtol:.0e}", t, b, ratio, f"{r.error:.1e}", nf))
    widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(heads)]
    line = "-" * (sum(widths) + 3 * (len(widths) - 1))
    fmt = lambda c: " | ".join(  # noqa: E731
        f"{v:<{w}}" if i == 0 else f"{v:>{w}}" for i, (v, w) in enumerate(zip(c, widths))
    )
    return "\n".join([line, fmt(heads), line, *(fmt(c) for c in cells), line])


def rows_table(rows: list[Row]) -> C.Table:
    """The rows of :func:`format_table` as a :class:`_common.Table` (for run.py's Markdown output)."""
    table = C.Table(f"Strokes of {SYSTEM}: liecontrol.simulate vs scipy solve_ivp",
                    ["method", "rtol", "time/stroke", "(min)", "peer/lc", "end-state err", "RHS evals"])
    for r in rows:
        table.add(
            r.method + (f" {r.note}" if r.note else ""),
            f"{r.rtol:.0e}",
            C.fmt_time(r.time),
            "-" if r.best is None else C.fmt_time(r.best),
            f"{r.time / r.base:.2f}x" if r.base else "-",
            f"{r.error:.1e}",
            f"{r.nfev:.0f}" if r.nfev is not None else "-",
        )
    return table


def record(args: argparse.Namespace, rows: list[Row], single: dict[str, float], batch: dict[str, float],
           peer: tuple[str, float], peer_loop: float) -> None:
    """The Markdown table and the targets of the issue, for run.py (ratios ours / peer)."""
    table = rows_table(rows)
    table.notes.append("peer/lc: solve_ivp (or loop) time over liecontrol's, per stroke; > 1: liecontrol is faster")
    C.emit(table, show=False)
    scale = GOAL_BATCH_STROKES / args.batch
    label, t_peer = peer
    for mode, t1 in single.items():
        C.record_target(C.Target(f"1 stroke, rtol 1e-10 ({mode})", t1, GOAL_SINGLE,
                                 peers={f"solve_ivp DOP853 on the {label}, same rtol": t1 / t_peer}))
    for mode, tb in batch.items():
        C.record_target(C.Target(f"{GOAL_BATCH_STROKES:,} strokes batched ({mode})", tb * GOAL_BATCH_STROKES,
                                 GOAL_BATCH, peers={f"loop of solve_ivp DOP853 on the {label}": tb / peer_loop},
                                 extrapolated=scale != 1, note="per-stroke ratios"))


# --------------------------------------------------------------------------- main


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description="Time strokes of purcell-wall: liecontrol.simulate vs solve_ivp.")
    parser.add_argument("--batch", type=int, default=None, help="strokes in the batch (default 1000; --quick: 100)")
    parser.add_argument(
        "--loop", type=int, default=None, help="amplitudes of the batch in the solve_ivp loop (default 50; --quick: 5)"
    )
    parser.add_argument(
        "--repeat", type=int, default=None, help="timed repetitions of one stroke (default 200; --quick: 20)"
    )
    parser.add_argument("--rounds", type=int, default=None,
                        help="interleaved rounds of the goal's ratio (default 60; --quick: 5)")
    parser.add_argument("--quick", action="store_true", help="small sizes, for a smoke run in ~15 s")
    parser.add_argument("--no-jit", action="store_true",
                        help="CasADi's virtual machine only ($LIECONTROL_JIT=0; no native rows, the peer's CasADi "
                             "right-hand side on the virtual machine too)")
    args = parser.parse_args(argv)
    q = args.quick
    args.batch = args.batch if args.batch is not None else (100 if q else 1000)
    args.loop = args.loop if args.loop is not None else (5 if q else 50)
    args.repeat = args.repeat if args.repeat is not None else (20 if q else 200)
    args.peer_repeat = max(3, args.repeat // 20)
    args.batch_repeat = 1 if q else 3
    args.rounds = args.rounds if args.rounds is not None else (5 if q else 60)
    for name in ("batch", "loop", "repeat", "rounds"):
        if getattr(args, name) < 1:
            parser.error(f"--{name} must be >= 1")
    args.loop = min(args.loop, args.batch)
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print the report; 0 on success, 1 if the two right-hand sides disagree."""
    args = parse_args(argv)
    saved_env = os.environ.get(lc._jit.ENV)
    if args.no_jit:
        os.environ[lc._jit.ENV] = "0"
    try:
        return _main(args)
    finally:
        if args.no_jit:
            if saved_env is None:
                os.environ.pop(lc._jit.ENV, None)
            else:
                os.environ[lc._jit.ENV] = saved_env


def _main(args: argparse.Namespace) -> int:
    t_start = time.perf_counter()
    title = f"Strokes of {SYSTEM}: liecontrol.simulate vs scipy solve_ivp"
    C.print_header(title)
    native = lc._compile.compiler() is not None and not args.no_jit
    print(
        f"stroke  : commutator_stroke({WORD!r}, xi) = xi on h_m, xi on h_p, -xi on h_m, -xi on h_p (4 x time 1) | "
        f"x0 = {tuple(X0.tolist())} | xi = {XI} | rtol {RTOL:g}, atol {ATOL:g}\n"
        f"batch   : {args.batch} strokes, xi = linspace(0.01, 0.2); solve_ivp loop over {args.loop} of them | "
        f"repeat {args.repeat} (liecontrol), {args.peer_repeat} (solve_ivp) | threads {lc._threads.map_threads()}"
    )

    # ---- check the NumPy RHS against liecontrol's fields (on a system object of its own)
    check_sys = lc.load_system(SYSTEM)
    qs = C.swimmer_states(8, np.random.default_rng(2024))
    H_lc = check_sys.evaluate(["h_m", "h_p"], qs)  # (2, N, 5)
    H_np = np.stack([numpy_purcell.fields(q).T for q in qs], axis=1)  # (2, N, 5)
    rhs_diff = err(H_lc, H_np)
    print(f"check   : max |h_numpy - h_liecontrol| over {len(qs)} random valid states = {rhs_diff:.2e}", flush=True)
    if not rhs_diff < RHS_TOLERANCE:
        print(f"ERROR: the NumPy RHS disagrees with liecontrol ({rhs_diff:.3e} >= {RHS_TOLERANCE:g})")
        return 1
    print()

    # ---- references
    t_load, system = timed(lambda: lc.load_system(SYSTEM))
    stroke = lc.commutator_stroke(system, WORD, XI)
    print("[reference] solve_ivp DOP853 at rtol 1e-13 ...", flush=True)
    x_ref, nfev_ref = peer_stroke(stroke, X0, "DOP853", REF_RTOL, REF_ATOL)
    xis = np.linspace(0.01, 0.2, args.batch)
    subset = np.unique(np.linspace(0, args.batch - 1, args.loop).round().astype(int))
    strokes = [lc.commutator_stroke(system, WORD, float(v)) for v in xis]
    refs_subset = np.array([peer_stroke(strokes[i], X0, "DOP853", REF_RTOL, REF_ATOL)[0] for i in subset])

    # ---- liecontrol, one stroke and the batch, per mode
    rows: list[Row] = []
    t_build = None
    if native:
        print("[liecontrol] the native integrator's library (jit=True: compiled now or found in the disk cache) ...",
              flush=True)
        t_build, _ = timed(lambda: lc.simulate(lc.load_system(SYSTEM), stroke, X0, jit=True))
    modes: list[tuple[str, bool | None]] = [("default", None)] + ([("jit=True", True)] if native else [])
    modes.append(("jit=False", False))
    single: dict[str, float] = {}
    batch: dict[str, float] = {}
    errs: dict[str, float] = {}
    for label, jit in modes:
        print(f"[liecontrol] {label}: one stroke, the batch of {args.batch} ...", flush=True)
        fresh = lc.load_system(SYSTEM)  # a new system object: nothing in memory, only the disk cache
        run = lambda s=fresh, j=jit: lc.simulate(s, stroke, X0, rtol=RTOL, atol=ATOL, jit=j)  # noqa: E731
        t_first, _ = timed(run)
        t1, t1_min, res = median_min_time(run, args.repeat)
        tb_first, _ = timed(lambda s=fresh, j=jit: lc.simulate(s, strokes, X0, rtol=RTOL, atol=ATOL, jit=j))
        tb, res_b = median_time(lambda s=fresh, j=jit: lc.simulate(s, strokes, X0, rtol=RTOL, atol=ATOL, jit=j),
                                args.batch_repeat)
        t_loop, out = timed(lambda s=fresh, j=jit: [lc.simulate(s, strokes[i], X0, rtol=RTOL, atol=ATOL,
                                                                jit=j).final for i in subset])
        e1, eb = err(res.final, x_ref), err(res_b.final[subset], refs_subset)
        single[label], batch[label], errs[label] = t1, tb / args.batch, e1
        what = {"default": "(warm disk cache)", "jit=True": "(native DOP853)", "jit=False": "(CVODES, VM)"}[label]
        rows += [
            Row(f"liecontrol simulate, 1 stroke, {label}, 1st call", RTOL, t_first, None, e1, note=what),
            Row(f"liecontrol simulate, 1 stroke, {label}", RTOL, t1, None, e1, best=t1_min, note=what),
            Row(f"liecontrol batched, {args.batch} strokes, {label}, 1st call", RTOL, tb_first / args.batch, None,
                eb, note="(per stroke)"),
            Row(f"liecontrol batched, {args.batch} strokes, {label}", RTOL, tb / args.batch, None, eb,
                note="(per stroke)"),
            Row(f"liecontrol {label}, loop of single calls, {len(subset)} of {args.batch}", RTOL, t_loop / len(subset),
                tb / args.batch, err(np.array(out), refs_subset), note="(per stroke)"),
        ]
    tight = lambda: lc.simulate(system, stroke, X0, rtol=REF_RTOL, atol=REF_ATOL)  # noqa: E731
    tight()
    t_tight, t_tight_min, res_tight = median_min_time(tight, max(3, args.repeat // 10))
    err_tight = err(res_tight.final, x_ref)
    rows.append(Row("liecontrol simulate, 1 stroke, default", REF_RTOL, t_tight, None, err_tight, best=t_tight_min))

    # ---- solve_ivp, one stroke: on the compiled CasADi RHS and on the NumPy RHS, the stated tolerances and a sweep
    print("[solve_ivp] one stroke ...", flush=True)
    casadi_label = "CasADi RHS (native)" if native else "CasADi RHS (VM)"
    peer_rhs = {casadi_label: casadi_rhs(system, native), "NumPy RHS": None}
    base = single["default"]
    peers: dict[tuple[str, str, float, float], tuple[float, float, int]] = {}
    for rhs_label, rhs in peer_rhs.items():
        for method in ("DOP853", "RK45"):
            for rtol, atol in [(RTOL, ATOL), *SWEEP]:
                if rhs is not None and (method, rtol) != ("DOP853", RTOL):
                    continue  # the CasADi RHS at the stated tolerance only (the goal's peer)
                run = lambda m=method, r=rtol, a=atol, f=rhs: peer_stroke(stroke, X0, m, r, a, f)  # noqa: E731
                run()  # warm-up
                t, tmin, (x, nfev) = median_min_time(run, args.peer_repeat)
                peers[(rhs_label, method, rtol, atol)] = (t, err(x, x_ref), nfev)
                rows.append(Row(f"solve_ivp {method}, {rhs_label}, 1 stroke", rtol, t, base, err(x, x_ref), nfev,
                                best=tmin))
    # ---- the goal's ratio, interleaved: on a machine whose speed drifts from one minute to the next (a virtual
    # machine with neighbours), timing the two one after the other can put them in different states; rounds of
    # (liecontrol: the median of 5 calls, solve_ivp: one call) see the same state, and the ratio is per round
    print(f"[ratio] {args.rounds} interleaved rounds of liecontrol (default) and solve_ivp DOP853 ...", flush=True)
    goal_rhs = peer_rhs[casadi_label]
    ours = lambda: lc.simulate(system, stroke, X0, rtol=RTOL, atol=ATOL)  # noqa: E731
    theirs = lambda: peer_stroke(stroke, X0, "DOP853", RTOL, ATOL, goal_rhs)  # noqa: E731
    ours(), theirs()
    ratios, t_ours, t_theirs = [], [], []
    for _ in C.progress(range(args.rounds), "rounds"):
        a = median_min_time(ours, 5)[0]
        b = timed(theirs)[0]
        t_ours.append(a)
        t_theirs.append(b)
        ratios.append(b / a)
    interleaved = (float(np.median(ratios)), float(np.percentile(ratios, 25)), float(np.percentile(ratios, 75)),
                   float(np.median(t_ours)), float(np.median(t_theirs)))
    rows.append(Row(f"interleaved: liecontrol default, 1 stroke ({args.rounds} rounds, median)", RTOL,
                    interleaved[3], None, err(ours().final, x_ref)))
    rows.append(Row(f"interleaved: solve_ivp DOP853, {casadi_label}, 1 stroke ({args.rounds} rounds, median)", RTOL,
                    interleaved[4], interleaved[3], err(theirs()[0], x_ref), theirs()[1]))
    print(f"[solve_ivp] Python loop over {len(subset)} of the {args.batch} amplitudes ...", flush=True)
    loops: dict[tuple[str, str], float] = {}
    for rhs_label, rhs in peer_rhs.items():
        for method in ("DOP853", "RK45"):
            if rhs is not None and method != "DOP853":
                continue
            t, out = timed(lambda m=method, f=rhs: [peer_stroke(strokes[i], X0, m, RTOL, ATOL, f) for i in subset])
            loops[(rhs_label, method)] = t / len(subset)
            rows.append(Row(f"solve_ivp {method}, {rhs_label}, loop {len(subset)} of {args.batch}", RTOL,
                            t / len(subset), batch["default"], err(np.array([o[0] for o in out]), refs_subset),
                            float(np.mean([o[1] for o in out]))))

    # ---- a long segment: the unicycle's circle (closed form), native against CVODES
    uni = lc.load_system("unicycle")
    circle = lc.Stroke([LONG], [[1.0, 1.0]], uni.field_names)
    exact = np.array([np.sin(LONG), 1 - np.cos(LONG), LONG])
    for label, jit in [m for m in modes if m[0] != "default"]:
        lc.simulate(uni, circle, [0, 0, 0], jit=jit)
        t, tmin, r = median_min_time(lambda j=jit: lc.simulate(uni, circle, [0, 0, 0], jit=j), 5)
        rows.append(Row(f"long segment: unicycle circle, duration {LONG:g}, {label}", RTOL, t, None,
                        err(r.final, exact), best=tmin, note="(error vs closed form)"))

    print()
    print(format_table(rows))
    print(
        "errors  : max |x_end - x_ref| over the 5 components (batched and loop rows: over the "
        f"{len(subset)} amplitudes of the loop); x_ref = solve_ivp DOP853 rtol {REF_RTOL:g} atol {REF_ATOL:g} "
        f"({nfev_ref} RHS evals)\n"
        f"          |x_ref| = {np.abs(x_ref).max():.3g}, net displacement |x_ref - x0| = {err(x_ref, X0):.3g}; "
        f"liecontrol at rtol {REF_RTOL:g} vs x_ref: {err_tight:.1e} (cross-check of the reference)\n"
        "ratio   : peer time / liecontrol time, per stroke: solve_ivp '1 stroke' rows vs liecontrol default 1 stroke, "
        "solve_ivp loop rows vs liecontrol default batched, liecontrol loop rows vs the batched call of their mode; "
        "> 1 means liecontrol is faster; interleaved rows: medians over rounds of (5 liecontrol calls, 1 solve_ivp "
        "call), the goal's ratio is the median of the per-round ratios\n"
        f"CasADi RHS: T*G(x)u as one CasADi function {'compiled to native code ' if native else ''}called from "
        "Python through a buffered caller (liecontrol._threads.BufferedCall), its parameter-only subexpressions "
        "computed once (liecontrol._hoist), as in liecontrol's native integrator"
    )

    goal_peer = peers[(casadi_label, "DOP853", RTOL, ATOL)]
    record(args, rows, single, batch, (casadi_label, goal_peer[0]), loops[(casadi_label, "DOP853")])
    C.record_target(C.Target(f"1 stroke, rtol 1e-10 (default), interleaved with solve_ivp ({args.rounds} rounds)",
                             interleaved[3], GOAL_SINGLE,
                             peers={f"solve_ivp DOP853 on the {casadi_label}, same rtol, same rounds":
                                    1.0 / interleaved[0]}))

    # ---- verdicts
    print()
    print(f"goals   : one stroke <= {GOAL_SINGLE * 1e3:g} ms by default, >= {GOAL:g}x faster than solve_ivp DOP853 on "
          f"the {casadi_label} at rtol {RTOL:g}; {GOAL_BATCH_STROKES:,} strokes in one call <= {GOAL_BATCH:g} s")
    met = True
    ratio_i, q25, q75 = interleaved[:3]
    print(f"  interleaved: {ratio_i:.1f}x solve_ivp DOP853 (median of {args.rounds} rounds; quartiles {q25:.1f}x-"
          f"{q75:.1f}x; liecontrol {interleaved[3] * 1e3:.3f} ms, solve_ivp {interleaved[4] * 1e3:.2f} ms) "
          f"({'MET' if ratio_i >= GOAL else 'NOT MET'})")
    for label in single:
        ratio = goal_peer[0] / single[label]
        tb = batch[label] * GOAL_BATCH_STROKES
        ok1, ok2, ok3 = single[label] <= GOAL_SINGLE, ratio >= GOAL, tb <= GOAL_BATCH
        if label == "default":
            met = ok1 and ratio_i >= GOAL and ok3  # the ratio of the same rounds (the line above)
        print(f"  {label:9s}: 1 stroke {single[label] * 1e3:.3f} ms ({'MET' if ok1 else 'NOT MET'}), "
              f"{ratio:.1f}x solve_ivp DOP853 ({goal_peer[0] * 1e3:.2f} ms; errors {errs[label]:.1e} vs "
              f"{goal_peer[1]:.1e}) ({'MET' if ok2 else 'NOT MET'}), {GOAL_BATCH_STROKES:,} strokes "
              f"{tb:.3f} s{' (extrapolated)' if args.batch != GOAL_BATCH_STROKES else ''} "
              f"({'MET' if ok3 else 'NOT MET'})")
    print(f"  => goals {'MET' if met else 'NOT MET'} by the default call"
          + ("" if native else " (no C compiler or --no-jit: the default is CVODES on the virtual machine)"))
    if t_build is not None:
        print(f"  native library: {t_build:.2f} s for the first jit=True call of this run (compiled now, or loaded "
              "from the disk cache)")
    print(f"total run time: {time.perf_counter() - t_start:.1f} s (load_system {t_load * 1e3:.0f} ms; load avg at "
          f"the end {C.load_text()})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
