"""The robustness figures are drawn from the verdict's own flags and name the drivers the JSON names."""

from __future__ import annotations

import numpy as np

from umbilical_design.app.reports.robustness_plots import (margin_histogram_data, margin_histograms, scatter_matrix,
                                                           scatter_parameters)
from umbilical_design.robustness.evaluate import SampleRecord
from umbilical_design.robustness.result import RobustnessResult
from umbilical_design.robustness.runners import RunInfo

NAMES = ("a", "b", "c", "d", "e")


def _result(n=400):
    """Failures driven by the fifth parameter only, flagged failed with a positive margin (a
    verdict the margin alone does not make)."""
    rng = np.random.default_rng(1)
    vals = rng.uniform(0.9, 1.1, (n, len(NAMES)))
    failed = vals[:, 4] > 1.07
    margin = np.where(failed, 8.55, rng.uniform(5.0, 20.0, n))
    recs = tuple(SampleRecord(i, tuple(vals[i]), (0.0 if failed[i] else 1.0, margin[i])) for i in range(n))
    return RobustnessResult(names=NAMES, columns=("following.contact.ok", "following.contact.margin"),
                            criteria=("following.contact",), records=recs, run=RunInfo("test", 1, 1, n, 1.0),
                            interval_method="wilson", identity={}), failed


def test_histogram_counts_the_flag_and_says_when_the_margin_disagrees():
    result, failed = _result()
    data = margin_histogram_data(result, "following.contact")
    assert data["failures"] == int(failed.sum()) == len(data["failed"])
    assert data["disagree"] == int(failed.sum())               # every failure has a margin >= 0
    fig = margin_histograms(result)
    title = fig.axes[0].get_title()
    assert f"{int(failed.sum())} failed" in title and "disagree" in title


def test_scatter_draws_the_drivers_the_json_names():
    result, _ = _result()
    json_drivers = {d["parameter"] for d in result.to_json()["drivers"] if d["criterion"] == "any"}
    crit, params, how = scatter_parameters(result)
    assert crit == "any" and params[0] == "e" and "e" in json_drivers
    assert set(params) <= {d.parameter for d in result.drivers["any"] if d.score > 0}
    fig = scatter_matrix(result)
    labels = {ax.get_xlabel().split(" [")[0] for ax in fig.axes if ax.get_xlabel()}
    assert labels == set(params)
