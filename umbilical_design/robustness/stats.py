"""Failure probabilities with their 95 % intervals, and what drives the failures.

- :func:`proportion_interval`: the Wilson score interval or the exact Clopper-Pearson one
  (``scipy.stats.binomtest(...).proportion_ci``, methods ``wilson`` and ``exact``).
- :func:`drivers`: per criterion and parameter, the failure rate conditional on the parameter's
  value in equal-count bins (quantiles of the samples); a parameter's score is the spread of
  those rates (highest bin rate - lowest), the ranking names the parameters whose value most
  changes the chance of failure, and a chi-square test of independence (bins x pass/fail)
  says whether that spread is more than chance (p < 1 %, Bonferroni-adjusted over the
  parameters: a driver). The Spearman rank correlation of the parameter with the
  criterion's margin is given beside it (its sign says which way the parameter hurts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

INTERVALS = ("wilson", "clopper-pearson")
SIGNIFICANCE = 0.01
"""p-value below which a parameter's bins differ significantly in failure rate."""


def proportion_interval(failures: int, samples: int, *, method: str = "wilson",
                        confidence: float = 0.95) -> tuple[float, float]:
    """Two-sided ``confidence`` interval of a binomial proportion ``failures / samples``
    ((0, 1) when there are no samples)."""
    if method not in INTERVALS:
        raise ValueError(f"method must be one of {INTERVALS}, not {method!r}")
    if samples <= 0:
        return 0.0, 1.0
    from scipy.stats import binomtest

    ci = binomtest(int(failures), int(samples)).proportion_ci(
        confidence_level=confidence, method="wilson" if method == "wilson" else "exact")
    return float(ci.low), float(ci.high)


@dataclass(frozen=True)
class CriterionStats:
    """One criterion over the sweep."""

    name: str
    samples: int
    failures: int
    interval: tuple[float, float]
    method: str

    @property
    def probability(self) -> float:
        return self.failures / self.samples if self.samples else math.nan

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "samples": self.samples, "failures": self.failures,
                "probability": self.probability, "interval": list(self.interval), "interval_method": self.method,
                "confidence": 0.95}


def criterion_stats(name: str, failed: npt.NDArray[np.bool_], method: str) -> CriterionStats:
    """:class:`CriterionStats` of a boolean failure vector."""
    n, k = int(failed.size), int(np.count_nonzero(failed))
    return CriterionStats(name=name, samples=n, failures=k, interval=proportion_interval(k, n, method=method),
                          method=method)


@dataclass(frozen=True)
class Driver:
    """How one parameter's value changes one criterion's failure rate."""

    criterion: str
    parameter: str
    score: float
    spearman: float
    bins: tuple[tuple[float, float, int, int], ...]     # (low, high, samples, failures) per bin
    p_value: float = math.nan

    @property
    def significant(self) -> bool:
        """The rates differ between the bins at the 1 % level (chi-square test of independence)."""
        return bool(self.p_value < SIGNIFICANCE)

    def to_json(self) -> dict[str, Any]:
        return {"criterion": self.criterion, "parameter": self.parameter, "score": self.score,
                "p_value": self.p_value, "significant": self.significant,
                "spearman_with_margin": self.spearman,
                "bins": [{"low": lo, "high": hi, "samples": n, "failures": k, "failure_rate": k / n if n else None}
                         for lo, hi, n, k in self.bins]}


def bin_count(samples: int) -> int:
    """Equal-count bins for the conditional rates: 2 to 10, about 20 samples a bin."""
    return int(min(10, max(2, samples // 20)))


def conditional_rates(values: npt.NDArray[np.float64], failed: npt.NDArray[np.bool_],
                      bins: int) -> tuple[tuple[float, float, int, int], ...]:
    """(low, high, samples, failures) of each equal-count bin of ``values`` (ranked, so ties
    and a constant parameter give well-defined bins)."""
    order = np.argsort(values, kind="stable")
    out = []
    for part in np.array_split(order, bins):
        if len(part) == 0:
            continue
        out.append((float(values[part].min()), float(values[part].max()), int(len(part)),
                    int(np.count_nonzero(failed[part]))))
    return tuple(out)


def independence_p_value(bins: tuple[tuple[float, float, int, int], ...]) -> float:
    """p-value of the chi-square test that failure is independent of the bin (1 when the
    table is degenerate: one bin, or no failures or no passes)."""
    table = np.array([[k, n - k] for *_, n, k in bins], dtype=float)
    if len(table) < 2 or table[:, 0].sum() == 0 or table[:, 1].sum() == 0:
        return 1.0
    from scipy.stats import chi2_contingency

    return float(chi2_contingency(table, correction=False).pvalue)


def _spearman(x: npt.NDArray[np.float64], y: npt.NDArray[np.float64]) -> float:
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 3 or np.ptp(x[ok]) == 0 or np.ptp(y[ok]) == 0:
        return math.nan
    from scipy.stats import spearmanr

    return float(spearmanr(x[ok], y[ok]).statistic)


def drivers(names: list[str], values: npt.NDArray[np.float64], criterion: str, failed: npt.NDArray[np.bool_],
            margin: npt.NDArray[np.float64] | None = None) -> list[Driver]:
    """Every parameter ranked by how much it drives ``criterion``'s failures (highest score
    first; ties by name). ``values``: samples x parameters. ``p_value`` is the chi-square
    test's, times the number of parameters (Bonferroni), at most 1."""
    n = len(failed)
    out = []
    for j, name in enumerate(names):
        col = values[:, j]
        b = conditional_rates(col, failed, bin_count(n)) if n else ()
        rates = [k / m for _, _, m, k in b if m]
        score = (max(rates) - min(rates)) if rates else 0.0
        if np.ptp(col) == 0 if n else True:
            score = 0.0                  # a parameter that did not vary drives nothing
        out.append(Driver(criterion=criterion, parameter=name, score=float(score),
                          spearman=_spearman(col, margin) if margin is not None else math.nan, bins=b,
                          p_value=min(1.0, independence_p_value(b) * len(names)) if score > 0 else 1.0))
    return sorted(out, key=lambda d: (-d.score, d.parameter))


__all__ = ["CriterionStats", "Driver", "INTERVALS", "bin_count", "conditional_rates", "criterion_stats", "drivers",
           "proportion_interval"]
