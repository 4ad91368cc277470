"""Benchmark: simulating strokes of the Purcell swimmer near a wall, liecontrol against scipy's solve_ivp.

The stroke is the paper's 4-periodic control (``commutator_stroke(system,
"[h_m,h_p]", ξ)``: ξ on h_m for time 1, ξ on h_p, −ξ on h_m, −ξ on h_p) on
``purcell-wall`` (exact Katz–Blake–Paveri-Fontana law, 24 Gauss–Legendre
nodes per link) from ``(0, 2, 0, 0, 0)`` at ξ = 0.1, rtol 1e-10, atol 1e-12.

* liecontrol: ``liecontrol.simulate`` (CVODES, Adams, segment by segment,
  validity checked at 8 points per segment) for one stroke (first call, which
  builds the integrator, and the median of warm calls), and for a batch of
  strokes with different ξ in one call (``Function.map``);
* the peer: ``scipy.integrate.solve_ivp`` (DOP853 and RK45, same
  tolerances, plus a small tolerance sweep) on the hand-written, vectorised
  NumPy right-hand side of ``numpy_purcell.py``, one ``solve_ivp`` call per
  segment; the batch by a Python loop over a subset of the amplitudes.

Accuracy: the end state against a tight reference (solve_ivp DOP853, rtol
1e-13, atol 1e-15, NumPy RHS); liecontrol at rtol 1e-13 is printed as a
cross-check of the reference.

Run from the repository root: ``python benchmarks/bench_strokes.py``
(``--quick`` for a smoke run). A benchmark, not a test: it prints a table
and returns 1 only if the two right-hand sides disagree.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

import liecontrol as lc
from liecontrol._simulate import WATCH_POINTS, simulator  # diagnostics only (read-only)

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
GOAL = 20.0
GOAL_SINGLE = 1e-3  # targets of the performance issue: one stroke <= 1 ms, 1,000 strokes batched <= 0.5 s
GOAL_BATCH, GOAL_BATCH_STROKES = 0.5, 1000
RHS_TOLERANCE = 1e-12  # sanity limit on |h_numpy − h_liecontrol|


# --------------------------------------------------------------------------- helpers


def peer_stroke(stroke: lc.Stroke, x0: np.ndarray, method: str, rtol: float, atol: float) -> tuple[np.ndarray, int]:
    """The stroke with solve_ivp on the NumPy RHS, one call per segment; end state and RHS evaluations."""
    x, nfev = np.asarray(x0, dtype=float), 0
    for dur, u in zip(stroke.durations, stroke.controls):
        sol = solve_ivp(numpy_purcell.make_rhs(u), (0.0, float(dur)), x, method=method, rtol=rtol, atol=atol)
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
    table = C.Table(f"Strokes of {SYSTEM}: liecontrol.simulate vs scipy solve_ivp (NumPy RHS)",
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


def record(args: argparse.Namespace, rows: list[Row], t_lc: float, t_lc_b: float, peers: dict, loops: dict,
           lc_loops: dict, t_jit: float | None, t_jb: float | None) -> None:
    """The Markdown table and the targets of the issue, for run.py (ratios ours / peer)."""
    table = rows_table(rows)
    table.notes.append("peer/lc: solve_ivp (or loop) time over liecontrol's, per stroke; > 1: liecontrol is faster")
    C.emit(table, show=False)
    same = {m: peers[(m, RTOL, ATOL)][0] for m in ("DOP853", "RK45")}
    same_loop = {m: loops[(m, RTOL, ATOL)][0] for m in ("DOP853", "RK45")}
    scale = GOAL_BATCH_STROKES / args.batch
    for mode, t1, tb, loop_key in (("virtual machine", t_lc, t_lc_b, "virtual machine"),
                                   ("native (jit)", t_jit, t_jb, "native RHS")):
        if t1 is None or tb is None:
            why = "--no-jit" if args.no_jit else "no C compiler"
            C.record_target(C.Target(f"1 stroke, rtol 1e-10 ({mode})", None, GOAL_SINGLE, note=why))
            C.record_target(C.Target(f"{GOAL_BATCH_STROKES:,} strokes batched ({mode})", None, GOAL_BATCH,
                                     note=why))
            continue
        C.record_target(C.Target(f"1 stroke, rtol 1e-10 ({mode})", t1, GOAL_SINGLE,
                                 peers={f"solve_ivp {m}, same rtol": t1 / same[m] for m in same}))
        C.record_target(C.Target(
            f"{GOAL_BATCH_STROKES:,} strokes batched ({mode})", tb * GOAL_BATCH_STROKES, GOAL_BATCH,
            peers={"loop of single simulate": tb / lc_loops[loop_key][0],
                   **{f"loop of solve_ivp {m}": tb / same_loop[m] for m in same_loop}},
            extrapolated=scale != 1, note="per-stroke ratios"))


# --------------------------------------------------------------------------- main


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description="Time strokes of purcell-wall: liecontrol.simulate vs solve_ivp.")
    parser.add_argument("--batch", type=int, default=None, help="strokes in the batch (default 1000; --quick: 100)")
    parser.add_argument(
        "--loop", type=int, default=None, help="amplitudes of the batch in the solve_ivp loop (default 50; --quick: 5)"
    )
    parser.add_argument(
        "--repeat", type=int, default=None, help="timed repetitions of one stroke (default 30; --quick: 5)"
    )
    parser.add_argument("--quick", action="store_true", help="small sizes, for a smoke run in ~15 s")
    parser.add_argument("--no-jit", action="store_true", help="no native right-hand side rows (virtual machine only)")
    args = parser.parse_args(argv)
    q = args.quick
    args.batch = args.batch if args.batch is not None else (100 if q else 1000)
    args.loop = args.loop if args.loop is not None else (5 if q else 50)
    args.repeat = args.repeat if args.repeat is not None else (5 if q else 30)
    args.peer_repeat = max(3, args.repeat // 3)
    args.batch_repeat = 1 if q else 2
    for name in ("batch", "loop", "repeat"):
        if getattr(args, name) < 1:
            parser.error(f"--{name} must be >= 1")
    args.loop = min(args.loop, args.batch)
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print the report; 0 on success, 1 if the two right-hand sides disagree."""
    args = parse_args(argv)
    t_start = time.perf_counter()
    title = f"Strokes of {SYSTEM}: liecontrol.simulate vs scipy solve_ivp (NumPy RHS)"
    C.print_header(title)
    print(
        f"stroke  : commutator_stroke({WORD!r}, xi) = xi on h_m, xi on h_p, -xi on h_m, -xi on h_p (4 x time 1) | "
        f"x0 = {tuple(X0.tolist())} | xi = {XI} | rtol {RTOL:g}, atol {ATOL:g}\n"
        f"batch   : {args.batch} strokes, xi = linspace(0.01, 0.2); solve_ivp loop over {args.loop} of them | "
        f"repeat {args.repeat} (liecontrol), {args.peer_repeat} (solve_ivp)"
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

    # ---- liecontrol, one stroke
    t_load, system = timed(lambda: lc.load_system(SYSTEM))
    stroke = lc.commutator_stroke(system, WORD, XI)

    def sim(rtol: float = RTOL, atol: float = ATOL) -> lc.SimulationResult:
        return lc.simulate(system, stroke, X0, rtol=rtol, atol=atol)

    print("[liecontrol] one stroke ...", flush=True)
    t_first, res = timed(sim)
    t_lc, t_lc_min, res = median_min_time(sim, args.repeat)
    x_lc = res.final
    t_first_tight, _ = timed(lambda: sim(rtol=REF_RTOL, atol=REF_ATOL))
    t_lc_tight, t_lc_tight_min, res_tight = median_min_time(
        lambda: sim(rtol=REF_RTOL, atol=REF_ATOL), max(3, args.repeat // 3)
    )
    x_lc_tight = res_tight.final

    # ---- references
    print("[reference] solve_ivp DOP853 at rtol 1e-13 ...", flush=True)
    x_ref, nfev_ref = peer_stroke(stroke, X0, "DOP853", REF_RTOL, REF_ATOL)
    xis = np.linspace(0.01, 0.2, args.batch)
    subset = np.unique(np.linspace(0, args.batch - 1, args.loop).round().astype(int))
    strokes = [lc.commutator_stroke(system, WORD, float(v)) for v in xis]
    refs_subset = np.array([peer_stroke(strokes[i], X0, "DOP853", REF_RTOL, REF_ATOL)[0] for i in subset])

    # ---- liecontrol, batch
    print(f"[liecontrol] batch of {args.batch} strokes ...", flush=True)
    t_batch_first, res_b = timed(lambda: lc.simulate(system, strokes, X0, rtol=RTOL, atol=ATOL))
    t_batch, res_b = median_time(lambda: lc.simulate(system, strokes, X0, rtol=RTOL, atol=ATOL), args.batch_repeat)
    err_batch = err(res_b.final[subset], refs_subset)
    t_lc_b = t_batch / args.batch

    # ---- liecontrol with the natively compiled right-hand side (simulate(..., jit=True)), when a C compiler exists
    native = lc._compile.compiler() is not None and not args.no_jit
    if native:
        print("[liecontrol] native right-hand side ...", flush=True)
        jsim = lambda: lc.simulate(system, stroke, X0, rtol=RTOL, atol=ATOL, jit=True)  # noqa: E731
        t_jit_first, _ = timed(jsim)
        t_jit, t_jit_min, res_j = median_min_time(jsim, args.repeat)
        err_jit = err(res_j.final, x_ref)
        t_jb, res_jb = median_time(
            lambda: lc.simulate(system, strokes, X0, rtol=RTOL, atol=ATOL, jit=True), args.batch_repeat
        )
        err_jb = err(res_jb.final[subset], refs_subset)
        t_jb /= args.batch

    # ---- liecontrol, the batch as a plain Python loop of single simulate calls (the peer of the batched call)
    print(f"[liecontrol] Python loop of single simulate calls over {len(subset)} of the {args.batch} strokes ...",
          flush=True)
    lc_loops: dict[str, tuple[float, float]] = {}
    for label, extra in [("virtual machine", {}), *([("native RHS", {"jit": True})] if native else [])]:
        t, out = timed(lambda e=extra: [lc.simulate(system, strokes[i], X0, rtol=RTOL, atol=ATOL, **e).final
                                        for i in subset])
        lc_loops[label] = (t / len(subset), err(np.array(out), refs_subset))

    # ---- solve_ivp, one stroke: the stated tolerances and a sweep
    print("[solve_ivp] one stroke ...", flush=True)
    peers: dict[tuple[str, float, float], tuple[float, float, int]] = {}
    peer_min: dict[tuple[str, float, float], float] = {}
    for method in ("DOP853", "RK45"):
        for rtol, atol in [(RTOL, ATOL), *SWEEP]:
            run = lambda m=method, r=rtol, a=atol: peer_stroke(stroke, X0, m, r, a)  # noqa: E731
            run()  # warm-up
            t, tmin, (x, nfev) = median_min_time(run, args.peer_repeat)
            peers[(method, rtol, atol)] = (t, err(x, x_ref), nfev)
            peer_min[(method, rtol, atol)] = tmin

    # ---- solve_ivp, loop over a subset of the batch (every configuration)
    print(f"[solve_ivp] Python loop over {len(subset)} of the {args.batch} amplitudes ...", flush=True)
    loops: dict[tuple[str, float, float], tuple[float, float, float]] = {}
    for cfg in peers:
        def loop(cfg=cfg):
            return [peer_stroke(strokes[i], X0, *cfg) for i in subset]

        t, out = timed(loop)
        xs = np.array([o[0] for o in out])
        loops[cfg] = (t / len(subset), err(xs, refs_subset), float(np.mean([o[1] for o in out])))

    # ---- diagnostics: where the time goes
    # (1) the compiled stroke function liecontrol.simulate calls, without its Python around it (read-only use of
    #     liecontrol._simulate internals, for the diagnosis only)
    pvals = np.array([system.param_defaults[k] for k in system.param_names])
    fn = simulator(system, RTOL, ATOL, WATCH_POINTS).stroke_function(stroke.n_segments, 1)
    U, TT, PP = stroke.controls.T, stroke.durations[None, :], np.repeat(pvals[:, None], stroke.n_segments, axis=1)
    fn(X0, U, TT, PP)
    t_raw, t_raw_min, _ = median_min_time(lambda: fn(X0, U, TT, PP), args.repeat)
    # (2) RHS evaluations of liecontrol's integrator: a replica of the one simulate builds (same options)
    x, u, T = system.state, ca.SX.sym("u", system.n_inputs), ca.SX.sym("T")
    G = ca.horzcat(*[system.fields[k] for k in system.field_names])
    ode = ca.cse(T * (G @ u))

    def cvodes_counts(rtol: float, atol: float) -> tuple[int, int]:
        opts = {
            "abstol": atol,
            "reltol": rtol,
            "max_num_steps": 100000,
            "linear_multistep_method": "adams",
            "nonlinear_solver_iteration": "functional",
        }
        grid = list(np.linspace(0, 1, WATCH_POINTS + 1)[1:])
        dae = {"x": x, "p": ca.vertcat(u, T, system.params), "ode": ode}
        integ = ca.integrator("replica", "cvodes", dae, 0.0, grid, opts)
        xs_, nfev, nsteps = X0.copy(), 0, 0
        for dur, uu in zip(stroke.durations, stroke.controls):
            out = integ(x0=xs_, p=np.r_[uu, dur, pvals])
            xs_ = np.asarray(out["xf"])[:, -1]
            st = integ.stats()
            nfev += int(st.get("nfevals", 0))
            nsteps += int(st.get("nsteps", 0))
        return nfev, nsteps

    nfev_lc, nsteps_lc = cvodes_counts(RTOL, ATOL)
    nfev_lc_tight, _ = cvodes_counts(REF_RTOL, REF_ATOL)
    # (3) cost of one RHS evaluation: CasADi SX virtual machine (mapped, no Python per call) and the NumPy RHS
    f_ode = ca.Function("ode", [x, ca.vertcat(u, T, system.params)], [ode])
    nmap = 2000
    fm = f_ode.map(nmap)
    Xm, Pm = np.tile(X0[:, None], nmap), np.tile(np.r_[XI, 0.0, 1.0, pvals][:, None], nmap)
    fm(Xm, Pm)
    t_rhs_ca = median_min_time(lambda: fm(Xm, Pm), 7)[1] / nmap
    qv, uv = np.array([0.0, 2.0, 0.1, 0.3, -0.2]), np.array([XI, 0.0])
    nrep = 500
    numpy_purcell.rhs(0.0, qv, uv)
    t_rhs_np = median_min_time(lambda: [numpy_purcell.rhs(0.0, qv, uv) for _ in range(nrep)], 7)[1] / nrep
    t_res_np = median_min_time(lambda: [numpy_purcell.resistance(qv) for _ in range(nrep)], 7)[1] / nrep

    elapsed = time.perf_counter() - t_start
    err_lc = err(x_lc, x_ref)
    err_lc_tight = err(x_lc_tight, x_ref)

    # ---- table
    rows = [
        Row("liecontrol simulate, 1 stroke, 1st call", RTOL, t_first, None, err_lc, note="(builds CVODES)"),
        Row("liecontrol simulate, 1 stroke", RTOL, t_lc, None, err_lc, nfev_lc, best=t_lc_min),
        Row("liecontrol simulate, 1 stroke", REF_RTOL, t_lc_tight, None, err_lc_tight, nfev_lc_tight,
            best=t_lc_tight_min),
        Row(f"liecontrol batched, {args.batch} strokes, 1st call", RTOL, t_batch_first / args.batch, None,
            err_batch, note="(per stroke)"),
        Row(f"liecontrol batched, {args.batch} strokes", RTOL, t_lc_b, None, err_batch, note="(per stroke)"),
    ]
    if native:
        rows += [
            Row("liecontrol native RHS, 1 stroke, 1st call", RTOL, t_jit_first, None, err_jit,
                note="(C compile or disk cache)"),
            Row("liecontrol native RHS, 1 stroke", RTOL, t_jit, None, err_jit, nfev_lc, best=t_jit_min),
            Row(f"liecontrol native RHS, batched {args.batch}", RTOL, t_jb, None, err_jb, note="(per stroke)"),
        ]
    for label, (t, e) in lc_loops.items():
        base = t_lc_b if label == "virtual machine" else t_jb
        rows.append(Row(f"liecontrol {label}, loop of single calls, {len(subset)} of {args.batch}", RTOL, t, base,
                        e, note="(per stroke)"))
    for (method, rtol, atol), (t, e, nfev) in peers.items():
        rows.append(Row(f"solve_ivp {method}, 1 stroke", rtol, t, t_lc, e, nfev, best=peer_min[(method, rtol, atol)]))
    for (method, rtol, atol), (t, e, nfev) in loops.items():
        rows.append(Row(f"solve_ivp {method}, loop {len(subset)} of {args.batch}", rtol, t, t_lc_b, e, nfev))
    print()
    print(format_table(rows))
    print(
        "errors  : max |x_end - x_ref| over the 5 components (batched and loop rows: over the "
        f"{len(subset)} amplitudes of the loop); x_ref = solve_ivp DOP853 rtol {REF_RTOL:g} atol {REF_ATOL:g} "
        f"({nfev_ref} RHS evals)\n"
        f"          |x_ref| = {np.abs(x_ref).max():.3g}, net displacement |x_ref - x0| = {err(x_ref, X0):.3g}; "
        f"liecontrol at rtol {REF_RTOL:g} vs x_ref: {err_lc_tight:.1e} (cross-check of the reference)\n"
        "ratio   : solve_ivp time / liecontrol time, per stroke: '1 stroke' rows vs liecontrol 1 stroke (warm, "
        "rtol 1e-10), loop rows vs liecontrol batched (the loop of single liecontrol calls vs the batched call of "
        "its mode); > 1 means liecontrol is faster\n"
        "RHS evals: per stroke (liecontrol: CVODES statistics of a replica of its integrator)"
    )

    record(args, rows, t_lc, t_lc_b, peers, loops, lc_loops, t_jit if native else None, t_jb if native else None)

    # ---- goal
    def fastest(table: dict, limit: float):
        ok = {k: v for k, v in table.items() if v[1] <= limit}
        return min(ok, key=lambda k: ok[k][0]) if ok else None

    print()
    print(f"goal    : liecontrol >= {GOAL:g}x faster than solve_ivp at equal accuracy")
    same = [(m, RTOL, ATOL) for m in ("DOP853", "RK45")]
    s1 = min(same, key=lambda k: peers[k][0])
    sb = min(same, key=lambda k: loops[k][0])
    print(
        f"  same tolerance (rtol {RTOL:g}), fastest solve_ivp: 1 stroke {s1[0]} {peers[s1][0] / t_lc:.2f}x, "
        f"batch {sb[0]} {loops[sb][0] / t_lc_b:.2f}x; solve_ivp is then the more accurate "
        f"({peers[s1][1]:.1e} / {loops[sb][1]:.1e} vs liecontrol {err_lc:.1e} / {err_batch:.1e})"
    )
    met = True
    checks = [
        ("1 stroke", peers, t_lc, err_lc, f"rtol {RTOL:g}"),
        ("batch", loops, t_lc_b, err_batch, f"rtol {RTOL:g}"),
        ("1 stroke", peers, t_lc_tight, err_lc_tight, f"rtol {REF_RTOL:g}"),
    ]
    if native:
        checks += [
            ("1 stroke, native RHS", peers, t_jit, err_jit, f"rtol {RTOL:g}"),
            ("batch, native RHS", loops, t_jb, err_jb, f"rtol {RTOL:g}"),
        ]
    met_vm = None
    for i, (label, table, t_mine, e_mine, tol) in enumerate(checks):
        if i == 3:
            met_vm, met = met, True
        best = fastest(table, e_mine)
        if best is None:
            # solve_ivp never as accurate: compare with its most accurate configuration (in liecontrol's favour)
            best = min(table, key=lambda k: table[k][1])
            note = "no solve_ivp configuration reached this error; its most accurate one"
        else:
            note = "fastest solve_ivp at least as accurate"
        t_peer, e_peer = table[best][0], table[best][1]
        ratio = t_peer / t_mine
        met &= ratio >= GOAL
        print(
            f"  equal accuracy, {label}, liecontrol {tol} (error {e_mine:.1e}): {note} is {best[0]} rtol "
            f"{best[1]:g} (error {e_peer:.1e}, {t_peer * 1e3:.2f} ms) -> {ratio:.2f}x"
        )
    if met_vm is None:
        print(f"  => goal {'MET' if met else 'NOT MET'} (no C compiler: virtual machine only)")
    else:
        print(f"  => goal {'MET' if met_vm else 'NOT MET'} with CasADi's virtual machine, "
              f"{'MET' if met else 'NOT MET'} with the native right-hand side (jit=True)")

    # ---- where the time goes
    print()
    print("where the time goes (per-call costs: minimum of 7 blocks, the least disturbed by other load):")
    print(
        f"  liecontrol: load_system {t_load * 1e3:.0f} ms; 1st simulate call {t_first * 1e3:.0f} ms (builds the "
        f"CVODES integrator and the segment/mapaccum functions; {t_first_tight * 1e3:.0f} ms at rtol "
        f"{REF_RTOL:g}) vs {t_lc * 1e3:.2f} ms warm; batch of {args.batch}: 1st call {t_batch_first:.2f} s, warm "
        f"{t_batch:.2f} s (map is serial: no parallelism, so per stroke ~ the single call)"
    )
    print(
        f"  liecontrol warm stroke {t_lc * 1e3:.2f} ms (min {t_lc_min * 1e3:.2f}); the compiled stroke function "
        f"alone {t_raw * 1e3:.2f} ms (min {t_raw_min * 1e3:.2f}), so simulate's Python costs ~"
        f"{max(t_lc_min - t_raw_min, 0.0) * 1e3:.2f} ms; CVODES (Adams, functional iteration): {nfev_lc} RHS evals, "
        f"{nsteps_lc} steps per stroke; one field evaluation in CasADi's SX virtual machine "
        f"({f_ode.n_instructions():,} instructions) {t_rhs_ca * 1e6:.1f} us -> {nfev_lc * t_rhs_ca * 1e3:.2f} ms "
        f"of RHS in a stroke of {t_raw_min * 1e3:.2f} ms (min)"
    )
    d853, rk45 = peers[("DOP853", RTOL, ATOL)], peers[("RK45", RTOL, ATOL)]
    print(
        f"  NumPy RHS {t_rhs_np * 1e6:.0f} us per call (resistance matrix {t_res_np * 1e6:.0f} us, then the 3x3 "
        f"numpy.linalg.solve); solve_ivp at rtol {RTOL:g}: DOP853 {d853[2]} evals -> "
        f"{d853[2] * t_rhs_np * 1e3:.1f} ms of RHS in a stroke of "
        f"{peer_min[('DOP853', RTOL, ATOL)] * 1e3:.1f} ms (min), "
        f"RK45 {rk45[2]} evals -> {rk45[2] * t_rhs_np * 1e3:.1f} ms in {peer_min[('RK45', RTOL, ATOL)] * 1e3:.1f} ms"
    )
    print(
        f"  RHS cost ratio NumPy / CasADi = {t_rhs_np / t_rhs_ca:.1f}x; RHS evals per stroke: liecontrol {nfev_lc}, "
        f"DOP853 {d853[2]}, RK45 {rk45[2]} (the stroke is smooth and slow: explicit RK takes few, large steps)"
    )
    print(f"total run time: {elapsed:.1f} s (load avg at the end {C.load_text()})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
