"""The registry of named systems (entry-point group ``liecontrol.systems``)."""

import pytest

import liecontrol as lc
from liecontrol import ParameterError, UnknownSystemError


def test_catalog_is_registered():
    systems = lc.available_systems()
    for name in ["unicycle", "heisenberg", "martinet", "chained"]:
        assert name in systems and systems[name]
    assert list(systems) == sorted(systems)


def test_load_system_builds_each_catalog_entry():
    for name in ["unicycle", "heisenberg", "martinet", "chained"]:
        sys_ = lc.load_system(name)
        assert isinstance(sys_, lc.DriftlessSystem)
        assert sys_.n_inputs == 2


def test_structural_option():
    assert lc.load_system("chained", n=6).dimension == 6
    with pytest.raises(ParameterError, match="integer >= 2"):
        lc.load_system("chained", n=1)
    with pytest.raises(ParameterError, match="integer >= 2"):
        lc.load_system("chained", n=2.5)


def test_unknown_names_list_the_valid_ones():
    with pytest.raises(UnknownSystemError, match="unknown system 'nope'.*heisenberg"):
        lc.load_system("nope")
    with pytest.raises(ParameterError, match=r"unknown parameter\(s\) m for system 'chained' .*; parameters: "
                                             r"\(none\); builder options: n$"):
        lc.load_system("chained", m=3)


def test_unknown_parameter_lists_parameters_and_options_once_without_internal_names():
    with pytest.raises(ParameterError) as info:
        lc.load_system("purcell-wall", foo=1)
    message = str(info.value)
    params = message.split("parameters: ")[1].split(";")[0].split(", ")
    options = message.split("builder options: ")[1].split(", ")
    assert params == ["L_m", "L_0", "L_p", "r", "mu"]
    assert "name" not in options and "nodes" in options and not set(options) & set(params)
    assert len(options) == len(set(options))
    assert lc.load_system("purcell-wall", name="renamed").name == "renamed"  # internal options still work


def test_builder_options_with_defaults():
    def build(n=3, *, k=1.0, name=None, tol=None):
        return None

    plugin = lc.SystemPlugin(build, "demo")
    assert plugin.options() == ("n", "k", "name", "tol")
    assert plugin.builder_options() == {"n": 3, "k": 1.0, "tol": None}
    assert plugin.builder_options(exclude=["k"]) == {"n": 3, "tol": None}
    assert lc.SystemPlugin(build, "demo", internal=("name", "tol")).builder_options() == {"n": 3, "k": 1.0}


def test_plugin_options():
    plugin = lc.SystemPlugin(lambda n=3, *, k=1.0: None, "demo")
    assert plugin.options() == ("n", "k")
