"""The CLI: exit codes, JSON interface, files written, help and version."""

from __future__ import annotations

import json
import math

import pytest
from click.testing import CliRunner

from umbilical_design import __version__
from umbilical_design.app.cli import main
from umbilical_design.gainfile.file import load_gainfile

PLACE_POLES_KEYS = {"omega_h_rad_s", "zeta_h", "k_sh", "omega_nc_rad_s", "gains", "poles",
                    "routh_stable", "bandwidth_rad_s", "overshoot_pct", "rise_time_s",
                    "settling_time_s", "pid"}


def run(*args):
    return CliRunner().invoke(main, list(args))


def test_version_and_help_on_every_command():
    r = run("--version")
    assert r.exit_code == 0 and __version__ in r.output
    assert run("--help").exit_code == 0
    for name in main.commands:
        r = run(name, "--help")
        assert r.exit_code == 0 and "Usage:" in r.output, name


def test_place_poles_json_is_the_stable_interface():
    r = run("place-poles", "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert PLACE_POLES_KEYS <= set(doc)
    assert set(doc["gains"]) == {"k_df", "k_vf", "k_af"}
    assert len(doc["poles"]) == 3 and all(len(p) == 2 for p in doc["poles"])
    assert {"kp", "ki", "kd", "bandwidth_rad_s", "overshoot_pct", "rise_time_s", "settling_time_s"} <= set(doc["pid"])
    assert doc["routh_stable"] is True and doc["feasible"] is True
    assert doc["bandwidth_rad_s"] == pytest.approx(doc["omega_nc_rad_s"], rel=0.005)


def test_omega_options_convert():
    a = json.loads(run("place-poles", "--json", "--omega-nc-hz", "15").output)   # within the rig's reach
    assert a["omega_nc_rad_s"] == pytest.approx(2 * math.pi * 15)
    assert a["omega_nc_rad_s"] < a["omega_nc_max_rad_s"]
    b = json.loads(run("place-poles", "--json", "--omega-nc-ratio", "0.9").output)
    assert b["omega_nc_rad_s"] == pytest.approx(0.9 * b["omega_h_rad_s"])
    c = json.loads(run("place-poles", "--json", "--cylinder", "asymmetric").output)
    assert c["cylinder_model"] == "asymmetric" and c["omega_h_rad_s"] < a["omega_h_rad_s"]
    d = json.loads(run("place-poles", "--json", "--no-compensation").output)
    assert d["compensated"] is False and d["zeta_h"] > b["zeta_h"]


@pytest.mark.parametrize("args", [
    ["--omega-nc-hz", "nan"], ["--omega-nc-hz", "inf"], ["--omega-nc-hz", "-3"],
    ["--omega-nc-hz", "abc"], ["--omega-nc-hz", "40", "--omega-nc-ratio", "1"],
    ["--plant", "/nonexistent/plant.toml"], ["--cylinder", "double"],
])
def test_bad_input_exits_2(args):
    r = run("place-poles", *args)
    assert r.exit_code == 2, r.output
    assert "Traceback" not in r.output


def test_infeasible_request_exits_1_and_writes_nothing(tmp_path):
    g = tmp_path / "gains.toml"
    r = run("place-poles", "--omega-nc-hz", "60", "--gains", str(g), "--out", str(tmp_path / "out"))
    assert r.exit_code == 1
    assert "beyond the input range" in r.output
    assert not g.exists() and not (tmp_path / "out").exists()


def test_writes_gains_and_plots(tmp_path):
    g = tmp_path / "gains.toml"
    out = tmp_path / "out"
    r = run("place-poles", "--gains", str(g), "--out", str(out))
    assert r.exit_code == 0, r.output
    h = load_gainfile(g).hydraulic
    assert h.routh_stable and h.k_df > 0
    for name in ("servo_bode.png", "servo_step.png", "place_poles.json"):
        assert (out / name).stat().st_size > 1000
    assert (out / "servo_bode.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_show_derivation():
    r = run("place-poles", "--show-derivation")
    assert r.exit_code == 0 and "k_df = omega_nc**3/(k_sh*omega_h**2)" in r.output
    r = run("place-poles", "--show-derivation", "--latex")
    assert r.exit_code == 0 and r"\frac{\omega_{nc}^{3}}{k_{sh} \omega_{h}^{2}}" in r.output


def test_flow_compensation_command(tmp_path):
    r = run("flow-compensation", "--frequency-hz", "10", "--json", "--out", str(tmp_path))
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    t = doc["tones"][0]
    assert t["frequency_hz"] == 10 and t["thd_compensated_pct"] < t["thd_uncompensated_pct"]
    assert (tmp_path / "flow_tracking.png").exists() and (tmp_path / "flow_distortion.png").exists()
    assert run("flow-compensation", "--load-pressure-ratio", "0.95").exit_code == 2


def test_usage_errors_are_one_line_naming_the_command():
    r = CliRunner().invoke(main, ["place-poles", "--bogus"])
    assert r.exit_code == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("Error: ") and "--bogus" in lines[0], r.stderr
    r = CliRunner().invoke(main, ["check-gains"])
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1


def test_plant_and_gain_files_swapped_are_named(tmp_path):
    from tests.conftest import REPO

    r = run("place-poles", "--plant", str(REPO / "examples" / "gains.toml"))
    assert r.exit_code == 2 and "is a gain file, not a plant file" in r.output
    r = run("check-gains", str(REPO / "examples" / "plant.toml"))
    assert r.exit_code == 2 and "this is a plant file, not a gain file" in r.output


@pytest.mark.slow
def test_design_steps_are_reported_with_their_end():
    from umbilical_design.app.pipeline import STEPS, run_design
    from umbilical_design.plant.file import load_plant

    events = []
    run_design(load_plant(None), command="t", tool_version="0", on_step=lambda i, n: events.append(("start", i, n)),
               on_done=lambda i, n: events.append(("done", i, n)), prove_docking=False)   # (reported, skipped)
    expected = []
    for i in range(len(STEPS) - 1):          # the last step (writing) is the command's
        expected += [("start", i, STEPS[i]), ("done", i, STEPS[i])]
    assert events == expected


@pytest.mark.slow
def test_design_verifies_its_gain_file_once(tmp_path, monkeypatch):
    """The costliest verification runs once per design, not in run_design and again on the file."""
    import umbilical_design.verify as verify
    from umbilical_design.app.reports import render

    calls = []
    real = verify.verify_gainfile
    monkeypatch.setattr(verify, "verify_gainfile", lambda *a, **k: calls.append(1) or real(*a, **k))
    monkeypatch.setattr(render, "draw", lambda job: b"")      # plots are not the point here
    r = run("design", "--out", str(tmp_path), "--quiet", "--no-prove-docking")   # (the runtime verifies the file
    assert r.exit_code == 0, r.output                                           # it docks once more, by design)
    assert len(calls) == 1
    assert "ok: " in r.output and "[1/5]" not in r.output       # no progress when not a terminal
