"""A figure to draw, named by its builder: what the commands hand to the renderer."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["FigureJob"]


@dataclass(frozen=True)
class FigureJob:
    """One figure to draw: ``builder`` names a function ``"module:function"`` returning a
    ``matplotlib.figure.Figure`` from ``args`` / ``kwargs`` (picklable: result objects, arrays);
    ``name`` is the file name the caller will give it (and the job's key)."""

    name: str
    builder: str
    args: tuple = ()
    kwargs: dict = field(default_factory=dict)
