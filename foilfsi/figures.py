"""The one figure helper of the application: matplotlib figures without pyplot, saved atomically.

A bare `matplotlib.figure.Figure` renders through the Agg canvas without pyplot's global state or a
display, so drawing a figure never changes the caller's matplotlib backend. matplotlib is imported
inside the functions.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from foiltools.files import atomic_path

__all__ = ["new_figure", "save_png"]


def new_figure(size: tuple[float, float], **options: Any) -> Any:
    """A new `Figure` of ``size`` (inches) on the Agg canvas; ``options`` go to `Figure` (e.g. ``layout``)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=size, **options)
    FigureCanvasAgg(figure)
    return figure


def save_png(figure: Any, path: str | Path, *, dpi: int = 120, tight: bool = False) -> Path:
    """Write the figure as a PNG at ``path``, atomically; ``tight`` crops to the drawn area."""
    target = Path(path)
    with atomic_path(target) as temporary:
        figure.savefig(temporary, dpi=dpi, format="png", bbox_inches="tight" if tight else None)
    return target
