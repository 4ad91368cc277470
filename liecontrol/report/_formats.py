"""Output formats of the reports and the plain-text / Markdown primitives they share."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from .._errors import InvalidInputError

__all__ = [
    "FORMATS",
    "check_format",
    "num",
    "vec",
    "assignments",
    "text_table",
    "md_escape",
    "md_table",
]

FORMATS: tuple[str, ...] = ("text", "markdown", "html", "json")
"""The output formats every report function accepts."""


def check_format(fmt: Any, formats: Sequence[str] = FORMATS) -> str:
    """``fmt`` if it is one of ``formats``, else an :class:`~liecontrol.InvalidInputError`.

    Parameters
    ----------
    fmt : object
        The requested format.
    formats : sequence of str
        The accepted formats (default :data:`FORMATS`).

    Returns
    -------
    str
        The format.
    """
    if not isinstance(fmt, str) or fmt not in formats:
        raise InvalidInputError(f"`fmt` must be one of {', '.join(map(repr, formats))}, got {fmt!r}")
    return fmt


def num(value: float, digits: int = 6) -> str:
    """A number in ``%g`` style with ``digits`` significant digits, without a negative zero.

    Parameters
    ----------
    value : float
    digits : int, default 6

    Returns
    -------
    str
    """
    v = float(value)
    if not math.isfinite(v):
        return str(v)
    return f"{v + 0.0:.{digits}g}"


def vec(values: Iterable[float], digits: int = 6) -> str:
    """``[a, b, c]`` with every entry formatted by :func:`num`."""
    return "[" + ", ".join(num(v, digits) for v in values) + "]"


def assignments(names: Sequence[str], values: Iterable[float], digits: int = 6) -> str:
    """``a=1, b=2`` (``(none)`` when empty)."""
    text = ", ".join(f"{k}={num(v, digits)}" for k, v in zip(names, values))
    return text or "(none)"


def text_table(head: Sequence[str], rows: Sequence[Sequence[str]], indent: str = "") -> list[str]:
    """A plain-text table: left-aligned columns separated by two spaces, a dashed rule under the head.

    Parameters
    ----------
    head : sequence of str
        Column titles.
    rows : sequence of sequence of str
        Cells, one row per entry, as many cells as titles.
    indent : str, default ""
        Prefix of every line.

    Returns
    -------
    list of str
        The lines of the table.
    """
    table = [list(head), *[list(r) for r in rows]]
    widths = [max(len(r[i]) for r in table) for i in range(len(head))]
    lines = [indent + "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in table]
    lines.insert(1, indent + "  ".join("-" * w for w in widths))
    return lines


_MD_SPECIAL = set("\\`*_[]#|~")


def md_escape(text: str) -> str:
    r"""``text`` safe inline in Markdown: markup characters backslash-escaped, ``<``, ``>``, ``&`` as entities.

    Escaped: ``\ ` * _ [ ] # | ~`` (with ``[`` and ``]`` escaped no link or
    image can form, so parentheses and ``!`` stay as they are).

    Parameters
    ----------
    text : str

    Returns
    -------
    str
        Renders as ``text`` literally; no HTML tag or Markdown markup survives.
    """
    out = []
    for ch in str(text):
        if ch == "<":
            out.append("&lt;")
        elif ch == ">":
            out.append("&gt;")
        elif ch == "&":
            out.append("&amp;")
        elif ch in _MD_SPECIAL:
            out.append("\\" + ch)
        elif ch in "\r\n":
            out.append(" ")
        else:
            out.append(ch)
    return "".join(out)


def md_table(head: Sequence[str], rows: Sequence[Sequence[str]], align: str | None = None) -> list[str]:
    """A Markdown (GFM) table; cells are used as given (escape them first where needed).

    Parameters
    ----------
    head : sequence of str
    rows : sequence of sequence of str
    align : str, optional
        One letter per column: ``l``, ``r`` or ``c`` (default: all left).

    Returns
    -------
    list of str
    """
    align = align or "l" * len(head)
    rule = {"l": ":---", "r": "---:", "c": ":---:"}
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(rule[a] for a in align) + "|"]
    lines.extend("| " + " | ".join(r) + " |" for r in rows)
    return lines
