"""Every shipped fault scenario (``verify.docking_scenarios``: those with ``expect_safe_stop``) run
as ``simulate-docking --scenario NAME`` runs it -- the docking world, the force plate, seed 0 --
with its verdict: each passes (the safe stop after the fault, the contact force within the
scenario's budget, the reference never stepping and, unlatched, at rest and holding by the
hold's last second, the platform in the proven workspace) -- except ``stuck-valve``, which fails:
a jammed spool keeps its flow whatever the controller commands, and the simulated rig has no
supply isolation valve to stop it (docs/docking.md gives its figures by the jam's instant)."""

from __future__ import annotations

import pytest

from umbilical_design.runtime import Phase
from umbilical_design.sim.docking_job import SAFE_STOP_HOLD_S, run_docking
from umbilical_design.verify.docking_scenarios import SCENARIOS

pytestmark = pytest.mark.slow      # closed-loop runs of the docking world, 6-14 s simulated each

EXPECTED = {
    # name: (the words of the safe stop's reason, latched at the stop)
    "vision-lost": ("vision lost", False),
    "force-spike": ("contact force", False),
    "stuck-valve": ("legs off their references", False),
    "latched-stop": ("contact force", True),
}
"""The verdict each fault scenario must give: all pass."""


def test_every_fault_scenario_has_its_verdict_here():
    assert {n for n, sc in SCENARIOS.items() if sc.expect_safe_stop} == set(EXPECTED)


STUCK_VALVE_FAILS = pytest.mark.xfail(
    strict=True, reason="a jammed spool drives its leg until the safe stop and beyond it: the watchdog "
    "stops it 0.8-2.4 s after the jam and no isolation valve is modelled, so the platform leaves the "
    "proven workspace (and, jammed in the insertion, drives the pins into the port)")


@pytest.mark.parametrize("name", [pytest.param(n, marks=STUCK_VALVE_FAILS) if n == "stuck-valve" else n
                                  for n in sorted(EXPECTED)])
def test_the_fault_scenario_passes(gains, name):
    sc = SCENARIOS[name]
    run = run_docking(gains, sc, seed=0)
    crit = {c.name: c for c in run.criteria()}
    failed = {n: (c.value, c.limit) for n, c in crit.items() if not c.ok}
    assert run.ok, failed
    words, latched = EXPECTED[name]
    stop = run.safe_stop
    assert stop is not None and stop.t_s >= sc.fault_t_s and words in stop.reason, stop
    assert run.final_phase == "safe_stop"
    assert crit["peak_contact_force"].limit == sc.force_criterion_n
    held = run.reference_after_stop
    assert held is not None and held["latched"] is latched and held["pins_in_bores"] is latched
    if latched:
        assert "reference_held" not in crit          # the port carries the connector: the stop follows it
    else:
        assert crit["reference_held"].ok and held["last_s_m"] < 1e-3
        # the stop ends its withdrawal and its deceleration well within the hold
        assert held["travel_m"] < 0.05, held
    assert len(run.data) / run.servo_hz == pytest.approx(stop.t_s + SAFE_STOP_HOLD_S, abs=0.01)
    assert Phase.SAFE_STOP in {tr.target for tr in run.transitions}


def test_a_stuck_valve_is_stopped_by_the_watchdog(gains):
    """The part of the stuck-valve verdict the runtime owns: it detects the jam and stops safely,
    the reference never stepping (the scenario as a whole fails: see the module docstring)."""
    sc = SCENARIOS["stuck-valve"]
    run = run_docking(gains, sc, seed=0)
    crit = {c.name: c for c in run.criteria()}
    stop = run.safe_stop
    assert stop is not None and sc.fault_t_s <= stop.t_s <= sc.fault_t_s + 3.0, stop
    assert "legs off their references" in stop.reason, stop
    assert run.final_phase == "safe_stop"
    assert crit["finite"].ok and crit["reference_rate"].ok
