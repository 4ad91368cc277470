"""Plain text and Markdown of a :class:`~liecontrol.RankReport` (``str(report)``, ``report.to_markdown()``)."""

from __future__ import annotations

import numpy as np

from .._rank import RankReport
from .._words import parse_word, word_depth

__all__ = ["rank_text", "rank_markdown"]



def _rows(report: RankReport) -> list[tuple[str, str, str, str, str]]:
    spanning = set(report.spanning)
    rows = []
    for w, val in zip(report.words, report.word_values):
        rows.append(
            (
                str(word_depth(parse_word(w))),
                w,
                "[" + ", ".join(f"{v + 0.0:.6g}" for v in val) + "]",
                f"{np.linalg.norm(val):.3g}",
                "yes" if w in spanning else "",
            )
        )
    return rows


def _header(report: RankReport) -> str:
    pt = ", ".join(f"{k}={v:.6g}" for k, v in report.point_dict().items())
    return f"rank test of {report.system!r} at ({pt})"


def _params_text(report: RankReport) -> str:
    return ", ".join(f"{k}={v:.6g}" for k, v in report.params.items()) or "(none)"


def _summary_lines(report: RankReport) -> list[str]:
    sv = ", ".join(f"{s:.3g}" for s in report.singular_values)
    return [
        f"growth vector: ({', '.join(map(str, report.growth_vector))}); rank {report.rank} of {report.dimension}; "
        f"step {report.step if report.step is not None else '—'}",
        f"normalised singular values (depth ≤ {report.depth}): {sv}; smallest of the spanning set "
        f"{report.min_singular_value:.3g}; tol {report.tol:.1e}",
        f"verdict: {report.verdict}",
        f"decision: {_decision_text(report)}",
    ]


def _decision_text(report: RankReport) -> str:
    if report.decision == "numeric":
        return "numeric (floating point, relative tolerance tol; rank_test(..., exact=True) for a proof)"
    return f"{report.decision} — {report.certificate}" if report.certificate else report.decision


def rank_text(report: RankReport) -> str:
    """The plain-text report of a rank test: point, parameters, a table of the words, the verdict.

    Parameters
    ----------
    report : RankReport
        The result of :func:`liecontrol.rank_test`.

    Returns
    -------
    str
        What ``str(report)`` prints.
    """
    head = ("depth", "word", "value", "norm", "basis")
    rows = [head, *_rows(report)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    table = [
        "  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip() for r in rows
    ]
    table.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(
        [_header(report), f"parameters: {_params_text(report)}", "", *table, "", *_summary_lines(report)]
    )


def rank_markdown(report: RankReport) -> str:
    """A Markdown report: the point, parameters, a table of words and the verdict.

    Parameters
    ----------
    report : RankReport
        The result of :func:`liecontrol.rank_test`.

    Returns
    -------
    str
        What ``report.to_markdown()`` returns.
    """
    lines = [f"## {_header(report)}", "", f"Parameters: {_params_text(report)}", ""]
    lines.append("| depth | word | value | norm | in basis |")
    lines.append("|---:|:---|:---|---:|:---:|")
    for d, w, v, nrm, b in _rows(report):
        lines.append(f"| {d} | `{w}` | {v} | {nrm} | {'✓' if b else ''} |")
    lines.append("")
    lines.extend(f"- {line}" for line in _summary_lines(report))
    return "\n".join(lines) + "\n"
