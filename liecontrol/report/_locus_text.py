"""Plain text of a :class:`~liecontrol.LocusResult` (``str(result)``, the command line's ``singular-locus``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from .._loci import LocusResult

__all__ = ["locus_text"]


def locus_text(result: "LocusResult") -> str:
    """The located points of a singular locus, one line each, with the rank, growth and restoring brackets.

    Parameters
    ----------
    result : LocusResult
        The result of :func:`~liecontrol.singular_locus`.

    Returns
    -------
    str
        A header (system, depth, slice, measure and its words, base point),
        one line per located point (its coordinates to 12 significant
        digits, the rank at the depth, the growth vector and the depth and
        brackets that restore the rank), the counts of invalid sampled
        points and discarded candidates when there are any, and what was
        shown (:attr:`~liecontrol.LocusResult.findings`, one per line: the
        resolution reached, the curvature a hidden pair of roots would need,
        what is left inconclusive).
    """
    grid = " × ".join(f"{nm} in [{v.min():.6g}, {v.max():.6g}] ({v.size})" for nm, v in result.axes.items())
    lines = [
        f"singular locus of {result.system!r} at depth {result.depth} over {grid}",
        f"measure: {result.measure} of {', '.join(result.words)}",
    ]
    if result.point:
        lines.append("at " + ", ".join(f"{k}={v:.6g}" for k, v in result.point.items()))
    if not result.points:
        lines.append(f"no point where the rank at depth {result.depth} drops below {result.dimension} was found")
    for p in result.points:
        where = ", ".join(f"{k}={v:.12g}" for k, v in p.coordinates.items())
        restore = (
            f"restored at depth {p.step} by {', '.join(p.restoring)}"
            if p.restored
            else f"not restored up to depth {p.report.depth}"
        )
        lines.append(
            f"  {where}: rank {p.rank} at depth {result.depth}, growth ({', '.join(map(str, p.growth))}); {restore}"
        )
    if result.invalid_points:
        lines.append(f"{result.invalid_points} sampled point(s) lie outside the model's validity")
    if result.discarded:
        lines.append(f"{result.discarded} candidate(s) discarded (full rank there, or outside the validity)")
    if result.findings:
        lines.append("shown:" if result.converged else "shown (inconclusive):")
        lines += [f"  - {f}" for f in result.findings]
    return "\n".join(lines)
