"""Figures without pyplot: making one and writing it.

Every figure of motionid is a :class:`matplotlib.figure.Figure` made here, never through
``matplotlib.pyplot``, so importing or plotting with motionid leaves the user's backend and
pyplot's figure list alone; a notebook shows a returned Figure as its output.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from matplotlib.figure import Figure


def subplots(nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float] = (8.0, 5.0),
             **kwargs: Any) -> tuple[Figure, Any]:
    """A new Figure (constrained layout) and its axes, as ``pyplot.subplots`` returns them.

    Parameters
    ----------
    nrows, ncols : int
        Grid of axes (default 1 x 1).
    figsize : (float, float)
        Width and height [inch] (default 8 x 5).
    **kwargs
        Passed to :meth:`Figure.subplots` (``sharex``, ``squeeze``, ``gridspec_kw`` ...).
    """
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.subplots(nrows, ncols, **kwargs)


def save_figure(fig: Figure, path: str | Path, dpi: int = 110) -> Path:
    """Write ``fig`` as PNG to ``path`` (creating the folder) and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path
