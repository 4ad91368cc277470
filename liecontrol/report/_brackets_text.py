"""Evaluated brackets as a table: plain text, Markdown or JSON (the command line's ``brackets``)."""

from __future__ import annotations

import json
from collections.abc import Sequence

import numpy as np

from .._system import DriftlessSystem
from ._formats import check_format

__all__ = ["brackets_text"]


def brackets_text(
    system: DriftlessSystem,
    words: Sequence[str],
    values: np.ndarray,
    point: np.ndarray,
    fmt: str = "text",
) -> str:
    """The values of bracket words at a point as a table.

    Parameters
    ----------
    system : DriftlessSystem
        The system the words belong to (names of the coordinates and parameters).
    words : sequence of str
        The ``K`` words, in the order of ``values``.
    values : numpy.ndarray, shape (K, n)
        Their values at ``point`` (:meth:`DriftlessSystem.evaluate`).
    point : numpy.ndarray, shape (n,)
        The point.
    fmt : {"text", "markdown", "json"}
        Plain-text table with a heading line, Markdown table, or JSON
        (``system``, ``point``, ``params`` (the defaults), ``brackets``).

    Returns
    -------
    str
    """
    fmt = check_format(fmt, ("text", "markdown", "json"))
    values = np.atleast_2d(np.asarray(values, dtype=float))
    if fmt == "json":
        payload = {
            "system": system.name,
            "point": dict(zip(system.state_names, map(float, point))),
            "params": dict(system.param_defaults),
            "brackets": [{"word": w, "value": [float(v) for v in val]} for w, val in zip(words, values)],
        }
        return json.dumps(payload, indent=2)
    head = ["word", *system.state_names]
    rows = [[w, *(f"{v + 0.0:.6g}" for v in val)] for w, val in zip(words, values)]
    if fmt == "markdown":
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join([f"`{r[0]}`", *r[1:]]) + " |" for r in rows]
    else:
        table = [head, *rows]
        widths = [max(len(r[i]) for r in table) for i in range(len(head))]
        lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in table]
        pt = ", ".join(f"{k}={v:.6g}" for k, v in zip(system.state_names, point))
        lines.insert(0, f"brackets of {system.name!r} at ({pt})")
    return "\n".join(lines)
