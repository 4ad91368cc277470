"""Results that miss their tolerance say so: closed forms that fail (or escape) their numeric check, rank
certificates that fail, warnings of the library on the command line.

The convention (liecontrol/_errors.py, liecontrol/cli.py): the API warns :class:`liecontrol.ConvergenceWarning`
or raises :class:`liecontrol.ConvergenceError`; the command prints the result and exits with status 3.
"""

from __future__ import annotations

import dataclasses
import warnings

import pytest

import liecontrol as lc
import liecontrol._cli.info as cli_info
import liecontrol.symbolic._closed_form as cf_module
from liecontrol.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def unverifiable(monkeypatch):
    """The numeric check finds the form off by 10 % (as a misread constant would make it)."""
    monkeypatch.setattr(cf_module, "_verify", lambda *a, **k: 0.1)


@pytest.fixture
def uncheckable(monkeypatch):
    """No random point allows a numeric check."""
    monkeypatch.setattr(cf_module, "_verify", lambda *a, **k: None)


def test_a_closed_form_that_fails_its_check_raises_with_the_form(unverifiable):
    with pytest.raises(lc.ConvergenceError, match="failed its numeric check.*0.1") as info:
        lc.closed_form(lc.load_system("heisenberg"), "[f,g]", at={"x": 0, "y": 0, "z": 0})
    assert info.value.result is not None and info.value.result.verified == 0.1
    # verify=False is the documented way to get it anyway, without a check
    form = lc.closed_form(lc.load_system("heisenberg"), "[f,g]", at={"x": 0, "y": 0, "z": 0}, verify=False)
    assert form.verified is None


def test_a_closed_form_that_could_not_be_checked_warns(uncheckable):
    with pytest.warns(lc.ConvergenceWarning, match="could not be checked numerically"):
        lc.closed_form(lc.load_system("heisenberg"), "[f,g]", at={"x": 0, "y": 0, "z": 0})


def test_brackets_closed_form_that_fails_its_check_exits_3(capsys, unverifiable):
    for fmt in ("text", "markdown", "json", "latex"):  # the section that says so is printed, then status 3
        code, out, err = run(capsys, "brackets", "heisenberg", "--closed-form", "--word", "[f,g]", "--format", fmt)
        assert code == 3 and "failed its numeric check" in out, fmt
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("liecontrol: error: --closed-form: the closed form failed")


def test_brackets_closed_form_unchecked_is_printed_and_exits_3(capsys, uncheckable):
    for fmt in ("text", "markdown", "json", "latex"):
        code, out, err = run(capsys, "brackets", "heisenberg", "--closed-form", "--word", "[f,g]", "--format", fmt)
        assert code == 3, fmt
        assert "could not be checked numerically" in err and "Traceback" not in err
        assert err.startswith("liecontrol: error:")
        if fmt != "json":
            assert "NOT CHECKED" in out, fmt
        else:
            assert '"verified": null' in out


def test_rank_report_shows_a_failed_check_and_exits_3(capsys, unverifiable):
    for fmt in ("text", "json"):
        code, out, err = run(capsys, "rank", "heisenberg", "--closed-form", "--format", fmt)
        assert code == 3, fmt
        assert "failed its numeric check" in out, fmt  # the section says so in every format
        assert err.startswith("liecontrol: error: --closed-form: the closed form failed its numeric check")
        assert len(err.strip().splitlines()) == 1


def test_a_failed_rank_certificate_exits_3(capsys, monkeypatch):
    real = cli_info.rank_test

    def uncertified(*args, **kwargs):
        rep = real(*args, **kwargs)
        return dataclasses.replace(rep, decision="uncertified", certificate="the 3×3 minor's enclosure contains 0")

    monkeypatch.setattr(cli_info, "rank_test", uncertified)
    code, out, err = run(capsys, "rank", "heisenberg", "--exact")
    assert code == 3 and out  # the report is printed all the same
    assert err.strip() == "liecontrol: error: --exact: the rank could not be certified (the 3×3 minor's enclosure contains 0)"
    code, _, err = run(capsys, "rank", "heisenberg")  # without --exact no certificate was asked for
    assert code == 0 and err == ""


def test_library_warnings_become_one_line_each(capsys, monkeypatch):
    """A UserWarning of the library is one 'liecontrol: warning:' line, not Python's two-line format; a
    ConvergenceWarning of a command that did not report it turns the status into 3."""
    real = cli_info.rank_test

    def noisy(*args, **kwargs):
        warnings.warn("something to know", UserWarning)
        warnings.warn("something to know", UserWarning)  # once per message
        warnings.warn("numpy says", DeprecationWarning)  # libraries' deprecation notices are not ours
        return real(*args, **kwargs)

    monkeypatch.setattr(cli_info, "rank_test", noisy)
    code, out, err = run(capsys, "rank", "heisenberg")
    assert code == 0 and err == "liecontrol: warning: something to know\n"

    def missed(*args, **kwargs):
        warnings.warn("missed by 3 %", lc.ConvergenceWarning)
        return real(*args, **kwargs)

    monkeypatch.setattr(cli_info, "rank_test", missed)
    code, out, err = run(capsys, "rank", "heisenberg")
    assert code == 3 and out and err == "liecontrol: error: missed by 3 %\n"


def test_a_parameter_named_in_a_value_takes_its_default_there_too():
    """Found by fuzzing: ``--at x=a`` on three-sphere (``a`` its sphere radius) left ``a`` a free symbol in x while
    the fields used a's default, and the numeric check failed by 1.5e-3. The documented rule — a parameter neither
    given nor kept takes its default — now holds in the values as well: x = a = 1/10, and the check passes."""
    system = lc.load_system("three-sphere")
    form = lc.closed_form(system, "h1", at={"x": "a", "L1": 1, "L2": 1})
    assert form.verified is not None and form.verified < 1e-12
    assert "a" not in form.symbols
    reference = lc.closed_form(system, "h1", at={"x": system.param_defaults["a"], "L1": 1, "L2": 1})
    assert form.expr == reference.expr
    kept = lc.closed_form(system, "h1", at={"x": "a", "L1": 1, "L2": 1}, keep=["a"])  # kept: one symbol a
    assert "a" in kept.symbols and kept.verified < 1e-12
