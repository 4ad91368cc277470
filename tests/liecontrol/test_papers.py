"""The paper-plugin contract (``liecontrol.PaperPlugin``) and the registry ``liecontrol.papers``."""

from __future__ import annotations

import json
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest

import liecontrol as lc
from liecontrol import _papers
from liecontrol.cli import main


class TinyPaper(lc.PaperPlugin):
    """A minimal plugin: two claims, two files whose names only it knows."""

    name = "tiny"
    title = "A tiny paper (A. Author)"
    description = "two claims, two files"

    def reproduce(self, out_dir, *, grid="default"):
        if grid not in ("quick", "default"):
            raise lc.InvalidInputError(f"unknown grid {grid!r}")
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        claims = [lc.Claim("sum", "1 + 1 = 2", "2", 2.0, True, f"computed 1 + 1 on grid {grid}"),
                  lc.Claim("odd", "2 is odd", "odd", "even", False, "2 = 2·1")]
        files = [out / "tiny-table.txt", out / "tiny-data.bin"]
        for f in files:
            f.write_text(grid)
        return lc.PaperResult(claims, files)


class Broken:
    """Not a PaperPlugin."""


@pytest.fixture
def registry(monkeypatch):
    """The entry-point group with the fake plugins of this module (and no other)."""

    def install(**targets):
        eps = {name: EntryPoint(name, f"{__name__}:{attr}", _papers.ENTRY_POINT_GROUP) for name, attr in targets.items()}
        monkeypatch.setattr(_papers, "_entry_points", lambda: eps)

    return install


TINY = TinyPaper()


def test_the_abstract_method_is_enforced():
    class NoReproduce(lc.PaperPlugin):
        name = "none"

    with pytest.raises(TypeError, match="reproduce"):
        NoReproduce()
    assert TINY.reproduce.__func__ is TinyPaper.reproduce


def test_paper_result_to_dict_and_sequence_of_claims(tmp_path):
    result = TINY.reproduce(tmp_path, grid="quick")
    d = result.to_dict()
    assert set(d) == {"claims", "files"}
    assert d["files"] == [str(tmp_path / "tiny-table.txt"), str(tmp_path / "tiny-data.bin")]
    assert d["claims"][0] == {"id": "sum", "claim": "1 + 1 = 2", "paper": "2", "model": 2.0, "agrees": True,
                              "evidence": "computed 1 + 1 on grid quick"}
    assert json.loads(json.dumps(d)) == d
    assert result.agreeing == 1 and len(result) == 2 and result[1].id == "odd"
    assert [c.id for c in result] == ["sum", "odd"]
    assert result == list(result.claims) and list(result.claims) == result  # what reproduce returned before
    assert all(isinstance(f, Path) for f in result.files)
    assert [lc.Claim(**c) for c in d["claims"]] == result
    with pytest.raises(lc.InvalidInputError, match="liecontrol.Claim"):
        lc.PaperResult([{"id": "x"}])


def test_load_paper_and_available_papers(registry):
    registry(tiny="TINY", other="TinyPaper")
    assert lc.load_paper("tiny") is TINY
    assert isinstance(lc.load_paper("other"), TinyPaper)  # a class is instantiated
    assert lc.available_papers() == {"other": "two claims, two files", "tiny": "two claims, two files"}
    with pytest.raises(lc.UnknownPaperError, match="several papers are registered; name one of: other, tiny"):
        lc.load_paper()


def test_unknown_paper_names_the_registered_ones(registry):
    registry(tiny="TINY", broken="Broken")
    with pytest.raises(lc.UnknownPaperError, match=r"unknown paper 'nope'; the registered papers are: broken, tiny"):
        lc.load_paper("nope")
    assert issubclass(lc.UnknownPaperError, lc.InvalidInputError) and issubclass(lc.UnknownPaperError, LookupError)
    with pytest.raises(lc.InvalidInputError, match="must point to a liecontrol.PaperPlugin instance, got type"):
        lc.load_paper("broken")
    assert lc.available_papers()["broken"].startswith("(cannot be loaded:")
    registry()
    with pytest.raises(lc.UnknownPaperError, match="no paper reproduction is registered"):
        lc.load_paper()


def test_the_real_entry_point_is_a_paper_plugin():
    paper = lc.load_paper("purcell-wall")
    assert isinstance(paper, lc.PaperPlugin) and paper.name == "purcell-wall"
    assert "purcell-wall" in lc.available_papers()


def test_cli_runs_a_plugin_without_knowing_its_files(registry, capsys, tmp_path):
    registry(tiny="TINY")
    out = tmp_path / "o"
    assert main(["paper", "-o", str(out), "--quick"]) == 0
    printed, err = capsys.readouterr()
    assert err == ""
    assert printed.startswith("A tiny paper (A. Author): 1 of 2 claims agree with the model; wrote ")
    assert f"{out / 'tiny-table.txt'} and {out / 'tiny-data.bin'}" in printed
    assert (out / "tiny-table.txt").read_text() == "quick"
    assert main(["paper", "tiny", "-o", str(out)]) == 0
    assert (out / "tiny-data.bin").read_text() == "default"


def test_cli_errors(registry, capsys, tmp_path):
    registry(tiny="TINY", other="TinyPaper")
    assert main(["paper", "-o", str(tmp_path)]) == 2
    assert "several papers are registered; name one of: other, tiny" in capsys.readouterr().err
    assert main(["paper", "nope", "-o", str(tmp_path)]) == 2
    assert "unknown paper 'nope'; the registered papers are: other, tiny" in capsys.readouterr().err
    registry()
    assert main(["paper", "-o", str(tmp_path)]) == 2
    assert "no paper reproduction is registered (entry-point group 'liecontrol.papers')" in capsys.readouterr().err


class NeedsNothing(TinyPaper):
    """A plugin that draws no figures."""

    name = "plain"
    requires = ()


class NeedsMissing(TinyPaper):
    name = "missing"
    requires = ("liecontrol_no_such_module",)


class Fails(TinyPaper):
    name = "fails"

    def reproduce(self, out_dir, *, grid="default"):
        raise RuntimeError("a bug in the plugin")


CALLS: list[str] = []


class Counted(TinyPaper):
    name = "counted"

    def reproduce(self, out_dir, *, grid="default"):
        CALLS.append(grid)
        return super().reproduce(out_dir, grid=grid)


COUNTED, PLAIN, MISSING, FAILS = Counted(), NeedsNothing(), NeedsMissing(), Fails()


@pytest.fixture
def no_matplotlib(monkeypatch):
    """matplotlib cannot be imported (as after a plain install without it)."""
    import sys

    for mod in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, mod)
    monkeypatch.setitem(sys.modules, "matplotlib", None)


def test_paper_without_matplotlib_exits_2_before_computing_and_writes_nothing(registry, capsys, tmp_path,
                                                                              no_matplotlib):
    registry(counted="COUNTED")
    CALLS.clear()
    out = tmp_path / "new" / "dir"
    assert main(["paper", "-o", str(out), "--quick"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("liecontrol: error: paper counted draws figures with matplotlib")
    assert "pip install" in err
    assert CALLS == [] and not (tmp_path / "new").exists()


def test_paper_requirements_are_the_plugins(registry, capsys, tmp_path, no_matplotlib):
    assert lc.PaperPlugin.requires == ("matplotlib",)
    registry(plain="PLAIN", missing="MISSING")
    assert main(["paper", "plain", "-o", str(tmp_path / "a"), "--quick"]) == 0  # needs no matplotlib
    capsys.readouterr()
    assert main(["paper", "missing", "-o", str(tmp_path / "b")]) == 2
    assert "needs the package liecontrol_no_such_module" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()


def test_a_failed_reproduction_leaves_no_empty_directory(registry, capsys, tmp_path):
    registry(fails="FAILS")
    kept = tmp_path / "kept"
    kept.mkdir()
    assert main(["paper", "-o", str(kept / "x" / "y")]) == 1
    assert "a bug in the plugin" in capsys.readouterr().err
    assert kept.is_dir() and not (kept / "x").exists()  # made by the command, removed; the existing one kept
    (tmp_path / "file").write_text("")
    assert main(["paper", "-o", str(tmp_path / "file")]) == 2
    assert "is not a directory" in capsys.readouterr().err
