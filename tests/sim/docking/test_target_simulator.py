"""The target simulator: triangle waves against their closed form."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.core.errors import ParameterError
from umbilical_design.sim.target_simulator import TargetSimulator, triangle_wave


@pytest.mark.parametrize("amp, speed", [(0.1, 0.05), (0.1, 0.1), (0.12, 0.04)])
def test_a_triangle_wave_has_its_amplitude_speed_and_period(amp, speed):
    period = 4.0 * amp / speed                     # closed form: up, down twice, up
    t = np.linspace(0.0, 3.0 * period, 20001)
    pos = np.array([triangle_wave(ti, amp, speed)[0] for ti in t])
    vel = np.array([triangle_wave(ti, amp, speed)[1] for ti in t])
    assert pos.max() == pytest.approx(amp, abs=1e-3 * amp)
    assert pos.min() == pytest.approx(-amp, abs=1e-3 * amp)
    np.testing.assert_allclose(np.abs(vel[1:]), speed, rtol=0, atol=1e-15)
    # the velocity is the position's slope, away from the corners (every quarter period)
    rng = np.random.default_rng(1)
    for ti in rng.uniform(0.0, 3.0 * period, 50):
        if min(abs(ti - q * period / 4) for q in range(13)) > 1e-3:
            slope = (triangle_wave(ti + 1e-6, amp, speed)[0] - triangle_wave(ti - 1e-6, amp, speed)[0]) / 2e-6
            assert slope == pytest.approx(triangle_wave(ti, amp, speed)[1], rel=1e-6)
    # periodic
    for ti in (0.3, 1.7, 2.9):
        assert triangle_wave(ti + period, amp, speed)[0] == pytest.approx(triangle_wave(ti, amp, speed)[0], abs=1e-12)


def test_the_simulator_holds_then_sways_about_its_start():
    sim = TargetSimulator(start_m=(1.2, -0.026, -0.093), amplitude_m=(0.0, 0.1, 0.1), speed_m_s=(0.0, 0.05, 0.04),
                          hold_s=2.0)
    assert sim(1.0) == ((1.2, -0.026, -0.093, 0.0, 0.0, 0.0), (0.0,) * 6)
    pose, twist = sim(3.0)                          # 1 s into the waves
    np.testing.assert_allclose(pose[:3], [1.2, -0.026 + 0.05, -0.093 + 0.04], atol=1e-12)
    np.testing.assert_allclose(twist[:3], [0.0, 0.05, 0.04], atol=1e-12)


@pytest.mark.parametrize("kw, field", [({"amplitude_m": (0.0, -0.1, 0.0)}, "amplitude_m"),
                                      ({"speed_m_s": (0.0, float("nan"), 0.0)}, "speed_m_s"),
                                      ({"start_m": (0.0, 0.0)}, "start_m"),
                                      ({"hold_s": -1.0}, "hold_s")])
def test_bad_waves_are_refused_by_name(kw, field):
    args = {"start_m": (0.0, 0.0, 0.0)} | kw
    with pytest.raises(ParameterError, match=field):
        TargetSimulator(**args)


def test_every_scenario_starts_with_the_port_beyond_the_pins_tips(plant):
    """At t = 0 the pins (on the connector face at the platform origin) must be out of the holes:
    the port's face further ahead than the pins are long, also at the waves' x extreme."""
    from umbilical_design.verify.docking_scenarios import SCENARIOS

    for sc in SCENARIOS.values():
        assert sc.port_start_m[0] - sc.sway_amplitude_m[0] > plant.docking.pin_length_m, sc.name
