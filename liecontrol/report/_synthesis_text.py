"""Synthesized strokes and steering results as text (the command line's ``synthesize`` and ``steer``)."""

from __future__ import annotations

import numpy as np

from .._synthesis import SteerResult, SynthesisResult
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
        f"synthesized stroke for {system.name!r}: displacement {size:g} · ({', '.join(f'{v:g}' for v in direction)})",
        res.summary(),
        "words and signed amplitudes: " + ", ".join(f"{w}: {a:+.6g}" for w, a in zip(res.words, res.amplitudes)),
        "segments (duration: controls " + ", ".join(system.field_names) + "):",
        *(f"  {d:g}: " + ", ".join(f"{u:+.6g}" for u in c) for d, c in zip(res.stroke.durations, res.stroke.controls)),
    ]
    text = "\n".join(lines)
    return "```\n" + text + "\n```" if fmt == "markdown" else text


def steer_text(system: DriftlessSystem, result: SteerResult) -> str:
    """A steering result in two lines: from where to where, the error, cycles, syntheses and the stroke.

    Parameters
    ----------
    system : DriftlessSystem
        The steered system.
    result : SteerResult
        The result of :func:`liecontrol.steer`.

    Returns
    -------
    str
    """
    res = result
    syntheses = {id(s): s for s in res.steps}
    return "\n".join(
        [
            f"steered {system.name!r} from {system.format_point(res.states[0])} to {system.format_point(res.final)}",
            f"error {res.error:.2e}; {len(res.steps)} gait cycles from {len(syntheses)} syntheses; stroke of "
            f"{res.stroke.n_segments} segments, T = {res.stroke.total_time:g}, closed: {res.stroke.is_closed()}",
        ]
    )
