"""The docking run's figures from a made-up time series: convergence (under 10 mm for 1 s, not a
crossing), the errors after it against the far / near thresholds (a tracking run's criteria),
the peak contact force, the return home."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from umbilical_design.runtime import Phase
from umbilical_design.runtime.phases import Transition
from umbilical_design.sim.docking_result import COLUMNS, DockingRun
from umbilical_design.verify.docking_scenarios import SCENARIOS

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps

HZ = 500.0
LIMITS = SimpleNamespace(tracking_error_far_m=0.010, tracking_error_near_m=0.007, near_distance_m=0.150,
                         contact_force_limit_n=300.0)


def _run(ey, ex=None, phase=None, fx=None, end_home=False, scenario="inserting"):
    n = len(ey)
    data = np.zeros((n, len(COLUMNS)))
    c = {name: i for i, name in enumerate(COLUMNS)}
    data[:, c["t_s"]] = np.arange(n) / HZ
    data[:, c["phase"]] = int(Phase.APPROACH) if phase is None else phase
    data[:, c["port_x_m"]] = 0.3 if ex is None else ex
    data[:, c["port_y_m"]] = ey
    if fx is not None:
        data[:, c["contact_fx_n"]] = fx
    trs = [Transition(0.0, Phase.PREPARATION, Phase.APPROACH, "dock")]
    if end_home:
        trs += [Transition(1.0, Phase.APPROACH, Phase.RETURNING, "undock"),
                Transition(1.5, Phase.RETURNING, Phase.PREPARATION, "home reached")]
    return DockingRun(scenario=SCENARIOS[scenario], columns=COLUMNS, data=data, transitions=tuple(trs),
                      home=np.zeros(6), limits=LIMITS, wall_s=1.0, tick_s=0.1, servo_hz=HZ, frames=(0, 0), seed=0,
                      world="test", reference_step_max_m=4e-4)


def test_a_crossing_is_not_convergence_but_staying_under_for_a_second_is():
    t = np.arange(int(5 * HZ)) / HZ
    ey = np.where(t < 1.0, 0.05 * np.cos(2 * np.pi * 3 * t), 0.004)   # crosses zero six times, then 4 mm
    run = _run(ey)
    assert run.col("t_s")[run.converged_index] == pytest.approx(1.0, abs=1.5 / HZ)
    e = run.tracking_errors()
    assert e["max"]["y"] == pytest.approx(0.004) and e["rms"]["y"] == pytest.approx(0.004)


def test_errors_after_convergence_are_judged_far_and_near():
    t = np.arange(int(4 * HZ)) / HZ
    ey = np.full_like(t, 0.002)
    ey[(t > 2.5) & (t < 2.6)] = 0.008          # 8 mm: within 10 mm far, beyond 7 mm near
    ex = np.where(t < 2.0, 0.3, 0.1)           # near the port from 2 s
    run = _run(ey, ex=ex, scenario="tracking")
    crit = {c.name: c for c in run.criteria()}
    assert crit["tracking_error_y_far"].ok and crit["tracking_error_y_far"].value == pytest.approx(0.002)
    assert not crit["tracking_error_y_near"].ok and crit["tracking_error_y_near"].value == pytest.approx(0.008)


def test_peak_force_home_and_the_json():
    n = int(2 * HZ)
    fx = np.zeros(n)
    fx[300] = 160.0
    phase = np.full(n, int(Phase.APPROACH))
    phase[int(1.5 * HZ):] = int(Phase.PREPARATION)
    run = _run(np.zeros(n), fx=fx, phase=phase, end_home=True)
    doc = run.to_json()
    assert doc["peak_contact_force_n"] == 160.0 and doc["peak_contact_wrench"][0] == 160.0
    assert doc["contact_t_s"] == pytest.approx(300 / HZ)
    assert doc["returned_home"] and doc["final_phase"] == "preparation"
    crit = {c["name"]: c for c in doc["criteria"]}
    assert not crit["peak_contact_force"]["ok"] and crit["peak_contact_force"]["limit"] == 150.0
    assert not crit["latched"]["ok"] and crit["returned_home"]["ok"]


def test_the_tracking_runs_through_the_docking_phase_until_the_pins_touch_the_port():
    """§5.3's thresholds guard the forward motion until the pins meet the port: an excursion in
    the docking phase before the touch counts, one after it (pins past the face) does not."""
    t = np.arange(int(4 * HZ)) / HZ
    phase = np.where(t < 2.0, int(Phase.APPROACH), int(Phase.DOCKING))
    ey = np.full_like(t, 0.002)
    ey[(t > 2.5) & (t < 2.6)] = 0.008           # docking, pins not yet at the port: 8 mm > 7 mm near
    ey[(t > 3.5) & (t < 3.6)] = 0.009           # after the touch at 3 s: the chamfers hold the pins
    run = _run(ey, ex=np.full_like(t, 0.1), phase=phase)
    c = {name: i for i, name in enumerate(COLUMNS)}
    run.data[t >= 3.0, c["pin_depth_m"]] = 0.001
    assert run.col("t_s")[run.tracking_window[1]] == pytest.approx(3.0, abs=1.5 / HZ)
    assert run.threshold_excess()["y"]["near"] == pytest.approx(0.008)
    # a world that gives no depth (NaN): the contact force marks the touch
    again = _run(ey, ex=np.full_like(t, 0.1), phase=phase, fx=np.where(t >= 3.0, 5.0, 0.0))
    again.data[:, c["pin_depth_m"]] = np.nan
    assert again.tracking_errors()["max"]["y"] == pytest.approx(0.008)


def test_the_errors_while_advancing_are_told_from_those_while_the_advance_stood():
    """2 s of approach: forward at 10 mm/s except 1.0-1.5 s, when it stands with a 9 mm error;
    a 6 mm error while moving at 0.5 s. Moving: 6 mm; standing: 0.5 s."""
    t = np.arange(int(2 * HZ)) / HZ
    ey = np.full_like(t, 0.001)
    ey[(t > 0.45) & (t < 0.55)] = 0.006
    ey[(t > 1.1) & (t < 1.4)] = 0.009
    run = _run(ey, ex=np.full_like(t, 0.1))
    c = {name: i for i, name in enumerate(COLUMNS)}
    v = np.where((t >= 1.0) & (t < 1.5), 0.0, 0.01)
    run.data[:, c["ref_x_m"]] = np.concatenate([[0.0], np.cumsum(v[:-1] / HZ)])
    adv = run.advance_errors()
    assert adv["moving_max_m"]["y"] == pytest.approx(0.006) and adv["moving_max_m"]["z"] == pytest.approx(0.0)
    assert adv["standing_s"] == pytest.approx(0.5, abs=1.5 / HZ)
    assert run.to_json()["tracking_while_advancing"] == adv
    assert run.threshold_excess()["y"]["near"] == pytest.approx(0.009)      # the 9 mm still shows


def _docking(entry_lateral_m, *, excursion_m=0.0, enter=True):
    """4 s of a docking run: approach to 2 s (the gate holding 0.5-0.8 s), docking after; each
    pin's tip 2 mm short of the face at 0 s closing at 2 mm/s so it reaches the face at 1.0 s
    (interpolated), its lateral offset ``entry_lateral_m`` at that instant (pin 2 1 mm nearer its
    hole's axis); a y excursion of ``excursion_m`` at 0.3 s; latched from 3 s; home not reached."""
    t = np.arange(int(4 * HZ)) / HZ
    run = _run(np.where((t > 0.3) & (t < 0.35), excursion_m, 0.001), ex=np.full_like(t, 0.1),
               phase=np.where(t < 2.0, int(Phase.APPROACH), int(Phase.DOCKING)))
    c = {name: i for i, name in enumerate(COLUMNS)}
    depth = (-0.002 + 0.002 * t) if enter else np.full_like(t, -0.002)
    for pin, less in ((1, 0.0), (2, 0.001)):
        run.data[:, c[f"pin{pin}_depth_m"]] = depth
        run.data[:, c[f"pin{pin}_lateral_m"]] = entry_lateral_m - less + 0.001 * (t - 1.0)   # drifting 1 mm/s
    run.data[:, c["advance_held"]] = ((t >= 0.5) & (t < 0.8)).astype(float)
    run.data[:, c["latched"]] = (t >= 3.0).astype(float)
    import dataclasses
    return dataclasses.replace(run, capture_width_m=0.0085)


def test_the_pins_are_judged_at_chamfer_entry_against_the_capture_width():
    ok = _docking(0.003, excursion_m=0.009)        # a 9 mm excursion before the entry: not a criterion
    crit = {c.name: c for c in ok.criteria()}
    assert crit["pins_captured"].ok and crit["pins_captured"].value == pytest.approx(0.003, abs=1e-12)
    assert crit["pins_captured"].limit == 0.0085
    assert not any(n.startswith("tracking_error") or n == "converged" for n in crit)
    cap = ok.capture
    assert cap["entry_t_s"] == [pytest.approx(1.0, abs=1e-9)] * 2
    assert cap["entry_lateral_m"] == [pytest.approx(0.003, abs=1e-12), pytest.approx(0.002, abs=1e-12)]
    assert ok.gate_hold_s == pytest.approx(0.3, abs=1.5 / HZ) and ok.time_to_dock_s == pytest.approx(3.0)
    doc = ok.to_json()
    assert doc["gate_hold_s"] == ok.gate_hold_s and doc["time_to_dock_s"] == ok.time_to_dock_s
    assert doc["capture"]["lateral_m"] == pytest.approx(0.003) and doc["capture"]["capture_width_m"] == 0.0085
    line = next(x for x in ok.summary().splitlines() if x.startswith("the pins reached"))
    assert line == ("the pins reached the chamfers at 1.00 / 1.00 s, 3.00 / 2.00 mm off their holes' axes "
                    "(capture 8.50 mm); time to dock 3.00 s; the §5.3 gate held the advance 0.30 s")
    wide = {c.name: c for c in _docking(0.009).criteria()}["pins_captured"]
    assert not wide.ok and wide.value == pytest.approx(0.009, abs=1e-12)
    assert "FAIL  pins' lateral error at chamfer entry  9.00 mm  ≤ 8.50 mm  margin −0.500 mm" == wide.line()
    never = {c.name: c for c in _docking(0.003, enter=False).criteria()}["pins_captured"]
    assert not never.ok and never.value is None
