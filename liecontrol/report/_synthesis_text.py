"""Synthesized strokes and steering results as text (the command line's ``synthesize`` and ``steer``)."""

from __future__ import annotations

import numpy as np

from .._steer import SteerResult
from .._synthesis import SynthesisResult
from .._system import DriftlessSystem
from ._formats import check_format

__all__ = ["synthesis_text", "steer_text"]


def synthesis_text(
    system: DriftlessSystem,
    result: SynthesisResult,
    size: float,
    direction: np.ndarray,
    fmt: str = "text",
) -> str:
    """A synthesized stroke: what was asked, the errors, the words and amplitudes, the segments.

    A result that missed its tolerance starts with the line ``NOT CONVERGED: ...`` (in Markdown in bold,
    before the code block), saying by how much and what may help.

    Parameters
    ----------
    system : DriftlessSystem
        The system of the synthesis.
    result : SynthesisResult
        The result of :func:`liecontrol.synthesize`.
    size : float
        The size of the displacement that was asked for.
    direction : numpy.ndarray, shape (n,)
        Its direction.
    fmt : {"text", "markdown"}
        Plain text, or the same text as a Markdown code block.

    Returns
    -------
    str
    """
    fmt = check_format(fmt, ("text", "markdown"))
    res = result
    lines = [
        *([] if res.converged else [res.message]),
        f"synthesized stroke for {system.name!r}: displacement {size:g} · ({', '.join(f'{v:g}' for v in direction)})",
        res.summary(),
        "words and signed amplitudes: " + ", ".join(f"{w}: {a:+.6g}" for w, a in zip(res.words, res.amplitudes)),
        "segments (duration: controls " + ", ".join(system.field_names) + "):",
        *(f"  {d:g}: " + ", ".join(f"{u:+.6g}" for u in c) for d, c in zip(res.stroke.durations, res.stroke.controls)),
    ]
    return _formatted(lines, res.converged, fmt)


def _formatted(lines: list[str], converged: bool, fmt: str) -> str:
    """Plain lines, or in Markdown a code block, after the loud first line in bold when not converged."""
    if fmt != "markdown":
        return "\n".join(lines)
    if converged:
        return "```\n" + "\n".join(lines) + "\n```"
    head, rest = lines[0].split(": ", 1)
    return f"**{head}**: {rest}\n\n```\n" + "\n".join(lines[1:]) + "\n```"


def steer_text(system: DriftlessSystem, result: SteerResult, fmt: str = "text") -> str:
    """A steering result: from where to where, the error, cycles, syntheses, what limited the steps, the stroke.

    A steer that stopped short of the target starts with the line ``NOT CONVERGED: ...`` (in Markdown in bold,
    before the code block) with the remaining distance and what may help.

    Parameters
    ----------
    system : DriftlessSystem
        The steered system.
    result : SteerResult
        The result of :func:`liecontrol.steer`.
    fmt : {"text", "markdown"}
        Plain text, or the same text as a Markdown code block.

    Returns
    -------
    str
    """
    fmt = check_format(fmt, ("text", "markdown"))
    res = result
    lines = [
        *([] if res.converged else [res.message]),
        f"steered {system.name!r} from {system.format_point(res.states[0])} to {system.format_point(res.final)}"
        + ("" if res.converged else f" (target {system.format_point(res.target)})"),
        f"error {res.error:.2e}; {len(res.steps)} gait cycles from {res.syntheses} syntheses; stroke of "
        f"{res.stroke.n_segments} segments, T = {res.stroke.total_time:g}, closed: {res.stroke.is_closed()}",
        res.step_note(),
    ]
    return _formatted(lines, res.converged, fmt)
