"""The failure-probability bound a validation sample gives.

N independent samples from the dispersions, k of which fail: with confidence 1 - beta the
failure probability p is below the one-sided Clopper-Pearson upper bound, the p at which
k or fewer failures in N has probability beta,

    P(X <= k | N, p) = beta,   i.e.   p = B^-1(1 - beta; k + 1, N - k)

(B^-1 the quantile of the beta distribution; ``scipy.stats.beta.ppf``). With k = 0 this is the
closed form eps = 1 - beta^(1/N) (the binomial CDF at 0 is (1 - p)^N), and the sample size
that proves eps with no failure is N = ceil(ln beta / ln(1 - eps)): 299 samples for 1 % at
95 %, 59 for 5 %. With k = N nothing is proven: the bound is 1.
"""

from __future__ import annotations

import math

from ..core.errors import ParameterError


def _check(samples: int, failures: int, confidence: float) -> None:
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise ParameterError("samples", samples, "must be an integer >= 1")
    if isinstance(failures, bool) or not isinstance(failures, int) or not 0 <= failures <= samples:
        raise ParameterError("failures", failures, f"must be an integer in [0, {samples}]")
    check_confidence(confidence)


def check_confidence(confidence: float, field: str = "--confidence") -> float:
    """A confidence level: a finite number in (0, 1)."""
    c = float(confidence)
    if not (math.isfinite(c) and 0.0 < c < 1.0):
        raise ParameterError(field, confidence, "must be a number in (0, 1), e.g. 0.95")
    return c


def zero_failure_bound(samples: int, confidence: float = 0.95) -> float:
    """eps = 1 - beta^(1/N), beta = 1 - confidence: the failure probability bound of N samples
    that all pass. Computed as -expm1(ln(beta) / N), exact to rounding for large N."""
    _check(samples, 0, confidence)
    return -math.expm1(math.log1p(-confidence) / samples)


def clopper_pearson_upper(failures: int, samples: int, confidence: float = 0.95) -> float:
    """The one-sided Clopper-Pearson upper bound of the failure probability, k of N failing
    (the module notes); 1 when every sample failed."""
    _check(samples, failures, confidence)
    if failures == samples:
        return 1.0
    if failures == 0:
        return zero_failure_bound(samples, confidence)
    from scipy.stats import beta

    return float(beta.ppf(confidence, failures + 1, samples - failures))


def failure_bound(failures: int, samples: int, confidence: float = 0.95) -> float:
    """The bound the certificate states: :func:`zero_failure_bound` with no failure, else
    :func:`clopper_pearson_upper` (the same formula; the closed form is used where it applies)."""
    return clopper_pearson_upper(failures, samples, confidence)


def samples_needed(epsilon: float, confidence: float = 0.95) -> int:
    """The least N whose zero-failure bound is at most ``epsilon``: ceil(ln beta / ln(1 - eps))."""
    e = float(epsilon)
    if not (math.isfinite(e) and 0.0 < e < 1.0):
        raise ParameterError("epsilon", epsilon, "must be a number in (0, 1)")
    check_confidence(confidence)
    n = max(1, math.ceil(math.log1p(-confidence) / math.log1p(-e)))
    while n > 1 and zero_failure_bound(n - 1, confidence) <= e:     # (rounding of the ratio)
        n -= 1
    while zero_failure_bound(n, confidence) > e:
        n += 1
    return n


__all__ = ["check_confidence", "clopper_pearson_upper", "failure_bound", "samples_needed", "zero_failure_bound"]
