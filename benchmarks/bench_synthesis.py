"""Benchmark: stroke synthesis with Newton refinement (``liecontrol.synthesize``) on ``purcell-wall``.

For target directions at ``x0 = (0, 2, 0, 0, 0)`` (away from the wall, along
it, a turn; size 1e-3), ``synthesize(system, x0, direction, size)`` writes
the direction in brackets, concatenates their commutator strokes and refines
the amplitudes by Newton's method on simulated end states until the relative
error is <= 1e-9. Timed: the first call (it builds the integrators) and the
median of warm calls; with CasADi's virtual machine and, when ``synthesize``
takes ``jit`` and a C compiler exists, the natively compiled right-hand side.
``refine=False`` is timed too (the unrefined stroke: rank test, bracket
decomposition and one simulation).

The peer is what a user would otherwise write with SciPy: the same bracket
decomposition and stroke shape (taken from liecontrol's unrefined result), the
signed displacements refined by ``scipy.optimize.least_squares`` (Levenberg–
Marquardt, finite differences) on end states from ``solve_ivp`` (DOP853, rtol
1e-12, atol 1e-14 like ``synthesize``) on the NumPy right-hand side of
``numpy_purcell.py``, segment by segment, stopped as soon as the relative
error is <= 1e-9. Its time excludes the decomposition.

Run ``python benchmarks/bench_synthesis.py`` (``--quick`` for a smoke run).
A benchmark, not a test: it prints a table and returns 1 only if a synthesis
does not converge.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402
import numpy_purcell  # noqa: E402

import liecontrol as lc  # noqa: E402

SYSTEM = "purcell-wall"
X0 = {"y": 2.0}
SIZE = 1e-3
TOL = 1e-9
RTOL, ATOL = 1e-12, 1e-14  # synthesize's integrator defaults
GOAL = 0.2
DIRECTIONS: dict[str, list[float]] = {
    "away from the wall (+y)": [0.0, 1.0, 0.0, 0.0, 0.0],
    "along the wall (+x)": [1.0, 0.0, 0.0, 0.0, 0.0],
    "turn (+theta)": [0.0, 0.0, 1.0, 0.0, 0.0],
}
VM, NATIVE = "virtual machine", "native (jit)"


# --------------------------------------------------------------------------- the SciPy peer


def stroke_from_z(system: lc.DriftlessSystem, words: Sequence[str], z: np.ndarray) -> lc.Stroke:
    """Commutator strokes of ``words`` with leading displacements ``z_j [w_j]``, concatenated (public API only).

    Word ``j`` of depth ``k`` gets amplitude ``|z_j|^(1/k)``; a negative
    ``z_j`` is a negative amplitude for odd ``k`` and the swapped bracket for
    even ``k`` (as ``synthesize`` does).
    """
    parts = []
    for w, zj in zip(words, z):
        tree = lc.parse_word(w, system.field_names)
        k = lc.word_depth(tree)
        a = abs(float(zj)) ** (1.0 / k)
        if zj < 0 and k % 2 == 1:
            parts.append(lc.commutator_stroke(system, tree, -a))
        elif zj < 0:
            parts.append(lc.commutator_stroke(system, (tree[1], tree[0]), a))
        else:
            parts.append(lc.commutator_stroke(system, tree, a))
    return lc.Stroke.concatenate(parts)


def scipy_end_state(stroke: lc.Stroke, x0: np.ndarray) -> np.ndarray:
    """End state of ``stroke`` by solve_ivp DOP853 on the NumPy RHS, one call per segment."""
    x = np.asarray(x0, dtype=float)
    for dur, u in zip(stroke.durations, stroke.controls):
        if not np.any(u):
            continue
        sol = solve_ivp(numpy_purcell.make_rhs(u), (0.0, float(dur)), x, method="DOP853", rtol=RTOL, atol=ATOL)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed: {sol.message}")
        x = sol.y[:, -1]
    return x


class _Converged(Exception):
    """Raised by the peer's residual once the target accuracy is reached (least_squares has no such test)."""


def scipy_synthesis(
    system: lc.DriftlessSystem, x0: np.ndarray, words: Sequence[str], z0: np.ndarray, target: np.ndarray
) -> tuple[float, int, int]:
    """Refine ``z`` with least_squares; relative error, number of simulations and segments of the final stroke.

    Stops as soon as the relative error is <= ``TOL`` (the criterion of
    ``synthesize``), else at least_squares' own convergence.
    """
    scale = float(np.linalg.norm(target - x0))
    count = [0]
    last = [np.array(z0, dtype=float)]
    z0 = np.array(z0, dtype=float)
    z0[np.abs(z0) <= 1e-12 * np.abs(z0).max()] = 0.0  # as synthesize does: words not needed start at 0

    def residual(z: np.ndarray) -> np.ndarray:
        count[0] += 1
        last[0] = z
        r = (scipy_end_state(stroke_from_z(system, words, z), x0) - target) / scale
        if np.linalg.norm(r) <= TOL:
            raise _Converged(float(np.linalg.norm(r)))
        return r

    try:
        sol = least_squares(residual, z0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200)
        err, last[0] = float(np.linalg.norm(sol.fun)), sol.x
    except _Converged as done:
        err = float(done.args[0])
    return err, count[0], stroke_from_z(system, words, last[0]).simplified().n_segments


# --------------------------------------------------------------------------- main


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=f"Time liecontrol.synthesize on {SYSTEM} against a SciPy peer.")
    parser.add_argument("--quick", action="store_true", help="one direction, few repeats (~10 s)")
    parser.add_argument("--repeat", type=int, default=None, help="timed warm calls (default 7; --quick: 2)")
    parser.add_argument("--peer-repeat", type=int, default=None,
                        help="timed runs of the SciPy peer (default 3; --quick: 1; 0: skip the peer)")
    parser.add_argument("--directions", type=int, default=None,
                        help=f"how many of the {len(DIRECTIONS)} directions (default all; --quick: 1)")
    parser.add_argument("--no-jit", action="store_true", help="no native (jit) rows, virtual machine only")
    args = parser.parse_args(argv)
    q = args.quick
    args.repeat = args.repeat if args.repeat is not None else (2 if q else 7)
    args.peer_repeat = args.peer_repeat if args.peer_repeat is not None else (1 if q else 3)
    args.directions = args.directions if args.directions is not None else (1 if q else len(DIRECTIONS))
    if args.repeat < 1 or args.peer_repeat < 0 or not 1 <= args.directions <= len(DIRECTIONS):
        parser.error(f"--repeat >= 1, --peer-repeat >= 0, 1 <= --directions <= {len(DIRECTIONS)}")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print its table; 0 on success, 1 if a synthesis does not converge."""
    args = parse_args(argv)
    t_start = time.perf_counter()
    title = f"Stroke synthesis on {SYSTEM}: liecontrol.synthesize (Newton refinement) vs SciPy least_squares"
    C.print_header(title)
    has_jit = C.supports(lc.synthesize, "jit") and C.c_compiler() is not None and not args.no_jit
    modes = [VM, NATIVE] if has_jit else [VM]
    print(f"settings: x0 = {X0} (else the default point) | size {SIZE:g} | tol {TOL:g} | integrator rtol {RTOL:g}, "
          f"atol {ATOL:g} | repeat {args.repeat} | peer repeat {args.peer_repeat} | modes: {', '.join(modes)}")
    print(flush=True)

    system = lc.load_system(SYSTEM)
    x0 = system.point(X0)
    table = C.Table(
        f"synthesize on {SYSTEM} at {tuple(x0.tolist())}, size {SIZE:g}, tol {TOL:g}",
        ["direction", "method", "1st call", "median", "ours / peer", "Newton it.", "segments", "rel. error",
         "goal", "status"],
    )
    status = 0
    main_times: dict[str, float] = {}
    peer_ratio: dict[str, float | None] = {}
    for d_name, direction in list(DIRECTIONS.items())[: args.directions]:
        print(f"[synthesize] {d_name} ...", flush=True)
        rows: list[tuple[Any, ...]] = []
        times: dict[str, float] = {}
        for mode in modes:
            extra: dict[str, Any] = {"jit": True} if mode == NATIVE else {}
            call = lambda e=extra: lc.synthesize(system, x0, direction, SIZE, tol=TOL, **e)  # noqa: E731
            t_first, res = C.timed(call)
            t_med, res = C.median_time(call, args.repeat)
            times[mode] = t_med
            if not res.converged:
                status = 1
            rows.append((f"synthesize, refined ({mode})", t_first, t_med, res.iterations, res.n_segments,
                         res.error_after, mode))
        unrefined = lambda: lc.synthesize(system, x0, direction, SIZE, refine=False)  # noqa: E731
        t_first, res0 = C.timed(unrefined)
        t_med, res0 = C.median_time(unrefined, args.repeat)
        rows.append((f"synthesize, refine=False ({VM})", t_first, t_med, 0, res0.n_segments, res0.error_after, None))

        t_peer = None
        if args.peer_repeat:
            words = list(res0.words)
            z0 = SIZE * np.asarray(res0.coefficients, dtype=float)
            target = x0 + SIZE * np.asarray(direction, dtype=float)
            samples = []
            for _ in C.progress(range(args.peer_repeat), "scipy peer"):
                t0 = time.perf_counter()
                err_peer, nsim, nseg_peer = scipy_synthesis(system, x0, words, z0, target)
                samples.append(time.perf_counter() - t0)
            t_peer = float(np.median(samples))
        for label, t_first, t_med, it, nseg, e, mode in rows:
            ratio = t_med / t_peer if t_peer and mode else None
            is_goal = mode is not None
            table.add(d_name, label, C.fmt_time(t_first), C.fmt_time(t_med), C.fmt_ratio(ratio), it, nseg,
                      f"{e:.1e}", C.fmt_time(GOAL) if is_goal else "",
                      ("MET" if t_med <= GOAL else "NOT MET") if is_goal else "")
        if t_peer is not None:
            table.add(d_name, f"peer: least_squares + solve_ivp DOP853 ({nsim} simulations)", "", C.fmt_time(t_peer),
                      "1x", "", nseg_peer, f"{err_peer:.1e}", "", "")
        if d_name == next(iter(DIRECTIONS)):
            main_times = times
            peer_ratio = {m: (times[m] / t_peer if t_peer else None) for m in modes}
        print()
    table.notes.append(
        "median over warm calls (1st call: builds the integrators in this process); rel. error |x(T) - target| / "
        "|size * direction| after refinement; ours / peer: time over that of the SciPy peer (same words and "
        "stroke shape, its decomposition not timed)"
    )
    if not has_jit:
        why = ("--no-jit" if args.no_jit else "synthesize has no `jit` keyword" if not C.supports(lc.synthesize)
               else "no C compiler")
        table.notes.append(f"native  : {why}: virtual machine only")
    C.emit(table)
    first = next(iter(DIRECTIONS))
    for mode in [VM, NATIVE]:
        C.record_target(C.Target(
            f"synthesize with refinement, {first} ({mode})", main_times.get(mode), GOAL,
            peers={"SciPy least_squares + solve_ivp": peer_ratio.get(mode)} if mode in main_times else {},
            note="" if mode in main_times else "not run: --no-jit, no jit keyword or no C compiler",
        ))
    print(f"total run time: {time.perf_counter() - t_start:.1f} s (load avg at the end {C.load_text()})")
    return status


if __name__ == "__main__":
    sys.exit(main())
