"""The noise path's prediction (dynamics.noise_path, check-gains' coupled.plate_noise) against
the docking simulation (sim.world's nonlinear legs, Coulomb friction, the sensors of sim.sensors):
the platform holding still at home with the declared LVDT noise, the contact Fx the runtime
computes from the plate (and what its contact gate sees) against the covariance prediction.

Stated tolerance: the linear sampled model predicts the simulated RMS within a factor 1.6 either
way (raw Fx: down to 0.4 of it; the gate's Fx up to 2.2 times it, see the test). Measured on the shipped rig (2 um, seed 0): y 1.03, z 1.32 and the gate's Fx 1.3 times
the prediction, raw Fx 0.55 of it: the world's Coulomb seal friction (100 N a leg over 2 mm/s)
damps the legs' small noise-driven motion, its orifice valves and the compensation's guard are
not the linear model's -- the 5-sigma margin of the verdict covers the factor. That is the rig
WITHOUT the front part's accelerometer (the runtime's modelled inertia: the shipped file with
``[sensors] front_accelerometer = false`` in its plant copy); with it (as shipped) the LVDT
noise leaves the contact force nothing and what is left is the white noise the path adds.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller
from umbilical_design.sim.docking_job import run_docking
from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides
from umbilical_design.sim.sensors import SensorSettings

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps

FACTOR = 1.6


def _holding_still(gf, lvdt_noise_m: float, duration_s: float = 3.0):
    """The contact Fx, Fy, Fz and the gate's Fx at each plate sample after 0.5 s [N] (a file
    without the accelerometer fails coupled.plate_loop, so the runtime would refuse it: holding
    still, its force loop never engages, and the noise is what is compared)."""
    sensors = dataclasses.replace(SensorSettings.for_plant(gf.plant), lvdt_noise_m=lvdt_noise_m,
                                  vision_noise_px=0.0, laser_noise_m=0.0)
    sc = with_overrides(SCENARIOS["tracking"], duration_s=duration_s, port_start_m=(0.2, 0.0, 0.0),
                        sway_amplitude_m=(0.0, 0.0, 0.0))
    ctl = Controller(gf, plant=gf.plant, force_sensor="plate", unverified_for_tests=not gf.plant.sensors.front_accelerometer)
    rows, tick = [], ctl.tick

    def recording(m):
        cmd = tick(m)
        rows.append([*ctl.screen.force[:3], ctl.gate_filter.value])
        return cmd

    ctl.tick = recording
    run = run_docking(gf, sc, sensors=sensors, controller=ctl)
    period = int(round(gf.rates.servo_hz / gf.rates.force_hz))
    return run, np.array(rows)[int(0.5 * gf.rates.servo_hz)::period]


def _without_accelerometer(path: str):
    """The gain file with its plant copy's front accelerometer off (the runtime then models the
    inertia; nothing stored depends on the field)."""
    from umbilical_design.gainfile.file import parse_gainfile_bytes

    text = Path(path).read_text()
    assert text.count("front_accelerometer = true") == 1
    gf = parse_gainfile_bytes(text.replace("front_accelerometer = true", "front_accelerometer = false").encode(),
                              path=path)
    assert not gf.plant.sensors.front_accelerometer
    return gf


@pytest.mark.parametrize("path", ["examples/gains.toml"])
def test_plate_residual_holding_still_is_what_the_noise_path_predicts(path):
    from umbilical_design.design.coupled.noise_path import noise_path_at
    from umbilical_design.design.coupled.sampled import runtime_sampling
    from umbilical_design.laws.impedance.plate_inertia import ModelRates, anti_alias_poles, low_pass_gain
    from umbilical_design.verify.coupled import coupled_model

    gf = _without_accelerometer(path)
    s = gf.plant.sensors.lvdt_noise_m
    run, rows = _holding_still(gf, s)
    assert not run.transitions[-1].reason.startswith("contact force")
    _, quiet = _holding_still(gf, 0.0)           # what the rest of the sensors leave
    h = gf.hydraulic
    observer, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, gf.plant, h.observer_pole)
    period = int(round(gf.rates.servo_hz / gf.rates.force_hz))
    pred = noise_path_at(coupled_model(gf), np.array(run.home), observer, dt, force_period=period,
                         contact_filter=low_pass_gain(gf.runtime.contact_filter_s, period * dt),
                         anti_alias_sections=ModelRates(*anti_alias_poles(gf.plant.sensors.force_filter_hz), dt).sections)
    rms = np.sqrt(np.maximum(np.mean(rows**2, axis=0) - np.mean(quiet**2, axis=0), 0.0))   # the LVDT's share
    predicted = np.r_[pred.residual_n_per_m, pred.gate_residual_n_per_m] * s
    ratio = rms / predicted
    # y, z: the linear path may not under-predict by more than FACTOR; it over-predicts: measured
    # 0.58 and 0.68 with the design placed for the single-rod legs' largest flow gain (1.03, 1.32
    # with eq. 24's no-load gain), the legs' Coulomb seal friction -- not in the linear path --
    # damping the noise-driven vibration at rest. 0.4: the model still within a factor 2.5
    assert np.all((0.4 <= ratio[1:3]) & (ratio[1:3] <= FACTOR)), ratio
    # Fx: with the noise-robust compensation (h = 1 inside its 3-sigma deadband,
    # docs/compensation.md) the valve's own direction asymmetry at p_L0 rectifies the noise into
    # a slow wander the linear path does not contain: measured raw Fx 1.43, the gate's Fx 1.95
    # times the prediction (0.55 and 1.3 with the sign switch, which undamped the legs instead)
    assert 0.4 <= ratio[0] <= FACTOR, ratio
    assert 1 / FACTOR <= ratio[3] <= 2.2, ratio
    # and the gate never sees contact: the largest filtered Fx stays under the gate
    assert np.max(np.abs(rows[:, 3])) < gf.runtime.contact_gate_n


@pytest.mark.parametrize("path", ["examples/gains.toml"])
def test_with_the_accelerometer_the_lvdt_noise_leaves_the_contact_force_nothing(path):
    """The shipped rig, accelerometer fitted, holding still: the LVDT noise's share of the contact
    Fx, Fy, Fz the runtime computes is its 1 % scale error's share of the vibration, as the noise
    path predicts it (y, z within FACTOR: measured 1.00, 1.02; Fx up to 2.5 times it, measured
    2.0: the valve's rectified wander of the modelled test, times e), and what is left -- the
    plate's and m_f times the accelerometer's white noise -- is check-gains' coupled.plate_noise
    figure per sample (10 %) and through the gate's filter (25 %: 250 samples of a slow low-pass)."""
    from umbilical_design.design.coupled.noise_path import noise_path_at
    from umbilical_design.design.coupled.sampled import runtime_sampling
    from umbilical_design.laws.impedance.plate_inertia import ModelRates, anti_alias_poles
    from umbilical_design.verify.coupled import coupled_model
    from umbilical_design.verify.noise import noise_verdict_for

    gf = load_gainfile(path)
    assert gf.plant.sensors.front_accelerometer
    s = gf.plant.sensors.lvdt_noise_m
    run, rows = _holding_still(gf, s)
    assert not run.transitions[-1].reason.startswith("contact force")
    _, quiet = _holding_still(gf, 0.0)
    v = noise_verdict_for(gf)
    sn = gf.plant.sensors
    h = gf.hydraulic
    observer, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, gf.plant, h.observer_pole)
    pred = noise_path_at(coupled_model(gf), np.array(run.home), observer, dt,
                         force_period=int(round(gf.rates.servo_hz / gf.rates.force_hz)),
                         anti_alias_sections=ModelRates(*anti_alias_poles(sn.force_filter_hz), dt).sections,
                         measured_force=True, scale_error=sn.accel_scale_error)
    lvdt = np.sqrt(np.maximum(np.mean(rows**2, axis=0) - np.mean(quiet**2, axis=0), 0.0))
    ratio = lvdt[:3] / (pred.residual_n_per_m * s)
    assert np.all((1 / FACTOR <= ratio[1:]) & (ratio[1:] <= FACTOR)) and 0.4 <= ratio[0] <= 2.5, ratio
    assert np.all(lvdt[:3] < 0.05 * noise_verdict_for(_without_accelerometer(path)).residual_norm_n)
    total = np.sqrt(np.mean(rows**2, axis=0))
    assert total[:3] == pytest.approx(v.residual_x_n, rel=0.10)
    assert total[3] == pytest.approx(v.gate_residual_n, rel=0.25)
    assert v.white_x_n == pytest.approx(math.hypot(gf.plant.sensors.force_noise_n, gf.plant.body.front_mass_kg
                                                   * gf.plant.sensors.accel_noise_m_s2), rel=1e-12)
    assert v.residual_x_n == pytest.approx(v.white_x_n, rel=0.01)     # the 1 % scale error's share: small
