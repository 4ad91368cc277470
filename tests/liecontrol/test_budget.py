"""Budgets of work: exact counts of the estimators, the budget value and its scopes, refusals before work.

References for the counts: Witt's formula for the dimensions of the free Lie algebra, equal to the number
of Lyndon words and of Hall words of each length (Reutenauer, *Free Lie Algebras*, 1993, Cor. 4.14 and
Thm 4.9; Serre, *Lie Algebras and Lie Groups*, Part I, Ch. IV, Thm 6.1); the binary counts are OEIS
A001037, the ternary ones A027376.
"""

from __future__ import annotations

import json
import math
from concurrent.futures import ThreadPoolExecutor

import casadi as ca
import numpy as np
import pytest

import liecontrol as lc
from liecontrol import catalog
from liecontrol._budget import (GROWTH_PRIOR, PROBE_SHARE, Budget, budget_from_text, build_in_stages, current,
                                hall_count, series_count, witt_count)
from liecontrol.cli import main

BINARY_LYNDON = [2, 1, 2, 3, 6, 9, 18, 30, 56, 99, 186, 335, 630, 1161, 2182, 4080, 7710, 14532, 27594, 52377]
"""OEIS A001037: binary Lyndon words (Hall words over two letters) of length 1, 2, …, 20."""

TERNARY_LYNDON = [3, 3, 8, 18, 48, 116, 312, 810, 2184, 5880]
"""OEIS A027376: ternary Lyndon words of length 1, 2, …, 10."""


# --------------------------------------------------------------------------- counts


def test_witt_counts_against_oeis():
    assert [witt_count(2, k) for k in range(1, 21)] == BINARY_LYNDON
    assert [witt_count(3, k) for k in range(1, 11)] == TERNARY_LYNDON
    assert [witt_count(1, k) for k in range(1, 5)] == [1, 0, 0, 0]


def test_hall_count_is_the_cumulative_witt_count_and_the_basis_size():
    for k in range(1, 21):
        assert hall_count(2, k) == sum(BINARY_LYNDON[:k])
    for k in range(1, 9):  # enumerated: Hall words of each length are Witt's number
        assert len(lc.hall_basis(["a", "b", "c"], k)) == hall_count(3, k) == sum(TERNARY_LYNDON[:k])
    assert hall_count(1, 10) == 1 and hall_count(2, 0) == 0
    assert hall_count(2, 100) == pytest.approx(sum(witt_count(2, k) for k in range(1, 101)))
    assert hall_count(2, 10**9) == math.inf  # counted without enumerating (and without huge integers)


def test_series_count():
    assert series_count(2, 8) == 510 == sum(2**k for k in range(1, 9))
    assert series_count(3, 4) == 120 and series_count(1, 7) == 7
    assert series_count(2, 10**6) == math.inf


def test_growth_estimate_of_a_known_doubling():
    """Items whose size doubles per level: probes measure ×2, the estimate of the next levels is exact."""
    x = ca.SX.sym("x")
    exprs = {0: x}
    for k in range(1, 12):
        exprs[k] = exprs[k - 1] * x + ca.substitute(exprs[k - 1], x, 2 * x)  # a copy: twice the nodes

    sizes = {0: int(ca.n_nodes(exprs[0]))}
    growth: dict[int, float] = {}
    pending = {k: [k] for k in range(1, 12)}
    with lc.budget(instructions=1e9):
        build_in_stages(pending, lambda k: (k - 1,), sizes, growth, lambda k: exprs[k], "test")
    assert all(sizes[k] == ca.n_nodes(exprs[k]) for k in range(12))
    assert all(1.5 < growth[k] < 2.5 for k in range(3, 12))
    # with a small budget: refused before the level that does not fit, with the estimate of all left
    sizes, growth = {0: 1}, {}
    limit = 400
    with lc.budget(instructions=limit), pytest.raises(lc.BudgetError) as info:
        build_in_stages(pending, lambda k: (k - 1,), sizes, growth, lambda k: exprs[k], "test")
    built = sum(v for k, v in sizes.items() if k > 0)
    assert built <= limit and info.value.budget == limit and info.value.estimate > limit
    assert max(sizes) < 11  # the last levels were never built
    assert GROWTH_PRIOR >= 4 and 0 < PROBE_SHARE < 1


# --------------------------------------------------------------------------- the budget value and its scopes


def test_budget_defaults_and_checks():
    b = Budget()
    assert (b.words, b.instructions, b.bytes) == (20_000, 1e7, 2.0**30)
    assert b.replace(bytes=4e9).bytes == 4e9 and b.replace(words=math.inf).words == math.inf
    for bad in (0, -1, float("nan"), True, "1e6"):
        with pytest.raises(lc.InvalidInputError, match="budget 'words'"):
            Budget(words=bad)
    with pytest.raises(lc.InvalidInputError, match="unknown budget"):
        b.replace(seconds=3)


def test_scopes_nest_and_keyword_mapping_keeps_the_others():
    assert current() == Budget()
    with lc.budget(instructions=5e7) as outer:
        assert current().instructions == 5e7 and outer.words == 20_000
        with lc.budget({"words": 10}):
            assert current() == Budget(words=10, instructions=5e7)
        with lc.budget(Budget(bytes=8)):
            assert current() == Budget(bytes=8)
        assert current() == outer
    assert current() == Budget()
    with pytest.raises(lc.InvalidInputError, match="`budget` must be"):
        with lc.budget(3):
            pass


def test_environment_variable(monkeypatch):
    monkeypatch.setenv("LIECONTROL_BUDGET", "words=10, instructions=inf")
    assert current() == Budget(words=10, instructions=math.inf)
    with lc.budget(words=11):  # a block wins over the variable
        assert current().words == 11 and current().instructions == math.inf
    assert len(lc.hall_basis(2, 4)) == 8  # 2 + 1 + 2 + 3 words fit
    with pytest.raises(lc.BudgetError, match="14 words"):
        lc.hall_basis(2, 5)
    monkeypatch.setenv("LIECONTROL_BUDGET", "wordz=3")
    with pytest.raises(lc.InvalidInputError, match="LIECONTROL_BUDGET"):
        current()


def test_budget_from_text():
    with budget_from_text(["words=7", "bytes=1e3"]):
        assert current() == Budget(words=7, bytes=1e3)
    with budget_from_text(None):
        assert current() == Budget()
    with pytest.raises(lc.InvalidInputError, match="--budget"):
        budget_from_text(["words=many"])


def test_error_names_estimate_budget_and_the_ways_to_raise_it():
    with pytest.raises(lc.BudgetError) as info:
        lc.hall_basis(2, 18)
    err = info.value
    assert err.estimate == sum(BINARY_LYNDON[:18]) == 31042 and err.budget == 20_000
    text = str(err)
    assert "3.1e+04 words" in text and "budget of 2e+04" in text
    assert "liecontrol.budget(words=3.2e+04)" in text and "--budget words=3.2e+04" in text
    assert "LIECONTROL_BUDGET=words=3.2e+04" in text and "\n" not in text
    assert len(lc.hall_basis(2, 18, budget={"words": 3.2e4})) == err.estimate  # the suggestion is enough


# --------------------------------------------------------------------------- the measured cases, refused before work


def _built_depths(system: lc.DriftlessSystem) -> set[int]:
    return {lc.word_depth(t) for t in system.evaluator.caches()["brackets"]}


def test_purcell_depth_7_refused_after_cheap_probes():
    sw = lc.load_system("purcell-wall")
    with pytest.raises(lc.BudgetError, match="instructions") as info:
        lc.rank_test(sw, depth=7)
    assert info.value.budget == 1e7 and info.value.estimate > 1e7
    # only the probes were built: the cheap depths, within PROBE_SHARE of the budget
    assert max(_built_depths(sw)) <= 4
    assert sum(sw.evaluator.caches()["sizes"].values()) <= PROBE_SHARE * 1e7 + 5000
    assert not sw.evaluator.caches()["functions"]  # nothing compiled


def test_single_long_word_refused():
    sw = lc.load_system("purcell-wall")
    word = "h_p"
    for _ in range(8):
        word = f"[h_m,{word}]"  # 9 letters
    with pytest.raises(lc.BudgetError, match="instructions") as info:
        sw.evaluate(word)
    assert info.value.estimate > info.value.budget == 1e7
    assert max(_built_depths(sw)) <= 5


def test_depth_100_refused_by_the_words_before_any_enumeration():
    h = lc.load_system("heisenberg")
    with pytest.raises(lc.BudgetError, match="words") as info:
        lc.rank_test(h, depth=100)
    assert info.value.estimate == pytest.approx(hall_count(2, 100))
    assert not h.evaluator.caches()["functions"]


def test_raising_the_budget_lets_it_run():
    sys3 = lc.load_system("three-sphere")  # cheap fields (about 144 nodes)
    with pytest.raises(lc.BudgetError):
        lc.rank_test(sys3, depth=4, budget={"instructions": 5e3})
    report = lc.rank_test(sys3, depth=4, budget={"instructions": 1e6})
    assert report.depth == 4


def test_chained_form_refused_by_bytes():
    with pytest.raises(lc.BudgetError, match="bytes") as info:
        catalog.chained(10**7)
    assert info.value.estimate == 7e9 and info.value.budget == 2**30
    # its rank test needs n × n numbers for the missed directions: refused before evaluating
    c = catalog.chained(400)
    with lc.budget(bytes=1e6), pytest.raises(lc.BudgetError, match="bytes") as info:
        lc.rank_test(c)
    assert info.value.estimate > 8 * 400 * 400
    assert not c.evaluator.caches()["functions"]


def test_sweep_grids_refused_before_allocation():
    h = lc.load_system("heisenberg")
    axes = {k: np.linspace(0, 1, 3000) for k in ("x", "y", "z")}
    with pytest.raises(lc.BudgetError, match="2.7e\\+10|27000000000 points") as info:
        lc.sweep(h, axes, progress=False)
    assert info.value.estimate > 3000**3 * 200
    with pytest.raises(lc.BudgetError, match="bytes"):
        lc.sweep(h, {"x": np.linspace(0, 1, 10**7)}, progress=False)
    with pytest.raises(lc.BudgetError, match="bytes"):
        lc.sweep(h, {"x": np.linspace(0, 1, 10)}, budget={"bytes": 1e3}, progress=False)


def test_sweep_chunks_run_within_the_callers_budget_on_threads():
    """The budget travels with the chunks: the worker's own system copy is built under it."""
    sys3 = lc.load_system("three-sphere")
    over = {"a": np.linspace(0.05, 0.1, 2)}
    with ThreadPoolExecutor(1) as pool, pytest.raises(lc.BudgetError, match="instructions"):
        lc.sweep(sys3, over, depth=4, executor=pool, progress=False, budget={"instructions": 5e3})
    with ThreadPoolExecutor(1) as pool:
        result = lc.sweep(sys3, over, depth=2, executor=pool, progress=False, budget={"instructions": 1e6})
    assert result.data["valid"].all()


# --------------------------------------------------------------------------- the command line


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize(
    "argv, match",
    [
        (("rank", "purcell-wall", "--depth", "7"), "instructions"),
        (("rank", "heisenberg", "--depth", "100"), "words"),
        (("brackets", "purcell-wall", "--word", "[h_m,[h_m,[h_m,[h_m,[h_m,[h_m,[h_m,[h_m,h_p]]]]]]]]"),
         "instructions"),
        (("sweep", "heisenberg", "--vary", "x=0:1:3000", "--vary", "y=0:1:3000", "--vary", "z=0:1:3000"), "bytes"),
        (("rank", "chained", "--param", "n=12000"), "bytes"),
    ],
)
def test_cli_refusals_exit_2_with_one_line(capsys, argv, match):
    code, _, err = _run(capsys, *argv)
    assert code == 2, err
    assert err.startswith("liecontrol: error: ") and err.count("\n") == 1 and "Traceback" not in err
    assert match in err and "budget" in err and "LIECONTROL_BUDGET" in err


def test_cli_environment_budget(capsys, monkeypatch):
    monkeypatch.setenv("LIECONTROL_BUDGET", "words=10")
    code, _, err = _run(capsys, "rank", "heisenberg", "--depth", "5")  # 14 words
    assert code == 2 and "14 words" in err and "budget of 10 words" in err
    code, out, _ = _run(capsys, "rank", "heisenberg", "--depth", "4")  # 8 words
    assert code == 0 and "(2, 3, 3, 3)" in out


def test_cli_adaptive_rank_pays_only_for_the_depth_reached(capsys):
    code, out, err = _run(capsys, "rank", "heisenberg", "--max-depth", "22", "--format", "json")
    assert code == 0, err
    report = json.loads(out)
    assert report["depth"] == 2 and report["growth_vector"] == [2, 3] and len(report["words"]) == 3
