"""The ``systems`` subcommand: the registered systems."""

from __future__ import annotations

import argparse
from typing import Any

from .._registry import available_systems
from .common import emit, flags

__all__ = ["register"]


def register(sub: Any) -> None:
    """Add ``systems`` to the subparsers ``sub``."""
    systems = sub.add_parser("systems", help="list the registered systems")
    flags(systems)
    systems.set_defaults(run=_cmd_systems)


def _cmd_systems(args: argparse.Namespace) -> None:
    systems = available_systems()
    width = max((len(n) for n in systems), default=0)
    emit("\n".join(f"{name.ljust(width)}  {desc}" for name, desc in systems.items()), None)
