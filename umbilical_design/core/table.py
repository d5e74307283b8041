"""Plain-text tables whose columns are as wide as their widest cell, so that any value --
1e-20 or 1e12, inf or nan -- stays in its column (numbers in %g form by default)."""

from __future__ import annotations

import math
from typing import Sequence


def num(value: float | None, digits: int = 4) -> str:
    """A number in ``digits`` significant figures (%g); '-' for None."""
    if value is None:
        return "-"
    v = float(value)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return f"{v:.{digits}g}"


def format_table(header: Sequence[str], rows: Sequence[Sequence[str]], *, left: int = 1,
                 indent: str = "", gap: int = 2) -> list[str]:
    """Lines of a table: the first ``left`` columns left-aligned, the others right-aligned,
    each column as wide as its widest cell, ``gap`` spaces between columns."""
    cols = len(header)
    for r in rows:
        if len(r) != cols:
            raise ValueError(f"a table row has {len(r)} cells, the header {cols}")
    widths = [max(len(str(c)) for c in col) for col in zip(header, *rows)]
    sep = " " * gap

    def line(cells: Sequence[str]) -> str:
        parts = [str(c).ljust(w) if i < left else str(c).rjust(w) for i, (c, w) in enumerate(zip(cells, widths))]
        return (indent + sep.join(parts)).rstrip()

    return [line(header)] + [line(r) for r in rows]
