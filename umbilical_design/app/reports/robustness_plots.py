"""Figures of a robustness sweep: the margin of every criterion as a histogram (the pass/fail
line at 0), and a scatter matrix of the parameters that drive the failures, failed samples
marked. Built on ``matplotlib.figure.Figure`` (no pyplot state); the CLI saves them."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from ._figure import new_figure, quiet


@quiet
def margin_histograms(result) -> Figure:
    """One histogram per criterion of its margin over the samples (finite margins; the count of
    non-finite ones in the title), the pass/fail boundary at 0 dashed."""
    from ...robustness.criteria import registry

    units = {c.name: c.margin_unit for ev in registry().values() for c in ev.criteria}
    names = list(result.criteria)
    cols = min(3, max(1, len(names)))
    rows = max(1, math.ceil(len(names) / cols))
    fig = new_figure(4.2 * cols, 3.0 * rows, left=0.07, right=0.98, bottom=0.12 / rows + 0.04, top=0.9, hspace=0.6)
    fig.suptitle(f"Margins of {len(result.records)} samples (>= 0 passes)")
    for k, name in enumerate(names):
        ax = fig.add_subplot(rows, cols, k + 1)
        m = result.margin(name)
        fin = m[np.isfinite(m)]
        failed = result.failed(name)
        if fin.size:
            ax.hist(fin, bins=min(50, max(5, int(math.sqrt(fin.size)))), color="tab:blue", alpha=0.8)
        ax.axvline(0.0, color="tab:red", linestyle="--", linewidth=1)
        extra = f", {int(m.size - fin.size)} non-finite" if fin.size < m.size else ""
        ax.set_title(f"{name}: {int(failed.sum())} failed{extra}", fontsize=9)
        unit = units.get(name, "1")
        ax.set_xlabel(f"margin [{unit}]" if unit != "1" else "margin [1]", fontsize=8)
        ax.set_ylabel("samples", fontsize=8)
        ax.tick_params(labelsize=7)
    return fig


def _unit(name: str) -> str:
    from ...robustness.parameters import BY_NAME

    u = BY_NAME[name].unit if name in BY_NAME else "1"
    return "x nominal" if u == "1" else u


@quiet
def scatter_matrix(result, parameters: list[str] | None = None, *, criterion: str = "any") -> Figure:
    """Pairs of ``parameters`` (default: the top drivers of ``criterion``, at most four), each
    sample a dot, the samples failing ``criterion`` red; the diagonal shows each parameter's
    histogram of passing and failing samples."""
    if parameters is None:
        ds = result.drivers.get(criterion, [])
        parameters = [d.parameter for d in ds if d.score > 0][:4] or list(result.names[:4])
    n = max(1, len(parameters))
    fig = new_figure(2.6 * n + 0.6, 2.6 * n + 0.4, left=0.1, right=0.98, bottom=0.1, top=0.92, hspace=0.15, wspace=0.15)
    failed = result.failed(criterion) if result.records else np.zeros(0, dtype=bool)
    fig.suptitle(f"Samples failing '{criterion}' (red, {int(failed.sum())}) among {len(result.records)}")
    idx = [result.names.index(p) for p in parameters]
    vals = result.values
    for r, i in enumerate(idx):
        for c, j in enumerate(idx):
            ax = fig.add_subplot(n, n, r * n + c + 1)
            if r == c:
                x = vals[:, i]
                ax.hist([x[~failed], x[failed]], bins=20, stacked=True, color=["0.6", "tab:red"])
            else:
                ax.scatter(vals[~failed, j], vals[~failed, i], s=4, color="0.6", linewidths=0)
                ax.scatter(vals[failed, j], vals[failed, i], s=6, color="tab:red", linewidths=0)
            if r == n - 1:
                ax.set_xlabel(f"{parameters[c]} [{_unit(parameters[c])}]", fontsize=7)
            else:
                ax.set_xticklabels([])
            if c == 0:
                ax.set_ylabel(f"{parameters[r]} [{_unit(parameters[r])}]" if r != c else "samples", fontsize=7)
            ax.tick_params(labelsize=6)
    return fig


__all__ = ["margin_histograms", "scatter_matrix"]
