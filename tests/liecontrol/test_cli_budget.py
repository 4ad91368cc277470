"""The command line's budgets of work: ``--budget NAME=VALUE`` raises (or lowers) one budget for one command,
grid axes are priced before they are allocated, and a stroke report asks for its highest order first."""

from __future__ import annotations

import numpy as np
import pytest

import liecontrol as lc
from tests.helpers import one_error_line
from tests.helpers import run_cli as run


def test_budget_option_lowers_and_raises_a_budget(capsys):
    # heisenberg through depth 3 has 2 + 1 + 2 = 5 Hall words (Witt's formula): refused with words=4, done with 5
    code, _, err = run(capsys, "rank", "heisenberg", "--depth", "3", "--budget", "words=4")
    assert code == 2 and "--budget words=" in one_error_line(err)
    code, out, _ = run(capsys, "rank", "heisenberg", "--depth", "3", "--budget", "words=5")
    assert code == 0 and "rank 3" in out


def test_budget_option_is_scoped_to_the_command(capsys):
    from liecontrol._budget import current

    before = current()
    code, _, _ = run(capsys, "rank", "heisenberg", "--budget", "words=1e9")
    assert code == 0 and current() == before and current().words != 1e9  # not left behind


@pytest.mark.parametrize("value", ["foo=3", "words", "words=-1", "words=abc"])
def test_bad_budget_values_are_usage_errors(capsys, value):
    code, out, err = run(capsys, "rank", "heisenberg", "--budget", value)
    assert code == 2 and out == "" and "--budget" in one_error_line(err)


def test_a_huge_grid_axis_is_refused_before_it_is_allocated(capsys):
    # 1e10 values of 8 bytes are 8e10 bytes, above the default 1 GiB
    code, out, err = run(capsys, "sweep", "heisenberg", "--vary", "x=0:1:1e10")
    line = one_error_line(err)
    assert code == 2 and out == "" and "--vary x" in line and "8e+10 bytes" in line


def test_a_rank_map_stops_at_the_depth_it_needs():
    """Heisenberg has full rank at depth 2 everywhere: a map allowed up to depth 22 builds depths 1-2 only (a budget
    of 3 words would refuse any deeper level)."""
    res = lc.sweep(lc.load_system("heisenberg"), {"x": np.linspace(0, 1, 5)}, budget={"words": 3},
                   progress=False)
    assert np.all(res.data["rank"] == 3)


def test_stroke_report_asks_for_the_highest_order_first(capsys, monkeypatch):
    import liecontrol.report._stroke_report as sr

    asked = []
    real = sr.predict

    def spy(*args, order, **kwargs):
        asked.append(order)
        return real(*args, order=order, **kwargs)

    monkeypatch.setattr(sr, "predict", spy)
    code, _, _ = run(capsys, "stroke", "heisenberg", "--word", "[f,g]", "--order", "4")
    assert code == 0 and asked[0] == 4 and sorted(asked) == [1, 2, 3, 4]
