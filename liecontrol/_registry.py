"""Registry of named systems, found through the entry-point group ``liecontrol.systems``.

A plugin package registers each system as an entry point whose object is a
:class:`SystemPlugin` (a builder plus a one-line description)::

    [project.entry-points."liecontrol.systems"]
    my-swimmer = "mypkg.models:MY_SWIMMER"
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import lru_cache
from importlib.metadata import EntryPoint, entry_points
from typing import Any

from ._errors import InvalidInputError, ParameterError, UnknownSystemError
from ._system import DriftlessSystem

__all__ = ["SystemPlugin", "available_systems", "load_system", "system_plugin", "ENTRY_POINT_GROUP"]

ENTRY_POINT_GROUP = "liecontrol.systems"


@dataclass(frozen=True)
class SystemPlugin:
    """A registered system: a builder and a one-line description.

    Parameters
    ----------
    build : callable
        ``build(**options) -> DriftlessSystem``. Its keyword arguments are the
        system's structural options (e.g. the number of states); model
        parameters are symbols of the built system with defaults.
    description : str
        One line shown by ``liecontrol systems``.
    internal : tuple of str, default ("name",)
        Keyword arguments of :attr:`build` that are accepted but not listed as options (they do not change
        the model, e.g. the name given to the built system).
    """

    build: Callable[..., DriftlessSystem]
    description: str
    internal: tuple[str, ...] = ("name",)

    def options(self) -> tuple[str, ...]:
        """Names of the keyword arguments of :attr:`build` (the internal ones included)."""
        sig = inspect.signature(self.build)
        return tuple(
            p.name for p in sig.parameters.values() if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)
        )

    def builder_options(self, exclude: Iterable[str] = ()) -> dict[str, Any]:
        """The options a user sets: keyword arguments of :attr:`build` with their defaults, once each.

        Parameters
        ----------
        exclude : iterable of str, optional
            Names left out, typically the built system's parameters (a builder keyword that sets a
            parameter's default is listed with the parameters).

        Returns
        -------
        dict of str to Any
            Option name -> its default in the signature of :attr:`build` (None when it has none), in
            the signature's order, without :attr:`internal` and ``exclude``.
        """
        skip = set(self.internal) | set(exclude)
        sig = inspect.signature(self.build)
        return {
            p.name: (None if p.default is p.empty else p.default)
            for p in sig.parameters.values()
            if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD) and p.name not in skip
        }


@lru_cache(maxsize=1)
def _entry_points() -> dict[str, EntryPoint]:
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def system_plugin(name: str) -> SystemPlugin:
    """The registered :class:`SystemPlugin` ``name`` (its builder and description).

    Parameters
    ----------
    name : str
        A name listed by :func:`available_systems`.

    Returns
    -------
    SystemPlugin

    Raises
    ------
    UnknownSystemError
        If no system has that name; the message lists the registered ones.
    """
    eps = _entry_points()
    if not isinstance(name, str):
        raise UnknownSystemError(
            f"a system is named by a string, got {type(name).__name__}; the registered systems are: "
            f"{', '.join(sorted(eps)) or '(none)'}"
        )
    if name not in eps:
        raise UnknownSystemError(
            f"unknown system {name!r}; the registered systems are: {', '.join(sorted(eps)) or '(none)'}"
        )
    obj = eps[name].load()
    if not isinstance(obj, SystemPlugin):
        raise InvalidInputError(
            f"the entry point {name!r} of group {ENTRY_POINT_GROUP!r} must point to a liecontrol.SystemPlugin, "
            f"got {type(obj).__name__}"
        )
    return obj


def available_systems() -> dict[str, str]:
    """Registered system names with their one-line descriptions, sorted by name."""
    out = {}
    for name in sorted(_entry_points()):
        try:
            out[name] = system_plugin(name).description
        except Exception as exc:  # a broken plugin must not hide the others
            out[name] = f"(cannot be loaded: {exc})"
    return out


def load_system(name: str, /, **params: Any) -> DriftlessSystem:
    """Build the registered system ``name``.

    Parameters
    ----------
    name : str
        A name listed by :func:`available_systems` (positional: a builder option may also be called
        ``name``).
    **params
        Structural options of the builder (e.g. ``n`` for ``chained``) and
        new defaults for model parameters.

    Returns
    -------
    DriftlessSystem

    Raises
    ------
    UnknownSystemError
        If no system has that name.
    ParameterError
        If a keyword is neither an option nor a parameter; the message lists
        the system's parameters and its builder options, once each.
    """
    plugin = system_plugin(name)
    options = plugin.options()
    build_kwargs = {k: v for k, v in params.items() if k in options}
    system = plugin.build(**build_kwargs)
    rest = {k: v for k, v in params.items() if k not in options}
    unknown = sorted(set(rest) - set(system.param_names))
    if unknown:
        listed = plugin.builder_options(exclude=system.param_names)
        raise ParameterError(
            f"unknown parameter(s) {', '.join(unknown)} for system {name!r} (neither a parameter nor a builder "
            f"option); parameters: {', '.join(system.param_names) or '(none)'}; builder options: "
            f"{', '.join(listed) or '(none)'}"
        )
    return system.with_param_defaults(**rest) if rest else system
