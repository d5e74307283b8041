"""Flow-compensation study: the distortion measure and the compensation's effect."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.hydraulic.flow_study import harmonic_amplitudes, run_flow_study, thd_pct
from umbilical_design.hydraulic.servo import servo_model
from umbilical_design.hydraulic.three_state import design_from_plant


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
    s = servo_model(plant)
    d = design_from_plant(plant, s, s.omega_h_rad_s)
    return run_flow_study(plant, s, d.gains, frequencies_hz=(10.0,), load_pressure_ratio=0.4)


def test_compensation_removes_most_acceleration_distortion(study):
    tone = study.tones[0]
    assert tone.thd_uncompensated_pct > 3.0, "the load must make the uncompensated valve asymmetric"
    assert tone.thd_compensated_pct < 0.2 * tone.thd_uncompensated_pct


def test_tracking_follows_the_reference(study):
    tone = study.tones[0]
    f = tone.frequency_hz
    ref = harmonic_amplitudes(tone.t_s, tone.reference_accel_m_s2, f)[0]
    got = harmonic_amplitudes(tone.t_s, tone.accel_compensated_m_s2, f)[0]
    # 10 Hz is well inside the 44 Hz Butterworth band: |G3(j w)| = 1/sqrt(1 + (w/w_nc)^6) ~ 1
    w_ratio = 2 * math.pi * f / 278.05
    assert got / ref == pytest.approx(1 / math.sqrt(1 + w_ratio**6), rel=0.03)


def test_no_load_no_asymmetry(plant, study):
    s = servo_model(plant)
    d = design_from_plant(plant, s, s.omega_h_rad_s)
    st = run_flow_study(plant, s, d.gains, frequencies_hz=(10.0,), load_pressure_ratio=0.0)
    tone = st.tones[0]
    # with p_L0 = 0 the flow law is odd-symmetric: even harmonics vanish, and what distortion
    # remains (odd, from the inertial p_L swing) is far below the loaded case
    amps = harmonic_amplitudes(tone.t_s, tone.accel_uncompensated_m_s2, tone.frequency_hz)
    assert amps[1] / amps[0] < 1e-3
    assert tone.thd_uncompensated_pct < 0.25 * study.tones[0].thd_uncompensated_pct
