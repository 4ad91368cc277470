"""``liecontrol optimize``: arguments to optimal_stroke, the report, figures, exit statuses."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from liecontrol.cli import main

HEIS = ["optimize", "heisenberg", "--segments", "8", "--substeps", "2"]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_to_with_free_coordinates(capsys):
    code, out, err = run(capsys, *HEIS, "--to", "z=0.1")
    assert code == 0 and err == ""
    assert out.startswith("OPTIMAL STROKE REPORT — heisenberg") and "z=0.1 (free: x, y)" in out


def test_direction_closed_json(capsys):
    code, out, err = run(capsys, *HEIS, "--direction", "0,0,1", "--size", "0.1", "--closed", "--format", "json")
    assert code == 0 and err == ""
    data = json.loads(out)
    assert data["converged"] and data["target"] == [0.0, 0.0, 0.1] and data["system"] == "heisenberg"
    assert abs(sum(d * u[0] for d, u in zip(data["stroke"]["durations"], data["stroke"]["controls"]))) < 1e-9


@pytest.mark.parametrize("fmt, start", [("text", "OPTIMAL"), ("markdown", "## Optimal stroke"),
                                        ("html", "<!DOCTYPE html>")])
def test_formats_and_output_file(capsys, tmp_path, fmt, start):
    target = tmp_path / f"report.{fmt}"
    code, out, err = run(capsys, *HEIS, "--to", "z=0.1", "--format", fmt, "-o", str(target))
    assert code == 0 and out == "" and err == ""
    text = target.read_text(encoding="utf-8")
    assert text.startswith(start)
    if fmt == "html":
        assert text.count("data:image/png;base64,") == 3


def test_options_reach_the_optimiser(capsys):
    code, out, _ = run(capsys, *HEIS, "--to", "z=0.1", "--cost", "time", "--input-bound", "0.1", "--durations",
                       "free", "--format", "json")
    assert code == 0
    data = json.loads(out)
    assert data["cost_name"] == "time"
    assert max(abs(u) for row in data["stroke"]["controls"] for u in row) <= 0.1 * (1 + 1e-9)
    code, out, _ = run(capsys, *HEIS, "--to", "z=0.1", "--cost", "effort", "--total-time", "2", "--starts", "2",
                       "--format", "json")
    data = json.loads(out)
    assert code == 0 and data["cost_name"] == "effort" and data["total_time"] == pytest.approx(2.0)
    assert len(data["start_costs"]) == 2
    code, out, _ = run(capsys, *HEIS, "--to", "z=0.1", "--bound", "x=-0.2:0.2", "--format", "json")
    data = json.loads(out)
    assert code == 0 and data["margins"]["bounds"] >= -1e-9


def test_figures(capsys, tmp_path):
    folder = tmp_path / "figs"
    code, _, err = run(capsys, *HEIS, "--to", "z=0.1", "--figures", str(folder))
    assert code == 0 and err == ""
    assert sorted(p.name for p in folder.iterdir()) == ["controls.png", "history.png", "shape.png"]
    assert all(p.read_bytes().startswith(b"\x89PNG") for p in folder.iterdir())


NOT_CONVERGED = [*HEIS, "--direction", "0,0,1", "--size", "1", "--closed", "--bound", "x=-0.05:0.05", "--bound",
                 "y=-0.05:0.05"]


def test_not_converged_exits_3(capsys, tmp_path):
    folder = tmp_path / "figs"
    code, out, err = run(capsys, *NOT_CONVERGED, "--figures", str(folder))
    assert code == 3
    assert "WARNING: not converged" in out  # the report is printed
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("liecontrol: error: the optimal stroke did not converge: ")
    assert "Warning" not in err  # no raw Python warning
    assert (folder / "controls.png").exists()


@pytest.mark.parametrize(
    "fmt, visible",
    [
        ("text", r"(?m)^WARNING: not converged: IPOPT ended with"),
        ("markdown", r"(?m)^> \*\*Warning:\*\* not converged: IPOPT ended with"),
        ("html", r"not converged: IPOPT ended with"),
    ],
)
def test_not_converged_is_visible_in_every_format(capsys, fmt, visible):
    """Every format says it before the numbers: text and Markdown in a warning line after the system, HTML in
    the verdict box at the top of the body, JSON in ``converged`` and ``message``."""
    import re

    code, out, err = run(capsys, *NOT_CONVERGED, "--format", fmt)
    assert code == 3 and len(err.strip().splitlines()) == 1
    match = re.search(visible, out)
    assert match, out[:2000]
    if fmt != "html":
        assert match.start() < out.index("segments (" if fmt == "text" else "### Segments")
    else:
        assert match.start() < out.index("<h2")  # the verdict comes before the first section
    if fmt == "text":
        code, out, _ = run(capsys, *NOT_CONVERGED, "--format", "json")
        data = json.loads(out)
        assert code == 3 and data["converged"] is False and data["message"].startswith("IPOPT ended with")


def test_optimal_stroke_warns_and_strict_raises():
    """The API: a ConvergenceWarning with the reason, or with ``strict=True`` a ConvergenceError."""
    import liecontrol as lc

    heis = lc.load_system("heisenberg")
    kwargs = dict(direction=[0, 0, 1], size=1.0, closed=True, bounds={"x": (-0.05, 0.05), "y": (-0.05, 0.05)},
                  segments=8, substeps=2)
    with pytest.warns(lc.ConvergenceWarning, match="optimal_stroke did not converge: IPOPT ended with"):
        res = lc.optimal_stroke(heis, [0, 0, 0], **kwargs)
    assert not res.converged
    with pytest.raises(lc.ConvergenceError, match="optimal_stroke did not converge"):
        lc.optimal_stroke(heis, [0, 0, 0], strict=True, **kwargs)
    with pytest.raises(lc.InvalidInputError, match="`strict`"):
        lc.optimal_stroke(heis, [0, 0, 0], strict="yes", **kwargs)


def test_optimal_gait_warns_and_strict_raises(monkeypatch):
    """No small gait problem fails on its own, so IPOPT's report is made to say it stopped early: the gait is then
    not converged, warned about, or with ``strict=True`` an error."""
    import warnings

    import liecontrol as lc
    from liecontrol import _optimal

    heis = lc.load_system("heisenberg")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert lc.optimal_gait(heis, [0, 0, 0], [0, 0, 1], segments=8, substeps=2, strict=True).converged
    real = _optimal._solve_from

    def stopped(*args, **kwargs):
        z, start, reached, stats = real(*args, **kwargs)
        return z, start, reached, {**stats, "success": False, "return_status": "Maximum_Iterations_Exceeded"}

    monkeypatch.setattr(_optimal, "_solve_from", stopped)
    with pytest.warns(lc.ConvergenceWarning, match="optimal_gait did not converge: IPOPT ended with Maximum_Iter"):
        assert not lc.optimal_gait(heis, [0, 0, 0], [0, 0, 1], segments=8, substeps=2).converged
    with pytest.raises(lc.ConvergenceError, match="optimal_gait did not converge"):
        lc.optimal_gait(heis, [0, 0, 0], [0, 0, 1], segments=8, substeps=2, strict=True)


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--to", "q=1"], "--to names unknown state variable 'q'"),
        (["--to", "z"], "expected NAME=VALUE"),
        (["--to", "z=0.1", "--bound", "x=1"], "expected NAME=LOWER:UPPER"),
        (["--to", "z=0.1", "--bound", "x=-1:abc"], "'abc' is not a number"),
        (["--to", "z=0.1", "--bound", "x=1:-1"], "lower bound must be below"),
        (["--to", "z=0.1", "--bound", "q=-1:1"], "--bound names unknown state variable 'q'"),
        (["--to", "z=0.1", "--cost", "time"], "--cost time needs --input-bound"),
        (["--to", "z=0.1", "--cost", "metric"], "declares none"),
        (["--to", "z=0.1", "--cost", "fast"], "invalid choice"),
        (["--direction", "0,0,1"], "--direction needs --size"),
        (["--to", "z=0.1", "--size", "1"], "--size goes with --direction"),
        (["--to", "z=0.1", "--direction", "0,0,1"], "not allowed with"),
        (["--direction", "0,1", "--size", "0.1"], "`direction` must be 3 finite numbers"),
        ([], "one of the arguments --to --direction is required"),
        (["--to", "z=0.1", "--segments", "0"], "`segments`"),
        (["--to", "z=0.1", "--margin", "0.1"], "needs validity conditions"),
        (["--to", "z=0.1", "-o", "/nonexistent-dir/x.txt"], "cannot write"),
    ],
)
def test_bad_input_exits_2(capsys, argv, match):
    code, out, err = run(capsys, *HEIS, *argv)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and err.startswith("liecontrol: error: ")
    assert match in err


@pytest.mark.slow
def test_purcell_wall(tmp_path):
    # a child process: the real standard error, where CasADi's evaluation warnings are silenced
    proc = subprocess.run(
        [sys.executable, "-m", "liecontrol", "optimize", "purcell-wall", "--at", "y=2", "--direction", "0,1,0,0,0",
         "--size", "1e-3", "--closed", "--segments", "6", "--substeps", "2", "--figures", str(tmp_path)],
        capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0 and proc.stderr == ""
    assert "wall at y = 0" in proc.stdout and "converged       yes" in proc.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["controls.png", "history.png", "plane.png", "shape.png"]


def test_html_without_matplotlib_exits_2(capsys, monkeypatch):
    import sys as _sys

    for mod in [m for m in _sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(_sys.modules, mod)
    monkeypatch.setitem(_sys.modules, "matplotlib", None)
    code, out, err = run(capsys, *HEIS, "--to", "z=0.1", "--format", "html")
    assert code == 2 and out == "" and "liecontrol[plots]" in err
