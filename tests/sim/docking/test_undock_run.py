"""The undock in the docking world (``sim.world``: pins in chamfered holes with clearance, the
latch, the port on its compliant mount), with the ideal force sensor: the runtime relaxes, then
commands the latch open (the device opens it only on ``Command.release_latch``), withdraws, and
goes home -- without the 428 N the latch opened under load cost."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.runtime import Phase
from umbilical_design.sim.docking_job import run_docking
from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides
from umbilical_design.sim.sensors import SensorSettings

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps


@pytest.fixture(scope="module")
def following(gains):
    """``following``, latched 3 s (the port swaying at sec. 5.2's speeds since 8 s), then undock."""
    sc = with_overrides(SCENARIOS["following"], duration_s=20.0, follow_s=3.0)
    return run_docking(gains, sc, sensors=SensorSettings.for_plant(gains.plant, force_reads="contact"))


def _force(run):
    return np.sqrt(run.col("contact_fx_n") ** 2 + run.col("contact_fy_n") ** 2 + run.col("contact_fz_n") ** 2)


def _lateral(run):
    return np.sqrt(run.col("contact_fy_n") ** 2 + run.col("contact_fz_n") ** 2)


def test_the_latch_opens_only_relaxed_and_the_run_goes_home(gains, following):
    run = following
    comp = gains.plant.compliance
    t, latched, force = run.col("t_s"), run.col("latched"), _force(run)
    k_latch = int(np.argmax(latched > 0.5))
    k_open = k_latch + int(np.argmax(latched[k_latch:] < 0.5))
    assert k_open > k_latch                                       # latched, then opened
    reasons = [(tr.t_s, tr.reason) for tr in run.transitions]
    t_ask = next(ts for ts, s in reasons if "relaxing" in s)
    t_cmd = next(ts for ts, s in reasons if "latch commanded open" in s)
    assert t_ask < t_cmd < t[k_open] <= t_cmd + 0.01              # the device obeys the command
    # before the request the following's drag held more than the relaxed force; at the opening,
    # over the hold, the true contact force stayed under it (the ideal sensor samples it at 100 Hz)
    lateral = _lateral(run)
    assert np.max(lateral[(t > t_ask - 0.5) & (t < t_ask)]) > comp.undock_relaxed_force_n
    hold = (t >= t_cmd - comp.undock_relaxed_hold_s) & (t <= t[k_open])
    assert np.max(lateral[hold]) < 1.5 * comp.undock_relaxed_force_n
    # what the opening releases: no spike (428 N 16 ms after the unlatch under load); as the
    # following's drag takes over, the pins meet their bores across the clearance once (a 2-4 ms
    # contact: 174 N with the gains placed for eq. 24's no-load flow gain, 218 N with those placed
    # for the single-rod legs' largest gain), well under the 300 N criterion
    after = (t >= t[k_open]) & (t < t[k_open] + 0.1)
    assert np.max(force[after]) < 250.0
    assert np.max(force[t > 7.0]) <= run.scenario.force_criterion_n
    assert run.final_phase == "preparation" and run.returned_home
    crit = {c.name: c.ok for c in run.criteria()}
    assert all(crit.values()), crit


def test_no_lateral_motion_relative_to_the_port_until_the_pin_is_out(gains, following):
    """While returning with the pins in their bores (past the chamfers) the connector moves with
    the port sideways: the relative motion within the bores' clearance (the pins cross it when the
    port reverses) and 0.5 mm of their compliance and the mount's, then goes home."""
    run = following
    ret = run.col("phase") == int(Phase.RETURNING)
    pin_in = ret & (run.col("pin_depth_m") > gains.plant.docking.chamfer_depth_m)
    assert pin_in.sum() > 200
    for a in ("y", "z"):
        rel = run.col(f"{a}_m") - run.col(f"port_{a}_m")
        assert np.max(np.abs(rel[pin_in])) < gains.plant.docking.hole_clearance_m + 0.5e-3, a
