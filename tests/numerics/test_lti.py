"""The numpy-only LTI helpers against python-control."""

from __future__ import annotations

import control
import numpy as np
import pytest

from umbilical_design.numerics import lti
from umbilical_design.numerics.zoh import _zoh_expm, zoh


def _systems():
    rng = np.random.default_rng(7)
    out = []
    for _ in range(5):
        poles = np.concatenate([-rng.uniform(1, 50, 1),
                                (lambda z: [z, np.conj(z)])(complex(-rng.uniform(1, 20), rng.uniform(1, 60)))])
        den = np.real(np.poly(poles))
        num = np.array([rng.uniform(0.5, 2.0), den[-1]])
        out.append((num, den))
    return out


@pytest.mark.parametrize("num,den", _systems())
def test_step_responses_match_python_control(num, den):
    t = np.linspace(0, 3.0, 3001)
    ref = control.step_response(control.tf(num, den), t).outputs
    a, b, c, d = lti.companion(num, den)
    # |y - y_ref| <= 1e-8 (both exact methods)
    np.testing.assert_allclose(lti.step_response(a, b, c, d, t), ref, atol=1e-8)
    np.testing.assert_allclose(lti.tf_step_response(num, den, t), ref, atol=1e-8)
    np.testing.assert_allclose(lti._step_zoh(a, b, c, d, t), ref, atol=1e-8)


@pytest.mark.parametrize("num,den", _systems())
def test_bandwidth_and_frequency_response(num, den):
    sys = control.tf(num, den)
    a, b, c, d = lti.companion(num, den)
    w = np.geomspace(0.1, 100, 50)
    np.testing.assert_allclose(lti.freq_response(a, b, c, d, w), sys(1j * w), rtol=1e-10)
    np.testing.assert_allclose(lti.tf_freq_response(num, den, w), sys(1j * w), rtol=1e-12)
    # ours is the half-power point |G| = |G(0)|/sqrt(2), i.e. -3.0103 dB
    half_power_db = -20 * np.log10(np.sqrt(2))
    assert lti.bandwidth(a, b, c, d) == pytest.approx(float(control.bandwidth(sys, dbdrop=half_power_db)), rel=1e-6)


def test_step_metrics_match_step_info():
    num, den = [100.0], [1.0, 8.0, 100.0]  # zeta = 0.4: overshoot exp(-pi z/sqrt(1-z^2)) = 25.38 %
    t = np.linspace(0, 3, 30001)
    y = lti.tf_step_response(np.array(num), np.array(den), t)
    m = lti.step_metrics(t, y, 1.0)
    info = control.step_info(control.tf(num, den), t)
    z = 0.4
    assert m.overshoot_pct == pytest.approx(100 * np.exp(-np.pi * z / np.sqrt(1 - z * z)), rel=1e-4)
    assert m.overshoot_pct == pytest.approx(info["Overshoot"], rel=1e-3)
    assert m.rise_time_s == pytest.approx(info["RiseTime"], abs=2e-4)
    assert m.settling_time_s == pytest.approx(info["SettlingTime"], abs=2e-4)


def test_routh_third_order_matches_roots():
    rng = np.random.default_rng(3)
    for _ in range(2000):
        a2, a1, a0 = rng.uniform(-2, 5, 3)
        stable = bool(np.all(np.roots([1.0, a2, a1, a0]).real < 0))
        if abs(a2 * a1 - a0) < 1e-9 or min(abs(a2), abs(a0)) < 1e-9:
            continue
        assert lti.routh_third_order(a2, a1, a0) == stable, (a2, a1, a0)
    # eq. 40 alone is not enough: a2 a1 > a0 holds here, yet python-control finds a pole at
    # s = +2.17 (s^3 - s^2 - 3 s + 1), and the corrected test says unstable
    a2, a1, a0 = -1.0, -3.0, 1.0
    poles = control.tf([1.0], [1.0, a2, a1, a0]).poles()
    assert a2 * a1 > a0 and poles.real.max() == pytest.approx(2.1701, abs=1e-4)
    assert not lti.routh_third_order(a2, a1, a0)


def test_zoh_by_eigenvectors_matches_the_matrix_exponential():
    from scipy.linalg import expm

    rng = np.random.default_rng(4)
    cases = [np.array([[0, 1, 0], [0, 0, 1], [0, -7.7e4, -21.0]]),          # an integrator (lam = 0)
             np.array([[0, 1], [-400.0, -508.0]]), rng.normal(size=(4, 4))]
    for a in cases:
        b = rng.normal(size=(a.shape[0], 1))
        phi, gam = zoh(a, b, 2e-3)
        ref_phi, ref_gam = _zoh_expm(a, b, 2e-3, expm)
        np.testing.assert_allclose(phi, ref_phi, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(gam, ref_gam, rtol=1e-9, atol=1e-15)
