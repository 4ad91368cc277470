"""Every public function, class and method documents its parameters (numpydoc), as python-control checks.

"Public" is what the packages export: the ``__all__`` of ``liecontrol``,
``liecontrol.report``, ``liecontrol.symbolic``, ``swimmers``, ``swimmers.drag``
and ``swimmers.paper``, and the public methods of the exported classes. A
callable with parameters (besides ``self``/``cls``) has a ``Parameters``
section (for a class: in the class docstring, or ``Attributes`` for a
dataclass, whose fields are its parameters) naming each of them;
``*args``/``**kwargs`` are documented as ``*args``/``**kwargs``.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re

import pytest

MODULES = ("liecontrol", "liecontrol.report", "liecontrol.symbolic", "liecontrol.checks", "swimmers", "swimmers.drag", "swimmers.paper")
SECTION = re.compile(r"^(\s*)(Parameters|Attributes|Other Parameters)\n\1-{3,}\n", re.M)
NEXT_SECTION = re.compile(r"^\s*[A-Z][A-Za-z ]+\n\s*-{3,}\s*$", re.M)


def documented_names(doc: str | None, sections: tuple[str, ...] = ("Parameters", "Other Parameters")) -> set[str]:
    """Names in the given numpydoc sections of ``doc``."""
    if not doc:
        return set()
    doc = inspect.cleandoc(doc)
    names: set[str] = set()
    for m in SECTION.finditer(doc):
        if m.group(2) not in sections:
            continue
        indent = len(m.group(1))
        body = doc[m.end():]
        nxt = NEXT_SECTION.search(body)
        body = body[: nxt.start()] if nxt else body
        for line in body.splitlines():
            if not line.strip() or len(line) - len(line.lstrip()) != indent:
                continue
            head = line.strip().split(" : ")[0]
            for part in head.split(","):
                part = part.strip()
                if part:
                    names.add(part)
    return names


def _params(fn) -> list[str]:
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return []
    out = []
    for p in sig.parameters.values():
        if p.name in ("self", "cls"):
            continue
        if p.kind is p.VAR_POSITIONAL:
            out.append(f"*{p.name}")
        elif p.kind is p.VAR_KEYWORD:
            out.append(f"**{p.name}")
        else:
            out.append(p.name)
    return out


def _missing(params: list[str], documented: set[str]) -> list[str]:
    bare = {d.lstrip("*") for d in documented}
    return [p for p in params if p not in documented and p.lstrip("*") not in bare]


def _public_objects():
    seen = set()
    for modname in MODULES:
        mod = importlib.import_module(modname)
        for name in getattr(mod, "__all__", ()):
            obj = getattr(mod, name)
            if id(obj) in seen or not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            seen.add(id(obj))
            yield f"{modname}.{name}", obj
            if inspect.isclass(obj) and not issubclass(obj, BaseException):
                for attr, member in vars(obj).items():
                    if attr.startswith("_") or not inspect.isfunction(member):
                        continue
                    yield f"{modname}.{name}.{attr}", member


OBJECTS = dict(_public_objects())


@pytest.mark.parametrize("qualname", sorted(OBJECTS))
def test_parameters_are_documented(qualname):
    obj = OBJECTS[qualname]
    if inspect.isclass(obj):
        if issubclass(obj, BaseException):
            return
        if dataclasses.is_dataclass(obj):
            params = [f.name for f in dataclasses.fields(obj) if f.init]
            documented = documented_names(obj.__doc__, ("Parameters", "Attributes", "Other Parameters"))
        else:
            init = obj.__dict__.get("__init__")
            params = _params(init) if init is not None and inspect.isfunction(init) else []
            documented = documented_names(obj.__doc__) | documented_names(getattr(init, "__doc__", None))
    else:
        params = _params(obj)
        documented = documented_names(inspect.getdoc(obj))  # an override inherits its base's documentation
    assert (inspect.getdoc(obj) or "").strip(), f"{qualname} has no docstring"
    missing = _missing(params, documented)
    assert not missing, f"{qualname}: parameters not documented in a numpydoc Parameters section: {missing}"


def test_parser_reads_numpydoc():
    doc = """Summary.

    Parameters
    ----------
    a, b : int
        Two.
    c
        Three.
    **kw
        Rest.

    Returns
    -------
    out : float
    """
    assert documented_names(doc) == {"a", "b", "c", "**kw"}
    assert _missing(["a", "b", "c", "**kw", "d"], documented_names(doc)) == ["d"]
