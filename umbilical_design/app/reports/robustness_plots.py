"""Figures of a robustness sweep: the margin of every criterion as a histogram (the pass/fail
line at 0), and a scatter matrix of the parameters that drive the failures, failed samples
marked. Built on ``matplotlib.figure.Figure`` (no pyplot state); the CLI saves them."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from ._figure import new_figure, quiet


def margin_histogram_data(result, name: str) -> dict:
    """One criterion's margins split by the verdict's own flag (``NAME.ok``): finite margins of
    the passing and of the failing samples, the count of non-finite margins, the failures (the
    flag's, as the sweep's statistics count them) and how many flags disagree with the margin's
    sign (a failure with a margin >= 0 or a pass below 0: the margin is then not the whole
    verdict, and the figure says so rather than hide the failures among the passes)."""
    m = result.margin(name)
    failed = result.failed(name)
    fin = np.isfinite(m)
    disagree = int(np.count_nonzero(fin & ((failed & (m >= 0.0)) | (~failed & (m < 0.0)))))
    return {"passed": m[fin & ~failed], "failed": m[fin & failed], "non_finite": int(np.count_nonzero(~fin)),
            "failures": int(np.count_nonzero(failed)), "disagree": disagree}


@quiet
def margin_histograms(result) -> Figure:
    """One histogram per criterion of its margin over the samples (finite margins; the count of
    non-finite ones in the title), stacked by the verdict's flag (failed red), the pass/fail
    boundary at 0 dashed (:func:`margin_histogram_data`)."""
    from ...robustness.criteria import registry

    units = {c.name: c.margin_unit for ev in registry().values() for c in ev.criteria}
    names = list(result.criteria)
    cols = min(3, max(1, len(names)))
    rows = max(1, math.ceil(len(names) / cols))
    fig = new_figure(4.2 * cols, 3.0 * rows, left=0.07, right=0.98, bottom=0.12 / rows + 0.04, top=0.9, hspace=0.6)
    fig.suptitle(f"Margins of {len(result.records)} samples (>= 0 passes)")
    for k, name in enumerate(names):
        ax = fig.add_subplot(rows, cols, k + 1)
        data = margin_histogram_data(result, name)
        fin = np.concatenate([data["passed"], data["failed"]])
        if fin.size:
            ax.hist([data["passed"], data["failed"]], bins=min(50, max(5, int(math.sqrt(fin.size)))), stacked=True,
                    color=["tab:blue", "tab:red"], alpha=0.8, label=["passed (the flag)", "failed (the flag)"])
        ax.axvline(0.0, color="tab:red", linestyle="--", linewidth=1)
        extra = f", {data['non_finite']} non-finite" if data["non_finite"] else ""
        odd = f"\n{data['disagree']} flag(s) disagree with the margin's sign" if data["disagree"] else ""
        ax.set_title(f"{name}: {data['failures']} failed{extra}{odd}", fontsize=9)
        unit = units.get(name, "1")
        ax.set_xlabel(f"margin [{unit}]" if unit != "1" else "margin [1]", fontsize=8)
        ax.set_ylabel("samples", fontsize=8)
        ax.tick_params(labelsize=7)
    return fig


def scatter_parameters(result, criterion: str = "any") -> tuple[str, list[str], str]:
    """The criterion and parameters the scatter draws by default, and a line saying which: the
    drivers with a score > 0 the sweep names for ``criterion`` (at most four: ``result.drivers``,
    whose top ones ``to_json`` lists), else those of the criterion with the most failures that
    has drivers, else (no driver anywhere) the first four dispersed parameters, said plainly."""
    named = {c: [d.parameter for d in ds if d.score > 0][:4] for c, ds in result.drivers.items()}
    if named.get(criterion):
        return criterion, named[criterion], f"the drivers of '{criterion}'"
    ranked = sorted((c for c in named if named[c] and c != criterion),
                    key=lambda c: (-int(np.count_nonzero(result.failed(c))), c))
    if ranked:
        return ranked[0], named[ranked[0]], f"the drivers of '{ranked[0]}' ('{criterion}' has none)"
    return criterion, list(result.names[:4]), "no criterion has a driver: the first dispersed parameters"


def _unit(name: str) -> str:
    from ...robustness.parameters import BY_NAME

    u = BY_NAME[name].unit if name in BY_NAME else "1"
    return "x nominal" if u == "1" else u


@quiet
def scatter_matrix(result, parameters: list[str] | None = None, *, criterion: str = "any") -> Figure:
    """Pairs of ``parameters`` (default: :func:`scatter_parameters`, the drivers the sweep's JSON
    names), each sample a dot, the samples failing the criterion red; the diagonal shows each
    parameter's histogram of passing and failing samples."""
    how = "the parameters given"
    if parameters is None:
        criterion, parameters, how = scatter_parameters(result, criterion)
    n = max(1, len(parameters))
    fig = new_figure(2.6 * n + 0.6, 2.6 * n + 0.4, left=0.1, right=0.98, bottom=0.1, top=0.9, hspace=0.15, wspace=0.15)
    failed = result.failed(criterion) if result.records else np.zeros(0, dtype=bool)
    fig.suptitle(f"Samples failing '{criterion}' (red, {int(failed.sum())}) among {len(result.records)}\n{how}",
                 fontsize=10)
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


__all__ = ["margin_histogram_data", "margin_histograms", "scatter_matrix", "scatter_parameters"]
