"""Quintic approach (eq. 87) and its closed-form minimum duration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.laws.platform.trajectory import Quintic, min_duration_s


def test_eq87_and_its_peaks():
    z0, T = 0.12, 3.0
    q = Quintic.between(0.0, T, z0, 0.0)
    for s in np.linspace(0, 1, 11):
        # eq. 87: z = z0 + (0 - z0)(10 s^3 - 15 s^4 + 6 s^5)
        assert q.state(s * T)[0] == pytest.approx(z0 - z0 * (10 * s**3 - 15 * s**4 + 6 * s**5), abs=1e-15)
    t = np.linspace(0, T, 20001)
    v = np.array([q.state(x)[1] for x in t])
    a = np.array([q.state(x)[2] for x in t])
    assert np.max(np.abs(v)) == pytest.approx(1.875 * z0 / T, rel=1e-8)
    assert np.max(np.abs(a)) == pytest.approx(10 / math.sqrt(3) * z0 / T**2, rel=1e-6)
    assert q.state(0)[1:] == (0.0, 0.0) and abs(q.state(T)[1]) < 1e-15 and q.state(T)[2] == 0.0


def test_minimum_duration_is_tight():
    for d, vmax, amax in ((0.12, 0.1, 0.5), (0.01, 0.1, 0.05), (0.3, 0.02, 1.0)):
        T = min_duration_s(d, vmax, amax)
        q = Quintic.between(0.0, T, d, 0.0)
        t = np.linspace(0, T, 4001)
        v = max(abs(q.state(x)[1]) for x in t)
        a = max(abs(q.state(x)[2]) for x in t)
        assert v <= vmax * (1 + 1e-9) and a <= amax * (1 + 1e-6)
        assert max(v / vmax, a / amax) == pytest.approx(1.0, rel=1e-5)  # one limit is reached


def test_replan_is_smooth_and_within_limits():
    q = Quintic.approach(0.0, 0.12, v_max_m_s=0.1, a_max_m_s2=0.5)
    t1 = 0.4 * q.duration_s
    r = q.replan(t1, 0.03, v_max_m_s=0.1, a_max_m_s2=0.5)
    for k in range(3):
        assert r.state(t1)[k] == pytest.approx(q.state(t1)[k], abs=1e-12)
    t = np.linspace(t1, r.end_s, 2001)
    assert max(abs(r.state(x)[1]) for x in t) <= 0.1 * (1 + 1e-6)
    assert r.state(r.end_s)[0] == pytest.approx(0.03, abs=1e-12)


def test_exact_peaks_bound_the_sampled_ones():
    q = Quintic.between(0.0, 2.0, 0.1, -0.05, 0.03, -0.2, 0.01, 0.0)
    pv, pa = q.peaks()
    t = np.linspace(0, 2.0, 200001)
    sv = max(abs(q.state(x)[1]) for x in t)
    sa = max(abs(q.state(x)[2]) for x in t)
    assert sv <= pv * (1 + 1e-12) and pv == pytest.approx(sv, rel=1e-8)
    assert sa <= pa * (1 + 1e-12) and pa == pytest.approx(sa, rel=1e-6)


def test_replan_from_a_state_accelerating_past_the_limit_stays_near_it():
    """Over the speed limit and still accelerating: no C^2 quintic can keep |z'| <= |v|, so the
    re-plan takes the duration with the smallest excess instead of growing without bound."""
    q = Quintic.between(0.0, 0.7, 0.0, 0.05, 0.03, 0.1)
    z, v, a = q.state(0.3)
    assert v > 0.1 and a > 0
    r = q.replan(0.3, 0.06, v_max_m_s=0.1, a_max_m_s2=0.5)
    assert 0.1 < r.duration_s < 5.0
    pv, pa = r.peaks()
    assert pv < 1.02 * v and pa <= 0.5 * 1.02
    assert r.state(r.end_s) == pytest.approx((0.06, 0.0, 0.0), abs=1e-12)


def test_real_roots_in_against_numpy():
    from umbilical_design.laws.platform.trajectory import real_roots_in

    rng = np.random.default_rng(11)
    for _ in range(300):
        c = tuple(rng.normal(0, 1, rng.integers(2, 6)))
        got = real_roots_in(c, -2.0, 2.0)
        ref = sorted(r.real for r in np.roots(c[::-1]) if abs(r.imag) < 1e-7 and -2.0 <= r.real <= 2.0)
        assert len(got) == len(ref)
        np.testing.assert_allclose(got, ref, atol=1e-6)
