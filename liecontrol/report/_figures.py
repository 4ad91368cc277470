"""Matplotlib, an optional dependency: figures drawn off-screen on the Agg canvas and embedded as PNG data URIs.

No pyplot: figures are :class:`matplotlib.figure.Figure` objects on a
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg`, so the global
backend of the caller is never changed, no window is opened and no figure is
left registered anywhere.
"""

from __future__ import annotations

import base64
import io
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

from .._errors import OptionalDependencyError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["MissingDependencyError", "require_matplotlib", "plotting", "new_figure", "to_data_uri"]

_RC: dict[str, Any] = {
    "text.usetex": False,
    "font.size": 9.5,
    "axes.titlesize": 10.5,
    "axes.labelsize": 9.5,
    "legend.fontsize": 8.5,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "figure.dpi": 100,
    "savefig.bbox": "tight",
}


MissingDependencyError = OptionalDependencyError
"""The former name of :class:`liecontrol.OptionalDependencyError` (kept so old imports work)."""


def require_matplotlib() -> None:
    """Raise :class:`MissingDependencyError` unless matplotlib (with its Agg canvas) can be imported."""
    try:
        import matplotlib  # noqa: F401
        from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: F401
        from matplotlib.figure import Figure  # noqa: F401
    except ImportError as exc:
        raise MissingDependencyError(
            "HTML reports draw figures with matplotlib, which is not installed: "
            "pip install 'liecontrol[plots]' (or use fmt='text', 'markdown' or 'json')"
        ) from exc


@contextmanager
def plotting() -> Iterator[None]:
    """Context in which figures are built and saved: checks matplotlib, fixes the style (no TeX)."""
    require_matplotlib()
    import matplotlib

    with matplotlib.rc_context(_RC):
        yield


def new_figure(width: float, height: float) -> "Figure":
    """A figure of ``width`` × ``height`` inches on an Agg canvas (no pyplot)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def to_data_uri(fig: "Figure", dpi: int = 110) -> str:
    """Render ``fig`` as PNG, release it, and return ``data:image/png;base64,…``."""
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    finally:
        fig.clf()
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")
