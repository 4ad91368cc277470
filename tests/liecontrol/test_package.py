"""The package's public surface: one version, lazy names listed, every exported name resolvable, every
public return type exported, exceptions from one module with consistent bases."""

from __future__ import annotations

import importlib
import importlib.metadata
import inspect
import re
import sys
import tomllib
from pathlib import Path

import pytest

import liecontrol as lc

ROOT = Path(__file__).resolve().parents[2]
PUBLIC_MODULES = ("liecontrol", "liecontrol.report", "liecontrol.symbolic")


def test_version_has_one_source():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in meta["project"] and "version" in meta["project"]["dynamic"]
    assert meta["tool"]["setuptools"]["dynamic"]["version"]["attr"] == "liecontrol._version.__version__"
    from liecontrol._version import __version__

    assert lc.__version__ == __version__ == importlib.metadata.version("liecontrol")
    written = [p for p in ROOT.joinpath("liecontrol").rglob("*.py") if re.search(r"__version__\s*=", p.read_text())]
    assert [p.name for p in written] == ["_version.py"]


def test_dir_lists_the_lazy_names_without_importing_them():
    code = (
        "import sys, liecontrol; names = dir(liecontrol); "
        "assert 'closed_form' in names and 'ClosedForm' in names and 'SimplificationTimeout' in names; "
        "assert 'sympy' not in sys.modules, 'dir() imported SymPy'"
    )
    import subprocess

    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.parametrize("module", PUBLIC_MODULES)
def test_every_exported_name_resolves(module):
    mod = importlib.import_module(module)
    for name in mod.__all__:
        assert getattr(mod, name) is not None, f"{module}.{name}"
    assert len(set(mod.__all__)) == len(mod.__all__), f"{module}.__all__ has duplicates"


def _liecontrol_classes() -> dict[str, type]:
    """Every class defined in a liecontrol module, by name."""
    out: dict[str, type] = {}
    for name, mod in list(sys.modules.items()):
        if not name.startswith("liecontrol") or mod is None:
            continue
        for attr, value in vars(mod).items():
            if inspect.isclass(value) and (value.__module__ or "").startswith("liecontrol"):
                out.setdefault(value.__name__, value)
    return out


def test_every_public_return_type_is_exported():
    for module in PUBLIC_MODULES:
        importlib.import_module(module)
    classes = _liecontrol_classes()
    exported = {id(getattr(importlib.import_module(m), n)) for m in PUBLIC_MODULES for n in importlib.import_module(m).__all__}
    missing = []
    for module in PUBLIC_MODULES:
        mod = importlib.import_module(module)
        for name in mod.__all__:
            obj = getattr(mod, name)
            callables = [obj]
            if inspect.isclass(obj):
                callables = [m for a, m in vars(obj).items() if not a.startswith("_") and inspect.isfunction(m)]
                callables += [m.fget for a, m in vars(obj).items() if isinstance(m, property) and not a.startswith("_")]
            for fn in callables:
                if not callable(fn):
                    continue
                ann = getattr(fn, "__annotations__", {}).get("return")
                if ann is None:
                    continue
                for ident in re.findall(r"[A-Za-z_][A-Za-z0-9_]*", str(ann)):
                    cls = classes.get(ident)
                    if cls is not None and id(cls) not in exported and not ident.startswith("_"):
                        missing.append(f"{module}.{name}: returns {ident} ({cls.__module__})")
    assert not missing, "\n".join(sorted(set(missing)))


def test_exceptions_live_in_one_module():
    from liecontrol import _errors

    for name in _errors.__all__:
        cls = getattr(_errors, name)
        assert getattr(lc, name) is cls, f"liecontrol.{name} is not liecontrol._errors.{name}"
        # errors derive from LieControlError; the one warning class is a UserWarning
        assert issubclass(cls, lc.LieControlError) or (name == "ConvergenceWarning" and issubclass(cls, UserWarning))
    # every exception a public module exports is one of _errors' (internal signals may live elsewhere)
    for module in PUBLIC_MODULES + ("liecontrol.checks", "liecontrol.catalog"):
        mod = importlib.import_module(module)
        for name in getattr(mod, "__all__", ()):
            obj = getattr(mod, name)
            if inspect.isclass(obj) and issubclass(obj, BaseException):
                assert obj.__module__ == "liecontrol._errors", f"{module}.{name} is defined in {obj.__module__}"


def test_exception_bases_are_consistent():
    # bad input and missing extras -> exit status 2 in the CLI; failed computations -> 1
    assert issubclass(lc.OptionalDependencyError, lc.InvalidInputError)
    assert issubclass(lc.OptionalDependencyError, ImportError)
    assert issubclass(lc.SimplificationTimeout, TimeoutError)
    assert not issubclass(lc.SimplificationTimeout, ValueError)
    assert issubclass(lc.SimulationError, RuntimeError) and issubclass(lc.SteeringError, RuntimeError)
    from liecontrol.report import MissingDependencyError

    assert MissingDependencyError is lc.OptionalDependencyError
    err = lc.OptionalDependencyError("HTML reports draw figures with matplotlib", extra="plots")
    assert "pip install 'liecontrol[plots]'" in str(err) and err.extra == "plots"
