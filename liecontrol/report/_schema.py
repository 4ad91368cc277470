"""JSON output of the reports: schemas, the common ``report`` block, strict serialisation.

Rank report (``rank_report(..., fmt="json")``)
----------------------------------------------
Every key of :meth:`liecontrol.RankReport.to_dict` (schema
``"liecontrol.rank-report/1"``, unchanged) plus one key ``"report"``::

    schema                    str      "liecontrol.rank-report/1"
    system                    str      name of the system
    params                    object   parameter name -> float (values used)
    point                     object   coordinate name -> float
    dimension                 int      n
    rank                      int
    growth_vector             [int]    (dim Δ¹, dim Δ², …)
    step                      int|null degree of nonholonomy
    bracket_generating        bool
    depth                     int      largest bracket length evaluated
    spanning                  [str]    words of the basis, lowest depth first
    words                     [object] {word: str, depth: int, value: [float] (n),
                                        norm: float, spanning: bool}
    singular_values           [float]  normalised matrix of all words
    spanning_singular_values  [float]  normalised spanning set
    tol                       float
    close                     bool
    close_reason              str
    missing_directions        [[float]] (n - rank) x n
    verdict                   str
    report                    object   the report block, below

Stroke report (``stroke_report(..., fmt="json")``), schema ``"liecontrol.stroke-report/1"``::

    schema          str       "liecontrol.stroke-report/1"
    system          str       name of the system
    params          object    parameter name -> float (values used)
    x0              object    coordinate name -> float, the start state
    stroke          object    {inputs: [str], durations: [float] (K), controls: [[float]] (K x m)}
    switch_times    [float]   K + 1 times: start of every segment and the end
    n_segments      int       K
    total_time      float
    net_input       object    input name -> float, ∫ u dt
    closed          bool      ∫ u dt = 0 (the shape returns, for swimmers)
    effort          float     ∫ |u|² dt
    final           object    coordinate name -> float, simulated end state
    displacement    object    coordinate name -> float, simulated final − x0
    predictions     [object]  one per order, ascending:
                              {order: int, final: object, displacement: object,
                               error: object (predicted − simulated, by coordinate),
                               error_norm: float (Euclidean),
                               relative_error: float|null (error_norm / |displacement|)}
    rtol            float     integrator tolerances of the simulation
    atol            float
    report          object    the report block, below

The report block (both)::

    schema        str      "liecontrol.report/1"
    kind          str      "rank" or "stroke"
    generator     str      "liecontrol <version>"
    system        object   {name: str, description: str, state_names: [str],
                            field_names: [str], param_names: [str],
                            param_defaults: object (name -> float),
                            plane: [str]|null  (metadata["plane"]),
                            wall: float|null   (metadata["wall"]),
                            validity: object   (condition name -> description)}
    near_singular bool     rank reports only: true when ``warnings`` is not empty
    warnings      [object] {code: str, message: str}; codes "close-decision",
                           "neighbour-rank", "neighbour-growth",
                           "small-singular-value" (rank), "order-not-improving" (stroke)
    neighbours    [object] rank reports only: {point: object, rank: int,
                           growth_vector: [int], step: int|null, close: bool}
                           for each nearby rank test given
    closed_forms  object|null rank reports only: null unless asked for
                           (rank_report(..., closed_forms=...)); otherwise the
                           spanning brackets in closed form, below

The closed-forms block (also the JSON of ``liecontrol brackets --closed-form
--format json``, with ``schema = "liecontrol.closed-forms/1"`` and ``system``)::

    status         str      "ok", "timeout", "unsupported" or "empty"
    message        str      why there is no closed form (empty when ok)
    keep           [str]    what was kept, as asked ("y", "ell=log(2*y/r)")
    defaults       [str]    command line: state variables set to the default point
    words          [object] {word: str, value: [str] (n, SymPy str),
                             latex: str (the column), latex_components: [str] (n)}
    symbols        [str]    symbols of the result
    definitions    object   named sub-expression -> {value: str, latex: str}
    substitutions  object   state variable or parameter -> value used (SymPy str)
    det            object|null {value: str, latex: str}
    seconds        float|null
    exact          bool|null
    verified       float|null largest relative deviation from CasADi

Non-finite numbers are written as ``null``; the text is strict JSON (UTF-8,
not ASCII-escaped). Keys are stable within a schema version; new keys may be
added, existing ones are not renamed or removed.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

from ._singular import ReportWarning
from ._system_info import SystemInfo

__all__ = ["REPORT_SCHEMA", "STROKE_REPORT_SCHEMA", "generator", "report_block", "finite", "dumps"]

REPORT_SCHEMA = "liecontrol.report/1"
"""Schema of the ``report`` block."""

STROKE_REPORT_SCHEMA = "liecontrol.stroke-report/1"
"""Schema of a stroke report."""


def generator() -> str:
    """``"liecontrol <version>"``."""
    from .. import __version__  # late: the package may still be initialising when this module is imported

    return f"liecontrol {__version__}"


def report_block(kind: str, info: SystemInfo, warnings: Sequence[ReportWarning], **extra: Any) -> dict[str, Any]:
    """The ``report`` block: schema, kind, generator, system description, warnings and ``extra`` keys.

    Parameters
    ----------
    kind : str
        ``"rank"`` or ``"stroke"``.
    info : SystemInfo
    warnings : sequence of ReportWarning
    **extra
        Further keys of the block (e.g. ``near_singular``, ``neighbours``).

    Returns
    -------
    dict
    """
    block: dict[str, Any] = {
        "schema": REPORT_SCHEMA,
        "kind": kind,
        "generator": generator(),
        "system": info.to_dict(),
    }
    block.update(extra)
    block["warnings"] = [w.to_dict() for w in warnings]
    return block


def finite(value: float) -> float | None:
    """``float(value)``, or None when it is not finite (JSON has no NaN or infinity)."""
    v = float(value)
    return v if math.isfinite(v) else None


def _clean(obj: Any) -> Any:
    if isinstance(obj, float):
        return finite(obj)
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    return obj


def dumps(data: dict[str, Any]) -> str:
    """Strict JSON text (indent 2, UTF-8 characters kept, non-finite numbers as null).

    Parameters
    ----------
    data : dict
        JSON-like data (NumPy scalars and arrays are converted).

    Returns
    -------
    str
    """
    return json.dumps(_clean(data), indent=2, ensure_ascii=False, allow_nan=False) + "\n"
