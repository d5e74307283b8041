"""The runtime refuses an unproven gain file, and
its screen catches clock jumps, vision errors while following, absurd load pressures and an
unstable loop -- with the reference never stepping."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest
import tomli_w

from umbilical_design.core.errors import GainFileError
from umbilical_design.gainfile.file import gainfile_from_dict, load_gainfile
from umbilical_design.runtime import Controller, Measurement, Phase
from umbilical_design.sim.reference_plant import ReferencePlant

from tests.conftest import REPO
from tests.runtime.face_contact import face_contact_gains

GAINS = REPO / "examples" / "gains.toml"
PLANT = REPO / "examples" / "plant.toml"


@pytest.fixture(scope="module")
def gains():
    return face_contact_gains(load_gainfile(GAINS))     # sim.reference_plant's pinless plants (face_contact)


def _negated_kv(tmp_path):
    doc = tomllib.loads(GAINS.read_text())
    doc["hydraulic"]["k_vf"] = -doc["hydraulic"]["k_vf"]
    p = tmp_path / "negated.toml"
    p.write_text(tomli_w.dumps(doc))
    return p


def test_from_gain_file_refuses_a_file_check_gains_rejects_naming_the_checks(tmp_path):
    p = _negated_kv(tmp_path)
    with pytest.raises(GainFileError) as err:
        Controller.from_gain_file(p, plant=PLANT)
    text = str(err.value)
    assert "hydraulic.gains" in text and "check-gains" in text and str(p) in text
    assert "\n" not in text


def test_the_opt_out_exists_for_tests_only_and_is_explicit(tmp_path):
    c = Controller.from_gain_file(_negated_kv(tmp_path), unverified_for_tests=True)
    assert c.gains.hydraulic.k_vf < 0
    assert Controller.from_gain_file(GAINS, plant=PLANT).gains.hydraulic.k_vf > 0       # the shipped file passes


def test_an_unstable_loop_run_anyway_is_stopped_by_the_watchdog(gains, tmp_path):
    """k_v negated (loop spectral radius 1.056): with the opt-out the runtime runs it; it
    limit-cycles in and out of saturation (reported: 91 % of ticks saturated, legs at 4x v_max,
    no fault), and the watchdog's saturated fraction stops it."""
    bad = Controller(face_contact_gains(load_gainfile(_negated_kv(tmp_path))), unverified_for_tests=True,
                     force_sensor="contact")
    plant = ReferencePlant(gains=bad.gains, port_m=bad.stewart.home[:3] + np.array([0.05, 0.0, 0.0]))
    m = Measurement()
    stop_tick = None
    for k in range(1000):
        plant.measure(m)
        m.request = "dock" if k == 10 else ""
        cmd = bad.tick(m)
        if cmd.phase == Phase.SAFE_STOP:
            stop_tick = k
            break
        plant.step(cmd.valve_v)
    assert stop_tick is not None, "the diverging loop was never stopped"
    # (placed for the single-rod legs' largest flow gain, the shipped gains are half what they were
    # and the diverging loop now first throws the connector off the port's axis: another monitor
    # of the same divergence)
    assert "saturated" in cmd.fault or "off their references" in cmd.fault or "off the connector's axis" in cmd.fault
    assert stop_tick * 0.002 <= 1.0          # the limit cycle builds up over ~0.5 s, then ~0.2 s of duty


def _approach(gains, seconds=0.6, port=(0.08, 0.0, 0.0)):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array(port))
    m = Measurement()
    for k in range(int(seconds * 500)):
        plant.measure(m)
        m.request = "dock" if k == 5 else ""
        c.tick(m)
        plant.step(c.cmd.valve_v)
    assert c.machine.phase == Phase.APPROACH
    return c, plant, m


def _step_limit(gains):
    dt = 1.0 / gains.rates.servo_hz
    return gains.runtime.reference_speed_max_m_s * dt * (1 + 1e-9)


@pytest.mark.parametrize("shift_s", [10.0, -1.0, 0.5, -0.002, 0.0])
def test_a_clock_jump_during_the_approach_is_a_fault_and_no_reference_step(gains, shift_s):
    """Reported: all stamps +10 s stepped the reference 25.6 mm, -1 s 6.4 mm."""
    c, plant, m = _approach(gains)
    before = c.cmd.pose_reference.copy()
    plant.measure(m)
    m.t_s += shift_s - (0.002 if shift_s == 0.0 else 0.0)   # 0.0: the clock stalls
    m.force_t_s += shift_s
    m.vision_t_s += shift_s
    cmd = c.tick(m)
    assert cmd.phase == Phase.SAFE_STOP and "clock" in cmd.fault
    assert np.max(np.abs(cmd.pose_reference[:3] - before[:3])) <= _step_limit(gains)


@pytest.mark.parametrize("which", ["force", "vision"])
def test_a_sensor_stamp_from_the_future_is_a_fault(gains, which):
    c, plant, m = _approach(gains)
    plant.measure(m)
    setattr(m, f"{which}_t_s", m.t_s + 5.0)
    cmd = c.tick(m)
    assert cmd.phase == Phase.SAFE_STOP and "future" in cmd.fault and which in cmd.fault


def _following(gains):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.03, 0.0, 0.0]))
    m = Measurement()
    latched_from = None
    for k in range(500 * 6):
        plant.measure(m)
        m.request = "dock" if k == 5 else ""
        if latched_from is None and c.machine.phase == Phase.DOCKING and plant.contact_force() > 9.0:
            latched_from = k
        m.latched = latched_from is not None
        c.tick(m)
        plant.step(c.cmd.valve_v)
        if c.machine.phase == Phase.FOLLOWING and k > (latched_from or 0) + 100:
            return c, plant, m
    raise AssertionError(f"never following: {c.machine.phase.name} {c.machine.fault}")


def _run_with(c, plant, m, ticks, corrupt):
    log = []
    for k in range(ticks):
        plant.measure(m)
        m.latched = True
        corrupt(m, k)
        before = c.cmd.pose_reference.copy()
        cmd = c.tick(m)
        log.append((cmd.phase, cmd.fault, np.max(np.abs(cmd.pose_reference[:3] - before[:3]))))
        plant.step(cmd.valve_v)
        if cmd.phase == Phase.SAFE_STOP:
            break
    return log


def test_a_persistent_vision_error_while_following_stops_without_moving_sideways(gains):
    """Reported: +1 m in y, latched, drove the platform 617 mm sideways in 0.7 s."""
    c, plant, m = _following(gains)
    y0 = plant.pose[1]

    def corrupt(m, k):
        m.port_offset_m[1] += 1.0

    log = _run_with(c, plant, m, 500, corrupt)
    assert log[-1][0] == Phase.SAFE_STOP and "port" in log[-1][1]
    assert len(log) <= 21                       # the first vision frame with the error (25 Hz)
    assert max(s for *_, s in log) <= _step_limit(gains)
    assert abs(plant.pose[1] - y0) < 1e-3


def test_one_bad_frame_while_following_is_a_fault_not_a_30_mm_move(gains):
    c, plant, m = _following(gains)
    y0 = plant.pose[1]
    seen = []

    def corrupt(m, k):
        if not seen and m.vision_t_s == plant.t_s:      # the next new frame
            seen.append(k)
            m.port_offset_m[1] += 0.03

    log = _run_with(c, plant, m, 100, corrupt)
    assert log[-1][0] == Phase.SAFE_STOP and "relative to the latched connector" in log[-1][1]
    assert abs(plant.pose[1] - y0) < 1e-3


def test_frozen_vision_while_following_is_a_fault_after_the_timeout(gains):
    """Reported: vision frozen for 3 s raised nothing."""
    c, plant, m = _following(gains)
    frozen = {}

    def corrupt(m, k):
        frozen.setdefault("t", m.vision_t_s)
        frozen.setdefault("offset", m.port_offset_m.copy())
        m.vision_t_s = frozen["t"]
        m.port_offset_m[:] = frozen["offset"]

    log = _run_with(c, plant, m, 1500, corrupt)
    assert log[-1][0] == Phase.SAFE_STOP and "vision lost" in log[-1][1]
    assert len(log) * 0.002 <= gains.limits.vision_timeout_s + 0.05


@pytest.mark.parametrize("value", [1e300, -1e300, np.inf, 20e6])
def test_absurd_load_pressures_are_a_fault(gains, value):
    c, plant, m = _approach(gains)
    plant.measure(m)
    m.load_pressures_pa[3] = value
    cmd = c.tick(m)
    assert cmd.phase == Phase.SAFE_STOP and "leg 4 load pressure" in cmd.fault


def test_a_missing_pressure_sensor_is_not_a_fault(gains):
    c, plant, m = _approach(gains)
    plant.measure(m)
    m.load_pressures_pa[:] = np.nan
    m.load_pressures_pa[0] = 3e6
    assert c.tick(m).phase == Phase.APPROACH


def test_the_screen_tolerances_come_from_the_gain_file(gains):
    from dataclasses import replace

    doc = gains.to_dict()
    loose = replace(gains.runtime, clock_tolerance_s=0.0019)
    gf = gainfile_from_dict(doc)
    gf = replace(gf, sections={**gf.sections, "runtime": loose})
    c = Controller(gf, unverified_for_tests=True, force_sensor="contact")
    assert c.screen.limits.clock_tolerance_s == 0.0019
    assert c.screen.limits.pressure_max_pa == gains.plant.supply.supply_pressure_pa + gains.runtime.pressure_tolerance_pa
    assert c.legs.settings.watchdog_gain == 1.0 / (gains.runtime.watchdog_s * gains.rates.servo_hz)
    assert c.legs.settings.watchdog_duty_max == gains.runtime.watchdog_duty_max
    assert c.reference.limits.step_max[0] == gains.runtime.reference_speed_max_m_s / gains.rates.servo_hz


def test_the_runtime_uses_every_verified_field_it_needs(gains):
    """[adaptive] x_e_initial (was replaced by 0.0) and the [hydraulic] compensation guard and
    deadband (were taken from the plant copy) are the ones the runtime runs."""
    from dataclasses import replace

    h = replace(gains.hydraulic, compensation_guard_fraction=0.11, compensation_deadband_v=0.37)
    ad = replace(gains.adaptive, x_e_initial=0.0123, k_e_initial=1.5e4)
    gf = replace(gains, sections={**gains.sections, "hydraulic": h, "adaptive": ad})
    c = Controller(gf, unverified_for_tests=True, force_sensor="contact")
    assert (c.comp.guard_fraction, c.comp.deadband_v) == (0.11, 0.37)
    c.impedance.engage(1.25, [1.25, 0, 0, 0, 0, 0], [0.0] * 6)
    assert c.estimator.position_estimate == pytest.approx(0.0123, rel=1e-15)
    assert c.impedance.x_e_estimate_m == pytest.approx(1.25 + 0.0123, rel=1e-15)
    assert c.estimator.stiffness_estimate == 1.5e4
