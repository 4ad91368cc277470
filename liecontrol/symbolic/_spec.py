"""What the caller asks of a closed form, read: values and expressions, the keep-spec, a system's parametrisation.

- :func:`parse_value` reads a value (a number, read exactly, a string parsed
  by SymPy, or a SymPy expression) with every free symbol real;
- :func:`normalise_keep` is the one reader of the *keep-spec* (what stays
  symbolic): names, mappings name → expression, pairs, or command-line text
  ``"y,ell=log(2*y/r)"`` (``text=True``); :class:`KeepItem` is one entry;
- :func:`split_top` splits command-line text at the commas outside parentheses;
- :func:`apply_parametrisation` applies the parametrisation a system declares
  in ``metadata["parametrisation"]`` when the keep-spec names one of its symbols.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, NamedTuple

import sympy as sp

from .._errors import SymbolicError
from .._system import DriftlessSystem
from ._algorithm import exact_rational
from ._parse import parse_expression

__all__ = ["KeepItem", "apply_parametrisation", "normalise_keep", "parse_value", "split_top"]


def parse_value(value: Any, what: str, names: Mapping[str, sp.Symbol]) -> sp.Expr:
    """A value given by the caller as a SymPy expression in real symbols.

    Parameters
    ----------
    value : number, str or sympy.Basic
        A number (read exactly, floats by their shortest decimal), a string
        read by :func:`liecontrol.symbolic._parse.parse_expression` (numbers,
        names, arithmetic and a whitelist of functions; never evaluated as
        Python), or a SymPy expression.
    what : str
        Its name in error messages (e.g. ``"`at`['y']"``).
    names : mapping of str to sympy.Symbol
        The symbols a string may name; every other free symbol becomes a real
        symbol of the same name.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    SymbolicError
        A string that does not parse, or a value that is not a number.
    """
    if isinstance(value, sp.Basic):
        expr = value
    elif isinstance(value, str):
        expr = parse_expression(value, what, names)  # restricted grammar: user text never runs as Python
    else:
        return sp.Rational(*exact_rational(value, what).as_integer_ratio())
    # every free symbol as a real symbol of the same name
    repl = {s: names.get(s.name, sp.Symbol(s.name, real=True)) for s in expr.free_symbols if isinstance(s, sp.Symbol)}
    return expr.xreplace(repl)


class KeepItem(NamedTuple):
    """One entry of a keep-spec.

    Attributes
    ----------
    name : str
        A state variable or parameter kept symbolic, or the name of a new
        symbol standing for a sub-expression.
    expression : object or None
        That sub-expression (a string or a SymPy expression); None for a
        plain name.
    text : str
        The entry as the caller wrote it (``"y"``, ``"ell=log(2*y/r)"``), for outputs.
    """

    name: str
    expression: Any
    text: str


def _item(name: str, expression: Any, text: str | None = None) -> KeepItem:
    if text is None:
        text = name if expression is None else f"{name}={expression}"
    return KeepItem(name, expression, text)


def split_top(text: str) -> list[str]:
    """Split at the commas outside parentheses: ``"a=1,ell=log(2*y/r)"`` → ``["a=1", "ell=log(2*y/r)"]``.

    Parameters
    ----------
    text : str
        Comma-separated parts (command-line values).

    Returns
    -------
    list of str
        The parts, stripped; empty parts are dropped.
    """
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth = max(depth - 1, 0)
        elif ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [p.strip() for p in parts if p.strip()]


def _text_items(keep: Any) -> list[KeepItem]:
    items = [keep] if isinstance(keep, str) else list(keep or [])
    out: list[KeepItem] = []
    seen: set[str] = set()
    for item in items:
        for part in split_top(item):
            name, sep, expr = part.partition("=")
            name, expr = name.strip(), expr.strip()
            if not name.isidentifier() or (sep and not expr):
                raise SymbolicError(f"expected NAME or NAME=EXPR, got {part!r}")
            if name in seen:
                raise SymbolicError(f"{name!r} is given twice")
            seen.add(name)
            out.append(KeepItem(name, expr if sep else None, part))
    return out


def normalise_keep(keep: Any, *, text: bool = False) -> list[KeepItem]:
    """The keep-spec of a closed form (what stays symbolic) as a list of :class:`KeepItem`, in order.

    The one reader of the keep-spec: :func:`~liecontrol.closed_form`, the
    reports and the command line use it.

    Parameters
    ----------
    keep : None, str, mapping, iterable or KeepItem
        Without ``text``: a name (``"y"``), a mapping name → expression
        (``{"ell": "log(2*y/r)"}``), or an iterable of names, mappings,
        pairs ``(name, expression)`` and :class:`KeepItem` (``["y", {"ell":
        "log(2*y/r)"}]``); None: nothing kept. With ``text``: command-line
        text, a string or an iterable of strings, each of comma-separated
        parts ``NAME`` or ``NAME=EXPR`` (commas inside parentheses do not
        split: ``"y,ell=log(2*y/r)"``).
    text : bool, default False
        Read ``keep`` as command-line text; a name given twice is then an error.

    Returns
    -------
    list of KeepItem
        Names are not checked against a system here (:func:`~liecontrol.closed_form` does).

    Raises
    ------
    SymbolicError
        An entry that is neither a name nor a pair (name, expression); with
        ``text``, a part that is not ``NAME`` or ``NAME=EXPR`` ("expected NAME
        or NAME=EXPR, got ...") or a name given twice ("... is given twice").
    """
    if text:
        return _text_items(keep)
    if keep is None:
        return []
    if isinstance(keep, str):
        return [_item(keep, None)]
    if isinstance(keep, Mapping):
        return [_item(k, v) for k, v in keep.items()]
    out: list[KeepItem] = []
    try:
        items = list(keep)
    except TypeError:
        raise SymbolicError(f"`keep` must be names, a mapping name -> expression, or both, got {keep!r}") from None
    for item in items:
        if isinstance(item, KeepItem):
            out.append(item)
        elif isinstance(item, str):
            out.append(_item(item, None))
        elif isinstance(item, Mapping):
            out.extend(_item(k, v) for k, v in item.items())
        elif isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str):
            out.append(_item(*item))
        else:
            raise SymbolicError(f"`keep`: {item!r} is neither a name nor a pair (name, expression)")
    return out


def apply_parametrisation(system: DriftlessSystem, keep: Any, params: Mapping[str, Any]) -> dict[str, Any]:
    """The parameter values with the system's declared parametrisation applied, when ``keep`` names one of its symbols.

    A system may declare ``metadata["parametrisation"] = {"params":
    {parameter: expression}, "symbols": {symbol: value}}`` (the Purcell
    swimmers: ``L_0 = lam*L``, ``L_m = L_p = L``, with ``lam = L = 1``). When
    a plain name of ``keep`` is one of those symbols and not a state variable
    or parameter of the system, every parameter not already in ``params``
    takes its expression, in which the symbols not kept take their values
    (``keep=["lam", "y"]`` gives ``L_0 = "lam"``, ``L_m = L_p = "1"``).

    Parameters
    ----------
    system : DriftlessSystem
        The system (its ``metadata``, state and parameter names).
    keep : keep-spec
        As for :func:`normalise_keep` (a list of :class:`KeepItem` as it returns).
    params : mapping of str to object
        The values or expressions the caller gave for some parameters; they win
        over the parametrisation.

    Returns
    -------
    dict of str to object
        ``params`` with the parametrisation's expressions (strings) added; a
        copy of ``params`` when the system declares none or ``keep`` names
        none of its symbols.
    """
    spec = system.metadata.get("parametrisation")
    out = dict(params)
    if not isinstance(spec, Mapping):
        return out
    symbols = dict(spec.get("symbols", {}))
    known = {*system.state_names, *system.param_names}
    kept = {item.name for item in normalise_keep(keep) if item.expression is None}
    wanted = (kept & set(symbols)) - known
    if not wanted:
        return out
    values = {sp.Symbol(k): sp.nsimplify(v) for k, v in symbols.items() if k not in kept}
    for param, expr in dict(spec.get("params", {})).items():
        if param in system.param_names and param not in out:
            value = expr if isinstance(expr, sp.Basic) else parse_expression(
                str(expr), f"the parametrisation of {param!r}", {k: sp.Symbol(k) for k in symbols}, real=False)
            out[param] = str(value.xreplace(values))
    return out
