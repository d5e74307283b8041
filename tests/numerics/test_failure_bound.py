"""The certificate's failure-probability bound against closed forms and independent methods."""

from __future__ import annotations

import math

import pytest
from scipy.stats import binom, binomtest

from umbilical_design.core.errors import ParameterError
from umbilical_design.numerics.failure_bound import (clopper_pearson_upper, failure_bound, samples_needed,
                                                     zero_failure_bound)


def test_zero_failure_bound_closed_form():
    # eps = 1 - beta^(1/N); N = 299 -> 0.997 % at 95 %, N = 59 -> 4.95 % (tolerance: rounding)
    assert zero_failure_bound(299, 0.95) == pytest.approx(1 - 0.05 ** (1 / 299), rel=1e-12)
    assert zero_failure_bound(299, 0.95) == pytest.approx(0.009969, abs=5e-6)
    assert zero_failure_bound(59, 0.95) == pytest.approx(0.04951, abs=5e-5)
    assert zero_failure_bound(299, 0.95) <= 0.01 < zero_failure_bound(298, 0.95)
    assert zero_failure_bound(59, 0.95) <= 0.05 < zero_failure_bound(58, 0.95)


def test_samples_needed_is_ln_beta_over_ln_one_minus_eps():
    # N = ceil(ln beta / ln(1 - eps))
    assert samples_needed(0.01, 0.95) == 299
    assert samples_needed(0.05, 0.95) == 59
    for eps, conf in ((0.1, 0.9), (0.001, 0.99), (0.2, 0.5)):
        n = samples_needed(eps, conf)
        assert n == math.ceil(math.log(1 - conf) / math.log(1 - eps))
        assert zero_failure_bound(n, conf) <= eps < (zero_failure_bound(n - 1, conf) if n > 1 else 1.0)


def test_clopper_pearson_with_no_failure_is_the_closed_form():
    for n in (1, 8, 59, 60, 299, 1000):
        from scipy.stats import beta

        # the beta quantile B^-1(conf; 1, N) = 1 - (1 - conf)^(1/N)
        assert float(beta.ppf(0.95, 1, n)) == pytest.approx(zero_failure_bound(n, 0.95), rel=1e-10)
        assert clopper_pearson_upper(0, n) == zero_failure_bound(n)


def _bisect_upper(k: int, n: int, conf: float) -> float:
    """The p with P(X <= k | n, p) = 1 - conf, by bisection on the binomial CDF (decreasing in p)."""
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if binom.cdf(k, n, mid) > 1 - conf:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("k,n", [(1, 59), (3, 60), (8, 8), (7, 8), (50, 299), (251, 299), (1, 10000)])
@pytest.mark.parametrize("conf", [0.95, 0.99, 0.8])
def test_clopper_pearson_against_bisection_and_binomtest(k, n, conf):
    got = clopper_pearson_upper(k, n, conf)
    if k == n:
        assert got == 1.0
        return
    assert got == pytest.approx(_bisect_upper(k, n, conf), rel=1e-9, abs=1e-12)
    # scipy's one-sided exact interval (alternative 'less': [0, upper])
    ci = binomtest(k, n, alternative="less").proportion_ci(confidence_level=conf, method="exact")
    assert got == pytest.approx(ci.high, rel=1e-9)


def test_known_value_one_failure_in_59():
    # one failure in 59 at 95 %: p solves P(X <= 1) = (1 - p)^58 (1 + 58 p) = 0.05, p = 7.79 %
    p = clopper_pearson_upper(1, 59)
    assert (1 - p) ** 58 * (1 + 58 * p) == pytest.approx(0.05, rel=1e-9)
    assert p == pytest.approx(0.0779, abs=5e-5)
    assert failure_bound(0, 59) < failure_bound(1, 59) < failure_bound(2, 59)


@pytest.mark.parametrize("call,field", [
    (lambda: failure_bound(-1, 10), "failures"), (lambda: failure_bound(11, 10), "failures"),
    (lambda: failure_bound(0, 0), "samples"), (lambda: failure_bound(0, 10, 1.0), "--confidence"),
    (lambda: failure_bound(0, 10, float("nan")), "--confidence"), (lambda: samples_needed(0.0), "epsilon"),
    (lambda: failure_bound(True, 10), "failures")])
def test_bad_input_names_the_field(call, field):
    with pytest.raises(ParameterError) as exc:
        call()
    assert exc.value.field == field
