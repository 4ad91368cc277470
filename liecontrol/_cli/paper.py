"""The ``paper`` subcommand: reproduce a registered paper's figures and claims table."""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path
from typing import Any

from .._errors import OptionalDependencyError
from .common import UsageError, emit, flags, require_matplotlib

__all__ = ["register"]


def register(sub: Any) -> None:
    """Add ``paper`` to the subparsers ``sub``."""
    pa = sub.add_parser("paper", help="reproduce a paper's figures and claims table")
    pa.add_argument("name", nargs="?", metavar="NAME", help="a registered paper (default: the only one)")
    pa.add_argument("-o", "--output", required=True, metavar="DIR", help="output directory")
    pa.add_argument("--quick", action="store_true", help="coarse grids")
    flags(pa)
    pa.set_defaults(run=_cmd_paper)


def _cmd_paper(args: argparse.Namespace) -> None:
    from .._papers import PaperResult, load_paper

    paper = load_paper(args.name)  # UnknownPaperError (exit 2) names the registered papers
    _check_requirements(paper)  # before the computation: nothing is written when a package is missing
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise UsageError(f"-o: {args.output!r} exists and is not a directory")
    created = [p for p in (out, *out.parents) if not p.exists()]
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"cannot create {args.output!r}: {exc.strerror or exc}") from None
    try:
        result = paper.reproduce(out, grid="quick" if args.quick else "default")
    except BaseException:
        for folder in created:  # the directories made here, if the failed run left them empty
            try:
                folder.rmdir()
            except OSError:
                break
        raise
    if not isinstance(result, PaperResult):
        raise TypeError(f"{type(paper).__name__}.reproduce must return a liecontrol.PaperResult, "
                        f"got {type(result).__name__}")
    files = [str(f) for f in result.files]
    wrote = (", ".join(files[:-1]) + " and " + files[-1]) if len(files) > 1 else (files[0] if files else "no files")
    emit(f"{paper.title}: {result.agreeing} of {len(result.claims)} claims agree with the model; wrote {wrote}", None)


def _check_requirements(paper: Any) -> None:
    """Import the modules the plugin's ``requires`` names; an OptionalDependencyError for the first missing."""
    requires = getattr(paper, "requires", ("matplotlib",))
    for module in ([requires] if isinstance(requires, str) else list(requires)):
        if module == "matplotlib":
            require_matplotlib(f"paper {paper.name}")
            continue
        try:
            importlib.import_module(module)
        except ImportError:
            raise OptionalDependencyError(
                f"paper {paper.name} needs the package {module}, which is not installed: pip install {module}"
            ) from None
