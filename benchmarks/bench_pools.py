"""Benchmark: process pools that build the system once per worker, against pools that receive it with every task.

Two scenarios on ``purcell-wall`` (exact law), each timed with a fresh pool of
``--workers`` processes (worker start-up and compilation included, as a user
pays them), median over ``--repeat`` runs, baseline and new code in the same
process one after the other:

* ``rank tests`` — ``N`` calls ``rank_test(system, point, depth=4)`` submitted
  to a pool (the user's own tasks). Baseline: a plain
  ``ProcessPoolExecutor`` — every task unpickles a new system and compiles its
  rank functions again. New: ``process_pool(system, workers)`` — every worker
  builds the system when it starts and keeps what it compiled; ``submit`` sends
  a reference of a few bytes.
* ``sweep`` — ``liecontrol.sweep`` over ``P`` points in chunks of ``--chunk``
  (many small tasks) with ``executor=`` a pool. Baseline: the former behaviour,
  every chunk carrying the pickled system (an executor that is not recognised
  as a process pool); then a plain ``ProcessPoolExecutor`` (the chunks carry a
  reference with the pickled system: rebuilt once per worker); then
  ``process_pool`` (built by the initializer; the chunks carry the reference
  only). The three sweeps agree exactly (checked).

Run ``python benchmarks/bench_pools.py`` (``--quick`` for a smoke run). A
benchmark, not a test: it prints a table and returns 1 only if the results of
baseline and new code differ.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402

import liecontrol as lc  # noqa: E402
from liecontrol import process_pool  # noqa: E402

SYSTEM = "purcell-wall"
DEPTH = 4
SWEEP_DEPTH = 3


class Opaque(Executor):
    """A process pool hidden behind a plain ``Executor``: ``sweep`` sends the pickled system with every chunk
    (what it did for every process pool before chunks travelled by reference)."""

    def __init__(self, pool: ProcessPoolExecutor) -> None:
        self.pool = pool

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        return self.pool.submit(fn, *args, **kwargs)


def rank_growth(system: lc.DriftlessSystem, y: float, alpha: float) -> tuple[int, ...]:
    """One task of the user's own pool: a rank test at ``(y, alpha_m)``."""
    return lc.rank_test(system, {"y": y, "alpha_m": alpha}, depth=DEPTH).growth_vector


def run_rank_tests(pool: Executor, system: lc.DriftlessSystem, points: np.ndarray) -> list[tuple[int, ...]]:
    futures = [pool.submit(rank_growth, system, float(y), float(a)) for y, a in points]
    return [f.result() for f in futures]


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="smoke run: fewer tasks and points, one repeat")
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--tasks", type=int, default=None, help="rank tests submitted (default 40; --quick 8)")
    parser.add_argument("--points", type=int, default=None, help="sweep points (default 2000; --quick 200)")
    parser.add_argument("--chunk", type=int, default=20, help="sweep points per chunk (default 20)")
    parser.add_argument("--repeat", type=int, default=None, help="runs per row, fresh pools (default 3; --quick 1)")
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    """Run both scenarios and print the table; 0 on success, 1 if baseline and new results differ."""
    args = parse_args(argv)
    tasks = args.tasks or (8 if args.quick else 40)
    npts = args.points or (200 if args.quick else 2000)
    repeat = args.repeat or (1 if args.quick else 3)
    t_start = time.perf_counter()
    C.print_header(f"Process pools on {SYSTEM}: the system built once per worker vs sent with every task")
    print(f"settings: {args.workers} workers | {tasks} rank tests (depth {DEPTH}) | sweep of {npts} points "
          f"(depth {SWEEP_DEPTH}) in chunks of {args.chunk} | {repeat} run(s) per row, a fresh pool each")
    print(flush=True)
    system = lc.load_system(SYSTEM)
    rng = np.random.default_rng(0)
    points = np.column_stack([rng.uniform(1.0, 3.0, tasks), rng.uniform(-1.0, 1.0, tasks)])
    over = {"y": np.linspace(1.0, 3.0, npts)}
    status = 0

    def timed_pool(make: Callable[[], Any], work: Callable[[Any], Any]) -> tuple[float, Any]:
        times, result = [], None
        for _ in range(repeat):
            t0 = time.perf_counter()
            pool = make()
            try:
                result = work(pool)
            finally:
                (pool.pool if isinstance(pool, Opaque) else pool).shutdown()
            times.append(time.perf_counter() - t0)
        return float(np.median(times)), result

    table = C.Table(f"{SYSTEM}: {args.workers} worker processes, fresh pool per run (start-up and compilation "
                    "included)", ["scenario", "pool", "median", "per task", "vs baseline"])
    print(f"[rank tests] {tasks} tasks ...", flush=True)
    t_base, base = timed_pool(lambda: ProcessPoolExecutor(args.workers), lambda p: run_rank_tests(p, system, points))
    t_new, new = timed_pool(lambda: process_pool(system, args.workers), lambda p: run_rank_tests(p, system, points))
    if base != new:
        status = 1
        print("rank tests: the growth vectors differ", flush=True)
    table.add(f"{tasks} rank tests", "ProcessPoolExecutor: system in every task (baseline)", C.fmt_time(t_base),
              C.fmt_time(t_base / tasks), "1x")
    table.add(f"{tasks} rank tests", "process_pool(system, workers)", C.fmt_time(t_new), C.fmt_time(t_new / tasks),
              C.fmt_ratio(t_new / t_base))

    nchunks = -(-npts // args.chunk)
    print(f"[sweep] {npts} points, {nchunks} chunks ...", flush=True)

    def sweep_on(pool: Executor) -> lc.SweepResult:
        return lc.sweep(system, over, depth=SWEEP_DEPTH, executor=pool, chunk_size=args.chunk, progress=False)

    rows = [
        ("sweep chunks carry the pickled system (baseline)", lambda: Opaque(ProcessPoolExecutor(args.workers))),
        ("ProcessPoolExecutor: reference with payload", lambda: ProcessPoolExecutor(args.workers)),
        ("process_pool(system, workers): reference only", lambda: process_pool(system, args.workers)),
    ]
    first: tuple[float, lc.SweepResult] | None = None
    for label, make in rows:
        t, res = timed_pool(make, sweep_on)
        if first is None:
            first = (t, res)
        elif not all(np.array_equal(res[k], first[1][k], equal_nan=True) for k in ("rank", "min_singular_value")):
            status = 1
            print(f"sweep ({label}): results differ from the baseline", flush=True)
        table.add(f"sweep, {nchunks} chunks", label, C.fmt_time(t), C.fmt_time(t / nchunks),
                  C.fmt_ratio(t / first[0]))
    table.notes.append("vs baseline: time / baseline time, < 1 is faster; per task: median / tasks (or chunks)")
    C.emit(table)
    print(f"\nrun time {C.fmt_time(time.perf_counter() - t_start)}; load avg at the end {C.load_text()}")
    return status


if __name__ == "__main__":
    sys.exit(main())
