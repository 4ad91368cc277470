"""Usability of the command line: missing matplotlib, ``sweep --plot`` paths, the sweep table, ``systems``, and
process pools whose workers build the system once."""

from __future__ import annotations

import json
import os
import pickle
import re
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import liecontrol as lc
from liecontrol import _sweep
from liecontrol._sweep_tasks import SweepTask, SystemPool, SystemRef, execute, process_pool
from liecontrol.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def no_matplotlib(monkeypatch):
    """matplotlib cannot be imported (as after an install without it)."""
    for mod in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, mod)
    monkeypatch.setitem(sys.modules, "matplotlib", None)


@pytest.fixture
def no_sweep(monkeypatch):
    """The sweep must not be computed (the command is to stop before)."""

    def refuse(*args, **kwargs):
        raise AssertionError("the sweep was computed")

    monkeypatch.setattr(_sweep, "sweep", refuse)


# --------------------------------------------------------------------------- matplotlib


def test_sweep_plot_without_matplotlib_exits_2_before_computing(capsys, tmp_path, no_matplotlib, no_sweep):
    code, out, err = run(capsys, "sweep", "heisenberg", "--vary", "x=0:1:3", "--plot", str(tmp_path / "m.png"),
                         "-o", str(tmp_path / "t.txt"))
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "--plot draws figures with matplotlib, which is not installed" in err
    assert "pip install" in err
    assert list(tmp_path.iterdir()) == []


def test_matplotlib_is_a_dependency():
    import tomllib
    from pathlib import Path

    meta = tomllib.loads((Path(__file__).resolve().parents[2] / "pyproject.toml").read_text())
    deps = [d.split(">")[0].split("=")[0].strip() for d in meta["project"]["dependencies"]]
    assert "matplotlib" in deps
    assert meta["project"]["optional-dependencies"]["plots"] == ["matplotlib>=3.7,<4"]  # the old extra still works


# --------------------------------------------------------------------------- --plot paths


def test_plot_into_an_existing_directory(capsys, tmp_path):
    code, out, err = run(capsys, "sweep", "heisenberg", "--vary", "x=0:1:3", "--plot", str(tmp_path))
    assert code == 0 and err == ""
    assert (tmp_path / "sweep.png").stat().st_size > 0
    assert not tmp_path.with_suffix(".png").exists()
    assert out.rstrip().endswith(f"plot written to {tmp_path / 'sweep.png'}")


def test_plot_name_without_extension_and_non_text_formats(capsys, tmp_path):
    code, out, err = run(capsys, "sweep", "heisenberg", "--vary", "x=0:1:3", "--plot", str(tmp_path / "map"),
                         "--format", "csv")
    assert code == 0 and out.startswith("x,rank,")  # the CSV on stdout stays clean
    assert err == f"liecontrol: plot written to {tmp_path / 'map.png'}\n"
    assert (tmp_path / "map.png").is_file()


@pytest.mark.parametrize(
    "plot, output, match",
    [
        ("m.txt", None, "not an image format; use one of .*\\.png"),
        ("nodir/", None, "the directory 'nodir/' does not exist"),
        ("m.png", ".", "-o: '.' is a directory"),
        ("m.png", "m.png", "name the same file"),
    ],
)
def test_bad_plot_or_output_paths_exit_2_before_computing(capsys, tmp_path, monkeypatch, no_sweep, plot, output,
                                                          match):
    monkeypatch.chdir(tmp_path)
    argv = ["sweep", "heisenberg", "--vary", "x=0:1:3", "--plot", plot] + (["-o", output] if output else [])
    code, out, err = run(capsys, *argv)
    assert code == 2 and err.count("\n") == 1
    assert re.search(match, err), err
    assert list(tmp_path.iterdir()) == []


def test_no_output_file_when_the_plot_fails(capsys, tmp_path, monkeypatch):
    def fail(self, path, quantity=None):
        raise lc.InvalidInputError("`path`: cannot write it")

    monkeypatch.setattr(lc.SweepResult, "plot", fail)
    code, _, err = run(capsys, "sweep", "heisenberg", "--vary", "x=0:1:3", "--plot", str(tmp_path / "m.png"),
                       "-o", str(tmp_path / "t.txt"))
    assert code == 2 and "cannot write it" in err
    assert list(tmp_path.iterdir()) == []


def test_no_plot_left_when_the_output_fails(capsys, tmp_path, monkeypatch):
    from liecontrol._cli import common, maps

    def fail(text, output):
        raise common.UsageError(f"cannot write {output!r}: disk full")

    monkeypatch.setattr(maps, "emit", fail)
    code, _, err = run(capsys, "sweep", "heisenberg", "--vary", "x=0:1:3", "--plot", str(tmp_path / "m.png"),
                       "-o", str(tmp_path / "t.txt"))
    assert code == 2 and "disk full" in err
    assert list(tmp_path.iterdir()) == []


def test_library_plot_path_rules(tmp_path):
    result = lc.sweep(lc.load_system("heisenberg"), {"x": [0.0, 1.0]}, progress=False)
    assert result.plot(tmp_path / "a") == tmp_path / "a.png" and (tmp_path / "a.png").is_file()
    with pytest.raises(lc.InvalidInputError, match="is a directory"):
        result.plot(tmp_path)
    with pytest.raises(lc.InvalidInputError, match="not an image format"):
        result.plot(tmp_path / "a.csv")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png"]


# --------------------------------------------------------------------------- the sweep table


def test_rank_sweep_prints_a_table_of_the_grid(capsys):
    code, out, err = run(capsys, "sweep", "martinet", "--vary", "y=-1:1:3", "--vary", "x=0:1:2")
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert lines[0].startswith("SweepResult(rank test of 'martinet' over y[3] × x[2] (6 points)")
    assert lines[2].split() == ["y", "x", "rank", "full", "rank", "at", "depth", "growth", "min", "singular", "value"]
    rows = [line.split(None, 4) for line in lines[4:]]
    assert len(rows) == 6
    assert rows[2][:4] == ["0", "0", "3", "3"] and "(2, 2, 3)" in rows[2][4]  # singular at y = 0
    assert rows[0][:4] == ["-1", "0", "3", "2"] and "(2, 3)" in rows[0][4]


def test_large_grids_are_truncated_with_a_note(capsys):
    code, out, _ = run(capsys, "sweep", "heisenberg", "--vary", "x=0:1:5", "--vary", "y=0:1:6", "--rows", "4")
    lines = out.splitlines()
    body = lines[4:]
    assert code == 0 and len(body) == 5
    assert body[2] == "… 26 rows omitted; --format csv (or --rows 0) gives every row"
    assert body[0].split()[:2] == ["0", "0"] and body[-1].split()[:2] == ["1", "1"]
    code, out, _ = run(capsys, "sweep", "heisenberg", "--vary", "x=0:1:5", "--vary", "y=0:1:6", "--rows", "0")
    assert len(out.splitlines()) == 4 + 30 and "omitted" not in out
    assert run(capsys, "sweep", "heisenberg", "--vary", "x=0:1:5", "--rows", "-1")[0] == 2


def test_stroke_sweep_table_and_invalid_points():
    wall = lc.load_system("purcell-wall")
    res = lc.sweep(wall, {"y": [-0.5, 2.0]}, depth=2, progress=False)
    text = str(res)
    assert text.startswith(repr(res))
    assert text.splitlines()[2].split()[-1] == "note"
    invalid, ok = text.splitlines()[4:]
    assert invalid.split() == ["-0.5", "-", "-", "-", "-", "invalid"]
    assert ok.split()[:2] == ["2", "3"]
    uni = lc.load_system("unicycle")
    moved = lc.sweep(uni, {"theta": [0.0, 1.0]}, stroke=lc.commutator_stroke(uni, "[drive,turn]", 0.1), progress=False)
    lines = moved.table().splitlines()
    assert lines[2].split() == ["theta", "delta_x", "delta_y", "delta_theta"]
    assert float(lines[4].split()[2]) == pytest.approx(moved["delta_y"][0], rel=1e-5)
    with pytest.raises(lc.InvalidInputError, match="max_rows"):
        moved.table(-1)


# --------------------------------------------------------------------------- systems


def test_systems_lists_states_inputs_parameters_and_options(capsys):
    code, out, err = run(capsys, "systems")
    assert code == 0 and err == ""
    block = out.split("purcell-wall  ", 1)[1].split("\npurcell-wall-linearized", 1)[0]
    assert "states: x, y, theta, alpha_m, alpha_p; inputs: h_m, h_p" in block
    assert "parameters: L_m=1, L_0=1, L_p=1, r=0.01, mu=1" in block
    options = block.split("builder options: ")[1].split("\n")[0].split(", ")
    assert "nodes=24" in options and not any(o.startswith(("name", "L_m", "r=", "mu")) for o in options)
    assert "builder options: n=4" in out.split("chained", 1)[1].split("heisenberg", 1)[0]
    assert "'liecontrol systems NAME'" in out


def test_one_system_in_detail_and_as_json(capsys):
    code, out, _ = run(capsys, "systems", "purcell-wall")
    assert code == 0
    assert "states (default point)  x=0, y=2, theta=0, alpha_m=0, alpha_p=0" in out
    assert "wall_clearance:" in out and "input metric            yes" in out
    code, out, _ = run(capsys, "systems", "chained", "--format", "json")
    info = json.loads(out)
    assert info["parameters"] == {} and info["options"] == {"n": 4} and info["inputs"] == ["g1", "g2"]
    code, out, _ = run(capsys, "systems", "--format", "json")
    assert {i["name"] for i in json.loads(out)} >= {"unicycle", "purcell-wall"}
    code, _, err = run(capsys, "systems", "nope")
    assert code == 2 and "unknown system 'nope'" in err


def test_unknown_param_lists_parameters_and_builder_options_once(capsys):
    code, _, err = run(capsys, "rank", "purcell-wall", "--param", "foo=1")
    assert code == 2 and err.count("\n") == 1
    assert "parameters: L_m, L_0, L_p, r, mu; builder options: L, lam, nodes, max_nodes" in err  # no ratio near a wall
    assert "name" not in err.split("builder options:")[1]


# --------------------------------------------------------------------------- process pools


def _identity(system):
    """In a worker: which process and which object received the system."""
    return os.getpid(), id(system), os.environ.get("LIECONTROL_THREADS")


def _growth(system, y):
    return lc.rank_test(system, {"y": y}).growth_vector


def test_process_pool_workers_build_the_system_once():
    heis = lc.load_system("heisenberg")
    with process_pool(heis, 1) as pool:
        first, second = pool.submit(_identity, heis).result(), pool.submit(_identity, system=heis).result()
        assert first == second and first[2] == "1"  # the same copy in the worker, one CasADi thread there
        assert list(pool.map(_growth, [heis, heis], [0.0, 1.0])) == [(2, 3), (2, 3)]
        serial = lc.sweep(heis, {"x": np.linspace(0, 1, 6)}, progress=False)
        pooled = lc.sweep(heis, {"x": np.linspace(0, 1, 6)}, executor=pool, chunk_size=2, progress=False)
        assert (serial["rank"] == pooled["rank"]).all()
        assert np.array_equal(serial["min_singular_value"], pooled["min_singular_value"])
        other = lc.load_system("unicycle")
        assert pool.reference(other) is None and pool.reference(heis) is not None
        assert pool.submit(_identity, other).result()[1] != first[1]  # other systems travel as usual
    with ProcessPoolExecutor(1) as plain:  # without the initializer every task gets a new object
        assert plain.submit(_identity, heis).result()[1] != plain.submit(_identity, heis).result()[1]


def test_sweep_tasks_travel_by_reference_on_process_pools():
    heis = lc.load_system("heisenberg")
    task = SweepTask(_growth, heis, np.zeros((1, 3)), np.zeros((0, 1)))
    seen: list[SweepTask] = []

    class Recorder(ProcessPoolExecutor):  # records what it is given, runs nothing
        def submit(self, fn, /, *args, **kwargs):
            seen.append(args[0])
            if len(seen) == 2:
                raise KeyboardInterrupt
            return super().submit(int)

    with Recorder(1) as plain, pytest.raises(KeyboardInterrupt):
        execute([task, task], plain, False, "test")
    ref = seen[0].system
    assert isinstance(ref, SystemRef) and ref.payload is not None  # a plain pool: built by a worker's first task
    assert seen[1].system is ref
    with process_pool(heis, 1) as pool:  # no worker is started: nothing is submitted
        assert isinstance(pool, SystemPool) and pool.reference(heis).payload is None
        assert pool.reference(lc.load_system("heisenberg")).key == pool.reference(heis).key  # an equal system
    with pytest.raises(RuntimeError, match="does not have the system"):
        pickle.loads(pickle.dumps(SystemRef("0" * 64)))


def test_process_pool_bad_arguments():
    with pytest.raises(lc.InvalidInputError, match="workers"):
        process_pool(lc.load_system("heisenberg"), 0)
    for bad in (["heisenberg"], 3, ()):
        with pytest.raises(lc.InvalidInputError, match="DriftlessSystem"):
            process_pool(bad, 1)


def test_cli_workers_give_the_serial_result(capsys):
    argv = ["sweep", "heisenberg", "--vary", "x=0:1:4", "--format", "csv"]
    assert run(capsys, *argv, "--workers", "1") == run(capsys, *argv)
