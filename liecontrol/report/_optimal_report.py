"""The optimal-stroke report: the problem, the cost, whether and why it converged, margins, starts, segments."""

from __future__ import annotations

import base64
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._checks import check_system
from .._errors import InvalidInputError
from .._optimal_result import OptimalGaitResult, OptimalStrokeResult
from .._simulate import simulate
from .._stroke import Stroke
from .._system import DriftlessSystem
from . import _html as H
from ._formats import assignments, check_format, md_escape, md_table, num, text_table
from ._schema import dumps, generator, report_block
from ._singular import ReportWarning
from ._system_info import SystemInfo

__all__ = ["optimal_report", "optimal_figures", "OPTIMAL_REPORT_SCHEMA", "OPTIMAL_FIGURES"]

OPTIMAL_REPORT_SCHEMA = "liecontrol.optimal-report/1"
"""Schema of an optimal-stroke (or gait) report: ``result.to_dict()`` plus ``schema``, ``kind``, ``system``,
``params``, ``state_names``, ``field_names`` and the ``report`` block."""

OPTIMAL_FIGURES = ("controls", "shape", "plane", "history")
"""Names of the figures of an optimal-stroke report (``plane`` only for systems with ``metadata["plane"]``)."""

_DENSE = 16


@dataclass(frozen=True)
class _Outcome:
    info: SystemInfo
    kind: str  # "stroke" or "gait"
    result: Any
    x0: np.ndarray
    target: np.ndarray | None  # NaN where free; None for gaits
    direction: np.ndarray | None  # unit direction of the motion sought
    times: np.ndarray
    trajectory: np.ndarray
    path_note: str
    warnings: tuple[ReportWarning, ...]

    @property
    def stroke(self) -> Stroke:
        return self.result.stroke


def _run(system: DriftlessSystem, result: Any, x0: Any, params: Mapping[str, float] | None) -> _Outcome:
    if isinstance(result, OptimalStrokeResult):
        kind = "stroke"
        start = np.asarray(result.x0, float)
        if x0 is not None:
            raise InvalidInputError("`x0` is given by an OptimalStrokeResult (result.x0); do not pass it")
        target = np.asarray(result.target, float)
        d = np.where(np.isfinite(target), target - start, 0.0)
        direction = d / np.linalg.norm(d) if np.any(d) else None
    elif isinstance(result, OptimalGaitResult):
        kind = "gait"
        if x0 is None and result.x0 is None:
            raise InvalidInputError("this OptimalGaitResult does not record its start: give `x0` (the gait's x0)")
        start = system.points(result.x0 if x0 is None else x0, what="`x0`")[0][0]
        target = None
        direction = np.asarray(result.direction, float)
    else:
        raise InvalidInputError(
            f"`result` must be an OptimalStrokeResult or OptimalGaitResult, got {type(result).__name__}"
        )
    result.stroke.for_system(system)
    pmat, batch = system.param_matrix(params)
    if batch is not None:
        raise InvalidInputError("`params` must give one value per parameter for an optimal-stroke report, not arrays")
    values = {k: float(pmat[i, 0]) for i, k in enumerate(system.param_names)}
    note = ""
    try:
        sim = simulate(system, result.stroke, start, params=values, rtol=1e-10, atol=1e-12, dense=_DENSE)
        times, traj = np.asarray(sim.times, float), np.asarray(sim.trajectory, float)
    except Exception as exc:  # noqa: BLE001 - a failed path is reported, not raised
        note = f"the path could not be re-simulated ({type(exc).__name__}: {exc})"
        times = np.asarray(result.stroke.switch_times, float)
        traj = np.vstack([start, np.asarray(result.final, float)])
        times = np.array([times[0], times[-1]])
    warns = []
    if not result.converged:
        warns.append(ReportWarning("not-converged", f"not converged: {result.message}"))
    if note:
        warns.append(ReportWarning("path-failed", note))
    return _Outcome(SystemInfo.of(system, values), kind, result, start, target, direction, times, traj, note,
                    tuple(warns))


def optimal_report(
    system: DriftlessSystem,
    result: OptimalStrokeResult | OptimalGaitResult,
    fmt: str = "text",
    *,
    x0: Any = None,
    params: Mapping[str, float] | None = None,
) -> str:
    """Describe an optimal stroke (:func:`liecontrol.optimal_stroke`) or gait (:func:`liecontrol.optimal_gait`).

    Parameters
    ----------
    system : DriftlessSystem
        The system the result was computed for.
    result : OptimalStrokeResult or OptimalGaitResult
        The optimiser's result.
    fmt : {"text", "markdown", "html", "json"}, default "text"
        Text and Markdown: the problem (start, target or direction), the cost (and the start's), the error,
        whether it converged and why not, the margins of bounds and validity, the spread of the costs over the
        starts, and the segments. JSON: ``result.to_dict()`` with ``schema``
        (``liecontrol.optimal-report/1``), ``kind``, the system's name, parameters, coordinates and the
        ``report`` block (strict JSON). HTML: one self-contained page with figures (the controls; the path in
        shape space over the bracket of the two fields along the target direction; the body in the physical plane
        with the wall, when the system declares ``metadata["plane"]``; the cost per IPOPT iteration).
    x0 : array_like (n,) or mapping, optional
        The start of a gait (an :class:`~liecontrol.OptimalGaitResult` does not record it); not for strokes.
    params : mapping of str to float, optional
        The parameter values the result was computed with (default: the system's defaults).

    Returns
    -------
    str

    Raises
    ------
    InvalidInputError
        Bad arguments.
    OptionalDependencyError
        ``fmt="html"`` without matplotlib (install ``liecontrol[plots]``).
    """
    check_system(system)
    fmt = check_format(fmt)
    if fmt == "html":
        from ._figures import require_matplotlib

        require_matplotlib()
    out = _run(system, result, x0, params)
    if fmt == "json":
        return _json(out)
    if fmt == "text":
        return _text(out)
    if fmt == "markdown":
        return _markdown(out)
    return _html(system, out)


def optimal_figures(
    system: DriftlessSystem,
    result: OptimalStrokeResult | OptimalGaitResult,
    *,
    x0: Any = None,
    params: Mapping[str, float] | None = None,
) -> dict[str, bytes]:
    """The figures of :func:`optimal_report`'s HTML page as PNG files.

    Parameters
    ----------
    system : DriftlessSystem
        The system the result was computed for.
    result : OptimalStrokeResult or OptimalGaitResult
        The optimiser's result.
    x0 : array_like (n,) or mapping, optional
        The start of a gait (not for strokes).
    params : mapping of str to float, optional
        The parameter values (default: the system's defaults).

    Returns
    -------
    dict of str to bytes
        ``{"controls": png, "shape": png, "plane": png, "history": png}`` (:data:`OPTIMAL_FIGURES`; no
        ``"plane"`` without ``metadata["plane"]``).

    Raises
    ------
    OptionalDependencyError
        Without matplotlib (install ``liecontrol[plots]``).
    """
    check_system(system)
    from ._figures import require_matplotlib

    require_matplotlib()
    out = _run(system, result, x0, params)
    return {name: base64.b64decode(uri.split(",", 1)[1]) for name, (uri, _) in _figures(system, out).items()}


def _figures(system: DriftlessSystem, out: _Outcome) -> dict[str, tuple[str, str]]:
    """Figure name -> (data URI, caption)."""
    from ._figures import plotting
    from ._optimal_figures import history_figure, optimal_plane_figure, shape_path_figure
    from ._stroke_figures import controls_figure

    r = out.result
    params = out.info.params
    figs: dict[str, tuple[str, str]] = {}
    with plotting():
        figs["controls"] = (
            controls_figure(out.stroke, out.info.field_names),
            f"The optimal controls over time ({out.stroke.n_segments} segments; switch times dotted).",
        )
        uri, note = shape_path_figure(system, out.trajectory, out.x0, out.direction, params)
        figs["shape"] = (
            uri,
            "The path in the plane of two coordinates (the inputs' own when they are directly actuated) over the "
            "component of the bracket of the two fields along the target direction, at the start with these two "
            "coordinates varied: a closed path gains, to leading order, the bracket integrated over the area it "
            f"encloses. {note}".rstrip(),
        )
        if out.info.plane is not None:
            uri, note = optimal_plane_figure(system, out.times, out.trajectory, out.target, out.info.plane, params,
                                             out.info.wall)
            wall = f" The thick grey line is the wall y = {num(out.info.wall)}." if out.info.wall is not None else ""
            figs["plane"] = (
                uri,
                f"Left: the body at several instants (colour: time) and the path.{wall} Right: the path enlarged, "
                f"with the start, the end and the target. {note}".rstrip(),
            )
        cost = r.cost if out.kind == "stroke" else None
        figs["history"] = (
            history_figure(r.history, cost, r.cost_name),
            "The objective of the nonlinear program at every IPOPT iteration of the kept start"
            + (f" (dashed: the {r.cost_name} of the re-simulated, polished stroke)." if cost is not None else
               " (for a gait: minus the displacement)."),
        )
    return figs


# ---------------------------------------------------------------------- shared rows
def _fmt(v: float) -> str:
    return "free" if not np.isfinite(v) else num(v)


def _problem_lines(out: _Outcome) -> list[tuple[str, str]]:
    names = out.info.state_names
    r = out.result
    s = r.stroke
    rows = [("start x0", assignments(names, out.x0))]
    if out.kind == "stroke":
        fixed = [(k, v) for k, v in zip(names, out.target) if np.isfinite(v)]
        free = [k for k, v in zip(names, out.target) if not np.isfinite(v)]
        rows.append(("target", ", ".join(f"{k}={num(v)}" for k, v in fixed) + (f" (free: {', '.join(free)})"
                                                                                if free else "")))
    else:
        rows.append(("direction", assignments(names, r.direction)))
        rows.append(("budget", f"{r.cost_name} ≤ {num(r.budget)}"))
    rows.append(("stroke", f"{s.n_segments} segments, total time {num(s.total_time)}, "
                           f"{'closed' if s.is_closed() else 'not closed'}"))
    return rows


def _result_lines(out: _Outcome) -> list[tuple[str, str]]:
    r = out.result
    rows = []
    if out.kind == "stroke":
        rows.append(("cost", f"{r.cost_name} {num(r.cost)} (start {num(r.start_cost)})"))
        rows.append(("length, effort", f"∫|u| dt = {num(r.length)}, ∫|u|² dt = {num(r.effort)}"))
        rows.append(("error", f"{r.error:.2e} relative, after {r.polish_iterations} polish step(s)"))
    else:
        rows.append(("displacement", f"{num(r.displacement)} along the direction"))
        rows.append(("cost", f"{r.cost_name} {num(r.cost)} (budget {num(r.budget)})"))
        rows.append(("efficiency", f"{num(r.efficiency)} (displacement per unit of {r.cost_name})"))
    rows.append(("converged", "yes" if r.converged else f"no: {r.message}"))
    rows.append(("solver", f"IPOPT {r.status} in {r.iterations} iterations, {r.solve_time:.3g} s in all"))
    margins = ", ".join(f"{k} {num(v, 4)}" for k, v in r.margins.items() if np.isfinite(v)) or "none"
    rows.append(("margins", f"{margins} (smallest slack on the re-simulated path)"))
    if out.kind == "stroke":
        rows.append(("starts", _starts_text(r)))
    return rows


def _starts_text(r: OptimalStrokeResult) -> str:
    costs = list(r.start_costs)
    finite = [c for c in costs if np.isfinite(c)]
    if not costs:
        return "none recorded"
    text = f"{len(finite)} of {len(costs)} solved"
    if len(finite) > 1:
        text += f", costs {num(min(finite))} … {num(max(finite))} (spread {num(max(finite) - min(finite), 3)})"
    elif finite:
        text += f", cost {num(finite[0])}"
    return text


def _segment_rows(out: _Outcome) -> list[list[str]]:
    s = out.stroke
    return [
        [str(k + 1), num(t0), num(d), *(num(u) for u in uk), num(d * float(np.linalg.norm(uk)))]
        for k, (t0, d, uk) in enumerate(zip(s.switch_times[:-1], s.durations, s.controls))
    ]


def _segment_head(out: _Outcome) -> tuple[str, ...]:
    return ("#", "start", "duration", *out.info.field_names, "length")


def _state_rows(out: _Outcome) -> list[list[str]]:
    r = out.result
    tgt = out.target if out.target is not None else np.full(len(out.x0), np.nan)
    return [[k, num(a), _fmt(t), num(f), num(f - a)]
            for k, a, t, f in zip(out.info.state_names, out.x0, tgt, r.final)]


_STATE_HEAD = ("coordinate", "x0", "target", "final", "final − x0")


def _title(out: _Outcome) -> str:
    return f"Optimal {'stroke' if out.kind == 'stroke' else 'gait'}: {out.info.name}"


# ---------------------------------------------------------------------- json
def _json(out: _Outcome) -> str:
    data: dict[str, Any] = {
        "schema": OPTIMAL_REPORT_SCHEMA,
        "kind": out.kind,
        "system": out.info.name,
        "params": dict(out.info.params),
        "state_names": list(out.info.state_names),
        "field_names": list(out.info.field_names),
        **out.result.to_dict(),
    }
    if out.kind == "gait":
        data["x0"] = out.x0.tolist()
    data["report"] = report_block("optimal", out.info, out.warnings)
    return dumps(data)


# ---------------------------------------------------------------------- text
def _text(out: _Outcome) -> str:
    lines = [f"OPTIMAL {out.kind.upper()} REPORT — {out.info.name}", *out.info.text_lines(), ""]
    lines.extend(f"WARNING: {w.message}" for w in out.warnings)
    if out.warnings:
        lines.append("")
    width = max(len(k) for k, _ in [*_problem_lines(out), *_result_lines(out)])
    lines.extend(f"{k.ljust(width)}  {v}" for k, v in _problem_lines(out))
    lines.append("")
    lines.extend(f"{k.ljust(width)}  {v}" for k, v in _result_lines(out))
    lines.append("")
    lines.append("states:")
    lines.extend(text_table(_STATE_HEAD, _state_rows(out), indent="  "))
    lines.append("")
    lines.append(f"segments ({out.stroke.n_segments}):")
    lines.extend(text_table(_segment_head(out), _segment_rows(out), indent="  "))
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------- markdown
def _markdown(out: _Outcome) -> str:
    lines = [f"## {md_escape(_title(out))}", "", *out.info.markdown_lines(), ""]
    for w in out.warnings:
        lines.extend([f"> **Warning:** {md_escape(w.message)}", ""])
    lines.extend(["### Problem", ""])
    lines.extend(md_table(("", ""), [[md_escape(k), md_escape(v)] for k, v in _problem_lines(out)]))
    lines.extend(["", "### Result", ""])
    lines.extend(md_table(("", ""), [[md_escape(k), md_escape(v)] for k, v in _result_lines(out)]))
    lines.extend(["", "### States", ""])
    lines.extend(md_table([md_escape(h) for h in _STATE_HEAD],
                          [[f"`{r[0]}`", *r[1:]] for r in _state_rows(out)], "lrrrr"))
    lines.extend(["", f"### Segments ({out.stroke.n_segments})", ""])
    head = _segment_head(out)
    lines.extend(md_table([h if h in ("#", "start", "duration", "length") else f"`{h}`" for h in head],
                          _segment_rows(out), "r" * len(head)))
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------- html
def _html(system: DriftlessSystem, out: _Outcome) -> str:
    r = out.result
    figs = _figures(system, out)
    verdict = H.verdict_box(
        "converged" if r.converged else f"not converged: {r.message}", "ok" if r.converged else "bad"
    )
    head = _segment_head(out)
    body = [
        verdict,
        H.warning_box("Warning", [w.message for w in out.warnings if w.code != "not-converged"]),
        H.section("System", out.info.html()),
        H.section("Problem", H.definitions(_problem_lines(out))),
        H.section("Result", H.definitions(_result_lines(out)),
                  H.table(_STATE_HEAD, _state_rows(out), numeric=[False, True, True, True, True])),
        H.section(f"Segments ({out.stroke.n_segments})",
                  H.table(head, _segment_rows(out), numeric=[True] * len(head))),
        H.section("Figures", *(H.figure(uri, caption, name) for name, (uri, caption) in figs.items())),
    ]
    cost = f"{r.cost_name} {num(r.cost)}"
    return H.page(
        _title(out),
        f"{out.stroke.n_segments}-segment {'stroke' if out.kind == 'stroke' else 'gait'}, {cost}, "
        f"{'converged' if r.converged else 'not converged'}",
        [b for b in body if b],
        footer=f"generated by {generator()}",
    )
