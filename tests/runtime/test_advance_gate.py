"""§5.3's gate on the approach's advance (runtime.phases.PhaseMachine.forward_allowed,
runtime.reference.ReferenceGenerator.approach, Command.advance_held): the advance goes on only
while the tracked y, z error is below 10 mm, 7 mm within 150 mm of the port; while it is not,
x comes to rest and holds, and the command says so."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.plant.file import default_plant
from umbilical_design.runtime.phases import Phase, PhaseMachine
from umbilical_design.runtime.reference import ReferenceGenerator, ReferenceLimits

DT = 0.002


def _machine() -> PhaseMachine:
    lim = default_plant().limits          # the thresholds the gain file's [limits] copies (paper §5.3)
    return PhaseMachine(tracking_error_far_m=lim.tracking_error_far_m, tracking_error_near_m=lim.tracking_error_near_m,
                        near_distance_m=lim.near_distance_m, contact_gate_n=0.5)


@pytest.mark.parametrize("lateral, distance, allowed", [
    (0.0095, 0.20, True),       # 9.5 mm beyond 150 mm: under 10 mm
    (0.0100, 0.20, False),      # at 10 mm: "less than" 10 mm is not met
    (0.0105, 0.20, False),
    (0.0095, 0.10, False),      # 9.5 mm within 150 mm: over 7 mm
    (0.0069, 0.10, True),
    (0.0069, 0.1499, True),
    (0.0080, 0.1500, True),     # at 150 mm the far threshold still applies ("less than 150 mm")
    (float("nan"), 0.20, False),  # no estimate: no advance
])
def test_the_gate_is_10_mm_and_7_mm_within_150_mm(lateral, distance, allowed):
    lim = default_plant().limits
    assert (lim.tracking_error_far_m, lim.tracking_error_near_m, lim.near_distance_m) == (0.01, 0.007, 0.15)
    assert _machine().forward_allowed(lateral, distance) is allowed


def test_a_track_request_never_advances():
    pm = _machine()
    pm.step(0.0, fault="", request="track", vision_ok=True, contact_force_n=0.0, latched=False, at_home=True)
    assert pm.phase == Phase.APPROACH and pm.forward_allowed(0.0, 0.3) is False


def _generator() -> ReferenceGenerator:
    # the approach's quintic at 0.1 m/s and 0.5 m/s^2, 0.2 mm a tick at most; no creep, no lateral filter
    lim = ReferenceLimits(DT, (0.1,) * 6, (0.5,) * 6, (2e-4,) * 6, 0.1, 0.5, 0.005, 0.002)
    g = ReferenceGenerator(lim, (0.0,) * 6)
    g.start([0.0] * 6)
    return g


def _approach(g, pm, port_x, error_of_t, seconds, t0=0.0):
    """Tick the approach for ``seconds``: the pose estimate on the reference in x and ``error_of_t``
    [m] off the port in y (held there, as a platform that cannot close the error), the port still."""
    xs, allowed = [], []
    for k in range(int(round(seconds / DT))):
        t = t0 + k * DT
        pose = [g.ref[0], 0.0, 0.0, 0.0, 0.0, 0.0]
        port = [port_x, error_of_t(t), 0.0]
        allowed.append(g.approach(t, pose, port, t, pm.forward_allowed))
        xs.append(g.ref[0])
    return np.array(xs), np.array(allowed)


def test_the_advance_holds_while_the_error_exceeds_the_gate_and_goes_on_below_it():
    g, pm = _generator(), _machine()
    # 12 mm off, 300 mm from the port: held from the first tick, x never moves
    x, ok = _approach(g, pm, 0.3, lambda t: 0.012, 1.0)
    assert not ok.any() and np.all(x == 0.0)
    # 5 mm off: the advance goes on at once
    x, ok = _approach(g, pm, 0.3, lambda t: 0.005, 1.0, t0=1.0)
    assert ok.all() and x[-1] > 0.01 and np.all(np.diff(x) >= 0.0)
    # 8 mm: under 10 mm beyond 150 mm the advance goes on; within 150 mm it is over 7 mm: held
    x0 = x[-1]
    x, ok = _approach(g, pm, 0.3, lambda t: 0.008, 4.0, t0=2.0)
    before = np.concatenate([[x0], x[:-1]])                 # where the pose was when the gate judged
    assert np.array_equal(ok, 0.3 - before >= 0.15) and ok[0] and not ok[-1]
    k = int(np.argmin(ok))                                   # the first held tick
    v0 = (x[k - 1] - x[k - 2]) / DT
    stop = x[k:]
    # the stop's quintic (continuous acceleration, at most 0.5 m/s^2) ends at rest v0^2 / (2 a) on,
    # overshooting it by less than as much again on the way; at rest, short of the port, for 0.4 s
    assert stop[-1] - before[k] == pytest.approx(v0 * v0 / (2 * 0.5), abs=2 * v0 * DT)
    assert np.max(stop) - before[k] < v0 * v0 / 0.5
    assert np.all(stop[-200:] == stop[-1]) and stop[-1] < 0.3 - 0.005
    # 6 mm: under 7 mm, the advance resumes
    x2, ok = _approach(g, pm, 0.3, lambda t: 0.006, 0.5, t0=6.0)
    assert ok.all() and x2[-1] > stop[-1]


@pytest.mark.slow
def test_the_command_says_when_the_gate_holds():
    """The controller on the reference plant, the port 300 mm ahead and 30 mm to the side: held
    while the tracked lateral error is not under 10 mm (the platform closing it), advancing from
    then on, x still until then; a 'track' approach is never held."""
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.runtime import Controller, Measurement
    from umbilical_design.sim.reference_plant import ReferencePlant
    from tests.conftest import REPO
    from tests.runtime.face_contact import face_contact_gains

    gains = face_contact_gains(load_gainfile(REPO / "examples" / "gains.toml"))

    def run(c, plant, seconds, request):
        m, held, lateral, x = Measurement(), [], [], []
        for k in range(int(round(seconds * 500))):
            plant.measure(m)
            m.request = request if k == 1 else ""
            lateral.append(abs(c.port[1] - c.pose[1]) if k > 1 else float("nan"))
            cmd = c.tick(m)
            plant.step(cmd.valve_v)
            held.append(cmd.advance_held)
            x.append(cmd.pose_reference[0])
        return np.array(held), np.array(lateral), np.array(x)

    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    home = c.stewart.home
    plant = ReferencePlant(gains=gains, port_m=home[:3] + np.array([0.3, 0.03, 0.0]))
    held, lateral, x = run(c, plant, 2.0, "dock")
    assert c.machine.phase == Phase.APPROACH and cmd_phases_ok(c)
    k = int(np.argmin(held[3:])) + 3                                 # the first tick the gate let go
    assert held[3:k].all() and not held[k:].any() and k > 10
    assert np.all(np.abs(x[:k] - x[0]) < 1e-9) and x[-1] > x[0] + 0.005   # still while held, then forward
    assert np.all(lateral[3:k] >= 0.0095) and lateral[k] < 0.0105    # held while the tracked error was large
    t = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=home[:3] + np.array([0.3, 0.03, 0.0]))
    held, _, _ = run(t, plant, 0.5, "track")
    assert t.machine.phase == Phase.APPROACH and not held.any()


def cmd_phases_ok(c) -> bool:
    """No safe stop in the controller's log."""
    return all(tr.target != Phase.SAFE_STOP for tr in c.machine.log)
