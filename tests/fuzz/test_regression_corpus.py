"""Regression corpus: measured command lines and calls that once crashed, hung, ran out of memory, executed
user input or reported a wrong result, each a parametrized case with an id.

Every command line runs through ``liecontrol.cli.main`` in a forked child with a wall-clock bound and an
address-space limit (``tests/fuzz/_harness.py``), in its own temporary directory, so a regression is a failed
case naming the argv, never a hung or killed test run.  Commands that could run unbounded (``steer`` to far
targets or with tiny steps) run as ``python -m liecontrol`` in a subprocess under ``RLIMIT_AS`` with a hard
timeout.

What is asserted is the specification, not today's wording: the class of the exit status (0 done, 2 bad
input, 3 result missed its tolerance; never 1), exactly one stderr line ``liecontrol: error: ...`` on 2 and 3,
no traceback, no file written on failure, the option or keyword a message must name, and for refusals of
work above a budget that they come quickly (:data:`QUICK` seconds) and say "budget".

Limits: each forked case gets :data:`QUICK` seconds when it must be refused quickly and ``CASE_TIMEOUT``
(20 s) otherwise; subprocess cases :data:`SUBPROCESS_TIMEOUT` seconds; every case 3 GB of address space
beyond the test process's (``LIECONTROL_FUZZ_MEMORY_GB``).
"""

from __future__ import annotations

import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from tests.fuzz._harness import (ERROR_PREFIX, MEMORY_BYTES, TRACEBACK, Outcome, check_cli, run_cli, run_isolated,
                                 stderr_lines)

QUICK = 10.0
"""Seconds within which work above a budget must be refused (the estimate comes before the work)."""

SUBPROCESS_TIMEOUT = 60.0
"""Hard timeout of a ``python -m liecontrol`` case."""

ROOT = Path(__file__).resolve().parents[2]

PWNED = 'touch PWNED'
INJECTION = f'__import__("os").system("{PWNED}")'

WORD_9 = "[h_m,[h_p,[h_m,[h_p,[h_m,[h_p,[h_m,[h_p,h_m]]]]]]]]"


def _error_line(out: Outcome) -> str:
    lines = stderr_lines(out.stderr)
    return lines[-1] if lines else ""


def _assert_refused(out: Outcome, *names: str, budget: bool = False, quick: bool = False) -> None:
    """Exit status 2 with one ``liecontrol: error:`` line naming each of ``names`` (as words)."""
    check_cli(out, allowed=(2,))
    line = _error_line(out)
    for name in names:
        assert re.search(rf"(?<![\w-]){re.escape(name)}(?![\w])", line), (
            f"the error line does not name {name!r}: {line!r}\n{out.describe()}")
    if budget:
        assert re.search("budget", line, re.IGNORECASE), f"not a budget message: {line!r}\n{out.describe()}"
    if quick:
        assert out.elapsed <= QUICK, f"refused only after {out.elapsed:.1f} s (> {QUICK:g} s)\n{out.describe()}"


def _assert_flagged(out: Outcome) -> None:
    """Not a silent success: exit 3 (result printed, one error line) or 2 (refused up front, one line)."""
    check_cli(out, allowed=(2, 3))


# ----------------------------------------------------------------------------------------------------------
# user expressions are never executed


@pytest.mark.parametrize(
    "argv",
    [
        pytest.param(["brackets", "purcell-wall", "--closed-form", "--keep", f"ell={INJECTION}"], id="keep-named"),
        pytest.param(["brackets", "purcell-wall", "--closed-form", "--param", f"L_0={INJECTION}"], id="param-expr"),
        pytest.param(["brackets", "purcell-wall", "--closed-form", "--at", f"y={INJECTION}"], id="at-expr"),
        pytest.param(["brackets", "purcell-wall", "--param", f"L_0={INJECTION}"], id="param-number"),
        pytest.param(["brackets", "purcell-wall", "--at", f"y={INJECTION}"], id="at-number"),
        pytest.param(["rank", "purcell-wall", "--closed-form", "--keep", f"ell={INJECTION}"], id="rank-keep"),
        pytest.param(["rank", "purcell-wall", "--param", f"r={INJECTION}"], id="rank-param"),
        pytest.param(["rank", "purcell-wall", "--at", f"y={INJECTION}"], id="rank-at"),
    ],
)
def test_expressions_are_not_executed(argv):
    with tempfile.TemporaryDirectory(prefix="lcfuzz-") as tmp:
        out = run_cli(argv, cwd=Path(tmp))
        assert not (Path(tmp) / "PWNED").exists(), f"the shell command ran\n{out.describe()}"
    assert "PWNED" not in out.created
    check_cli(out, allowed=(2,))


# ----------------------------------------------------------------------------------------------------------
# synthesis sizes


SYNTH = ["synthesize", "purcell-wall", "--direction", "1,0,0,0,0"]


@pytest.mark.slow
@pytest.mark.parametrize("size", [pytest.param("1", id="size-1"), pytest.param("0.5", id="size-0.5")])
def test_synthesis_that_misses_is_not_silent(size):
    out = run_cli([*SYNTH, "--size", size])
    _assert_flagged(out)


@pytest.mark.parametrize("size", [pytest.param("1e-20", id="size-1e-20"), pytest.param("1e-300", id="size-1e-300")])
def test_tiny_synthesis_size(size):
    out = run_cli([*SYNTH, "--size", size])
    _assert_flagged(out)
    if out.value == 2:
        assert "--size" in _error_line(out) or "size" in _error_line(out), out.describe()


def test_huge_synthesis_size_is_refused_quickly():
    out = run_cli([*SYNTH, "--size", "1e6"], timeout=QUICK)
    _assert_refused(out, "--size", quick=True)


def test_negative_direction_is_a_value():
    out = run_cli(["synthesize", "heisenberg", "--direction", "-1,0,0"])
    check_cli(out, allowed=(0,))
    assert "-1" in out.stdout, out.describe()


# ----------------------------------------------------------------------------------------------------------
# singular loci


def _determinant_roots(ys: np.ndarray) -> list[float]:
    """Heights where the determinant of the Hall basis to depth 3 of purcell-wall-linearized changes sign."""
    import liecontrol as lc

    s = lc.load_system("purcell-wall-linearized")
    words = lc.hall_basis(list(s.field_names), 3)
    dets = np.array([np.linalg.det(np.atleast_2d(s.evaluate(words, s.point({"y": float(y)})))) for y in ys])
    change = np.nonzero(np.sign(dets[:-1]) != np.sign(dets[1:]))[0]
    return [0.5 * (ys[i] + ys[i + 1]) for i in change]


def test_singular_locus_finds_close_roots():
    roots = _determinant_roots(np.linspace(0.05, 1.0, 2001))
    assert len(roots) == 2, f"the reference itself changed: roots {roots}"
    argv = ["singular-locus", "purcell-wall-linearized", "--vary", "y=0.05:1.0", "--depth", "3"]
    out = run_cli(argv)
    check_cli(out, allowed=(0,))
    assert not re.search(r"no point where the rank", out.stdout), (
        f"the rank drops at y = {roots} but the locus reports none\n{out.describe()}\nstdout:\n{out.stdout}")
    out = run_cli([*argv, "--format", "json"])
    check_cli(out, allowed=(0,))
    found = [p["coordinates"]["y"] for p in json.loads(out.stdout)["points"]]
    for root in roots:
        assert any(abs(y - root) < 1e-3 for y in found), f"y = {root} not located; found {found}"


# ----------------------------------------------------------------------------------------------------------
# points and parameters


def test_huge_coordinate_names_it():
    out = run_cli(["rank", "purcell-wall", "--at", "y=1e308"])
    _assert_refused(out, "y")


def test_intersecting_links_are_refused():
    out = run_cli(["rank", "purcell-wall", "--at", "alpha_m=3.14159,alpha_p=-3.14159"])
    check_cli(out, allowed=(2,))
    line = _error_line(out)
    assert re.search(r"intersect|alpha_m|alpha_p|--at", line), f"the error line names nothing: {line!r}"


def test_thick_links_are_refused_or_warned():
    out = run_cli(["rank", "purcell-wall", "--param", "r=3.9"])
    check_cli(out, allowed=(0, 2))
    if out.value == 0:
        assert re.search(r"slender", out.stderr, re.IGNORECASE), (
            f"r = 3.9 (radius above the link length) accepted without a slenderness warning\n{out.describe()}")
    else:
        assert re.search(r"(?<!\w)r(?!\w)", _error_line(out)), out.describe()


def test_conflicting_lengths_are_refused():
    out = run_cli(["rank", "purcell-wall", "--param", "lam=1.2", "--param", "L_0=3"])
    _assert_refused(out, "lam", "L_0")


# ----------------------------------------------------------------------------------------------------------
# work above a budget is refused quickly, without MemoryError


@pytest.mark.parametrize(
    "argv",
    [
        pytest.param(["rank", "purcell-wall", "--depth", "7"], id="rank-depth-7"),
        pytest.param(["rank", "purcell-wall", "--depth", "100"], id="rank-depth-100"),
        pytest.param(["brackets", "purcell-wall", "--word", WORD_9], id="brackets-word-length-9"),
        pytest.param(["rank", "nlink-wall", "--param", "N=12"], id="nlink-wall-N-12"),
        pytest.param(["rank", "chained", "--param", "n=100000"], id="chained-n-100000"),
        pytest.param(["rank", "nlink-wall", "--param", "nodes=100000"], id="nlink-wall-nodes-100000"),
        pytest.param(["sweep", "heisenberg", "--vary", "x=0:1:10000000"], id="sweep-1e7-points"),
        pytest.param(["sweep", "heisenberg", "--vary", "x=0:1:3000", "--vary", "y=0:1:3000", "--vary", "z=0:1:3000"],
                     id="sweep-3-axes-of-3000"),
    ],
)
def test_work_above_budget_is_refused_quickly(argv):
    out = run_cli(argv, timeout=QUICK)
    assert "MemoryError" not in out.stderr and out.exception != "MemoryError", out.describe()
    _assert_refused(out, budget=True, quick=True)


def test_high_max_depth_stops_at_full_rank():
    out = run_cli(["rank", "heisenberg", "--max-depth", "22"], timeout=QUICK)
    check_cli(out, allowed=(0,))
    assert out.elapsed <= QUICK


# ----------------------------------------------------------------------------------------------------------
# steering never runs unbounded


def _limit_memory() -> None:  # pragma: no cover - runs in the child before exec
    os.setsid()
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_BYTES + 2**30, MEMORY_BYTES + 2**30))


def _run_module(argv: list[str], cwd: Path) -> tuple[int | None, str, str, float]:
    """``python -m liecontrol ARGV`` under the memory limit; (status or None on timeout, stdout, stderr, s)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    start = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "liecontrol", *argv], cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_limit_memory)
    try:
        out, err = proc.communicate(timeout=SUBPROCESS_TIMEOUT)
        status: int | None = proc.returncode
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, 9)  # the child's own session (setsid above)
        out, err = proc.communicate()
        status = None
    return status, out, err, time.perf_counter() - start


@pytest.mark.slow
@pytest.mark.parametrize(
    "argv",
    [
        pytest.param(["steer", "purcell-wall", "--to", "x=1000"], id="steer-far"),
        pytest.param(["steer", "purcell-wall", "--to", "x=0.1", "--max-step", "1e-9"], id="steer-tiny-step"),
    ],
)
def test_steering_is_bounded(argv):
    with tempfile.TemporaryDirectory(prefix="lcfuzz-") as tmp:
        status, out, err, elapsed = _run_module(argv, Path(tmp))
        created = os.listdir(tmp)
    shown = f"liecontrol {' '.join(argv)}: status {status} after {elapsed:.1f} s\nstderr:\n{err[-2000:]}"
    assert status is not None, f"not done within {SUBPROCESS_TIMEOUT:g} s\n{shown}"
    assert status in (2, 3), shown
    assert not TRACEBACK.search(err), shown
    lines = stderr_lines(err)
    assert len(lines) == 1 and lines[0].startswith(ERROR_PREFIX), shown
    if status == 2:
        assert out.strip() == "" and not created, shown


# ----------------------------------------------------------------------------------------------------------
# files


def test_plot_into_existing_directory_writes_nothing_beside_it():
    with tempfile.TemporaryDirectory(prefix="lcfuzz-") as tmp:
        folder = Path(tmp) / "figs"
        folder.mkdir()
        out = run_cli(["sweep", "heisenberg", "--vary", "x=0:1:3", "--plot", str(folder)], cwd=Path(tmp))
        assert not (Path(tmp) / "figs.png").exists(), f"wrote figs.png beside the directory\n{out.describe()}"
    check_cli(out, allowed=(0, 2))


# ----------------------------------------------------------------------------------------------------------
# the Python API


def test_simulate_refuses_unreachable_rtol():
    import liecontrol as lc

    def call():
        s = lc.load_system("heisenberg")
        return lc.simulate(s, lc.commutator_stroke(s, "[f,g]", 0.1), rtol=1e-20).final

    out = run_isolated(call, "simulate(heisenberg, rtol=1e-20)")
    assert problem_free(out), out.describe()
    assert out.exception is not None, f"rtol=1e-20 accepted\n{out.describe()}"
    assert isinstance(out.exc_object, lc.InvalidInputError), out.describe()
    assert "rtol" in out.message, out.describe()


def problem_free(out: Outcome) -> bool:
    """The child ran to its end (no time-out, signal or lost report)."""
    return not (out.timed_out or out.signal is not None or out.lost)
