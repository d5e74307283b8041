"""Figure construction and saving shared by the plot modules.

Figures are laid out with fixed margins (``Figure.subplots_adjust``) rather than a layout
engine: constrained layout measured every tick label of every axis twice per figure and cost
more than the rest of the drawing together.
"""

from __future__ import annotations

import functools
import io
import warnings
from pathlib import Path
from typing import Any, Callable

import numpy as np

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ...core.atomic import write_bytes_atomic


def quiet(build: Callable[..., Figure]) -> Callable[..., Figure]:
    """Run a figure builder without passing on numeric warnings (see :func:`save_figure`)."""

    @functools.wraps(build)
    def wrapper(*args: Any, **kwargs: Any) -> Figure:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return build(*args, **kwargs)

    return wrapper


def new_figure(width_in: float, height_in: float, *, left: float = 0.09, right: float = 0.97,
               bottom: float = 0.1, top: float = 0.92, hspace: float = 0.3, wspace: float = 0.25) -> Figure:
    """A ``Figure`` (no pyplot state) with fixed margins, fractions of the figure."""
    fig = Figure(figsize=(width_in, height_in))
    fig.subplots_adjust(left=left, right=right, bottom=bottom, top=top, hspace=hspace, wspace=wspace)
    return fig


PNG_COMPRESS_LEVEL = 1
"""zlib level of the PNGs: lossless at any level; 1 encodes in about half the time of
matplotlib's default (6) for files some 12 % larger."""


def figure_png(fig: Figure, *, dpi: int = 120) -> bytes:
    """``fig`` rendered to PNG bytes with the Agg canvas (headless). Numeric warnings raised
    while drawing (a log axis asked to show 1e300, say) are not passed on: the figures'
    numbers are reported, and judged, by the command that draws them."""
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        fig.savefig(buf, format="png", dpi=dpi, pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})
    return buf.getvalue()


def save_figure(fig: Figure, path: str | Path, *, dpi: int = 120) -> Path:
    """Render ``fig`` to PNG (:func:`figure_png`) and write it atomically."""
    write_bytes_atomic(path, figure_png(fig, dpi=dpi))
    return Path(path)
