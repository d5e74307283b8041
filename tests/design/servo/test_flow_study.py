"""Flow-compensation study: the distortion measure and the compensation's effect."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.design.servo.flow_study import harmonic_amplitudes, run_flow_study, thd_pct
from umbilical_design.design.servo.flow_gain import placed_servo_model
from umbilical_design.design.servo.three_state import design_from_plant


def test_thd_closed_form():
    f = 7.0
    t = np.arange(4000) / 4000 * (4 / f)
    y = 3.0 * np.sin(2 * math.pi * f * t) + 0.3 * np.cos(2 * math.pi * 2 * f * t) + 0.4 * np.sin(2 * math.pi * 3 * f * t)
    a = harmonic_amplitudes(t, y, f)
    np.testing.assert_allclose(a[:3], [3.0, 0.3, 0.4], atol=1e-12)
    # THD = sqrt(0.3^2 + 0.4^2)/3 = 16.67 %
    assert thd_pct(t, y, f) == pytest.approx(100 * 0.5 / 3.0, rel=1e-10)


@pytest.fixture(scope="module")
def study(plant):
    s = placed_servo_model(plant, flow_gain="no-load")
    d = design_from_plant(plant, s, s.omega_h_rad_s)
    return run_flow_study(plant, s, d.gains, frequencies_hz=(10.0,), load_pressure_ratio=0.4)


def test_compensation_removes_most_acceleration_distortion(study):
    tone = study.tones[0]
    assert tone.thd_uncompensated_pct > 3.0, "the load must make the uncompensated valve asymmetric"
    assert tone.thd_compensated_pct < 0.2 * tone.thd_uncompensated_pct


def test_tracking_follows_the_reference(study, plant):
    tone = study.tones[0]
    f = tone.frequency_hz
    ref = harmonic_amplitudes(tone.t_s, tone.reference_accel_m_s2, f)[0]
    got = harmonic_amplitudes(tone.t_s, tone.accel_compensated_m_s2, f)[0]
    # the Butterworth band: |G3(j w)| = 1/sqrt(1 + (w/w_nc)^6), w_nc = omega_h of the study's design
    w_ratio = 2 * math.pi * f / placed_servo_model(plant, flow_gain="no-load").omega_h_rad_s
    assert got / ref == pytest.approx(1 / math.sqrt(1 + w_ratio**6), rel=0.03)   # the loaded nonlinear leg: 1.7 %


def test_no_load_no_asymmetry(plant, study):
    s = placed_servo_model(plant, flow_gain="no-load")
    d = design_from_plant(plant, s, s.omega_h_rad_s)
    st = run_flow_study(plant, s, d.gains, frequencies_hz=(10.0,), load_pressure_ratio=0.0)
    tone = st.tones[0]
    # with p_L0 = 0 the flow law is odd-symmetric: even harmonics vanish, and what distortion
    # remains (odd, from the inertial p_L swing) is far below the loaded case
    amps = harmonic_amplitudes(tone.t_s, tone.accel_uncompensated_m_s2, tone.frequency_hz)
    assert amps[1] / amps[0] < 1e-3
    assert tone.thd_uncompensated_pct < study.tones[0].thd_uncompensated_pct


def test_no_load_distortion_grows_with_the_inertial_swing(plant, undecoupled_plant):
    """Without a static load what distortion remains is the inertial p_L swing m_l a / A1 through
    the square root of eq. 20: the shipped rig's 500 kg design mass swings p_L five times as far
    as the counter-example's 100 kg at the same tone (the amplitude depends on the cylinder
    only), so its odd distortion is larger -- but less than five times (the loop corrects part)."""
    thd = []
    for p in (plant, undecoupled_plant):
        s = placed_servo_model(p, flow_gain="no-load")
        d = design_from_plant(p, s, s.omega_h_rad_s)
        thd.append(run_flow_study(p, s, d.gains, frequencies_hz=(10.0,), load_pressure_ratio=0.0)
                   .tones[0].thd_uncompensated_pct)
    ratio = plant.cylinder.load_mass_kg / undecoupled_plant.cylinder.load_mass_kg
    assert 1.0 < thd[0] / thd[1] < ratio


def test_the_noise_deadband_keeps_most_of_the_compensations_gain(plant):
    # the shipped gain file's deadband (3 sigma of the LVDT noise's valve command: 0.28 V designed
    # for the no-load flow gain, 0.14 V for the single-rod legs' largest):
    # measured at 10 Hz, p_L0 = 0.4 p_s, THD 11.8 % without, 0.30 % with the 0.02 V floor,
    # 0.51 % with 0.28 V; a deadband past the tone's commands gives the compensation up
    from umbilical_design.gainfile.file import load_gainfile

    d_v = load_gainfile("examples/gains.toml").hydraulic.compensation_deadband_v
    assert 0.1 < d_v < 0.4
    s = placed_servo_model(plant, flow_gain="no-load")
    d = design_from_plant(plant, s, plant.design.omega_nc_ratio * s.omega_h_rad_s)
    t = run_flow_study(plant, s, d.gains, frequencies_hz=(10.0,), load_pressure_ratio=0.4, deadband_v=d_v).tones[0]
    assert t.thd_compensated_pct < 0.1 * t.thd_uncompensated_pct
    far = run_flow_study(plant, s, d.gains, frequencies_hz=(10.0,), load_pressure_ratio=0.4, deadband_v=4.9).tones[0]
    assert far.thd_compensated_pct > 0.5 * far.thd_uncompensated_pct
