"""Creating and atomically saving matplotlib figures."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from ..atomic import atomic_path

STYLE: dict[str, Any] = {"font.size": 11, "axes.titlesize": 12, "axes.labelsize": 11,
                         "legend.fontsize": 9, "figure.dpi": 110}


def new_figure(*, figsize: tuple[float, float] = (7.0, 4.5), **kwargs: Any) -> Figure:
    """A Figure with the house font sizes and constrained layout."""
    import matplotlib as mpl

    with mpl.rc_context(STYLE):
        return Figure(figsize=figsize, layout="constrained", **kwargs)


def save_figure(fig: Figure, path: str | os.PathLike[str], *, dpi: int = 130) -> Path:
    """Save ``fig`` to ``path`` atomically (format from the suffix) and return the path."""
    import matplotlib as mpl

    with atomic_path(path) as tmp, mpl.rc_context(STYLE):
        fig.savefig(tmp, dpi=dpi, format=Path(path).suffix.lstrip(".") or "png")
    return Path(path)
