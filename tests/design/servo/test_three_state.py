"""Three-state placement (eqs. 35-43, eq. 43 corrected) against closed forms, python-control
and sympy; the rig's limits; the PID baseline."""

from __future__ import annotations

import dataclasses
import math

import control
import numpy as np
import pytest

from umbilical_design.numerics import lti
from umbilical_design.design.servo import three_state as ts
from umbilical_design.design.servo.pid import pid_closed_loop_tf, ziegler_nichols_pid
from umbilical_design.laws.hydraulic.servo import ServoModel
from umbilical_design.design.servo.flow_gain import placed_servo_model


def random_servos(n=25, seed=11):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield ServoModel(omega_h_rad_s=rng.uniform(50, 800), zeta_h=rng.uniform(0.01, 0.6),
                         k_sh=rng.uniform(0.005, 0.5), area_m2=1e-3, total_volume_m3=5e-4,
                         flow_pressure_coefficient=1e-12, cylinder_model="symmetric",
                         compensated=True)


@pytest.fixture(scope="module")
def limits(plant):
    return ts.RigLimits.from_plant(plant)


def test_gains_closed_form_and_python_control():
    for s in random_servos():
        for ratio in (0.3, 0.9, 1.0, 1.6):
            w_nc = ratio * s.omega_h_rad_s
            kdf, kvf, kaf = ts.three_state_gains(s, w_nc)
            w, z, k = s.omega_h_rad_s, s.zeta_h, s.k_sh
            # corrected eq. 43: k_df = w_nc^3/(k w^2), k_vf = (2 w_nc^2 - w^2)/(k w^2), k_af = 2(w_nc - z w)/(k w^2)
            ref = (w_nc**3 / (k * w * w), (2 * w_nc**2 - w * w) / (k * w * w), 2 * (w_nc - z * w) / (k * w * w))
            for got, want in zip((kdf, kvf, kaf), ref):
                assert abs(got - want) <= 1e-12 * abs(want)
            poles = ts.butterworth3_poles(w_nc)
            for placed in (control.acker(s.a_matrix, s.b_matrix, poles),
                           control.place(s.a_matrix, s.b_matrix, poles)):
                placed = np.asarray(placed).ravel()
                np.testing.assert_allclose([kdf, kvf, kaf], placed, rtol=1e-9, atol=1e-9 * abs(kdf))


def test_achieved_poles_and_butterworth_bandwidth(plant, limits):
    s = placed_servo_model(plant)
    for ratio in (0.6, 0.8, 1.0, 1.1):
        d = ts.place_three_state(s, omega_nc_rad_s=ratio * s.omega_h_rad_s, limits=limits)
        np.testing.assert_allclose(np.sort_complex(d.poles), np.sort_complex(d.requested_poles),
                                   rtol=1e-9)
        # eq. 42 is the third-order Butterworth polynomial: -3 dB at omega_nc (within 0.5 %)
        assert d.bandwidth_rad_s == pytest.approx(d.omega_nc_rad_s, rel=0.005)
        assert d.routh_stable
        # the Butterworth step: 8.15 % overshoot whatever omega_nc; times scale as 1/omega_nc
        assert d.overshoot_pct == pytest.approx(8.15, abs=0.01)
        a, b, c, dd = d.closed_loop()
        info = control.step_info(control.ss(a, b, c, dd), np.linspace(0, 40 / d.omega_nc_rad_s, 40001))
        assert d.rise_time_s == pytest.approx(info["RiseTime"], rel=1e-3)
        assert d.settling_time_s == pytest.approx(info["SettlingTime"], rel=1e-3)


def test_symbolic_derivation_equals_numeric():
    from umbilical_design.design.servo.symbolic import derive, render

    d = derive()
    gains = d.gain_functions()
    routh = d.routh_functions()
    for s in random_servos(40, seed=5):
        w_nc = np.random.default_rng(int(s.k_sh * 1e6)).uniform(0.2, 2.0) * s.omega_h_rad_s
        num = ts.three_state_gains(s, w_nc)
        sym = gains(s.omega_h_rad_s, s.zeta_h, s.k_sh, w_nc)
        for a, b in zip(num, sym):
            assert abs(a - b) <= 1e-12 * max(abs(a), abs(b))
        a_cl = ts.closed_loop_matrices(s, num)[0]
        a2, a1, a0 = -a_cl[2, 2], -a_cl[2, 1], -a_cl[2, 0]
        r = routh(s.omega_h_rad_s, s.zeta_h, s.k_sh, *num)
        assert r[0] == pytest.approx(a2, rel=1e-12) and r[1] == pytest.approx(a0, rel=1e-12)
        assert r[2] == pytest.approx(a2 * a1 - a0, rel=1e-9)
    text = render(d)
    assert "k_af = 2*(-omega_h*zeta_h + omega_nc)/(k_sh*omega_h**2)" in text
    assert r"\begin{align*}" in render(d, latex=True)


def test_negative_gains_are_noted(plant, limits):
    s = placed_servo_model(plant)
    d = ts.place_three_state(s, omega_nc_rad_s=0.5 * s.omega_h_rad_s, limits=limits)
    assert d.k_vf < 0 and any("k_vf" in n for n in d.notes)
    d = ts.place_three_state(s, omega_nc_rad_s=0.02 * s.omega_h_rad_s, limits=limits)
    assert d.k_af < 0 and any("k_af" in n for n in d.notes)


def test_requests_beyond_the_rig_are_refused_in_numbers(plant, limits, undecoupled_plant):
    s = placed_servo_model(plant)
    # the input range: the peak command of a 1 mm step is k_df x 1 mm = omega_nc^3 / (k_sh omega_h^2)
    # x 1 mm (eq. 43), so it reaches u_max at omega_nc = (u_max k_sh omega_h^2 / 1 mm)^(1/3)
    w_edge = (limits.input_max_v * s.k_sh * s.omega_h_rad_s**2 / limits.reference_step_m) ** (1.0 / 3.0)
    assert not any("input range" in v for v in ts.place_three_state(s, omega_nc_rad_s=0.99 * w_edge,
                                                                   limits=limits).violations)
    d = ts.place_three_state(s, omega_nc_rad_s=1.01 * w_edge, limits=limits)
    assert any("beyond the input range +-10 V" in v for v in d.violations)
    fast = dataclasses.replace(limits, reference_step_m=1e-5)
    d = ts.place_three_state(s, omega_nc_rad_s=700.0, limits=fast)
    assert any("exceeds 0.5 x the valve's natural frequency" in v for v in d.violations)
    assert any("min_valve_loop_damping" in v for v in d.violations)
    # a 100 Hz valve destabilises the per-leg design for 100 kg at omega_nc = omega_h = 278 rad/s
    # once its dynamics are included (the counter-example rig); at the shipped rig's 124 rad/s
    # it still damps, less than the 200 Hz valve
    old = placed_servo_model(undecoupled_plant)
    slow = dataclasses.replace(ts.RigLimits.from_plant(undecoupled_plant),
                               valve_natural_frequency_rad_s=2 * math.pi * 100)
    d = ts.place_three_state(old, omega_nc_rad_s=old.omega_h_rad_s, limits=slow)
    assert d.valve_loop_min_damping < 0
    assert np.max(d.valve_loop_poles.real) > 0
    slow_here = dataclasses.replace(limits, valve_natural_frequency_rad_s=2 * math.pi * 100)
    here = ts.place_three_state(s, omega_nc_rad_s=s.omega_h_rad_s, limits=slow_here).valve_loop_min_damping
    assert 0 < here < ts.place_three_state(s, omega_nc_rad_s=s.omega_h_rad_s, limits=limits).valve_loop_min_damping


def test_valve_loop_matrix_tends_to_ideal_valve(plant):
    s = placed_servo_model(plant)
    g = ts.three_state_gains(s, s.omega_h_rad_s)
    p = np.linalg.eigvals(ts.valve_loop_matrix(s, g, valve_natural_frequency_rad_s=1e6,
                                               valve_damping_ratio=0.7))
    slow = np.sort_complex(p[np.abs(p) < 1e4])
    np.testing.assert_allclose(slow, np.sort_complex(ts.butterworth3_poles(s.omega_h_rad_s)), rtol=2e-3)


def test_max_feasible_omega_nc_is_the_edge(plant, limits):
    s = placed_servo_model(plant)
    w, why = ts.max_feasible_omega_nc(s, limits)
    assert why == "input range"
    assert not ts.place_three_state(s, omega_nc_rad_s=w * 0.999, limits=limits).violations
    assert ts.place_three_state(s, omega_nc_rad_s=w * 1.01, limits=limits).violations


def test_pid_baseline(plant):
    s = placed_servo_model(plant)
    pid = ziegler_nichols_pid(s)
    # the ultimate gain puts the proportional loop's poles on the imaginary axis at omega_h
    g = s.open_loop_tf()
    cl = control.feedback(pid.ultimate_gain_v_per_m * g, 1)
    p = np.asarray(cl.poles())
    assert np.max(p.real) == pytest.approx(0.0, abs=1e-6 * s.omega_h_rad_s)
    assert np.max(np.abs(p.imag)) == pytest.approx(s.omega_h_rad_s, rel=1e-9)
    # our closed loop equals python-control's feedback(C G, 1)
    c = control.tf([pid.kp * pid.tf_s + pid.kd, pid.kp + pid.ki * pid.tf_s, pid.ki], [pid.tf_s, 1.0, 0.0])
    ref = control.feedback(c * g, 1)
    num, den = pid_closed_loop_tf(s, pid.kp, pid.ki, pid.kd, pid.tf_s)
    w = np.geomspace(1, 3000, 30)
    np.testing.assert_allclose(lti.tf_freq_response(num, den, w), ref(1j * w), rtol=1e-9)
    info = control.step_info(ref, np.linspace(0, 2.0, 200001))
    assert pid.overshoot_pct == pytest.approx(info["Overshoot"], rel=1e-3)
    assert pid.stable
    # the honest Fig. 11 comparison: the three-state loop is wider and better damped
    d = ts.design_from_plant(plant, s, s.omega_h_rad_s)
    assert d.bandwidth_rad_s > 3 * pid.bandwidth_rad_s
    assert d.overshoot_pct < pid.overshoot_pct
