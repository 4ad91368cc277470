"""Numbers as text for the claims' evidence: significant digits, errors as bounds, vectors, sets;
and the two relative deviations the claims report."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["fmt_num", "fmt_err", "fmt_vec", "fmt_set", "rel_dev", "relwise_dev"]


def fmt_num(x: float, digits: int = 4) -> str:
    """A number with ``digits`` significant digits, ``−`` for minus, ``0`` for |x| < 1e-14.

    Parameters
    ----------
    x : array_like
        Abscissae.
    digits : int, optional
        Significant digits.

    Returns
    -------
    str
    """
    x = float(x)
    if abs(x) < 1e-14:
        return "0"
    return f"{x:.{digits}g}".replace("-", "−")


def fmt_err(x: float) -> str:
    """A (relative) error: two significant digits, ``< 1e-11`` below that (rounding-level values are not
    reproducible across machines, so they are reported as a bound).

    Parameters
    ----------
    x : array_like
        Abscissae.

    Returns
    -------
    str
    """
    x = float(x)
    if not np.isfinite(x):
        return "nan"
    return "< 1e−11" if x < 1e-11 else f"{x:.1e}".replace("-", "−")


def fmt_vec(v: Sequence[float], digits: int = 4) -> str:
    """A vector as ``(a, b, …)``, entries below 1e-13 of its scale as ``0``.

    Parameters
    ----------
    v : sequence of float
        The vector.
    digits : int, optional
        Significant digits.

    Returns
    -------
    str
    """
    v = np.asarray(v, float)
    scale = float(np.abs(v).max()) if v.size else 0.0
    return "(" + ", ".join("0" if abs(a) <= 1e-13 * max(scale, 1e-300) else fmt_num(a, digits) for a in v) + ")"


def fmt_set(values: Sequence[float], digits: int = 3) -> str:
    """Numbers as a set ``{a, b, …}``.

    Parameters
    ----------
    values : sequence of float
        The numbers.
    digits : int, optional
        Significant digits.

    Returns
    -------
    str
    """
    return "{" + ", ".join(fmt_num(v, digits) for v in values) + "}"


def rel_dev(a: np.ndarray, b: np.ndarray) -> float:
    """max |a − b| / max |b| (the scale of the reference).

    Parameters
    ----------
    a : array_like
        Values.
    b : array_like
        Reference values.

    Returns
    -------
    float
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


def relwise_dev(a: np.ndarray, b: np.ndarray) -> float:
    """max over entries of |a − b| / |b| (entrywise relative).

    Parameters
    ----------
    a : array_like
        Values.
    b : array_like
        Reference values.

    Returns
    -------
    float
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b) / np.abs(b)))
