"""The plant file's [sensors] (plant.sections.sensors.Sensors) is what the docking simulation's sensors
run on (SensorSettings.for_plant), the one declaration the adaptive proving run and check-gains'
noise path read, and the plate's anti-aliasing filter does what it says."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from umbilical_design.core.errors import ParameterError
from umbilical_design.plant.file import default_plant, load_plant
from umbilical_design.plant.sections.sensors import Sensors
from umbilical_design.sim.sensors import SensorSettings, SensorSuite


def test_for_plant_takes_every_sensors_field():
    """Every [sensors] figure reaches the simulated sensors, which declare no rig figure of their
    own (their fields beyond [sensors] are a scenario's); CLI overrides still win."""
    plant = default_plant()
    s = plant.sensors
    got = SensorSettings.for_plant(plant)
    assert isinstance(got, Sensors)
    for f in dataclasses.fields(s):
        assert getattr(got, f.name) == getattr(s, f.name), f.name
    assert {f.name for f in dataclasses.fields(got)} - {f.name for f in dataclasses.fields(s)} == {
        "vision_outage_s", "force_spike", "force_reads"}
    assert SensorSettings.for_plant(plant, lvdt_noise_m=1e-5, force_noise_n=None).lvdt_noise_m == 1e-5
    assert SensorSettings.for_plant(plant, force_noise_n=None).force_noise_n == s.force_noise_n


def test_the_lvdt_figure_is_the_converter_and_the_transducer():
    """The shipped rigs' LVDT noise: a 16-bit converter over the stroke (LSB / sqrt(12)) and ~1 um
    of transducer noise, root-sum-square, as their comments say (to the 0.1 um they are rounded to)."""
    for path in ("examples/plant.toml", "examples/section5/plant.toml"):
        plant = load_plant(path).plant
        quantisation = plant.cylinder.stroke_m / 2**16 / math.sqrt(12.0)
        assert plant.sensors.lvdt_noise_m == pytest.approx(math.hypot(quantisation, 1e-6), abs=0.05e-6), path
        # one declaration: the single-axis proving run is held to the same figures
        assert not hasattr(plant.simulation, "position_noise_m")


def test_anti_aliasing_filter_above_the_servo_nyquist_is_refused(tmp_path):
    """[sensors] force_filter_hz runs at the servo rate: at or above half of it, one line naming it."""
    text = open("examples/plant.toml", encoding="utf-8").read().replace("force_filter_hz = 40.0", "force_filter_hz = 250.0")
    p = tmp_path / "p.toml"
    p.write_text(text, encoding="utf-8")
    with pytest.raises(ParameterError, match="sensors.force_filter_hz"):
        load_plant(p)


class _Truth:
    def __init__(self, n: int = 0) -> None:
        self.leg_lengths_m = np.full(6, 1.4)
        self.load_pressures_pa = np.zeros(6)
        self.plate_wrench = np.zeros(6)
        self.contact_wrench = np.zeros(6)
        self.pose = np.zeros(6)
        self.port_pose = np.r_[1.0, 0, 0, 0, 0, 0]


def test_plate_reads_the_wrench_through_its_anti_aliasing_filter():
    """A 200 Hz wrench oscillation (beyond the 100 Hz plate's Nyquist) reaches the samples
    attenuated as the 40 Hz Butterworth does at 500 Hz (Tustin: 1 / sqrt(1 + (W/w_c)^4),
    W = (2/T) tan(w T / 2)); a steady wrench is read as it is (after the tare)."""
    plant = default_plant()
    settings = dataclasses.replace(SensorSettings.for_plant(plant), force_noise_n=0.0, force_latency_s=0.0,
                                   vision_dropout=0.0)
    from umbilical_design.runtime import Measurement

    def run(signal, ticks=4000, filter_hz=40.0):
        suite = SensorSuite(plant.vision, servo_hz=500.0, force_hz=100.0, vision_hz=25.0,
                            settings=dataclasses.replace(settings, force_filter_hz=filter_hz), seed=0)
        truth, m, out = _Truth(), Measurement(), []
        for k in range(ticks):
            truth.plate_wrench = np.r_[signal(k * 0.002), 0, 0, 0, 0, 0]
            suite.measure(k, truth, m)
            out.append(m.force_n[0])
        return np.array(out)

    f_hz = 130.0          # aliases to 30 Hz at 100 Hz sampling
    fold = run(lambda t: math.sin(2 * math.pi * f_hz * t))[2000:]
    raw = run(lambda t: math.sin(2 * math.pi * f_hz * t), filter_hz=0.0)[2000:]
    warped = 2.0 / 0.002 * math.tan(math.pi * f_hz * 0.002)
    expected = 1.0 / math.sqrt(1.0 + (warped / (2 * math.pi * 40.0)) ** 4)
    # the samples of a sine are themselves a sine (aliased): their RMS is amplitude / sqrt(2)
    assert np.sqrt(2 * np.mean(fold**2)) == pytest.approx(expected, rel=0.03)
    assert np.sqrt(2 * np.mean(raw**2)) == pytest.approx(1.0, rel=0.03)
    steady = run(lambda t: 0.0 if t < 0.5 else 20.0)
    assert steady[-1] == pytest.approx(20.0, abs=1e-6)


def test_the_accelerometer_is_read_with_the_plate_through_the_same_filter():
    """The front accelerometer's reading is the specific force through the plate's low-pass,
    sampled at the plate's ticks, delivered with its stamp and latency: driving the wrench's Fx
    and the specific force's x with the same signal gives the same samples (noise 0); its
    sensitivity error acts on the change from rest (zeroed there: -g read as it is); the noise
    is its stated RMS; without one fitted it reads NaN."""
    plant = default_plant()
    base = dataclasses.replace(SensorSettings.for_plant(plant), force_noise_n=0.0, vision_dropout=0.0,
                               accel_noise_m_s2=0.0, accel_scale_error=0.0)
    from umbilical_design.runtime import Measurement

    def run(settings, signal, ticks=1500):
        suite = SensorSuite(plant.vision, servo_hz=500.0, force_hz=100.0, vision_hz=25.0, settings=settings, seed=0)
        truth, m, out = _Truth(), Measurement(), []
        for k in range(ticks):
            x = signal(k * 0.002)
            truth.plate_wrench = np.r_[x, 0, 0, 0, 0, 0]
            truth.front_specific_force = np.r_[x, 0.0, 9.81]
            suite.measure(k, truth, m)
            out.append((m.force_t_s, m.force_n[0], *m.front_accel_m_s2))
        return np.array(out)

    wave = lambda t: 3.0 * math.sin(2 * math.pi * 7.0 * t) + 5.0 * math.sin(2 * math.pi * 130.0 * t)   # noqa: E731
    same = run(base, wave)
    assert np.array_equal(same[:, 1], same[:, 2])          # the plate is tared at 0: the same numbers
    assert np.all(same[:, 4] == 9.81)                      # gravity through the filter, as it is
    scaled = run(dataclasses.replace(base, accel_scale_error=0.01), wave)
    assert scaled[:, 2] == pytest.approx(1.01 * same[:, 2], abs=1e-12)
    assert np.all(scaled[:, 4] == 9.81)                    # no change from rest: no error
    noisy = run(dataclasses.replace(base, accel_noise_m_s2=1.5e-3), lambda t: 0.0, ticks=20000)
    samples = noisy[::5, 3]                                # y: one per plate sample
    assert np.std(samples[10:]) == pytest.approx(1.5e-3, rel=0.08)
    none = run(dataclasses.replace(base, front_accelerometer=False), wave, ticks=20)
    assert np.all(np.isnan(none[:, 2:]))
