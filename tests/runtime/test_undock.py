"""The undock while latched (``runtime.undock``): relax first, then command the latch
open, then withdraw along -x until the pin is out before any lateral motion, then home; a relax
or a latch that does not come in time ends in the compliant safe stop."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller, Measurement
from umbilical_design.runtime.phases import Phase
from umbilical_design.runtime.undock import IDLE, RELAXING, RELEASING, UndockSequence
from umbilical_design.sim.reference_plant import ReferencePlant

from tests.conftest import REPO

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps

PIN_K = 1.5e4          # the pin in its bore in series with the port's mount (as test_pin_and_following)


@pytest.fixture(scope="module")
def gains():
    return load_gainfile(REPO / "examples" / "gains.toml")


def _seq(**kw):
    args = dict(relaxed_force_n=20.0, hold_s=0.2, relax_timeout_s=5.0, latch_timeout_s=0.5)
    args.update(kw)
    return UndockSequence(**args)


# -- the sequence on a fake measurement stream (no plant) ---------------------------------------
def test_the_relaxed_force_is_the_lateral_one():
    """40 N along x (the pins slide along it: nothing to strike) beside 8 N sideways does not hold
    the latch closed; 12 N sideways (it crosses the bores' clearance) does."""
    for force, opens in (((40.0, 4.8, 6.4), True), ((0.0, 7.2, 9.6), False)):
        u = _seq(relaxed_force_n=10.0)
        for k in range(200):
            t = k * 0.002
            u.step(t, following=True, latched=True, request="undock" if k == 0 else "", force_t=t, force=force)
        assert u.release is opens, force



def test_the_sequence_relaxes_before_it_commands_the_latch_open():
    """A force decaying from 100 N (tau 0.3 s), samples at 100 Hz, ticks at 500 Hz: the latch is
    commanded open at the first tick at which every sample of the last 0.2 s was under 20 N, and
    the phase machine gets the undock only once the latch reports open."""
    u = _seq()
    latched, released_t, undock_t = True, math.nan, math.nan
    forces = []
    for k in range(1500):
        t = k * 0.002
        tf = math.floor(t / 0.01 + 1e-9) * 0.01
        f = 100.0 * math.exp(-tf / 0.3)
        forces.append((tf, f))
        req, fault = u.step(t, following=True, latched=latched, request="undock" if k == 0 else "",
                            force_t=tf, force=(0.0, 0.6 * f, 0.8 * f))
        assert fault == ""
        if u.release and math.isnan(released_t):
            released_t = t
            # every sample of the hold before it under the threshold, the one before the hold not
            hold = [ff for ts, ff in forces if released_t - 0.2 - 1e-9 <= ts <= released_t]
            assert max(hold) < 20.0
            assert any(ff >= 20.0 for ts, ff in forces if ts < released_t - 0.2 - 1e-9)
        if not math.isnan(released_t) and t >= released_t + 0.05 - 1e-9:
            latched = False                       # the device opened it 50 ms after the command
        if req == "undock":
            undock_t = t
            break
        assert req == ""                          # nothing for the machine while relaxing/releasing
    t_under = 0.3 * math.log(100.0 / 20.0)        # the force passes 20 N here (0.483 s)
    assert t_under + 0.2 <= released_t <= t_under + 0.2 + 0.02
    assert undock_t == pytest.approx(released_t + 0.05, abs=0.0021)


def test_a_sample_over_the_threshold_restarts_the_hold():
    u = _seq(hold_s=0.05)
    u.step(0.0, following=True, latched=True, request="undock", force_t=0.0, force=(0.0, 5.0, 0.0))
    for i, f in enumerate((5.0, 5.0, 5.0, 25.0) + (5.0,) * 8):
        t = 0.01 * (i + 1)
        u.step(t, following=True, latched=True, request="", force_t=t, force=(0.0, f, 0.0))
        if t < 0.095:
            assert not u.release, t                 # 0.04 s: a 25 N sample; its hold restarts at 0.05
    assert u.release and u.stage == RELEASING


def test_not_relaxed_in_time_is_a_fault_and_the_latch_stays_closed():
    u = _seq(relax_timeout_s=1.0)
    fault = ""
    for k in range(600):
        t = k * 0.002
        _, fault = u.step(t, following=True, latched=True, request="undock" if k == 0 else "", force_t=t,
                          force=(0.0, 60.0, 0.0))
        assert not u.release
        if fault:
            break
    assert "did not stay under 20 N" in fault and t == pytest.approx(1.002, abs=0.003)


def test_a_latch_that_does_not_open_is_a_fault():
    u = _seq(hold_s=0.02, latch_timeout_s=0.1)
    fault, t = "", 0.0
    for k in range(200):
        t = k * 0.002
        _, fault = u.step(t, following=True, latched=True, request="undock" if k == 0 else "", force_t=t,
                          force=(1.0, 0.0, 0.0))
        if fault:
            break
    assert "still reports closed" in fault and not u.release


def test_stop_passes_and_unlatched_undock_goes_straight_to_the_machine():
    u = _seq()
    u.step(0.0, following=True, latched=True, request="undock", force_t=0.0, force=(50.0, 0.0, 0.0))
    assert u.stage == RELAXING
    assert u.step(0.002, following=True, latched=True, request="stop", force_t=0.0, force=(50.0, 0.0, 0.0)) == \
        ("stop", "")
    assert u.stage == IDLE and not u.release
    assert u.step(0.004, following=True, latched=False, request="undock", force_t=0.0, force=(50.0, 0.0, 0.0)) == \
        ("undock", "")
    # outside the following (docking: no latch yet) the request passes unchanged
    assert u.step(0.006, following=False, latched=False, request="undock", force_t=0.0, force=(0.0,) * 3)[0] == "undock"


# -- the runtime on the coupled platform ---------------------------------------------------------
def _run(gains, *, seconds, motion=None, undock_t=5.0, offset=(0.13, 0.0, 0.0), latch_t=4.0, unverified=False):
    """Dock, latched from ``latch_t`` until the runtime commands the latch open (the device opens
    it between ticks, as the rig's does), an undock request (one tick) at ``undock_t``."""
    c = Controller(gains, plant=gains.plant, force_sensor="contact", unverified_for_tests=unverified)
    home = c.stewart.home
    plant = ReferencePlant(gains=gains, port_m=home[:3] + np.array(offset), port_stiffness_n_per_m=1.5e4,
                                force_noise_n=0.05, port_motion=motion, pin_stiffness_n_per_m=PIN_K)
    m = Measurement()
    latched, opened = False, False
    rows = []
    for k in range(int(seconds * 500)):
        plant.measure(m)
        t = plant.t_s
        if not opened and t >= latch_t - 1e-9:
            latched = True
        m.latched = latched
        m.request = "dock" if abs(t - 0.02) < 1e-6 else ("undock" if abs(t - undock_t) < 1e-6 else "")
        cmd = c.tick(m)
        if cmd.release_latch and latched:
            latched, opened = False, True
        plant.step(cmd.valve_v)
        f = np.hypot(plant.contact_force(), np.hypot(*plant.lateral_force()))
        rows.append((t, int(cmd.phase), f, float(np.linalg.norm(m.force_n[:3])), *cmd.pose_reference[:3],
                     *plant.port_m[:3], plant.pin_in(), 1.0 if cmd.release_latch else 0.0, 1.0 if latched else 0.0))
    return c, np.array(rows)


def _sway(t0, amplitude, omega):
    return lambda t: np.array([0.0, amplitude * (1.0 - math.cos(omega * (t - t0))) if t > t0 else 0.0, 0.0])


def test_the_runtime_relaxes_the_swaying_port_before_it_opens_the_latch(gains):
    """Latched, the port swaying +-50 mm at up to 50 mm/s (the drag 40 N): on the undock request
    the runtime stays in the following, relaxed (its log says so), and commands the latch open
    only once the force it measures has stayed under [compliance] undock_relaxed_force_n for
    undock_relaxed_hold_s; then the return."""
    comp = gains.plant.compliance
    c, r = _run(gains, seconds=12.0, motion=_sway(4.5, 0.05, 1.0), undock_t=6.0)
    t, phase, measured, release = r[:, 0], r[:, 1], r[:, 3], r[:, 11]
    asked = (t >= 6.0) & (t < 6.2)
    assert np.max(measured[asked]) > comp.undock_relaxed_force_n           # relaxing was needed
    k = int(np.argmax(release > 0.5))
    assert release[k] > 0.5 and t[k] > 6.0 + comp.undock_relaxed_hold_s
    hold = (t > t[k] - comp.undock_relaxed_hold_s) & (t <= t[k])
    assert np.max(measured[hold]) < comp.undock_relaxed_force_n
    assert np.all(phase[(t >= 6.0) & (t <= t[k])] == int(Phase.FOLLOWING))   # latched: no return yet
    assert phase[k + 1] == int(Phase.RETURNING)
    reasons = [tr.reason for tr in c.machine.log]
    assert any("relaxing" in s for s in reasons) and any("latch commanded open" in s for s in reasons)
    assert np.max(r[t > 4.0, 2]) <= gains.limits.contact_force_limit_n
    assert c.machine.phase in (Phase.RETURNING, Phase.PREPARATION)


def test_no_lateral_reference_motion_while_the_pin_is_engaged_during_the_return(gains):
    """Docked 8 mm / 4 mm aside of home, latched, undock: relaxed, unlatched, then the reference
    moves along -x only while the pin is in the hole -- y, z stay on the port's axis within 1.5 mm
    (the z reference gives way to the pin's push as x accelerates and the coupled legs dip z: 0.6 mm
    with the gains placed for eq. 24's no-load flow gain, 1.0 mm with those placed for the single-rod
    legs' largest gain, about half as stiff; compliance, not a move toward home, 4 mm away), the
    pin bearing under 50 N -- and home after."""
    c, r = _run(gains, seconds=10.0, offset=(0.13, 0.008, -0.004), undock_t=5.0)
    t, phase, pin = r[:, 0], r[:, 1], r[:, 10]
    ret = phase == int(Phase.RETURNING)
    pin_in = ret & (pin > 0.5)
    assert pin_in.sum() > 100 and (ret & (pin < 0.5)).sum() > 50
    for col in (5, 6):
        assert np.ptp(r[pin_in, col]) < 1.5e-3, col                # no lateral reference motion
        assert np.max(np.abs(r[pin_in, col] - r[pin_in, col + 3])) < 1.5e-3, col
    assert np.max(r[pin_in & (t > t[np.argmax(ret)] + 0.05), 2]) < 50.0
    assert np.all(np.diff(r[pin_in, 4]) <= 1e-7)                     # x only backs off
    # the first lateral move (1.5 mm off where the return began: past the compliance above) comes
    # once the pin and its margin are out
    k0 = int(np.argmax(ret))
    lat = np.hypot(r[:, 5] - r[k0, 5], r[:, 6] - r[k0, 6])
    k1 = int(np.argmax(ret & (lat > 1.5e-3)))
    out_x = r[k1, 7] - gains.plant.docking.pin_length_m - gains.plant.following.pin_clear_margin_m
    assert k1 > k0 and r[k1, 4] <= out_x + 1e-4
    assert np.max(np.abs(np.diff(r[ret, 4]))) <= gains.runtime.reference_speed_max_m_s / 500 + 1e-9
    assert c.machine.phase == Phase.PREPARATION
    out = ret & (pin < 0.5)
    assert np.ptp(r[out, 5]) > 0.005                                 # sideways only once it is out


def test_a_relax_timeout_stops_compliantly_with_the_port_swaying(gains):
    """Undock while latched with the port swaying, but a relaxation that cannot finish (a 1 N
    threshold, 0.5 s to reach it): the compliant safe stop (the latch never commanded open), the
    contact force within [limits] contact_force_limit_n."""
    p = gains.plant
    comp = dataclasses.replace(p.compliance, undock_relaxed_force_n=1.0, undock_relax_timeout_s=0.5)
    strict = dataclasses.replace(gains, plant=dataclasses.replace(p, compliance=comp))
    c, r = _run(strict, seconds=11.0, motion=_sway(4.5, 0.05, 1.0), undock_t=6.0, unverified=True)
    stopped = r[:, 1] == int(Phase.SAFE_STOP)
    assert stopped.sum() > 2.0 * 500 and np.ptp(r[stopped, 8]) > 0.02       # the port kept swaying
    assert not np.any(r[:, 11] > 0.5) and np.all(r[r[:, 0] > 4.1, 12] > 0.5)  # never unlatched
    assert "undock" in c.machine.fault
    assert any("compliant" in tr.reason for tr in c.machine.log)
    assert np.max(r[r[:, 0] > 4.0, 2]) <= gains.limits.contact_force_limit_n


def test_a_fault_while_releasing_withdraws_the_latch_command(gains):
    """The controller's undock step: relaxed, the latch commanded open; a fault on the next tick
    (the screen's) ends the sequence and the command, so the safe stop keeps the latch closed."""
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    c.machine.phase = Phase.FOLLOWING
    c.screen.force = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    for k in range(200):
        c.screen.t = c.screen.force_t_prev = 0.002 * k
        c._undock_step("undock" if k == 0 else "", True)
    assert c.cmd.release_latch and c.undock.stage == RELEASING
    c.screen.t += 0.002
    assert c._undock_step("", True, "stale force sample") == ("", "")
    assert not c.cmd.release_latch and c.undock.stage == IDLE
