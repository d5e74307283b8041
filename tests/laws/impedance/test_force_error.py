"""Steady-state force error, eqs. 55-64 with the eq. 61 correction."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.laws.impedance import force_error as fe


def _cases(n=500, seed=2):
    rng = np.random.default_rng(seed)
    return (rng.uniform(0.0, 0.1, n), rng.uniform(0.0, 0.1, n), 10 ** rng.uniform(2, 6, n),
            10 ** rng.uniform(2, 5, n), rng.uniform(-50, 50, n))


def test_eq58_59_60_closed_forms():
    x_d, x_e, k_e, k_d, f_r = _cases()
    e = fe.steady_state_error(x_d, x_e, k_e, k_d, f_r)
    k_eq = k_d * k_e / (k_d + k_e)                                  # eq. 59
    np.testing.assert_allclose(fe.equivalent_stiffness(k_d, k_e), k_eq, rtol=1e-12)
    np.testing.assert_allclose(e, k_eq * (f_r / k_e + x_e - x_d), rtol=1e-12, atol=1e-12)   # eq. 58, second form
    f = fe.steady_state_force(x_d, x_e, k_e, k_d, f_r)
    np.testing.assert_allclose(f, f_r - e, rtol=1e-12, atol=1e-12)                       # eq. 60
    np.testing.assert_allclose(f, k_eq * (f_r / k_d + x_d - x_e), rtol=1e-12, atol=1e-12)


def test_steady_state_is_the_impedance_equilibrium():
    # independent check: solve k_d (x - x_d) = f_r - k_e (x - x_e) for x, then f = k_e (x - x_e)
    x_d, x_e, k_e, k_d, f_r = _cases(seed=4)
    x = (f_r + k_d * x_d + k_e * x_e) / (k_d + k_e)
    np.testing.assert_allclose(fe.steady_state_force(x_d, x_e, k_e, k_d, f_r), k_e * (x - x_e), rtol=1e-10, atol=1e-10)


def test_eq61_correction():
    x_e, k_e, k_d, f_r = 0.05, 10_000.0, 2000.0, 10.0
    good = fe.zero_error_trajectory(x_e, k_e, f_r)
    assert good == pytest.approx(x_e + f_r / k_e, abs=1e-15)
    assert abs(fe.steady_state_error(good, x_e, k_e, k_d, f_r)) < 1e-12
    printed = fe.paper_eq61_trajectory(x_e, k_d, f_r)
    wrong = fe.steady_state_error(printed, x_e, k_e, k_d, f_r)
    # the printed eq. 61 leaves e_ss = k_d f_r (1 - k_e/k_d)/(k_d + k_e) = 6.667 N here
    assert wrong == pytest.approx(k_d * f_r * (1 - k_e / k_d) / (k_d + k_e), rel=1e-12)
    assert abs(wrong) > 1.0


def test_eq63_closed_form_and_consistency():
    rng = np.random.default_rng(9)
    n = 500
    k_e = 10 ** rng.uniform(3, 5, n)
    k_d = 10 ** rng.uniform(2, 4, n)
    f_r = rng.uniform(1, 50, n)
    x_e = rng.uniform(0, 0.1, n)
    dx = rng.uniform(-0.005, 0.005, n)
    dk = rng.uniform(-0.5, 0.5, n) * k_e
    e63 = fe.error_from_estimates(dx, dk, k_e, k_d, f_r)
    np.testing.assert_allclose(e63, k_d / (k_d + k_e) * (k_e * dx - dk / (k_e - dk) * f_r), rtol=1e-12, atol=1e-12)
    # and it is eq. 58 evaluated at x_d = x_e~ + f_r/k_e~
    x_d = (x_e - dx) + f_r / (k_e - dk)
    np.testing.assert_allclose(e63, fe.steady_state_error(x_d, x_e, k_e, k_d, f_r), rtol=1e-9, atol=1e-9)


def test_force_error_map():
    m = fe.force_error_map(10_000.0, 2000.0, 10.0, n=21)
    assert m.e_ss_n.shape == (21, 21)
    assert abs(m.e_ss_n[10, 10]) < 1e-12          # both errors zero -> no error
    assert m.e_ss_n[10, -1] > 0 > m.e_ss_n[10, 0]  # dx_e > 0 (port further) -> too little force
