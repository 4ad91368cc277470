"""``liecontrol synthesize`` and ``liecontrol steer``: refusals (exit 2), results that miss their tolerance (printed,
flagged first, exit 3), bounded steering; one stderr line, never a traceback.

The measured purcell-wall cases are run where they are fast (refusals before any simulation); a refined
synthesis that misses is reproduced by the unicycle sideways by 10 (0.05 s) instead of purcell-wall
``--size 1`` (36 % off, about 5 s).
"""

from __future__ import annotations

import json
import re

import pytest

from tests.helpers import one_error_line
from tests.helpers import run_cli as run

SYNTH = ["synthesize", "purcell-wall", "--direction", "1,0,0,0,0"]
MISS = ["synthesize", "unicycle", "--direction", "0,1,0", "--size", "10"]
STEER_SHORT = ["steer", "heisenberg", "--to", "z=1", "--max-step", "0.2", "--max-amplitude", "0.1", "--max-steps", "20",
               "--quiet"]


@pytest.mark.parametrize(
    "size, match",
    [
        ("1e-20", r"`size` \(--size\) = 1e-20 is too small .* use \|size\| >= 2.2e-07, or a larger `tol` \(--tol\)"),
        ("1e-300", r"`size` \(--size\) = 1e-300 is too small"),
        ("1e6", r"`size` \(--size\) = 1e\+06 is beyond the reach .* sizes up to \|size\| = 6.17 fit.*liecontrol steer"),
        ("-1e6", r"beyond the reach"),
        ("0", r"`size` must be finite and non-zero"),
        ("nan", r"`size` must be finite and non-zero"),
    ],
)
def test_synthesize_refuses_sizes_it_cannot_do(capsys, size, match):
    code, out, err = run(capsys, *SYNTH, "--size", size)
    assert code == 2 and out == ""
    assert re.search(match, one_error_line(err))


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--direction", "0,0,0,0,0"], "non-zero"),
        (["--direction", "1,0,0"], "shape (5,)"),
        (["--direction", "1,0,0,0,0", "--tol", "0"], "`tol` must be in"),
        (["--direction", "1,0,0,0,0", "--max-amplitude", "-1"], "`max_amplitude`"),
    ],
)
def test_synthesize_bad_input(capsys, argv, match):
    code, out, err = run(capsys, "synthesize", "purcell-wall", *argv)
    assert code == 2 and out == "" and match in one_error_line(err)


def test_synthesize_that_misses_says_so_in_every_format(capsys):
    code, out, err = run(capsys, *MISS)
    assert code == 3
    assert out.startswith("NOT CONVERGED: the stroke ends off the target by ")
    assert "tolerance 1e-09" in out.splitlines()[0] and "synthesized stroke for 'unicycle'" in out
    assert one_error_line(err).startswith("liecontrol: error: not converged: the stroke ends off the target by ")
    code, out, err = run(capsys, *MISS, "--format", "markdown")
    assert code == 3 and out.startswith("**NOT CONVERGED**: the stroke ends off the target") and "```" in out
    one_error_line(err)
    code, out, err = run(capsys, *MISS, "--format", "json")
    assert code == 3
    data = json.loads(out)
    assert data["converged"] is False and data["error_after"] > data["tol"] == 1e-9
    assert data["message"].startswith("NOT CONVERGED") and data["absolute_error"] > 0
    one_error_line(err)


def test_synthesize_within_tolerance_exits_0_and_tol_is_an_option(capsys):
    code, out, err = run(capsys, "synthesize", "unicycle", "--direction", "0,1,0", "--size", "0.5")
    assert code == 0 and err == "" and out.startswith("synthesized stroke for 'unicycle'")
    code, out, err = run(capsys, "synthesize", "heisenberg", "--at", "x=5,y=5,z=5", "--direction", "0,0,1",
                         "--size", "1e-7", "--tol", "1e-7", "--format", "json")
    assert code == 0 and json.loads(out)["tol"] == 1e-7


def test_unrefined_stroke_that_misses_exits_3(capsys):
    code, out, err = run(capsys, "synthesize", "unicycle", "--direction", "0,1,0", "--size", "0.5", "--no-refine")
    assert code == 3 and out.startswith("NOT CONVERGED") and "not refined" in out.splitlines()[0]
    assert "not refined" in one_error_line(err)


@pytest.mark.parametrize(
    "argv",
    [
        pytest.param(["steer", "purcell-wall", "--to", "x=1000"], id="far"),
        pytest.param(["steer", "purcell-wall", "--to", "x=0.02", "--max-step", "1e-9"], id="tiny-step"),
    ],
)
def test_steer_refuses_what_its_budget_cannot_reach(capsys, argv):
    """Was: over 400 s without output (x = 1000), a hang (max-step 1e-9). Now refused before any work."""
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    line = one_error_line(err)
    assert "(--max-step)" in line and "(--max-steps)" in line and "budget" in line


def test_steer_that_stops_short_prints_it_and_exits_3(capsys):
    code, out, err = run(capsys, *STEER_SHORT)
    assert code == 3
    first = out.splitlines()[0]
    assert first.startswith("NOT CONVERGED: steering stopped 0.6 from the target") and "after 20 steps" in first
    assert "(target (x=0, y=0, z=1))" in out
    line = one_error_line(err)
    assert "steering stopped 0.6 from the target" in line and "--max-steps" in line and "--max-amplitude" in line
    code, out, err = run(capsys, *STEER_SHORT, "--format", "json")
    data = json.loads(out)
    assert code == 3 and data["converged"] is False and data["cycles"] == 20 and data["error"] == pytest.approx(0.6)
    code, out, err = run(capsys, *STEER_SHORT, "--format", "markdown")
    assert code == 3 and out.startswith("**NOT CONVERGED**: steering stopped")


def test_steer_reports_what_limited_the_steps(capsys):
    """--max-step 10 had no visible effect: max_amplitude sets shorter steps, and the output now says so."""
    code, out, err = run(capsys, "steer", "heisenberg", "--to", "z=1", "--max-step", "10", "--quiet")
    assert code == 0 and err == ""
    assert "steps of up to 0.5 (max_step 10); step length set by max_amplitude = 0.5" in out
    code, out, err = run(capsys, "steer", "heisenberg", "--to", "z=1", "--max-step", "10", "--max-amplitude", "1",
                         "--quiet")
    assert code == 0 and "steps of up to 1 (max_step 10); step length set by the remaining distance" in out


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--max-steps", "0"], "`max_steps`"),
        (["--max-step", "0"], "`max_step`"),
        (["--tol", "1e-20"], "`tol` must be >= 1e-14"),
        (["--max-amplitude", "nan"], "`max_amplitude`"),
        (["--max-amplitude", "1e-9"], "too short to resolve"),
    ],
)
def test_steer_bad_input(capsys, argv, match):
    code, out, err = run(capsys, "steer", "heisenberg", "--to", "z=0.1", "--quiet", *argv)
    assert code == 2 and out == "" and match in one_error_line(err)


def test_steer_from_outside_the_validity_exits_2(capsys):
    code, out, err = run(capsys, "steer", "purcell-wall", "--at", "y=0.001", "--to", "y=0.2", "--quiet")
    assert code == 2 and out == "" and one_error_line(err).startswith("liecontrol: error: `x0` (--at): the state")
