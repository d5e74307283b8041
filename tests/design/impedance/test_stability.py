"""Contact-stability verdicts (eqs. 52-54): closed forms, the exact quadratic, the grid, and
direct simulation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.numerics import lti
from umbilical_design.design.impedance import stability as st

M_D, K_D = 5.0, 2000.0


def test_eq54_closed_form():
    k_e = np.array([0.0, 3.0, 8.0, 48.0]) * K_D
    # (sqrt(1 + kappa) - 1)/2 for kappa = 0, 3, 8, 48 -> 0, 0.5, 1, 3
    np.testing.assert_allclose(st.eq54_min_zeta(k_e, K_D), [0.0, 0.5, 1.0, 3.0], atol=1e-15)
    np.testing.assert_allclose(st.eq54_min_damping(M_D, K_D, k_e),
                               2 * math.sqrt(M_D * K_D) * np.array([0.0, 0.5, 1.0, 3.0]), rtol=1e-14)


def test_pure_spring_bound_equals_frequency_condition_on_a_dense_grid():
    kappa = np.geomspace(1e-3, 1e4, 400)
    zeta = np.geomspace(1e-4, 1e2, 400)
    kk, zz = np.meshgrid(kappa, zeta)
    b_d = zz * 2 * math.sqrt(M_D * K_D)
    bound = st.eq54_ok(M_D, b_d, K_D, kk * K_D)
    exact = st.frequency_ok(M_D, b_d, K_D, kk * K_D)
    # exclude points within 1e-9 of the boundary, where round-off decides
    near = np.abs(zz - st.eq54_min_zeta(kk * K_D, K_D)) < 1e-9 * (1 + zz)
    assert np.array_equal(bound[~near], exact[~near])
    assert bound.any() and (~bound).any()


@pytest.mark.slow
def test_exact_condition_agrees_with_a_fine_grid_and_a_coarse_grid_can_miss():
    rng = np.random.default_rng(5)
    n = 600
    kappa = 10 ** rng.uniform(-2, 3, n)
    be = 10 ** rng.uniform(-1, 3, n) * rng.integers(0, 2, n)
    me = 10 ** rng.uniform(-2, 1, n) * rng.integers(0, 2, n)
    zeta = st.eq54_min_zeta(kappa * K_D, K_D) * rng.uniform(0.5, 1.5, n)
    b_d = zeta * 2 * math.sqrt(M_D * K_D)
    exact = st.frequency_ok(M_D, b_d, K_D, kappa * K_D, be, me)
    fine = st.frequency_ok_grid(M_D, b_d, K_D, kappa * K_D, be, me, n=20000)
    coarse = st.frequency_ok_grid(M_D, b_d, K_D, kappa * K_D, be, me, n=200)
    margin = st.frequency_margin(M_D, b_d, K_D, kappa * K_D, be, me)
    clear = np.abs(margin) > 1e-3
    assert np.array_equal(exact[clear], fine[clear])
    # the grid can only miss a dip, never invent one: exact failures are never coarse passes... the
    # other way round: a coarse grid passes some exact failures
    assert not np.any(~coarse & exact)
    assert np.any(coarse & ~exact), "a 200-point grid should wrongly pass some near-boundary cases"


def test_damping_case_bound_fails_but_frequency_holds():
    k_e = 8.0 * K_D                         # eq. 54 needs zeta_d >= 1
    b_d = 0.8 * 2 * math.sqrt(M_D * K_D)    # zeta_d = 0.8: bound fails
    b_e = 200.0
    assert not st.eq54_ok(M_D, b_d, K_D, k_e)
    # exact with damping: b_d (b_d + b_e) >= m_d k_d (sqrt(1+kappa) - 1)^2
    assert b_d * (b_d + b_e) >= M_D * K_D * (math.sqrt(9.0) - 1) ** 2
    assert st.frequency_ok(M_D, b_d, K_D, k_e, b_e)
    assert st.frequency_ok_grid(M_D, b_d, K_D, k_e, b_e, n=5000)


def test_mass_case_bound_holds_but_frequency_fails():
    k_e = 0.5 * K_D
    b_d = 1.05 * float(st.eq54_min_damping(M_D, K_D, k_e))   # 5 % above the bound
    m_e = 10.0                              # an environment twice as heavy as m_d
    assert st.eq54_ok(M_D, b_d, K_D, k_e)
    assert not st.frequency_ok(M_D, b_d, K_D, k_e, 0.0, m_e)
    w, re = st.real_part_on_grid(M_D, b_d, K_D, k_e, 0.0, m_e, n=5000)
    assert np.min(re) < 0


def test_contact_min_pure_spring_closed_form():
    # H = 1 - k_e/D: p_min = 1 - kappa/(1+kappa) (1 + OS), OS = exp(-pi z'/sqrt(1-z'^2)),
    # z' = b_d / (2 sqrt(m_d (k_d + k_e))) (underdamped), else p_min = k_d/(k_d+k_e)
    for kappa in (0.5, 2.0, 3.0, 10.0, 80.0):
        for zeta in (0.05, 0.3, 0.7, 2.0, 8.0):
            k_e = kappa * K_D
            b_d = zeta * 2 * math.sqrt(M_D * K_D)
            zp = b_d / (2 * math.sqrt(M_D * (K_D + k_e)))
            if zp < 1:
                os_ = math.exp(-math.pi * zp / math.sqrt(1 - zp * zp))
                expected = 1 - kappa / (1 + kappa) * (1 + os_)
            else:
                expected = 1 / (1 + kappa)
            assert float(st.contact_min_ideal(M_D, b_d, K_D, k_e)) == pytest.approx(expected, abs=1e-9)


def test_bound_holds_but_contact_is_lost_for_kappa_above_one():
    k_e = 3.0 * K_D
    b_d = 1.01 * float(st.eq54_min_damping(M_D, K_D, k_e))
    assert st.eq54_ok(M_D, b_d, K_D, k_e) and st.frequency_ok(M_D, b_d, K_D, k_e)
    assert not st.contact_ok_ideal(M_D, b_d, K_D, k_e)
    t, p = st.simulate_contact_step(M_D, b_d, K_D, k_e, dt=1e-5, t_end=1.0)
    assert p[-1] < 0, "direct simulation must lose contact too"


@pytest.mark.parametrize("k_e,zeta,b_e,m_e", [
    (6000.0, 0.51, 0.0, 0.0), (6000.0, 2.0, 0.0, 0.0), (40000.0, 1.0, 150.0, 0.0),
    (40000.0, 4.0, 0.0, 2.0), (1000.0, 0.1, 20.0, 0.5), (200000.0, 12.0, 0.0, 0.0),
])
def test_ideal_contact_check_agrees_with_direct_simulation(k_e, zeta, b_e, m_e):
    b_d = zeta * 2 * math.sqrt(M_D * K_D)
    exact = float(st.contact_min_ideal(M_D, b_d, K_D, k_e, b_e, m_e))
    w_n = math.sqrt((K_D + k_e) / (M_D + m_e))
    dt = 1e-2 / w_n              # the check is exact; simulate at a tenth of a fine step
    t, p = st.simulate_contact_step(M_D, b_d, K_D, k_e, b_e, m_e, dt=dt / 10, t_end=40 / w_n)
    assert (p[-1] >= 0) == (exact >= -st.CONTACT_TOLERANCE)
    if p[-1] >= 0:
        assert float(np.min(p[1:])) == pytest.approx(exact, abs=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("k_e,zeta", [(6000.0, 0.51), (6000.0, 3.0), (60000.0, 8.0), (60000.0, 20.0), (2000.0, 0.3)])
def test_hydraulic_contact_check_agrees_with_direct_simulation(k_e, zeta):
    servo = st.ServoTF.butterworth3(278.05)
    b_d = zeta * 2 * math.sqrt(M_D * K_D)
    r = st.contact_servo(servo, M_D, b_d, K_D, k_e, with_series=True)
    num, den = st.servo_contact_tf(servo, M_D, b_d, K_D, k_e)
    fastest = float(np.max(np.abs(np.roots(den).real)))
    dt_check = 15.0 / (600 * fastest)   # the finest spacing of the grid that brackets extrema
    # the first swings hold every loss of contact: simulate 40 contact periods at a tenth of it
    t_end = min(r.t_s[-1], 40 * 2 * math.pi / math.sqrt((K_D + k_e) / M_D))
    t, p = st.simulate_contact_step(M_D, b_d, K_D, k_e, servo=servo, dt=dt_check / 10, t_end=t_end)
    lost_sim = p[-1] < 0
    assert lost_sim == (r.min_penetration < -st.CONTACT_TOLERANCE)
    # the two responses agree while in contact (the exact response evaluated at the same times)
    n = len(t) if not lost_sim else len(t) - 1
    exact = lti.tf_step_response(*st.servo_contact_tf(servo, M_D, b_d, K_D, k_e), t[:n])
    np.testing.assert_allclose(p[:n], exact, atol=1e-8)
    if not lost_sim:
        # and the check's exact margin (least p after the first swing) is the simulated one
        final = float(np.polyval(num, 0.0) / np.polyval(den, 0.0))
        half = int(np.argmax(p >= 0.5 * final))
        d = np.diff(p[half:])
        turns = np.nonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0]
        sim_margin = float(np.min(p[half + turns[0] + 1:])) if len(turns) else final
        # the check's minimum includes the limit t -> inf, beyond the simulated span
        assert min(sim_margin, final) == pytest.approx(r.min_penetration, abs=1e-6)


def test_hydraulic_servo_is_stricter_than_ideal_at_high_stiffness():
    servo = st.ServoTF.butterworth3(278.05)
    k_e = 50 * K_D
    b_d = 1.2 * 1114.0  # passes the ideal check over 1e3..1e5 (see the rig's suggest)
    assert st.contact_ok_ideal(M_D, b_d, K_D, k_e)
    assert not st.contact_ok_servo(servo, M_D, b_d, K_D, k_e)


def test_servo_tf_three_state_is_butterworth():
    # k_df k_sh w^2 = w_nc^3 etc. when the gains are the corrected eq. 43
    from umbilical_design.design.servo.flow_gain import placed_servo_model
    from umbilical_design.design.servo.three_state import three_state_gains
    from umbilical_design.plant.file import default_plant

    s = placed_servo_model(default_plant())
    g = three_state_gains(s, 250.0)
    tf = st.ServoTF.three_state(s.omega_h_rad_s, s.zeta_h, s.k_sh, *g)
    b = st.ServoTF.butterworth3(250.0)
    np.testing.assert_allclose(tf.den, b.den, rtol=1e-12)
    np.testing.assert_allclose(tf.num, b.num, rtol=1e-12)


def test_vectorised_sweep_shapes():
    k_e = np.geomspace(1e3, 1e5, 100_000)
    b_d = 2000.0
    assert st.eq54_ok(M_D, b_d, K_D, k_e).shape == (100_000,)
    assert st.frequency_ok(M_D, b_d, K_D, k_e).shape == (100_000,)
    assert st.contact_min_ideal(M_D, b_d, K_D, k_e).shape == (100_000,)
