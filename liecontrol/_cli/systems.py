"""The ``systems`` subcommand: the registered systems, their variables, inputs, parameters and builder options."""

from __future__ import annotations

import argparse
import json
from typing import Any

from .._registry import available_systems, system_plugin
from .common import emit, flags

__all__ = ["register"]

_HINT = ("'liecontrol systems NAME' shows one system in detail; --param NAME=VALUE sets a parameter's value or a "
         "builder option")


def register(sub: Any) -> None:
    """Add ``systems`` to the subparsers ``sub``."""
    systems = sub.add_parser(
        "systems", help="list the registered systems: states, inputs, parameters with defaults, builder options"
    )
    systems.add_argument("name", nargs="?", metavar="NAME", help="show this system in detail")
    systems.add_argument("--format", choices=["text", "json"], default="text")
    flags(systems)
    systems.set_defaults(run=_cmd_systems)


def _value(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def _assigned(values: dict[str, Any]) -> str:
    """``a=1, b, c=2`` (a name alone: no default)."""
    return ", ".join(k if v is None else f"{k}={_value(v)}" for k, v in values.items())


def _describe(name: str) -> dict[str, Any]:
    """What ``systems`` shows of one registered system (built with its default options)."""
    plugin = system_plugin(name)  # UnknownSystemError (exit 2) lists the registered names
    try:
        system = plugin.build()
    except Exception as exc:  # a broken plugin must not hide the others
        return {"name": name, "description": plugin.description, "error": f"cannot be built: {exc}"}
    return {
        "name": name,
        "description": plugin.description,
        "states": {nm: float(v) for nm, v in zip(system.state_names, system.default_point)},
        "inputs": list(system.field_names),
        "parameters": {k: float(v) for k, v in system.param_defaults.items()},
        "options": {k: v if v is None or isinstance(v, (bool, int, float, str)) else repr(v)
                    for k, v in plugin.builder_options(exclude=system.param_names).items()},
        "validity": dict(system.validity_conditions),
        "metric": system.metric is not None,
    }


def _summary(info: dict[str, Any], width: int) -> list[str]:
    lines = [f"{info['name'].ljust(width)}  {info['description']}"]
    pad = " " * (width + 2)
    if "error" in info:
        return lines + [f"{pad}({info['error']})"]
    lines.append(f"{pad}states: {', '.join(info['states'])}; inputs: {', '.join(info['inputs'])}")
    if info["parameters"]:
        lines.append(f"{pad}parameters: {_assigned(info['parameters'])}")
    if info["options"]:
        lines.append(f"{pad}builder options: {_assigned(info['options'])}")
    return lines


def _detail(info: dict[str, Any]) -> str:
    lines = [f"{info['name']}: {info['description']}"]
    if "error" in info:
        return "\n".join(lines + [f"  ({info['error']})"])
    rows = [
        ("states (default point)", _assigned(info["states"])),
        ("inputs (fields)", ", ".join(info["inputs"])),
        ("parameters (defaults)", _assigned(info["parameters"]) or "(none)"),
        ("builder options", _assigned(info["options"]) or "(none)"),
        ("input metric", "yes (cost: the integral of u'Qu)" if info["metric"] else "no (cost: the integral of |u|^2)"),
    ]
    width = max(len(k) for k, _ in rows)
    lines += [f"  {k.ljust(width)}  {v}" for k, v in rows]
    if info["validity"]:
        lines.append("  validity conditions:")
        lines += [f"    {k}: {v}" for k, v in info["validity"].items()]
    settable = [*info["parameters"], *info["options"]]
    if settable:
        lines.append(f"Set parameters and builder options with --param NAME=VALUE (e.g. --param {settable[0]}=...), "
                     "coordinates of the point with --at NAME=VALUE.")
    return "\n".join(lines)


def _cmd_systems(args: argparse.Namespace) -> None:
    if args.name is not None:
        info = _describe(args.name)
        emit(json.dumps(info, indent=2) if args.format == "json" else _detail(info), None)
        return
    infos = [_describe(name) for name in available_systems()]
    if args.format == "json":
        emit(json.dumps(infos, indent=2), None)
        return
    width = max((len(i["name"]) for i in infos), default=0)
    lines = [line for info in infos for line in _summary(info, width)]
    emit("\n".join([*lines, "", _HINT]), None)
