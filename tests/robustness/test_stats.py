"""Failure probabilities' intervals against closed forms, and the driver ranking on data whose
driver is known."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.robustness.stats import (conditional_rates, criterion_stats, drivers, independence_p_value,
                                               proportion_interval)

Z = 1.959963984540054        # the standard normal's 97.5 % quantile


def wilson_closed_form(k: int, n: int) -> tuple[float, float]:
    # (k + z^2/2) / (n + z^2) -+ z / (n + z^2) sqrt(k (n - k) / n + z^2 / 4)
    centre = (k + Z * Z / 2) / (n + Z * Z)
    half = Z / (n + Z * Z) * math.sqrt(k * (n - k) / n + Z * Z / 4)
    return centre - half, centre + half


@pytest.mark.parametrize("k, n", [(0, 100), (3, 100), (50, 100), (100, 100), (1, 7), (17, 10_000)])
def test_wilson_interval_is_the_closed_form(k, n):
    lo, hi = proportion_interval(k, n, method="wilson")
    elo, ehi = wilson_closed_form(k, n)
    assert lo == pytest.approx(max(0.0, elo), abs=1e-12)
    assert hi == pytest.approx(min(1.0, ehi), abs=1e-12)


def test_clopper_pearson_at_zero_and_all_failures_is_the_closed_form():
    # k = 0: upper = 1 - (alpha/2)^(1/n); k = n: lower = (alpha/2)^(1/n)
    for n in (10, 100, 3000):
        lo, hi = proportion_interval(0, n, method="clopper-pearson")
        assert lo == 0.0 and hi == pytest.approx(1.0 - 0.025 ** (1.0 / n), rel=1e-10)
        lo, hi = proportion_interval(n, n, method="clopper-pearson")
        assert hi == 1.0 and lo == pytest.approx(0.025 ** (1.0 / n), rel=1e-10)
    # the known value for 0 of 100 (the "rule of three" gives about 3/n for a one-sided 95 %)
    assert proportion_interval(0, 100, method="clopper-pearson")[1] == pytest.approx(0.036217, abs=1e-6)


def test_clopper_pearson_contains_wilson_centre_and_is_wider():
    for k, n in [(5, 40), (20, 200)]:
        w = proportion_interval(k, n, method="wilson")
        c = proportion_interval(k, n, method="clopper-pearson")
        assert c[0] <= w[0] and c[1] >= w[1]


def test_no_samples_gives_the_whole_unit_interval_and_stats_count():
    assert proportion_interval(0, 0) == (0.0, 1.0)
    s = criterion_stats("x", np.array([True, False, False, True]), "wilson")
    assert (s.samples, s.failures, s.probability) == (4, 2, 0.5)


def test_conditional_rates_and_the_driver_ranking_name_the_known_driver():
    rng = np.random.default_rng(0)
    n = 400
    values = rng.random((n, 3))
    failed = values[:, 1] > 0.7                # the second parameter alone decides
    ranked = drivers(["a", "b", "c"], values, "crit", failed, margin=0.7 - values[:, 1])
    assert ranked[0].parameter == "b" and ranked[0].significant and ranked[0].spearman == pytest.approx(-1.0)
    assert not ranked[1].significant and not ranked[2].significant
    bins = conditional_rates(values[:, 1], failed, 10)
    assert [b[2] for b in bins] == [40] * 10
    assert [b[3] for b in bins[:6]] == [0] * 6 and [b[3] for b in bins[8:]] == [40] * 2
    assert all(b[0] >= a[1] for a, b in zip(bins, bins[1:]))        # the bins are ordered, not overlapping


def test_independence_p_value_is_the_chi_square_closed_form():
    # two bins of 50, 10 and 30 failures: chi2 = n (ad - bc)^2 / (row and column sums) = 17.0667 (1 dof)
    bins = ((0, 1, 50, 10), (1, 2, 50, 30))
    from scipy.stats import chi2

    a, b, c, d = 10, 40, 30, 20
    stat = 100 * (a * d - b * c) ** 2 / ((a + b) * (c + d) * (a + c) * (b + d))
    assert independence_p_value(bins) == pytest.approx(chi2.sf(stat, 1), rel=1e-10)
    assert independence_p_value(((0, 1, 50, 0), (1, 2, 50, 0))) == 1.0
