"""The runtime on raw vision: the measurement carries the camera's target offsets and roll and
the three laser ranges, and the runtime turns them into the port through eqs. 1-10 -- the same
port as the processed offset gives; bad, implausible or stale raw data are a safe stop with no
reference step."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller, Measurement, Phase
from umbilical_design.sim.reference_plant import ReferencePlant
from umbilical_design.laws.vision.synthetic import frame_for_port

from tests.conftest import REPO
from tests.runtime.face_contact import face_contact_gains

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps

PORT = (0.08, 0.01, -0.005)


@pytest.fixture(scope="module")
def gains():
    return face_contact_gains(load_gainfile(REPO / "examples" / "gains.toml"))     # pinless plants (face_contact)


class RawVisionRig:
    """The docking plant with its vision replaced by a synthetic camera and lasers looking at
    the true port (the target untilted, rolled by 0.3 rad); ``port_offset_m`` is left as garbage
    to show the raw data win."""

    def __init__(self, plant, vision):
        self.plant, self.vision = plant, vision
        self.raw = [math.nan] * 6

    def measure(self, m):
        p = self.plant
        p.measure(m)
        if p.k % p.vision_period == 0:
            self.raw = list(frame_for_port(self.vision, p.pose, p.port_m, gamma_rad=0.3))
        if m.laser_ranges_m.shape != (3,):
            m.laser_ranges_m = np.zeros(3)
        m.camera_target[:] = self.raw[:3]
        m.laser_ranges_m[:] = self.raw[3:]
        m.port_offset_m[:] = (5.0, 5.0, 5.0)

    def step(self, valve_v):
        self.plant.step(valve_v)


def _run(gains, ticks, raw: bool, corrupt=None, start=0):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array(PORT))
    rig = RawVisionRig(plant, gains.plant.vision) if raw else plant
    m = Measurement()
    log = []
    for k in range(ticks):
        rig.measure(m)
        m.request = "dock" if k == 5 else ""
        if corrupt is not None and k >= start:
            corrupt(m, k)
        cmd = c.tick(m)
        log.append((cmd.phase, cmd.fault, cmd.pose_reference.copy(), list(c.port)))
        rig.step(cmd.valve_v)
    return c, plant, log


def test_the_runtime_estimates_the_port_from_raw_camera_and_lasers(gains):
    c, plant, log = _run(gains, 400, raw=True)
    assert c.machine.phase == Phase.APPROACH, c.machine.fault
    np.testing.assert_allclose(c.port, plant.port_m, rtol=0, atol=1e-9)       # measured 5e-11 m
    # the processed offset gives the same port, tick by tick (measured 2e-11 m: the FK pose's
    # rotation enters the raw chain), and the closed loop then tracks the same references
    # (measured 1.5e-6 m at worst over 0.8 s of tracking and approach)
    c2, _, log2 = _run(gains, 400, raw=False)
    np.testing.assert_allclose(np.array([r[3] for r in log[10:]]), np.array([r[3] for r in log2[10:]]), atol=1e-9)
    np.testing.assert_allclose(np.array([r[2] for r in log]), np.array([r[2] for r in log2]), atol=1e-5)


def _step_limit(gains):
    return gains.runtime.reference_speed_max_m_s / gains.rates.servo_hz * (1 + 1e-9)


def _set_laser(value):
    def corrupt(m, k):
        m.laser_ranges_m[1] = value
    return corrupt


@pytest.mark.parametrize("corrupt, words", [
    (_set_laser(math.nan), "non-finite camera or laser"),
    (_set_laser(7.0), "laser 2 range"),
    (_set_laser(0.01), "laser 2 range"),
    (lambda m, k: m.camera_target.__setitem__(0, 1e4), "outside the image"),
    (lambda m, k: m.laser_ranges_m.__setitem__(0, m.laser_ranges_m[0] + 0.05), "tilted"),
    (lambda m, k: setattr(m, "laser_ranges_m", np.zeros(2)), "malformed camera or laser"),
])
def test_bad_raw_vision_during_the_approach_is_a_safe_stop_without_a_step(gains, corrupt, words):
    c, plant, log = _run(gains, 300, raw=True, corrupt=corrupt, start=250)
    stops = [i for i, r in enumerate(log) if r[0] == Phase.SAFE_STOP]
    assert stops and stops[0] <= 250 + 20          # at the first new vision stamp (every 20 ticks)
    assert words in log[stops[0]][1]
    refs = np.array([r[2][:3] for r in log])
    assert np.max(np.abs(np.diff(refs, axis=0))) <= _step_limit(gains)


def test_frozen_raw_vision_is_a_fault_after_the_timeout(gains):
    frozen = {}

    def corrupt(m, k):
        frozen.setdefault("t", m.vision_t_s)
        m.vision_t_s = frozen["t"]
    c, plant, log = _run(gains, 400, raw=True, corrupt=corrupt, start=250)
    stops = [i for i, r in enumerate(log) if r[0] == Phase.SAFE_STOP]
    assert stops and "vision lost" in log[stops[0]][1]
    timeout_ticks = gains.limits.vision_timeout_s * gains.rates.servo_hz
    assert 250 + timeout_ticks - 20 <= stops[0] <= 250 + timeout_ticks + 2


def test_a_jump_in_raw_vision_is_a_port_jump_fault(gains):
    def corrupt(m, k):
        m.camera_target[1] += 100.0          # 100 px: ~50 mm at this range, in one frame
    c, plant, log = _run(gains, 300, raw=True, corrupt=corrupt, start=250)
    stops = [i for i, r in enumerate(log) if r[0] == Phase.SAFE_STOP]
    assert stops and "port estimate jumped" in log[stops[0]][1]


def test_raw_vision_garbage_never_raises_nor_moves_the_valves_off_range(gains):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array(PORT))
    rig = RawVisionRig(plant, gains.plant.vision)
    m = Measurement()
    rng = np.random.default_rng(7)
    pool = np.array([np.nan, np.inf, -np.inf, 0.0, 1e308, -1e308, 0.5, 1e4, -3.0])
    vmax = gains.hydraulic.input_max_v
    for k in range(5000):
        rig.measure(m)
        m.request = "dock" if k == 5 else ""
        if k > 200 and k % 7 == 0:
            m.camera_target[:] = pool[rng.integers(0, len(pool), 3)]
            m.laser_ranges_m[:] = pool[rng.integers(0, len(pool), 3)]
        cmd = c.tick(m)
        assert not cmd.fault.startswith("internal error"), cmd.fault
        assert np.all(np.abs(cmd.valve_v) <= vmax)
        rig.step(cmd.valve_v)
    assert c.machine.phase == Phase.SAFE_STOP
    assert any(t.target == Phase.SAFE_STOP and t.reason.startswith("vision") for t in c.machine.log)
