"""The layout rules of docs/architecture.md, enforced by walking the packages' syntax trees.

Naming rule (as in diffrax/equinox): a module whose name starts with an
underscore is private to its package (``liecontrol`` with its subpackages, or
``swimmers``); inside it, a name that sibling modules import carries no
underscore; a name with a leading underscore is used only in the file that
defines it. ``swimmers`` uses ``liecontrol``'s public API only. Module-level
imports form no cycle. No module is much over 800 lines.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("liecontrol", "swimmers")
MAX_LINES = 850  # "no module over about 800 lines"

# private attributes of other libraries' objects that are their public API
FOREIGN_PRIVATE = {"_replace", "_asdict", "_fields", "_field_defaults", "_make", "_getframe", "_exit", "_name_"}
# private attributes of other libraries without a public equivalent that gives identical results:
# SymPy's Add._from_args/Mul._from_args build a node without canonicalisation and without the cache
# (Add(..., evaluate=False) goes through both); mpmath's ivmpf._mpi_ are the raw end points of an
# interval (x.a and x.b are intervals, mpmath.mpf(x.a) rounds to the working precision)
FOREIGN_PRIVATE |= {"_from_args", "_mpi_"}


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            rel = path.relative_to(ROOT).with_suffix("")
            parts = list(rel.parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


MODULES = _modules()


def _package_of(module: str, path: Path) -> str:
    return module if path.name == "__init__.py" else module.rsplit(".", 1)[0]


def _resolve(module: str, path: Path, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = _package_of(module, path).split(".")
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _is_private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _imports(module: str, path: Path, toplevel_only: bool) -> list[tuple[str, list[str], int]]:
    """(imported module, imported names, line) for every import of our packages in the file."""
    tree = ast.parse(path.read_text())
    nodes = tree.body if toplevel_only else list(ast.walk(tree))
    out = []
    for node in nodes:
        if toplevel_only and isinstance(node, ast.If):  # `if TYPE_CHECKING:` blocks do not run
            continue
        if isinstance(node, ast.ImportFrom):
            target = _resolve(module, path, node)
            if target.split(".")[0] in PACKAGES:
                out.append((target, [a.name for a in node.names], node.lineno))
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] in PACKAGES:
                    out.append((a.name, [], node.lineno))
    return out


def _private_module_owner(target: str) -> str | None:
    """The package a private module (or a module inside a private one) belongs to, else None."""
    parts = target.split(".")
    for i, part in enumerate(parts):
        if _is_private(part):
            return ".".join(parts[:i])
    return None


def test_private_modules_are_imported_only_inside_their_package():
    bad = []
    for module, path in MODULES.items():
        for target, names, line in _imports(module, path, toplevel_only=False):
            candidates = [target] + [f"{target}.{n}" for n in names if f"{target}.{n}" in MODULES]
            for cand in candidates:
                owner = _private_module_owner(cand)
                if owner is not None and not (module == owner or module.startswith(owner + ".")):
                    bad.append(f"{path.relative_to(ROOT)}:{line} imports private {cand} of {owner}")
    assert not bad, "\n".join(bad)


def test_swimmers_use_the_public_api_of_liecontrol():
    bad = []
    for module, path in MODULES.items():
        if not module.startswith("swimmers"):
            continue
        for target, names, line in _imports(module, path, toplevel_only=False):
            if target.startswith("liecontrol") and (_private_module_owner(target) or any(map(_is_private, names))):
                bad.append(f"{path.relative_to(ROOT)}:{line} uses {target} {names}")
    assert not bad, "\n".join(bad)


def test_underscored_names_are_not_imported_from_other_modules():
    bad = []
    for module, path in MODULES.items():
        for target, names, line in _imports(module, path, toplevel_only=False):
            for name in names:
                if _is_private(name) and f"{target}.{name}" not in MODULES:
                    bad.append(f"{path.relative_to(ROOT)}:{line} imports {name} from {target}")
    assert not bad, "\n".join(bad)


def _defined_private_names(tree: ast.AST) -> set[str]:
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            names.add(node.attr)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((a.asname or a.name).split(".")[0] for a in node.names)
        elif isinstance(node, ast.arg):
            names.add(node.arg)
    for node in ast.walk(tree):  # __slots__ and dataclass fields
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    return {n for n in names if _is_private(n)}


def test_underscored_attributes_are_used_only_in_their_own_file():
    bad = []
    for module, path in MODULES.items():
        tree = ast.parse(path.read_text())
        own = _defined_private_names(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and _is_private(node.attr):
                if node.attr in own or node.attr in FOREIGN_PRIVATE:
                    continue
                bad.append(f"{path.relative_to(ROOT)}:{node.lineno} uses .{node.attr}, defined in another file")
    assert not bad, "\n".join(bad)


def test_no_import_cycles_at_module_level():
    graph: dict[str, set[str]] = defaultdict(set)
    for module, path in MODULES.items():
        for target, names, _ in _imports(module, path, toplevel_only=True):
            for cand in [target] + [f"{target}.{n}" for n in names]:
                if cand in MODULES and cand != module:
                    graph[module].add(cand)
    # a package's __init__ importing its own submodules is how re-exports work; a submodule importing the
    # package itself (`import liecontrol as lc` inside liecontrol) would be the cycle that matters
    state: dict[str, int] = {}
    stack: list[str] = []
    cycles = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if _is_init_edge(node, nxt):
                continue
            if state.get(nxt) == 1:
                cycles.append(" -> ".join(stack[stack.index(nxt):] + [nxt]))
            elif nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(MODULES):
        if node not in state:
            visit(node)
    assert not cycles, "\n".join(cycles)


def _is_init_edge(src: str, dst: str) -> bool:
    """An edge from a package to its own submodule (re-export), or from a submodule to a package's
    ``__init__`` that only re-exports (resolved to the defining module by Python anyway)."""
    return dst.startswith(src + ".") and MODULES[src].name == "__init__.py"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_module_size(module):
    lines = MODULES[module].read_text().count("\n")
    assert lines <= MAX_LINES, f"{MODULES[module].relative_to(ROOT)} has {lines} lines (> {MAX_LINES}); split it by concept"
