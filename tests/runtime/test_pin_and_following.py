"""The pin-aware runtime on the coupled platform (``ReferencePlant`` with a moving port and the guide
pin's lateral spring): the compliant safe stop while latched with the port swaying, the return
that withdraws along -x until the pin is out, and eq. 45's X_d' while following."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller, Measurement
from umbilical_design.runtime.phases import Phase
from umbilical_design.sim.reference_plant import ReferencePlant

from tests.conftest import REPO

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps

# the pin in its hole: a lateral spring -- the bore in series with the port's mount, i.e. the mount
# (sim.world: 1e6 N/m contact, 1e4 N/m mount), here 1.5e4 N/m like the plant's face; within the
# gain file's [compliance] latched_stiffness_min..max_n_per_m, the range the engaged admittance is proven over
PIN_K = 1.5e4


@pytest.fixture(scope="module")
def gains():
    return load_gainfile(REPO / "examples" / "gains.toml")


def _run(gains, *, seconds, motion=None, requests=(), latched=lambda t: False, offset=(0.13, 0.0, 0.0),
         rigid=False, watch=None, stop_at_docking=False):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    if rigid:                      # the previous behaviour: the pin ignored
        c._pin_engaged = lambda: False
    home = c.stewart.home
    plant = ReferencePlant(gains=gains, port_m=home[:3] + np.array(offset), port_stiffness_n_per_m=1.5e4,
                                force_noise_n=0.05, port_motion=motion, pin_stiffness_n_per_m=PIN_K)
    m = Measurement()
    req = {0.02: "dock", **dict(requests)}
    rows = []
    for k in range(int(seconds * 500)):
        plant.measure(m)
        t = plant.t_s
        m.request = next((r for t_r, r in req.items() if abs(t - t_r) < 1e-6), "")
        if stop_at_docking and c.machine.phase == Phase.DOCKING:
            m.request = "stop"            # the tick after the docking engages: the pins at the port's face
        m.latched = latched(t)
        cmd = c.tick(m)
        plant.step(cmd.valve_v)
        rows.append((t, int(cmd.phase), plant.contact_force(), float(np.hypot(*plant.lateral_force())),
                     *plant.pose[:3], *plant.port_m[:3], plant.pin_in(), *cmd.pose_reference[1:3]))
    return c, np.array(rows)


def _sway(t0, amplitude, omega):
    """y: A (1 - cos w (t - t0)) from t0: starts at rest, peak speed A w, peak acceleration A w^2."""
    return lambda t: np.array([0.0, amplitude * (1.0 - math.cos(omega * (t - t0))) if t > t0 else 0.0, 0.0])


def test_safe_stop_while_latched_with_the_port_swaying_stays_compliant(gains):
    """Latched, the port swaying +-50 mm at up to 50 mm/s, the operator stops: the stop follows
    the port at zero force target (its log says so) and the force stays <= 300 N
    ([limits] contact_force_limit_n); holding rigidly instead (the earlier runtime)
    passes the limit."""
    kw = dict(seconds=11.0, motion=_sway(6.5, 0.05, 1.0), requests={8.5: "stop"}, latched=lambda t: t >= 6.0)
    c, r = _run(gains, **kw)
    stopped = r[:, 1] == int(Phase.SAFE_STOP)
    assert stopped.sum() > 2.0 * 500 and np.ptp(r[stopped, 8]) > 0.02        # the port kept swaying
    limit = gains.limits.contact_force_limit_n
    force = np.hypot(r[:, 2], r[:, 3])
    assert np.max(force[r[:, 0] > 6.0]) <= limit
    assert np.max(force[stopped]) < 0.5 * limit
    assert any("compliant" in tr.reason and "zero force" in tr.reason for tr in c.machine.log)
    _, rigid = _run(gains, **kw, rigid=True)
    assert np.max(np.hypot(rigid[:, 2], rigid[:, 3])) > limit


def test_return_with_the_pin_engaged_moves_only_along_x_until_the_pin_is_out(gains):
    """Docked 8 mm / 4 mm aside of home, latched, then unlatched and undocked: no lateral motion
    while the pin is in the hole, then home. Moving home sideways at once (the earlier runtime) drags the pin through the hole's side."""
    kw = dict(seconds=10.0, offset=(0.13, 0.008, -0.004), requests={5.0: "undock"},
              latched=lambda t: 4.0 <= t < 4.9)
    c, r = _run(gains, **kw)
    ret = (r[:, 1] == int(Phase.RETURNING)) & (r[:, 0] >= 5.0)
    pin_in = ret & (r[:, 10] > 0.5)
    assert pin_in.sum() > 20 and (ret & (r[:, 10] < 0.5)).sum() > 50       # (40 ms of the pin's way out at least)
    # the connector stays on the port's axis within 1.5 mm (its z dips 0.7 mm as x accelerates,
    # the coupled legs and gravity -- 1.04 mm with this test plant's eq. 20 legs at half the flow
    # gain the design is placed for, dynamics.flow_gain; the z impedance gives way to the pin's
    # force: compliance)
    for col in (5, 6):
        assert np.max(np.abs(r[pin_in, col] - r[pin_in, col + 3])) < 1.5e-3
    assert np.max(r[pin_in, 3]) < 50.0                                      # the pin is not dragged
    assert c.machine.phase == Phase.PREPARATION                             # and home at the end
    assert any("withdrawing along -x" in tr.reason for tr in c.machine.log)
    _, rigid = _run(gains, **kw, rigid=True)
    rin = (rigid[:, 1] == int(Phase.RETURNING)) & (rigid[:, 10] > 0.5)
    assert np.max(rigid[rin, 3]) > 2 * 50.0


def test_safe_stop_unlatched_at_the_port_withdraws_and_holds_in_the_bores_follows(gains):
    """The port sways +-50 mm at up to 50 mm/s. Stopped as the docking engages (the pins' tips at
    the port's face, short of the bores), not latched: the stop withdraws along -x at zero force
    target until the pin is out, then its reference holds (under 1 mm over the last second while
    the port sways on) -- following the port sideways kept it moving for as long as the stop
    lasted. Stopped with the pins in the bores, the port carries the connector: the stop follows
    it at zero force target, the force within the limit."""
    c, r = _run(gains, seconds=8.0, motion=_sway(0.5, 0.05, 1.0), stop_at_docking=True)
    stopped = r[:, 1] == int(Phase.SAFE_STOP)
    k0 = int(np.argmax(stopped))
    assert k0 > 0 and stopped[k0:].all()
    reasons = [tr.reason for tr in c.machine.log]
    assert any("withdrawing along -x until the pin is out, then holding" in s for s in reasons), reasons
    assert any("the pin is out" in s and s.endswith("holding") for s in reasons), reasons
    last = r[:, 0] >= r[-1, 0] - 1.0
    assert np.ptp(r[last, 8]) > 0.01                                  # the port kept swaying
    travel = np.sum(np.hypot(np.diff(r[last, 11]), np.diff(r[last, 12])))
    assert travel < 1e-3, travel
    limit = gains.limits.contact_force_limit_n
    assert np.max(np.hypot(r[stopped, 2], r[stopped, 3])) <= limit
    # the pins in the bores (stopped 0.4 s after contact), not latched: it follows the port
    c, r = _run(gains, seconds=8.0, motion=_sway(4.6, 0.05, 1.0), requests={4.5: "stop"})
    assert r[np.searchsorted(r[:, 0], 4.5), 10] > 0.5
    reasons = [tr.reason for tr in c.machine.log]
    assert any("following the port at zero force target" in s and "the pins in the bores" in s for s in reasons)
    stopped = r[:, 1] == int(Phase.SAFE_STOP)
    assert np.ptp(r[stopped, 11]) > 0.02 and r[-1, 10] > 0.5          # moved with the port, the pin still in
    assert np.max(np.hypot(r[stopped, 2], r[stopped, 3])) <= limit
