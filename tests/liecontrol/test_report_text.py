"""The plain renderings the command line prints (report/_brackets_text, report/_synthesis_text) and the
results' data (``to_dict``) they are rendered from."""

from __future__ import annotations

import json

import numpy as np
import pytest

import liecontrol as lc
from liecontrol.catalog import HEISENBERG
from liecontrol.report import brackets_text, steer_text, synthesis_text


@pytest.fixture(scope="module")
def heisenberg():
    return HEISENBERG.build()


def test_brackets_text_json_carries_the_evaluated_values(heisenberg):
    point = np.array([0.3, -0.2, 0.5])
    words = ["f", "g", "[f,g]"]
    values = heisenberg.evaluate(words, point)
    data = json.loads(brackets_text(heisenberg, words, values, point, fmt="json"))
    assert [b["word"] for b in data["brackets"]] == words
    np.testing.assert_array_equal(np.array([b["value"] for b in data["brackets"]]), values)
    assert data["point"] == dict(zip(heisenberg.state_names, point.tolist()))


def test_brackets_text_tables(heisenberg):
    point = np.zeros(3)
    words = ["f", "[f,g]"]
    values = heisenberg.evaluate(words, point)
    text = brackets_text(heisenberg, words, values, point)
    assert text.splitlines()[0].startswith("brackets of 'heisenberg' at (")
    assert len(text.splitlines()) == 2 + len(words)
    md = brackets_text(heisenberg, words, values, point, fmt="markdown")
    assert md.splitlines()[0].startswith("| word |") and "`[f,g]`" in md
    with pytest.raises(lc.InvalidInputError, match="`fmt` must be one of 'text', 'markdown', 'json'"):
        brackets_text(heisenberg, words, values, point, fmt="html")


def test_synthesis_and_steering_render_their_data(heisenberg):
    x0 = np.zeros(3)
    direction = np.array([0.0, 0.0, 1.0])
    res = lc.synthesize(heisenberg, x0, direction, 1e-2)
    data = res.to_dict()
    assert data["converged"] is res.converged and data["words"] == list(res.words)
    assert lc.Stroke(**{k: data["stroke"][k] for k in ("durations", "controls")}).n_segments == res.n_segments
    json.dumps(data)  # serialisable
    text = synthesis_text(heisenberg, res, 1e-2, direction)
    assert "synthesized stroke for 'heisenberg'" in text and res.summary() in text
    assert synthesis_text(heisenberg, res, 1e-2, direction, fmt="markdown") == "```\n" + text + "\n```"
    goal = np.array([0.05, 0.0, 0.02])
    steered = lc.steer(heisenberg, x0, goal, progress=False)
    sdata = steered.to_dict()
    assert sdata["start"] == x0.tolist() and sdata["cycles"] == len(steered.steps)
    assert sdata["error"] == pytest.approx(np.linalg.norm(steered.final - goal))
    assert steer_text(heisenberg, steered).startswith("steered 'heisenberg' from (x=0, y=0, z=0)")
