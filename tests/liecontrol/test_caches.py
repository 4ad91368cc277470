"""Compiled-function caches do not grow under repeated calls with the same words and stroke shapes.

The caches are found by walking the system's cache object (``system.evaluator``:
symbolic brackets, compiled functions, maps, native functions, canonical word
sets, per-thread callers, simulators and their stroke functions, rank-test
plans, …), the per-thread system copies of sweeps (``liecontrol._sweep_tasks._LOCAL``)
and the ``functools`` caches of liecontrol's modules, so that a cache added
later is counted too. Every test warms up with one call, counts the keys,
repeats the call 20 times on other points, amplitudes or grid values (same
words, same number of segments, same batch size) and counts again; new keys
appear only for a genuinely new word set or shape.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable

import numpy as np
import pytest

import liecontrol as lc

REPEAT = 20


def _walk(obj: object, path: str, out: dict[str, int], seen: set[int], depth: int = 0) -> None:
    """Add ``path -> number of keys`` for every dict reachable from ``obj`` through liecontrol objects."""
    if id(obj) in seen or depth > 6:
        return
    seen.add(id(obj))
    if isinstance(obj, lc.DriftlessSystem):  # (a simulator's back reference): only its caches count
        _walk_system(obj, path, out, seen, depth + 1)
        return
    if isinstance(obj, dict):
        out[path] = out.get(path, 0) + len(obj)
        for key, value in list(obj.items()):
            _walk(value, f"{path}[{type(value).__name__}]", out, seen, depth + 1)
        return
    if isinstance(obj, threading.local):  # this thread's view
        for name, value in list(vars(obj).items()):
            _walk(value, f"{path}.{name}", out, seen, depth + 1)
        return
    module = type(obj).__module__ or ""
    if module.startswith("liecontrol") and hasattr(obj, "__dict__"):
        for name, value in list(vars(obj).items()):
            if isinstance(value, (dict, threading.local)) or type(value).__module__.startswith("liecontrol"):
                _walk(value, f"{path}.{name}", out, seen, depth + 1)


def _walk_system(system: lc.DriftlessSystem, path: str, out: dict[str, int], seen: set[int], depth: int = 0) -> None:
    """Walk every cache the system's evaluator declares (``evaluator.caches()``), by name."""
    seen.add(id(system.evaluator))
    for name, cache in system.evaluator.caches().items():
        _walk(cache, f"{path}.{name}", out, seen, depth + 1)


def cache_sizes(system: lc.DriftlessSystem) -> dict[str, int]:
    """Number of keys of every cache reachable from ``system`` and of liecontrol's module-level caches."""
    out: dict[str, int] = {}
    seen: set[int] = set()
    _walk_system(system, "system", out, seen)
    sweep_mod = sys.modules.get("liecontrol._sweep_tasks")
    local = getattr(getattr(sweep_mod, "_LOCAL", None), "systems", None)
    if local is not None:
        out["sweep copies"] = len(local)
        for i, copy in enumerate(list(local.values())):
            _walk_system(copy, f"sweep copy {i}", out, seen)
    for name, mod in list(sys.modules.items()):
        if not name.startswith("liecontrol") or mod is None:
            continue
        for attr, value in list(vars(mod).items()):
            info = getattr(value, "cache_info", None)
            if callable(info):
                out[f"{name}.{attr} (lru_cache)"] = info().currsize
    return out


def grown(before: dict[str, int], after: dict[str, int]) -> dict[str, tuple[int, int]]:
    """Caches with more keys after than before."""
    return {k: (before.get(k, 0), v) for k, v in after.items() if v > before.get(k, 0)}


def compiled_only(sizes: dict[str, int]) -> dict[str, int]:
    """Leave out the memo of word spellings (a new spelling of the same words is a new string key)."""
    return {k: v for k, v in sizes.items() if "canonical" not in k and "lru_cache" not in k}


@pytest.fixture(scope="module")
def system() -> lc.DriftlessSystem:
    return lc.load_system("purcell-wall")


@pytest.fixture(scope="module")
def points() -> np.ndarray:
    rng = np.random.default_rng(5)
    n = REPEAT + 1
    return np.column_stack([
        rng.uniform(-1, 1, n), rng.uniform(1.5, 3.0, n), rng.uniform(-0.3, 0.3, n),
        rng.uniform(-0.6, 0.6, n), rng.uniform(-0.6, 0.6, n),
    ])


def assert_no_growth(system: lc.DriftlessSystem, call: Callable[[int], object]) -> dict[str, int]:
    """Warm up with ``call(0)``, repeat ``call(1..REPEAT)``; the cache sizes must stay the same."""
    call(0)
    before = cache_sizes(system)
    for i in range(1, REPEAT + 1):
        call(i)
    after = cache_sizes(system)
    assert not grown(before, after), f"caches grew over {REPEAT} repeated calls: {grown(before, after)}"
    return after


def test_rank_test_fixed_depth(system, points):
    assert_no_growth(system, lambda i: lc.rank_test(system, points[i], depth=3))


def test_rank_test_adaptive(system, points):
    assert_no_growth(system, lambda i: lc.rank_test(system, points[i]))


def test_evaluate_one_point_and_batch(system, points):
    words = lc.hall_basis(list(system.field_names), 3)
    assert_no_growth(system, lambda i: system.evaluate(words, points[i]))
    assert_no_growth(system, lambda i: system.evaluate(words, points[i % 5: i % 5 + 10]))  # same batch size
    # the same words in another spelling: no new compiled function
    respelled = [w.replace(",", ", ") for w in words]
    before = compiled_only(cache_sizes(system))
    for i in range(REPEAT):
        system.evaluate(list(respelled), points[i])
    assert not grown(before, compiled_only(cache_sizes(system)))


def test_new_word_set_adds_keys_once(system, points):
    words = ["[h_m,[h_m,h_p]]", "h_p"]  # a word set not evaluated before
    before = cache_sizes(system)
    system.evaluate(words, points[0])
    first = cache_sizes(system)
    assert grown(before, first), "a new word set should compile (and cache) a new function"
    for i in range(1, REPEAT + 1):
        system.evaluate(words, points[i])
    assert not grown(first, cache_sizes(system))


def test_simulate_same_shape(system, points):
    def one(i: int) -> object:
        stroke = lc.commutator_stroke(system, "[h_m,h_p]", 0.05 + 0.005 * i)
        return lc.simulate(system, stroke, points[i])

    def batch(i: int) -> object:
        strokes = [lc.commutator_stroke(system, "[h_m,h_p]", 0.02 + 0.01 * j + 0.001 * i) for j in range(5)]
        return lc.simulate(system, strokes, points[i])

    assert_no_growth(system, one)
    assert_no_growth(system, batch)


def test_sweep_same_grid_shape(system):
    def call(i: int) -> object:
        return lc.sweep(system, {"y": np.linspace(1.5 + 0.01 * i, 3.0, 6)}, depth=3, executor=None, progress=False)

    assert_no_growth(system, call)


def test_cache_sizes_sees_the_caches(system, points):
    lc.rank_test(system, points[0], depth=3)
    lc.simulate(system, lc.commutator_stroke(system, "[h_m,h_p]", 0.1), points[0])
    sizes = cache_sizes(system)
    assert sum(v for k, v in sizes.items() if k.startswith("system")) > 0
    assert any("simulators" in k for k in sizes), sorted(sizes)
