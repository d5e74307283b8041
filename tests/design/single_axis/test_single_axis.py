"""The single-axis adaptive loop: convergence, V, engines, step convergence, scenarios."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from umbilical_design.design.impedance.check import hydraulic_servo
from umbilical_design.design.single_axis import single_axis as sa
from umbilical_design.design.single_axis.adaptive_job import SCENARIOS, run_adaptive


def _run(plant, scenario="paper", *, servo="hydraulic", dt=1e-3, engine="casadi", noise=0.0, **over):
    sv = hydraulic_servo(plant, None)[0] if servo == "hydraulic" else None
    x = plant.impedance
    sc = dataclasses.replace(SCENARIOS[scenario], **over)
    return run_adaptive(sc, m_d=x.mass[0], b_d=x.damping[0], k_d=x.stiffness[0], servo=sv,
                        adaptive=plant.adaptive, dt_s=dt, seed=3, force_noise_n=noise,
                        position_noise_m=0.0, engine=engine)


def test_paper_force_converges_and_v_never_rises_in_contact(paper_run):
    m = paper_run.metrics
    assert abs(m.final_force_n - 10.0) < 0.01
    assert m.settling_time_s is not None and m.settling_time_s < 4.0
    assert paper_run.lyapunov_final < paper_run.lyapunov_initial
    # over the whole run, V never increases on a tick in contact (noise-free)
    v = paper_run.adaptive["lyapunov"]
    in_contact = paper_run.adaptive["force_measured_n"][:-1] > 0.5
    assert np.all(np.diff(v)[in_contact] <= 1e-9 * v[0])
    assert paper_run.lyapunov_max_increase_in_contact() <= 1e-9 * v[0]
    # the non-adaptive baseline keeps the eq. 63 error: k_d/(k_d+k_e) k_e dx_e = 3.333 N
    assert paper_run.baseline_metrics.force_error_n == pytest.approx(2000 / 12000 * 1e4 * 0.002, rel=1e-3)


def test_estimates_stay_inside_the_lyapunov_bounds(paper_run):
    b = paper_run.estimate_bounds()
    k = paper_run.adaptive["k_e_estimate_n_per_m"]
    assert np.all((k >= b["k_e_n_per_m"][0]) & (k <= b["k_e_n_per_m"][1]))


@pytest.mark.parametrize("servo", ["ideal", "hydraulic"])
def test_casadi_and_python_evaluate_the_same_tick(plant, servo):
    a = _run(plant, servo=servo, engine="casadi", noise=0.05, duration_s=2.0)
    b = _run(plant, servo=servo, engine="python", noise=0.05, duration_s=2.0)
    for name in sa.OUTPUTS:
        np.testing.assert_allclose(a.adaptive[name], b.adaptive[name], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("servo", ["ideal", "hydraulic"])
def test_step_convergence(plant, servo):
    coarse = _run(plant, servo=servo, dt=1e-3)
    fine = _run(plant, servo=servo, dt=1e-4)
    # compare on the coarse grid
    f_fine = fine.adaptive["force_n"][::10]
    assert np.max(np.abs(coarse.adaptive["force_n"] - f_fine)) < 0.1
    assert abs(coarse.metrics.final_force_n - fine.metrics.final_force_n) < 1e-3
    assert coarse.adaptive["k_e_estimate_n_per_m"][-1] == pytest.approx(fine.adaptive["k_e_estimate_n_per_m"][-1], rel=1e-3)


def test_moving_port_adaptive_beats_baseline(plant, undecoupled_plant):
    """A port receding at v pulls b_d v off the contact force: the adaptive law can beat the
    baseline only where that leaves contact. With the counter-example's b_d = 2540 N s/m (f_r /
    b_d = 3.9 mm/s) the scenario's 2 mm/s keeps it: 4.75 N RMS against 6.52 N. The shipped rig's
    b_d = 4640 N s/m puts the edge at 2.2 mm/s, where both lose contact and the b_d v term is the
    error: at 1 mm/s the adaptive law still beats the baseline, by less."""
    run = _run(undecoupled_plant, "moving-port", noise=0.05)
    a, b = run.metrics.rms_force_error_n, run.baseline_metrics.rms_force_error_n
    assert a < 0.8 * b, (a, b)
    slow = _run(plant, "moving-port", noise=0.05, port_speed_m_s=0.001)
    a, b = slow.metrics.rms_force_error_n, slow.baseline_metrics.rms_force_error_n
    assert a < b, (a, b)
    b_d = plant.impedance.damping[0]
    assert a > b_d * 0.001 * 0.5           # the b_d v share of the error is there: about 4.6 N


def test_stiffness_step_readapts(plant):
    run = _run(plant, "stiffness-step")
    # k_e tripled with the connector where it is: the force jumps to three times what it was
    t, f = run.adaptive.t_s, run.adaptive["force_n"]
    k = int(np.searchsorted(t, run.scenario.stiffness_step_time_s))
    assert f[k] == pytest.approx(3.0 * f[k - 1], rel=2e-3)
    assert run.metrics.peak_force_n >= f[k]
    assert abs(run.metrics.final_force_n - 10.0) < 0.05
    assert abs(run.baseline_metrics.final_force_n - 10.0) > 2.0


def test_ideal_servo_matches_the_paper_loop(plant):
    run = _run(plant, servo="ideal")
    assert abs(run.metrics.final_force_n - 10.0) < 0.01


def test_contact_geometry():
    sc = SCENARIOS["moving-port"]
    t = np.linspace(0, 20, 2001)
    xe = sc.port_position(t)
    assert xe.max() == pytest.approx(sc.x_e_m + sc.port_amplitude_m, abs=1e-4)
    assert np.max(np.abs(np.diff(xe) / np.diff(t))) == pytest.approx(sc.port_speed_m_s, rel=1e-6)


def test_nonlinear_valve_servo_agrees_with_the_linear_loop(plant):
    """--servo nonlinear: the three-state loop on the nonlinear valve with flow compensation,
    the contact force loading the cylinder. At 10 N on a 14 MPa rig the linear model holds,
    so the two must agree closely -- a check of the nonlinear path, not of physics."""
    from umbilical_design.design.servo.flow_study import NonlinearLoop
    from umbilical_design.design.servo.flow_gain import placed_servo_model
    from umbilical_design.design.servo.three_state import three_state_gains

    from umbilical_design.design.impedance.stability import ServoTF

    sm = placed_servo_model(plant)
    gains = three_state_gains(sm, sm.omega_h_rad_s)
    loop = NonlinearLoop(plant, sm, gains, compensated=True)
    # the nonlinear leg is eq. 20's law: its linearisation has eq. 24's no-load flow gain, not the
    # single-rod legs' largest the gains are placed for (dynamics.flow_gain)
    k_sh = placed_servo_model(plant, flow_gain="no-load").k_sh
    sv = ServoTF.three_state(sm.omega_h_rad_s, sm.zeta_h, k_sh, *gains)
    x = plant.impedance
    sc = dataclasses.replace(SCENARIOS["paper"], x_start_m=0.0495, duration_s=2.0)
    kw = dict(m_d=x.mass[0], b_d=x.damping[0], k_d=x.stiffness[0], servo=sv, adaptive=plant.adaptive,
              dt_s=0.01, seed=0, force_noise_n=0.0, position_noise_m=0.0)
    lin = run_adaptive(sc, **kw)
    nl = run_adaptive(sc, nonlinear=loop, **kw)
    assert nl.adaptive.engine == "python" and nl.model.servo_name == "nonlinear"
    assert np.max(np.abs(nl.adaptive["force_n"] - lin.adaptive["force_n"])) < 0.05
    # and both are on their way to f_r (2 s is not the settling time of the shipped b_d)
    f = nl.adaptive["force_n"]
    assert abs(f[-1] - 10.0) < 0.5 * abs(f[len(f) // 2] - 10.0)
