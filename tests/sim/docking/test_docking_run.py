"""simulate-docking's job end to end, short: the runtime in the loop, the phases it logs, the
result's fields, determinism (one seed, one JSON), and the faults taking it to a safe stop."""

from __future__ import annotations

import json

import numpy as np
import pytest

from umbilical_design.app.cli.support import dumps_json
from umbilical_design.runtime import Controller, Phase
from umbilical_design.sim.docking_job import run_docking
from umbilical_design.verify.docking_scenarios import SCENARIOS, DockingScenario, with_overrides

from tests.sim.docking.conftest import WORLD

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps

FIELDS = {"scenario", "phases", "converged_t_s", "tracking_error_rms_m", "tracking_error_max_m", "contact_t_s",
          "inserted", "latched", "peak_contact_force_n", "peak_contact_wrench", "final_phase", "returned_home",
          "realtime_factor", "criteria", "port_path", "platform_path", "scenario_fitted", "tracking_while_advancing",
          "gate_hold_s", "capture", "time_to_dock_s", "reference_after_stop"}


def _run(gains, scenario: DockingScenario, seed=0, **kw):
    return run_docking(gains, scenario, seed=seed, world=WORLD, controller=Controller(gains, unverified_for_tests=True, force_sensor="contact"),
                       **kw)


@pytest.fixture(scope="module")
def short_insert(gains):
    return _run(gains, with_overrides(SCENARIOS["inserting"], duration_s=1.5))


def test_the_json_has_exactly_the_issues_fields(short_insert):
    doc = json.loads(dumps_json(short_insert.to_json()))
    assert set(doc) == FIELDS
    assert doc["scenario"] == "inserting"
    assert doc["phases"][0]["phase"] == "approach" and doc["phases"][0]["reason"]
    assert set(doc["tracking_error_rms_m"]) == {"y", "z"} == set(doc["tracking_error_max_m"])
    assert len(doc["peak_contact_wrench"]) == 6
    assert all(set(c) == {"name", "ok", "value", "limit"} for c in doc["criteria"])
    assert doc["realtime_factor"] > 0
    assert set(doc["capture"]) == {"entry_t_s", "entry_lateral_m", "lateral_m", "capture_width_m"}
    assert len(doc["capture"]["entry_t_s"]) == 2 and doc["gate_hold_s"] >= 0.0


def test_the_runtime_tracks_the_swaying_port_in_the_approach(short_insert):
    run = short_insert
    assert Phase.APPROACH in {tr.target for tr in run.transitions}
    # the connector moves toward the port: the lateral error at the end is below the start's
    _, ey, ez = run.errors
    a, b = run.tracking_window
    assert np.hypot(ey[b - 1], ez[b - 1]) < 0.5 * np.hypot(ey[a], ez[a])
    # the runtime's port estimate (raw camera + lasers through eqs. 1-10) is within 5 mm of the truth
    est = run.data[a + 50:b, run.columns.index("port_estimate_y_m")]
    true = run.col("port_y_m")[a + 50:b]
    assert np.max(np.abs(est - true)) < 5e-3


def test_the_same_seed_gives_the_same_json_byte_for_byte(gains, short_insert):
    """Every field but realtime_factor (wall-clock time) is the simulation's own."""
    def text(run):
        doc = run.to_json()
        doc["realtime_factor"] = None
        return dumps_json(doc)
    again = _run(gains, with_overrides(SCENARIOS["inserting"], duration_s=1.5))
    assert text(again) == text(short_insert)
    assert again.csv() == short_insert.csv()
    other = _run(gains, with_overrides(SCENARIOS["inserting"], duration_s=1.5), seed=1)
    assert other.csv() != short_insert.csv()


@pytest.mark.parametrize("name, words", [("vision-lost", "vision lost"), ("force-spike", "contact force")])
def test_a_fault_in_the_approach_takes_the_runtime_to_a_safe_stop(gains, name, words):
    sc = with_overrides(SCENARIOS[name], fault_t_s=0.6, duration_s=1.4)
    run = _run(gains, sc)
    stop = run.safe_stop
    assert stop is not None and stop.t_s >= 0.6 and words in stop.reason
    crit = {c.name: c for c in run.criteria()}
    assert crit["safe_stop_reached"].ok and crit["reference_rate"].ok


def test_tracking_requests_no_forward_motion(gains):
    """'track' (§5.2): the approach tracks y and z and never moves forward along x -- where
    'dock' on the same still, centred port moves forward at once."""
    still = {"duration_s": 1.2, "port_start_m": (0.2, 0.0, 0.0), "sway_amplitude_m": (0.0, 0.0, 0.0)}
    track = _run(gains, with_overrides(SCENARIOS["tracking"], **still))
    dock = _run(gains, with_overrides(SCENARIOS["inserting"], **still))
    assert track.transitions[0].target == Phase.APPROACH and "track" in track.transitions[0].reason
    a = track.tracking_window[0]
    x = track.col("ref_x_m")
    assert np.max(np.abs(x[a:] - x[a])) < 1e-4
    xd = dock.col("ref_x_m")
    assert xd[-1] - xd[dock.tracking_window[0]] > 5e-3


def test_the_docking_world_runs_under_the_runtime(gains):
    """A few ticks on the full plant (``sim.world.DockingWorld``): the harness drives it through
    the same interface."""
    from umbilical_design.sim.sensors import SensorSettings

    quiet = SensorSettings.for_plant(gains.plant, force_noise_n=0.0)
    run = run_docking(gains, with_overrides(SCENARIOS["inserting"], duration_s=0.06), world="world", sensors=quiet,
                      controller=Controller(gains, unverified_for_tests=True, force_sensor="contact"))
    assert len(run.data) == 30 and np.all(np.isfinite(run.data[:, :11]))
    assert run.transitions[0].target == Phase.APPROACH
    assert set(run.to_json()) == FIELDS
