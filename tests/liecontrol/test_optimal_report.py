"""The report of optimal strokes and gaits (liecontrol.report.optimal_report, optimal_figures)."""

from __future__ import annotations

import base64
import json
import re
import sys
import warnings

import numpy as np
import pytest

import liecontrol as lc
import liecontrol.catalog
from liecontrol.report import OPTIMAL_REPORT_SCHEMA, optimal_figures, optimal_report

pytest.importorskip("matplotlib")

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
DATA_URI = re.compile(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"')


@pytest.fixture(scope="module")
def heisenberg():
    return lc.catalog.HEISENBERG.build()


@pytest.fixture(scope="module")
def loop(heisenberg):
    """A closed loop moving z by 0.1 (twice its signed area)."""
    return lc.optimal_stroke(heisenberg, [0, 0, 0], direction=[0, 0, 1], size=0.1, segments=8, closed=True,
                             substeps=2)


@pytest.fixture(scope="module")
def free_end(heisenberg):
    """z fixed, x and y free."""
    return lc.optimal_stroke(heisenberg, [0, 0, 0], {"z": 0.1}, segments=8, substeps=2)


def test_text(heisenberg, loop):
    assert loop.converged
    text = optimal_report(heisenberg, loop)
    assert text.startswith("OPTIMAL STROKE REPORT — heisenberg")
    assert "converged       yes" in text
    assert "x=0, y=0, z=0.1" in text  # the target
    assert f"cost            length {loop.cost:.6g}" in text
    assert "segments (8):" in text and text.count("\n  8  ") == 1
    assert "closed" in text and "starts          1 of 1 solved" in text


def test_free_coordinates(heisenberg, free_end):
    text = optimal_report(heisenberg, free_end, "text")
    assert "z=0.1 (free: x, y)" in text
    md = optimal_report(heisenberg, free_end, "markdown")
    assert md.startswith("## Optimal stroke: heisenberg")
    assert "| `x` | 0 | free |" in md and "### Segments (8)" in md


def test_json(heisenberg, loop):
    data = json.loads(optimal_report(heisenberg, loop, "json"))
    assert data["schema"] == OPTIMAL_REPORT_SCHEMA and data["kind"] == "stroke"
    assert data["system"] == "heisenberg" and data["state_names"] == ["x", "y", "z"]
    assert data["converged"] is True and data["cost_name"] == "length"
    assert data["target"] == [0.0, 0.0, 0.1]
    assert len(data["stroke"]["durations"]) == 8 and data["history"]
    assert data["report"]["kind"] == "optimal" and data["report"]["warnings"] == []
    assert data["margins"] == {}


def test_json_free_target_is_null(heisenberg, free_end):
    data = json.loads(optimal_report(heisenberg, free_end, "json"))
    assert data["target"][:2] == [None, None] and data["target"][2] == pytest.approx(0.1)


def _images(page: str) -> list[bytes]:
    return [base64.b64decode(m) for m in DATA_URI.findall(page)]


def test_html(heisenberg, loop):
    page = optimal_report(heisenberg, loop, "html")
    assert page.startswith("<!DOCTYPE html>") and "</html>" in page
    images = _images(page)
    assert len(images) == 3  # controls, shape path, history (no plane)
    assert all(img.startswith(PNG_SIGNATURE) for img in images)
    assert "Verdict:</strong> converged" in page
    assert "http://" not in page and "https://" not in page  # self-contained


def test_figures(heisenberg, loop):
    figs = optimal_figures(heisenberg, loop)
    assert set(figs) == {"controls", "shape", "history"}
    assert all(png.startswith(PNG_SIGNATURE) for png in figs.values())


def test_not_converged_is_reported(heisenberg):
    with pytest.warns(UserWarning, match="did not converge"):
        res = lc.optimal_stroke(heisenberg, [0, 0, 0], direction=[0, 0, 1], size=1.0, segments=8, closed=True,
                                substeps=2, bounds={"x": (-0.05, 0.05), "y": (-0.05, 0.05)})
    assert not res.converged
    text = optimal_report(heisenberg, res)
    assert "WARNING: not converged:" in text and "converged       no: " in text
    data = json.loads(optimal_report(heisenberg, res, "json"))
    assert data["converged"] is False
    assert [w["code"] for w in data["report"]["warnings"]] == ["not-converged"]
    assert 'class="box bad"' in optimal_report(heisenberg, res, "html")


def test_gait(heisenberg):
    gait = lc.optimal_gait(heisenberg, [0, 0, 0], [0, 0, 1], segments=8, budget=1.0, substeps=2)
    np.testing.assert_array_equal(gait.x0, [0, 0, 0])  # the gait records its start
    assert optimal_report(heisenberg, gait) == optimal_report(heisenberg, gait, x0=[0, 0, 0])
    text = optimal_report(heisenberg, gait)
    assert text.startswith("OPTIMAL GAIT REPORT") and "efficiency" in text and "budget" in text
    data = json.loads(optimal_report(heisenberg, gait, "json", x0=[0, 0, 0]))
    assert data["kind"] == "gait" and data["x0"] == [0.0, 0.0, 0.0]
    assert set(optimal_figures(heisenberg, gait, x0=[0, 0, 0])) == {"controls", "shape", "history"}


def test_bad_arguments(heisenberg, loop):
    with pytest.raises(lc.InvalidInputError, match="fmt"):
        optimal_report(heisenberg, loop, "pdf")
    with pytest.raises(lc.InvalidInputError, match="OptimalStrokeResult"):
        optimal_report(heisenberg, "nope")
    with pytest.raises(lc.InvalidInputError, match="do not pass it"):
        optimal_report(heisenberg, loop, x0=[0, 0, 0])


def test_missing_matplotlib(heisenberg, loop, monkeypatch):
    for mod in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, mod)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(lc.OptionalDependencyError, match="plots"):
        optimal_report(heisenberg, loop, "html")
    with pytest.raises(lc.OptionalDependencyError, match="plots"):
        optimal_figures(heisenberg, loop)
    assert optimal_report(heisenberg, loop, "text")  # the plain formats need no matplotlib


def test_shape_coordinates_are_the_actuated_ones(heisenberg):
    from liecontrol.report._optimal_figures import actuated_coordinates

    assert actuated_coordinates(heisenberg, np.array([0.3, -0.2, 0.0]), {}) == [0, 1]


@pytest.mark.slow
def test_purcell_wall_every_format():
    swimmer = lc.load_system("purcell-wall")
    x0 = swimmer.point({"y": 2.0})
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # converges: no warning
        res = lc.optimal_stroke(swimmer, x0, direction=[0, 1, 0, 0, 0], size=1e-3, segments=6, closed=True,
                                substeps=2)
    assert res.converged
    text = optimal_report(swimmer, res)
    assert "physical plane: (x, y, theta); wall at y = 0" in text and "validity" in text
    assert json.loads(optimal_report(swimmer, res, "json"))["report"]["system"]["wall"] == 0.0
    assert optimal_report(swimmer, res, "markdown").startswith("## Optimal stroke: purcell-wall")
    page = optimal_report(swimmer, res, "html")
    assert len(_images(page)) == 4  # controls, shape (alpha_m, alpha_p), plane, history
    figs = optimal_figures(swimmer, res)
    assert set(figs) == {"controls", "shape", "plane", "history"}
