"""Non-finite chamber load pressures (the flow compensation h(p_L), on a rig with pressure
sensors) and a non-finite front accelerometer (the plate compensation, ``[sensors]
front_accelerometer``) in every phase: the tick does not raise, the safe stop comes on that
tick with the sensor named, and the pose reference never steps."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller, Measurement, Phase
from umbilical_design.sim.reference_plant import ReferencePlant

from tests.conftest import REPO
from tests.runtime.face_contact import face_contact_gains

pytestmark = pytest.mark.slow      # 15 closed-loop runs into each phase: the quick run leaves them to the full one

PHASES = (Phase.PREPARATION, Phase.APPROACH, Phase.DOCKING, Phase.FOLLOWING, Phase.RETURNING)
# (what is corrupted, the words the fault must carry)
FAULTS = {
    "pressure-nan": ("load_pressures_pa", 2, np.nan, "leg 3 load pressure"),
    "pressure-inf": ("load_pressures_pa", 2, np.inf, "leg 3 load pressure"),
    "accelerometer-nan": ("front_accel_m_s2", 1, np.nan, "accelerometer"),
}


@pytest.fixture(scope="module")
def gains():
    g = face_contact_gains(load_gainfile(REPO / "examples" / "gains.toml"))
    assert g.plant.sensors.front_accelerometer          # the shipped rig has one: the plate reads it
    return g


def _rest(gains):
    return -np.array(gains.plant.body.gravity_m_s2)     # a - g of the front part at rest


def _in_phase(gains, target):
    """A controller with the plate compensation, on the docking plant with pressure sensors,
    driven into ``target`` and some ticks on in it."""
    c = Controller(gains, plant=gains.plant, force_sensor="plate", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.03, 0.0, 0.0]),
                           pressure_sensors=True)
    m, rest = Measurement(), _rest(gains)
    latched_from = since = None
    dwell = 100 if target == Phase.FOLLOWING else 20
    for k in range(500 * 6):
        plant.measure(m)
        m.front_accel_m_s2[:] = rest
        m.request = ("dock" if k == 5 and target != Phase.PREPARATION
                     else "undock" if k == 60 and target == Phase.RETURNING else "")
        if (target == Phase.FOLLOWING and latched_from is None and c.machine.phase == Phase.DOCKING
                and plant.contact_force() > 9.0):
            latched_from = k
        m.latched = latched_from is not None
        c.tick(m)
        plant.step(c.cmd.valve_v)
        if c.machine.phase == target:
            since = k if since is None else since
            if k - since >= dwell and k > 40:
                return c, plant, m
    raise AssertionError(f"never {target.name}: {c.machine.phase.name} {c.machine.fault}")


@pytest.mark.parametrize("fault", list(FAULTS))
@pytest.mark.parametrize("phase", PHASES, ids=lambda p: p.name.lower())
def test_a_non_finite_pressure_or_accelerometer_is_a_safe_stop_in_every_phase(gains, phase, fault):
    field, index, value, words = FAULTS[fault]
    c, plant, m = _in_phase(gains, phase)
    assert np.all(np.isfinite(m.load_pressures_pa))     # the rig reads all six pressures
    # [runtime] reference_speed_max_m_s: the most the reference may move in a servo period
    step_max = gains.runtime.reference_speed_max_m_s / gains.rates.servo_hz * (1 + 1e-9)
    rest, latched = _rest(gains), m.latched
    steps = []
    for k in range(50):                                 # the fault, and the safe stop held under it
        plant.measure(m)
        m.front_accel_m_s2[:] = rest
        m.latched, m.request = latched, ""
        getattr(m, field)[index] = value
        before = c.cmd.pose_reference.copy()
        cmd = c.tick(m)                                 # must not raise
        steps.append(np.max(np.abs(cmd.pose_reference[:3] - before[:3])))
        if k == 0:
            assert cmd.phase == Phase.SAFE_STOP, (cmd.phase.name, cmd.fault)
            assert words in cmd.fault, cmd.fault
        assert cmd.phase == Phase.SAFE_STOP and np.all(np.isfinite(cmd.valve_v))
        plant.step(cmd.valve_v)
    assert max(steps) <= step_max, (max(steps), step_max)


def test_a_leg_never_read_stays_without_compensation_and_no_fault(gains):
    """NaN from the first tick on is no sensor fitted on that leg: not a fault."""
    c2 = Controller(gains, plant=gains.plant, force_sensor="plate", allow_unproven=True)
    plant2 = ReferencePlant(gains=gains, port_m=c2.stewart.home[:3] + np.array([0.03, 0.0, 0.0]),
                            pressure_sensors=True)
    m2, rest = Measurement(), _rest(gains)
    for k in range(100):
        plant2.measure(m2)
        m2.front_accel_m_s2[:] = rest
        m2.load_pressures_pa[4] = np.nan                # leg 5 has no sensor
        m2.request = "dock" if k == 5 else ""
        cmd = c2.tick(m2)
        plant2.step(cmd.valve_v)
    assert cmd.phase == Phase.APPROACH and cmd.fault == ""
