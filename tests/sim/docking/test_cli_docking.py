"""`umbilical-design simulate-docking`: exit codes, one-line errors, --json, --out."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main

from tests.sim.docking.conftest import WORLD
from tests.sim.docking.test_docking_run import FIELDS

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps


def _invoke(args):
    runner = CliRunner()
    return runner.invoke(main, ["simulate-docking", *args], catch_exceptions=False, standalone_mode=True)


@pytest.mark.parametrize("args, words", [
    (["--sway-amplitude-mm", "1,2"], "three comma-separated numbers"),
    (["--sway-amplitude-mm", "0,130,0"], "within [0, 120]"),
    (["--sway-speed-mm-s", "0,nan,0"], "--sway-speed-mm-s"),
    (["--port-start-mm", "a,b,c"], "--port-start-mm"),
    (["--duration", "-1"], "--duration"),
    (["--vision-noise-px", "inf"], "--vision-noise-px"),
    (["--scenario", "docking"], "--scenario"),
    (["--gains", "/nonexistent/gains.toml"], "gains.toml"),
])
def test_bad_input_is_one_line_and_exit_2(args, words, tmp_path):
    res = _invoke([*args, "--out", str(tmp_path / "out")])
    assert res.exit_code == 2, res.output
    err = res.stderr if hasattr(res, "stderr") else res.output
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and words in lines[0], err
    assert not (tmp_path / "out").exists()


def test_a_run_that_fails_a_criterion_exits_1_with_its_json_and_files(gains_path, tmp_path):
    """§5.2's 100 / 80 mm/s port cut to 0.6 s: not converged, not home (the port-speed limit,
    [runtime] port_speed_max_m_s, admits its 128 mm/s: no safe stop for it), exit 1."""
    out = tmp_path / "out"
    res = _invoke(["--gains", str(gains_path), "--scenario", "tracking", "--duration", "0.6", "--world", WORLD,
                   "--json", "--out", str(out), "--quiet"])
    assert res.exit_code == 1
    doc = json.loads(res.stdout)
    assert set(doc) == FIELDS and doc["scenario"] == "tracking"
    failed = {c["name"] for c in doc["criteria"] if not c["ok"]}
    assert "returned_home" in failed and "no_safe_stop" not in failed
    for name in ("docking_tracking_position.png", "docking_tracking_error.png", "docking_tracking_force.png",
                 "docking_tracking.csv", "docking_tracking.json"):
        assert (out / name).stat().st_size > 0
    assert json.loads((out / "docking_tracking.json").read_text()) == doc
    header = (out / "docking_tracking.csv").read_text().splitlines()[0]
    assert header.startswith("t_s,phase,x_m")


def test_a_fault_scenario_handled_safely_exits_0_and_one_missed_exits_1(gains_path):
    # fitted to the proven workspace: the §5.3 port path leaves it, and the platform tracking the
    # port there within the 0.8 s (z -112 mm) would fail platform_within_workspace
    args = ["--gains", str(gains_path), "--scenario", "force-spike", "--duration", "0.8", "--world", WORLD, "--quiet",
            "--fit-workspace"]
    res = _invoke([*args, "--fault-at-s", "0.4"])
    assert res.exit_code == 0, res.output
    assert "ok    safe stop reached: safe stop: contact force" in res.stdout
    res = _invoke([*args, "--fault-at-s", "5"])            # after the run's end: no safe stop
    assert res.exit_code == 1 and "safe_stop_reached" in res.stderr
