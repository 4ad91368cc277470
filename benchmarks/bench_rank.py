"""Benchmark: Chow–Rashevskii rank tests of the Purcell swimmer near a wall (``purcell-wall``, exact law).

Sections (``--skip`` leaves some out):

* ``single`` — ``liecontrol.rank_test(system, at, depth=4)`` at one point,
  through the Python API including the :class:`~liecontrol.RankReport`
  (points cycled over 64 random valid states, so that nothing is reused from
  one call to the next); also the adaptive depth, ``evaluate`` of the 8 Hall
  words and the raw compiled call, for where the time goes;
* ``map`` — a ``G × G`` map (default 100 × 100 = 10⁴ points, ``y × alpha_m``)
  of rank and smallest normalised singular value by ``liecontrol.sweep``, at
  depth 4 and adaptive, with ``executor=None`` (chunks one after the other in
  this process) and with the default executor (``"auto"``); the peer
  is a plain Python loop of ``rank_test`` over a subset of the grid points
  (per point, and the two agree point by point);
* ``build`` — load the system and compile the depth-4 bracket functions in a
  fresh process (no cache of this one helps): the first ``rank_test(depth=4)``
  and ``bracket_function`` of all 8 words; with native compilation
  (``jit=True``) when ``rank_test`` offers it, cold (an empty
  ``$LIECONTROL_CACHE``) and warm (the libraries cached by the cold run); the
  depth-4 bracket function compiled in one file and in chunks
  (``liecontrol._codegen``) at 1 and 2 compilers at once, with its time per
  point; and the map with the default ``jit=None`` on the warm cache;
* ``memory`` — peak RSS (``VmHWM``) of the 10⁴-point map and of the 1,000-stroke
  batch, each in its own process; the largest pool worker is shown too;
* ``leak`` — RSS after calls 1, 10 and 50 of the same call (rank test,
  evaluate, sweep, simulate), in one fresh process.

``jit=True`` is passed only to functions whose signature has ``jit``; rows of
native code are reported apart from CasADi's virtual machine.

Run ``python benchmarks/bench_rank.py`` (``--quick`` for a smoke run). A
benchmark, not a test: it prints tables and returns 1 only if the map and the
loop of single rank tests disagree.
"""

from __future__ import annotations

import argparse
import gc
import shutil
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402

import liecontrol as lc  # noqa: E402

SYSTEM = "purcell-wall"
DEPTH = 4
AXES = {"y": (1.0, 3.0), "alpha_m": (-1.0, 1.0)}  # every point of the swimmer stays >= 0.15 above the wall
GOAL_SINGLE = 1e-3
GOAL_MAP = 2.0
GOAL_BUILD = 2.0
FULL_MAP_POINTS = 10_000
FULL_BATCH = 1000
SECTIONS = ("single", "map", "build", "memory", "leak")
VM, NATIVE = "virtual machine", "native (jit)"
XI = 0.1
GROWTH_LIMIT_KIB = 1024  # RSS growth between the 2nd and the last checkpoint counted as growth


# --------------------------------------------------------------------------- helpers


NO_JIT = False  # --no-jit


def modes(func: Any) -> list[str]:
    """``[VM]`` plus ``NATIVE`` when ``func`` takes ``jit``, a C compiler exists and --no-jit was not given."""
    out = [VM]
    if C.supports(func, "jit") and C.c_compiler() is not None and not NO_JIT:
        out.append(NATIVE)
    return out


def jit_note(func: Any) -> str | None:
    """Why there is no native row for ``func`` (None when there is one)."""
    if NO_JIT:
        return "--no-jit: virtual machine only"
    if not C.supports(func, "jit"):
        return f"{func.__name__} has no `jit` keyword: virtual machine only"
    if C.c_compiler() is None:
        return "no C compiler: virtual machine only"
    return None


def kw(mode: str) -> dict[str, Any]:
    """Keyword arguments of a mode (the virtual machine asked for explicitly: the default is automatic native code)."""
    if mode == NATIVE:
        return {"jit": True}
    return {"jit": False} if C.supports(lc.rank_test, "jit") else {}


def grid_axes(size: int) -> dict[str, np.ndarray]:
    """The ``size × size`` map axes."""
    return {name: np.linspace(lo, hi, size) for name, (lo, hi) in AXES.items()}


def depth_label(depth: int | None) -> str:
    return "adaptive" if depth is None else f"depth={depth}"


# --------------------------------------------------------------------------- scenarios (run in a fresh process)


def scenario_build(kind: str, depth: int, jit: bool = False) -> dict[str, Any]:
    """Load the system and compile: ``kind`` ``"rank_test"`` (its first call) or ``"bracket_function"``."""
    t0 = time.perf_counter()
    system = lc.load_system(SYSTEM)
    t_load = time.perf_counter() - t0
    words = lc.hall_basis(list(system.field_names), depth)
    out: dict[str, Any] = {"load": t_load, "words": len(words)}
    if kind == "rank_test":
        t = time.perf_counter()
        report = lc.rank_test(system, system.default_point, depth=depth, **kw(NATIVE if jit else VM))
        out["build"] = time.perf_counter() - t
        t = time.perf_counter()
        lc.rank_test(system, system.default_point, depth=depth, **kw(NATIVE if jit else VM))
        out["second_call"] = time.perf_counter() - t
        out["growth"] = list(report.growth_vector)
    else:
        t = time.perf_counter()
        fn = system.bracket_function(words)
        out["build"] = time.perf_counter() - t
        t = time.perf_counter()
        system.evaluate(words, system.default_point, **kw(NATIVE if jit else VM))
        out["second_call"] = time.perf_counter() - t
        out["instructions"] = int(fn.n_instructions())
    return out


def scenario_split(chunk: int, flag: str, points: int) -> dict[str, Any]:
    """Compile the depth-4 bracket function (one file if ``chunk`` is 0, liecontrol's default cut if -1, else
    chunks of ``chunk``) and time it over ``points``."""
    import casadi as ca

    from liecontrol import _codegen, _compile

    system = lc.load_system(SYSTEM)
    lc.rank_test(system, None, depth=DEPTH, jit=False)
    key = next(iter(system.evaluator.caches()["functions"]))
    fn = system.evaluator.function(key)

    def write(directory: Path) -> list[tuple[Path, str]]:
        if chunk < 0:
            return _compile.casadi_sources([(fn, flag)])(directory)
        if chunk:
            return _codegen.split_sources(fn, directory, "part0", chunk=chunk, flag=flag) or []
        return _codegen.write_single(fn, directory, "part0", flag)

    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        lib = _compile.build_library(fn.name(), Path(tmp, "lib.so"), write)
        compile_time = time.perf_counter() - t
        if lib is None:
            return {"compile": compile_time, "per_point": float("nan")}
        ext = ca.external(fn.name(), str(lib)).map(points)
        rng = np.random.default_rng(0)
        x = np.tile(np.asarray(system.default_point, float)[:, None], (1, points))
        x[1] = rng.uniform(1.0, 3.0, points)
        p = np.tile(np.array([system.param_defaults[k] for k in system.param_names])[:, None], (1, points))
        best = np.inf
        for _ in range(3):
            t = time.perf_counter()
            ext(x, p)
            best = min(best, time.perf_counter() - t)
    return {"compile": compile_time, "per_point": best / points, "instructions": int(fn.n_instructions())}


def scenario_map(size: int, depth: int | None, executor: str | None, jit: bool | None = False) -> dict[str, Any]:
    """One ``size × size`` rank map (its time; the caller reads the peak RSS); ``jit=None``: the default call,
    timed twice (the first builds the bracket expressions)."""
    system = lc.load_system(SYSTEM)
    extra = {} if jit is None else kw(NATIVE if jit else VM)
    t = time.perf_counter()
    res = lc.sweep(system, grid_axes(size), depth=depth, executor=executor, progress=False, **extra)
    out = {"time": time.perf_counter() - t, "points": int(res.size), "invalid": int(res.invalid_points)}
    if jit is None:
        t = time.perf_counter()
        lc.sweep(system, grid_axes(size), depth=depth, executor=executor, progress=False)
        out["second"] = time.perf_counter() - t
    return out


def scenario_batch(n: int, jit: bool = False) -> dict[str, Any]:
    """``n`` paper strokes (ξ = linspace(0.01, 0.2)) from (0, 2, 0, 0, 0) in one ``simulate`` call."""
    system = lc.load_system(SYSTEM)
    strokes = [lc.commutator_stroke(system, "[h_m,h_p]", float(v)) for v in np.linspace(0.01, 0.2, n)]
    extra = kw(NATIVE if jit else VM)
    t = time.perf_counter()
    res = lc.simulate(system, strokes, system.default_point, **extra)
    return {"time": time.perf_counter() - t, "strokes": int(res.final.shape[0])}


def _cache_keys(system: lc.DriftlessSystem) -> int:
    """Keys of the system's compiled-function caches (diagnostic; read-only look at liecontrol internals)."""
    cache = getattr(system, "_cache", None)
    total = 0
    for value in getattr(cache, "__dict__", {}).values():
        if isinstance(value, dict):
            total += len(value)
            for sub in value.values():
                strokes = getattr(sub, "_strokes", None)
                if isinstance(strokes, dict):
                    total += len(strokes)
    return total


def scenario_leak(calls: list[int], depth: int, grid: int, batch: int) -> dict[str, Any]:
    """RSS (KiB) after the given numbers of repeated calls of each kind, and the cache keys after call 1 and the last."""
    system = lc.load_system(SYSTEM)
    words = lc.hall_basis(list(system.field_names), depth)
    pts = C.swimmer_states(1000, np.random.default_rng(11))
    stroke = lc.commutator_stroke(system, "[h_m,h_p]", XI)
    strokes = [lc.commutator_stroke(system, "[h_m,h_p]", float(v)) for v in np.linspace(0.01, 0.2, batch)]
    axes = grid_axes(grid)
    kinds = {
        f"rank_test depth={depth}": lambda i: lc.rank_test(system, pts[i % 1000], depth=depth),
        "rank_test adaptive": lambda i: lc.rank_test(system, pts[i % 1000]),
        f"evaluate {len(words)} words, 1 point": lambda i: system.evaluate(words, pts[i % 1000]),
        f"evaluate {len(words)} words, 1000 points": lambda i: system.evaluate(words, pts),
        f"sweep {grid}x{grid} depth={depth}, executor=None": lambda i: lc.sweep(
            system, axes, depth=depth, executor=None, progress=False
        ),
        "simulate 1 stroke": lambda i: lc.simulate(system, stroke, pts[i % 1000]),
        f"simulate batch of {batch}": lambda i: lc.simulate(system, strokes, system.default_point),
    }
    out: dict[str, Any] = {}
    top = max(calls)
    for name, fn in kinds.items():
        rss, first = {}, 0
        for i in range(1, top + 1):
            fn(i)
            if i == 1:
                first = _cache_keys(system)
            if i in calls:
                gc.collect()
                rss[str(i)] = C.rss_kib()
        out[name] = {"rss": rss, "keys_first": first, "keys_last": _cache_keys(system)}
    return out


# --------------------------------------------------------------------------- sections


def bench_single(args: argparse.Namespace, system: lc.DriftlessSystem) -> dict[tuple[str, str], float]:
    """Rank test at one point; returns the per-call medians by row key."""
    pts = C.swimmer_states(64, np.random.default_rng(7))
    words = lc.hall_basis(list(system.field_names), args.depth)
    table = C.Table(
        f"rank test of {SYSTEM} at one point (64 random valid states, cycled)",
        ["call", "mode", "1st call (compiles)", "per call (median)", "goal", "status"],
    )
    results: dict[tuple[str, str], float] = {}
    for mode in modes(lc.rank_test):
        for depth in (args.depth, None):
            counter = iter(range(1 << 62))
            call = lambda d=depth, m=mode: lc.rank_test(system, pts[next(counter) % 64], depth=d, **kw(m))  # noqa: E731
            t_first, report = C.timed(call)
            t = C.time_per_call(call, args.repeat)
            results[(depth_label(depth), mode)] = t
            goal = depth == args.depth and args.depth == DEPTH
            table.add(
                f"rank_test({depth_label(depth)}) + RankReport",
                mode,
                C.fmt_time(t_first),
                C.fmt_time(t),
                C.fmt_time(GOAL_SINGLE) if goal else "",
                ("MET" if t <= GOAL_SINGLE else "NOT MET") if goal else "",
            )
    fn = system.bracket_function(words)
    p0 = np.array([system.param_defaults[k] for k in system.param_names])
    counter = iter(range(1 << 62))
    t_eval = C.time_per_call(lambda: system.evaluate(words, pts[next(counter) % 64]), args.repeat)
    t_raw = C.time_per_call(lambda: fn(pts[next(counter) % 64], p0), args.repeat)
    table.add(f"evaluate({len(words)} Hall words, 1 point)", VM, "", C.fmt_time(t_eval), "", "")
    table.add("raw compiled bracket function call", VM, "", C.fmt_time(t_raw), "", "")
    report = lc.rank_test(system, system.default_point, depth=args.depth)
    table.notes.append(
        f"check   : growth vector at {tuple(system.default_point.tolist())} (depth {args.depth}) = "
        f"{report.growth_vector}; {fn.n_instructions():,} CasADi instructions for the {len(words)} words"
    )
    note = jit_note(lc.rank_test)
    if note:
        table.notes.append(f"native  : {note}")
    C.emit(table)
    print()
    for mode in modes(lc.rank_test):
        C.record_target(
            C.Target(
                f"rank_test depth {args.depth}, 1 point ({mode})",
                results[(depth_label(args.depth), mode)],
                GOAL_SINGLE,
                peers=bracket_peer("single"),
                note="incl. the RankReport",
            )
        )
    if jit_note(lc.rank_test):
        C.record_target(C.Target(f"rank_test depth {args.depth}, 1 point ({NATIVE})", None, GOAL_SINGLE,
                                 note=jit_note(lc.rank_test)))
    return results


def bracket_peer(key: str) -> dict[str, float | None]:
    """The SymPy comparison of bench_brackets (same run of run.py), when it ran before this script."""
    info = C.RECORDER.values.get("brackets")
    if not info:
        return {"SymPy (bench_brackets not run)": None}
    label = {
        "single": f"SymPy lambdify, 1-point evaluation (swimmer-like model, d={info['depth']})",
        "build": f"SymPy derivation + lambdify (swimmer-like model, d={info['depth']})",
    }[key]
    return {label: info[f"{key}_ratio"]}


def bench_map(args: argparse.Namespace, system: lc.DriftlessSystem) -> int:
    """Maps by sweep against a loop of rank_test; returns 1 if they disagree."""
    axes = grid_axes(args.grid)
    npts = args.grid**2
    mesh = np.meshgrid(*axes.values(), indexing="ij")
    flat_pts = np.repeat(system.default_point[None, :], npts, axis=0)
    for (name, _), m in zip(AXES.items(), mesh):
        flat_pts[:, system.state_names.index(name)] = m.ravel()
    subset = np.unique(np.linspace(0, npts - 1, min(args.loop, npts)).round().astype(int))
    scale = FULL_MAP_POINTS / npts
    table = C.Table(
        f"rank map of {SYSTEM}: {args.grid} x {args.grid} = {npts:,} points (y x alpha_m) by liecontrol.sweep",
        ["method", "mode", "1st call", "median", "per point", "ours / loop", "goal (10^4 pts)", "status"],
    )
    failed = 0
    variants = [(d, ex) for d in (args.depth, None) for ex in (None, "auto")]
    jobs = [(mode, d, ex) for mode in modes(lc.sweep) for d, ex in variants]
    loop_mode = {mode: mode if mode in modes(lc.rank_test) else VM for mode in modes(lc.sweep)}
    loop_time: dict[tuple[str, str], float] = {}
    loop_reports: dict[tuple[str, str], list[lc.RankReport]] = {}
    for mode in sorted(set(loop_mode.values()), key=[VM, NATIVE].index):
        for depth in (args.depth, None):
            lc.rank_test(system, flat_pts[subset[0]], depth=depth, **kw(mode))  # warm-up (compiles)
            t0 = time.perf_counter()
            reports = [
                lc.rank_test(system, flat_pts[i], depth=depth, **kw(mode))
                for i in C.progress(subset, f"loop rank_test {depth_label(depth)}")
            ]
            loop_time[(depth_label(depth), mode)] = (time.perf_counter() - t0) / len(subset)
            loop_reports[(depth_label(depth), mode)] = reports
    results = {}
    for mode, depth, executor in C.progress(jobs, "maps"):
        run = lambda d=depth, e=executor, m=mode: lc.sweep(  # noqa: E731
            system, axes, depth=d, executor=e, progress=False, **kw(m)
        )
        t_first, res = C.timed(run)
        t_med, _ = C.median_time(run, args.map_repeat) if args.map_repeat > 0 else (t_first, res)
        ex_label = "executor=None" if executor is None else "default executor ('auto')"
        per_point = t_med / npts
        lkey = (depth_label(depth), loop_mode[mode])
        ratio = per_point / loop_time[lkey]
        goal = depth is None or (depth == args.depth == DEPTH)
        status = ("MET" if t_med * scale <= GOAL_MAP else "NOT MET") if goal else ""
        table.add(
            f"sweep {depth_label(depth)}, {ex_label}",
            mode,
            C.fmt_time(t_first),
            C.fmt_time(t_med),
            C.fmt_time(per_point),
            C.fmt_ratio(ratio),
            C.fmt_time(GOAL_MAP) if goal else "",
            status,
        )
        results[(mode, depth, executor)] = (t_med, ratio)
        # agreement with the loop of single rank tests
        reports = loop_reports[lkey]
        rank = np.asarray(res["rank"]).ravel()[subset]
        msv = np.asarray(res["min_singular_value"]).ravel()[subset]
        same = sum(int(r == rep.rank) for r, rep in zip(rank, reports))
        dsv = max(abs(float(s) - rep.min_singular_value) for s, rep in zip(msv, reports))
        if same != len(subset) or not dsv < 1e-8:
            failed = 1
            table.notes.append(
                f"DISAGREEMENT: sweep {depth_label(depth)} {mode}: {same} of {len(subset)} ranks equal the loop's, "
                f"max |d min sv| {dsv:.2e}"
            )
        if executor is None and depth == args.depth:
            values, counts = np.unique(np.asarray(res["rank"]), return_counts=True)
            ranks = ", ".join(f"rank {int(v)}: {int(c)}" for v, c in zip(values, counts))
            table.notes.append(
                f"result  : {depth_label(depth)} ({mode}): {ranks} points"
                f", min sv in [{np.nanmin(res['min_singular_value']):.3g}, {np.nanmax(res['min_singular_value']):.3g}]"
                f", {res.invalid_points} invalid points; agrees with the loop at {same} of {len(subset)} points "
                f"(max |d min sv| {dsv:.1e})"
            )
    for (dl, mode), t in loop_time.items():
        table.add(f"peer: Python loop of rank_test({dl}), {len(subset)} points", mode, "", "", C.fmt_time(t), "1x",
                  "", "")
    table.notes.append(
        f"ours / loop: time per point of the map over that of a plain Python loop of single rank_test calls "
        f"(over {len(subset)} evenly spaced grid points; same mode where rank_test offers it)"
    )
    if npts != FULL_MAP_POINTS:
        table.notes.append(f"status  : judged on the time scaled to 10^4 points (x{scale:.3g}), from {npts:,} points")
    for func in (lc.sweep,):
        note = jit_note(func)
        if note:
            table.notes.append(f"native  : {note}")
    C.emit(table)
    print()
    for (mode, depth, executor), (t, ratio) in results.items():
        if depth not in (None, DEPTH):
            continue
        ex_label = "executor=None" if executor is None else "default executor"
        C.record_target(
            C.Target(
                f"map 10^4 points, {depth_label(depth)}, {ex_label} ({mode})",
                t * scale,
                GOAL_MAP,
                peers={"Python loop of rank_test": ratio},
                extrapolated=npts != FULL_MAP_POINTS,
            )
        )
    if jit_note(lc.sweep):
        C.record_target(C.Target(f"map 10^4 points ({NATIVE})", None, GOAL_MAP, note=jit_note(lc.sweep)))
    return failed


def bench_build(args: argparse.Namespace) -> None:
    """Build and compile in fresh processes."""
    table = C.Table(
        f"build + compile of the depth-{args.depth} bracket functions of {SYSTEM}, fresh process each "
        f"(median of {args.build_repeat})",
        ["scenario", "mode", "load_system", "compile", "load + compile", "next call", "import liecontrol", "status"],
    )
    runs: list[tuple[str, str, str, dict[str, str] | None]] = [
        ("first rank_test", "rank_test", VM, None),
        (f"bracket_function({len(lc.hall_basis(['a', 'b'], args.depth))} words)", "bracket_function", VM, None),
    ]
    native_ok = NATIVE in modes(lc.rank_test)
    medians: dict[str, float | None] = {}
    for label, kind, mode, _ in C.progress(runs, "builds"):
        res = [C.run_scenario("bench_rank", "scenario_build", {"kind": kind, "depth": args.depth},
                              timeout=args.build_budget) for _ in range(args.build_repeat)]
        medians[label] = _build_row(table, label, mode, res, args.build_budget)
    if native_ok:
        cache = Path(tempfile.mkdtemp(prefix="liecontrol-bench-cache-"))
        cold, warm = [], []
        for i in C.progress(range(args.build_repeat), "native builds"):
            d = cache / f"cold{i}"
            d.mkdir()
            cold.append(C.run_scenario("bench_rank", "scenario_build", {"kind": "rank_test", "depth": args.depth,
                                                                         "jit": True},
                                       timeout=args.build_budget, env={"LIECONTROL_CACHE": str(d)}))
        populated = [cache / f"cold{i}" for i, r in enumerate(cold) if r.ok]
        medians["cold"] = _build_row(table, "first rank_test, cold cache (C compile)", NATIVE, cold,
                                     args.build_budget)
        if populated:
            for _ in range(args.build_repeat):
                warm.append(C.run_scenario("bench_rank", "scenario_build", {"kind": "rank_test", "depth": args.depth,
                                                                             "jit": True},
                                           timeout=args.build_budget, env={"LIECONTROL_CACHE": str(populated[-1])}))
            medians["warm"] = _build_row(table, "first rank_test, warm cache (libraries cached)", NATIVE, warm,
                                         args.build_budget)
        else:
            table.add("first rank_test, warm cache", NATIVE, "", "", "", "", "", "not run: no cold build finished")
            medians["warm"] = None
    table.notes.append(
        "compile: the first call (rank_test builds and compiles the functions it needs) or bracket_function(); "
        "next call: the same call again, warm; import liecontrol excluded from the build time"
    )
    if native_ok:
        table.notes.append("native  : $LIECONTROL_CACHE set to a new empty directory per cold run, to the "
                           "directory of a cold run for the warm ones")
    else:
        table.notes.append(f"native  : {jit_note(lc.rank_test)}")
    C.emit(table)
    print()
    if native_ok:
        bench_split(args, populated[-1] if populated else None)
        shutil.rmtree(cache, ignore_errors=True)
    peers = bracket_peer("build")
    C.record_target(C.Target(f"build + compile depth {args.depth}, fresh process ({VM})", medians["first rank_test"],
                             GOAL_BUILD, peers=peers, note="load_system + first rank_test"))
    if native_ok:
        C.record_target(C.Target(f"build + compile depth {args.depth}, fresh process ({NATIVE}, cold cache)",
                                 medians.get("cold"), GOAL_BUILD, peers=peers))
        C.record_target(C.Target(f"build + compile depth {args.depth}, fresh process ({NATIVE}, warm cache)",
                                 medians.get("warm"), GOAL_BUILD, peers=peers))
    else:
        C.record_target(C.Target(f"build + compile depth {args.depth} ({NATIVE})", None, GOAL_BUILD,
                                 note=jit_note(lc.rank_test)))


def bench_split(args: argparse.Namespace, warm: Path | None) -> None:
    """The depth-4 bracket function compiled in one file and in chunks (liecontrol._codegen), 1 and 2 compilers at
    once, its time per point over 10⁴ points (serial CasADi map); and the default ``jit=None`` map, warm cache."""
    table = C.Table(f"native code of the depth-{DEPTH} bracket function of {SYSTEM}: one file or chunks",
                    ["C code", "flag", "compilers", "compile", "per point (serial map of 10⁴)", "status"])
    points = 1000 if args.quick else 10_000
    runs = [("one file (CasADi)", 0, "-O0", 1), ("default: one piece per compiler", -1, "-O0", 2),
            ("chunks of 1,000", 1000, "-O0", 2),
            ("chunks of 1,000", 1000, "-O1", 1), ("chunks of 1,000", 1000, "-O1", 2)]
    for label, chunk, flag, jobs in C.progress(runs, "split builds"):
        r = C.run_scenario("bench_rank", "scenario_split", {"chunk": chunk, "flag": flag, "points": points},
                           timeout=args.build_budget * 4, env={"LIECONTROL_JOBS": str(jobs)})
        if r.ok:
            table.add(label, flag, str(jobs), C.fmt_time(r.value["compile"]),
                      f"{r.value['per_point'] * 1e6:.1f} µs", "ok")
        else:
            table.add(label, flag, str(jobs), "", "", r.status)
    table.notes.append("compile: write the C code, compile it (the files in parallel, $LIECONTROL_JOBS at once), link")
    C.emit(table)
    print()
    if warm is None:
        return
    table = C.Table(f"rank map of {SYSTEM}, default jit=None, warm cache (the library of the cold run), fresh "
                    "process", ["map", "depth", "1st call", "2nd call", "per point (2nd)", "status"])
    size = 32 if args.quick else 100
    for depth in (DEPTH, None):
        r = C.run_scenario("bench_rank", "scenario_map", {"size": size, "depth": depth, "executor": None,
                                                          "jit": None},
                           timeout=args.build_budget * 4, env={"LIECONTROL_CACHE": str(warm)})
        if r.ok:
            table.add(f"{size} × {size}", depth_label(depth), C.fmt_time(r.value["time"]),
                      C.fmt_time(r.value["second"]), f"{r.value['second'] / r.value['points'] * 1e6:.1f} µs", "ok")
        else:
            table.add(f"{size} × {size}", depth_label(depth), "", "", "", r.status)
    table.notes.append("1st call: builds the bracket expressions (automatic differentiation), loads the cached "
                       "library, maps; 2nd call: the map alone")
    C.emit(table)
    print()


def _build_row(table: C.Table, label: str, mode: str, res: list[C.ScenarioResult], budget: float) -> float | None:
    ok = [r for r in res if r.ok]
    if not ok:
        status = f"> budget {budget:g} s" if any(r.status == "timeout" for r in res) else "error: " + res[0].error[-120:]
        table.add(label, mode, "", "", status if res[0].status == "timeout" else "", "", "", status)
        return None
    med = lambda key: float(np.median([r.value[key] for r in ok]))  # noqa: E731
    total = float(np.median([r.value["load"] + r.value["build"] for r in ok]))
    status = "ok" if len(ok) == len(res) else f"{len(res) - len(ok)} of {len(res)} failed or over budget"
    table.add(label, mode, C.fmt_time(med("load")), C.fmt_time(med("build")), C.fmt_time(total),
              C.fmt_time(med("second_call")), C.fmt_time(float(np.median([r.import_time for r in ok]))), status)
    return total


def bench_memory(args: argparse.Namespace) -> None:
    """Peak RSS of the map and of the batch, one fresh process each."""
    table = C.Table(
        "peak memory, one fresh process per scenario (RSS in MiB)",
        ["scenario", "mode", "time", "RSS after imports", "peak RSS", "peak - imports", "largest child peak"],
    )
    scen: list[tuple[str, str, str, dict[str, Any]]] = []
    for mode in modes(lc.sweep):
        for executor in (None, "auto"):
            scen.append((f"map {args.grid}x{args.grid} depth={args.depth}, "
                         f"{'executor=None' if executor is None else 'default executor'}", mode, "scenario_map",
                         {"size": args.grid, "depth": args.depth, "executor": executor, "jit": mode == NATIVE}))
    for mode in modes(lc.simulate):
        scen.append((f"batch of {args.batch} strokes, one simulate call", mode, "scenario_batch",
                     {"n": args.batch, "jit": mode == NATIVE}))
    for label, mode, func, kwargs in C.progress(scen, "memory"):
        r = C.run_scenario("bench_rank", func, kwargs, timeout=args.build_budget * 4)
        if not r.ok:
            table.add(label, mode, r.status, "", "", "", r.error[-100:])
            continue
        table.add(label, mode, C.fmt_time(r.value["time"]), C.fmt_mib(r.baseline_rss), C.fmt_mib(r.peak_rss),
                  C.fmt_mib(None if r.peak_rss is None or r.baseline_rss is None else r.peak_rss - r.baseline_rss),
                  C.fmt_mib(r.children_peak_rss) if r.children_peak_rss else "-")
    table.notes.append(
        "peak RSS: VmHWM of the scenario's process (imports, build and the call); largest child peak: "
        "getrusage(RUSAGE_CHILDREN) after the call: the largest child process (a process-pool worker, the C compiler)"
    )
    C.emit(table)
    print()


def bench_leak(args: argparse.Namespace) -> None:
    """RSS after repeated identical calls, one fresh process."""
    r = C.run_scenario(
        "bench_rank",
        "scenario_leak",
        {"calls": args.leak_calls, "depth": args.depth, "grid": args.leak_grid, "batch": args.leak_batch},
        timeout=args.build_budget * 10,
    )
    heads = [f"RSS after call {c}" for c in args.leak_calls]
    table = C.Table(
        "memory after repeated calls (same arguments shape), one fresh process",
        ["call", *heads, f"growth {args.leak_calls[1]} -> {args.leak_calls[-1]}", "cache keys (call 1 -> last)",
         "verdict"],
    )
    worst = 0.0
    if not r.ok:
        table.add("(scenario failed)", *([""] * len(heads)), "", "", f"{r.status} {r.error[-100:]}")
    else:
        for name, info in r.value.items():
            rss = [info["rss"].get(str(c)) for c in args.leak_calls]
            grow = None if None in rss else rss[-1] - rss[1]
            worst = max(worst, grow or 0)
            verdict = "-" if grow is None else ("no growth" if grow <= GROWTH_LIMIT_KIB else "GROWS")
            table.add(name, *[C.fmt_mib(v) for v in rss], C.fmt_mib(grow), f"{info['keys_first']} -> "
                      f"{info['keys_last']}", verdict)
    table.notes.append(
        f"verdict : 'no growth' when RSS grows by <= {GROWTH_LIMIT_KIB // 1024} MiB between call "
        f"{args.leak_calls[1]} and call {args.leak_calls[-1]} (gc.collect() before each reading); cache keys: "
        "entries of the system's compiled-function caches (all kinds so far) after call 1 and after the last call"
    )
    C.emit(table)
    print()
    C.record_target(C.Target(f"RSS growth over calls {args.leak_calls[1]} -> {args.leak_calls[-1]} (worst call)",
                             worst / 1024 if r.ok else None, GROWTH_LIMIT_KIB / 1024, unit="MiB",
                             note="rank_test, evaluate, sweep, simulate"))


# --------------------------------------------------------------------------- main


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=f"Rank tests of {SYSTEM}: single point, maps, build, memory.")
    parser.add_argument("--quick", action="store_true", help="small sizes, for a smoke run (~40 s)")
    parser.add_argument("--depth", type=int, default=DEPTH, help="bracket depth of the fixed-depth runs (default 4)")
    parser.add_argument("--grid", type=int, default=None, help="map points per axis (default 100; --quick: 25)")
    parser.add_argument("--loop", type=int, default=None,
                        help="grid points of the peer loop of rank_test (default 1000; --quick: 50)")
    parser.add_argument("--repeat", type=int, default=None,
                        help="timed blocks of the single-point rows (default 25; --quick: 5)")
    parser.add_argument("--map-repeat", type=int, default=None,
                        help="timed repetitions of each map after the first call (default 3; --quick: 1)")
    parser.add_argument("--build-repeat", type=int, default=None,
                        help="fresh processes per build scenario (default 3; --quick: 1)")
    parser.add_argument("--build-budget", type=float, default=None,
                        help="seconds allowed to one build process (default 600; --quick: 120)")
    parser.add_argument("--batch", type=int, default=None, help="strokes of the batch memory scenario "
                        "(default 1000; --quick: 100)")
    parser.add_argument("--leak-calls", default=None,
                        help="comma-separated call counts at which RSS is read (default 1,10,50; --quick: 1,3,6)")
    parser.add_argument("--leak-grid", type=int, default=None, help="points per axis of the repeated sweep "
                        "(default 20; --quick: 5)")
    parser.add_argument("--leak-batch", type=int, default=None, help="strokes of the repeated batch "
                        "(default 100; --quick: 10)")
    parser.add_argument("--skip", action="append", default=[], choices=SECTIONS, help="leave a section out")
    parser.add_argument("--no-jit", action="store_true", help="no native (jit) rows, virtual machine only")
    args = parser.parse_args(argv)
    q = args.quick
    defaults = {
        "grid": (25, 100), "loop": (50, 1000), "repeat": (5, 25), "map_repeat": (1, 3), "build_repeat": (1, 3),
        "build_budget": (120.0, 600.0), "batch": (100, FULL_BATCH), "leak_calls": ("1,3,6", "1,10,50"),
        "leak_grid": (5, 20), "leak_batch": (10, 100),
    }
    for name, (quick, full) in defaults.items():
        if getattr(args, name) is None:
            setattr(args, name, quick if q else full)
    try:
        args.leak_calls = sorted({int(c) for c in str(args.leak_calls).split(",") if c.strip()})
    except ValueError:
        parser.error("--leak-calls must be comma-separated integers, e.g. 1,10,50")
    if len(args.leak_calls) < 2 or args.leak_calls[0] < 1:
        parser.error("--leak-calls needs at least two positive counts")
    for name in ("depth", "grid", "loop", "repeat", "build_repeat", "batch", "leak_grid", "leak_batch"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be >= 1")
    if args.map_repeat < 0 or args.build_budget <= 0:
        parser.error("--map-repeat must be >= 0 and --build-budget > 0")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print its tables; 0 on success, 1 if the map and the loop disagree."""
    global NO_JIT
    args = parse_args(argv)
    NO_JIT = args.no_jit
    t_start = time.perf_counter()
    title = f"Rank tests of {SYSTEM} (exact wall law): single point, maps, build, memory"
    C.print_header(title)
    print(
        f"settings: depth {args.depth} | map {args.grid} x {args.grid} | loop {args.loop} | repeat {args.repeat} | "
        f"map repeat {args.map_repeat} | build repeat {args.build_repeat} (budget {args.build_budget:g} s) | "
        f"C compiler: {C.c_compiler() or 'none'} | jit keyword: "
        + ", ".join(f"{f.__name__} {'yes' if C.supports(f) else 'no'}" for f in (lc.rank_test, lc.sweep, lc.simulate))
    )
    print(flush=True)
    status = 0
    system = lc.load_system(SYSTEM)
    if "single" not in args.skip:
        print("[single] ...", flush=True)
        bench_single(args, system)
    if "map" not in args.skip:
        print("[map] ...", flush=True)
        status |= bench_map(args, system)
    if "build" not in args.skip:
        print("[build] fresh processes ...", flush=True)
        bench_build(args)
    if "memory" not in args.skip:
        print("[memory] fresh processes ...", flush=True)
        bench_memory(args)
    if "leak" not in args.skip:
        print("[leak] fresh process ...", flush=True)
        bench_leak(args)
    print(f"total run time: {time.perf_counter() - t_start:.1f} s (load avg at the end {C.load_text()})")
    return status


if __name__ == "__main__":
    sys.exit(main())
