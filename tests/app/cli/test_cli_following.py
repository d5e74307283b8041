"""`impedance-check` with the following verdicts: the JSON keys per axis, the defaults from the
plant's [following] (§5.3), --suggest designing for contact and following together (or naming
the two bounds that contradict), the previous design failing where it fails, bad input."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main

from tests.conftest import REPO

DECOUPLED = str(REPO / "examples" / "plant.toml")


def run(*args):
    return CliRunner().invoke(main, list(args))


def test_json_has_the_following_figures_per_axis_and_the_port_motion():
    r = run("impedance-check", "--plant", DECOUPLED, "--json", "--suggest")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    for name, axis in doc["axes"].items():
        assert {"following_lag_m", "following_force_n", "following_ok", "criteria"} <= set(axis)
        assert axis["following_ok"] and axis["following_lag_m"] >= 0 and axis["following_force_n"] >= 0
    assert doc["following"]["port_speed"][:3] == [0.01, 0.05, 0.04]        # §5.3 via [following]
    assert doc["following"]["feedforward"] is True
    assert doc["axes"]["y"]["criteria"] == ["contact", "following lag", "force budget"]
    assert doc["axes"]["roll"]["criteria"] == ["contact"]
    # designed for both: y lags less than §5.3's 7 mm, every contact verdict holds
    assert doc["axes"]["y"]["following_lag_m"] <= 0.007 and all(a["ok"] for a in doc["axes"].values())


def test_the_previous_design_fails_where_it_fails():
    """b_d = 2540 on every axis and the earlier runtime (no X_d'): x loses contact while
    the port recedes at 10 mm/s, y and z lag by b_d v / k_d (63.5 mm at 50 mm/s, plus the vision's
    age) -- and the damper force b_d v = 127 N nearly spends Fig. 20c's 150 N."""
    r = run("impedance-check", "--json", "--bd", "2540,2540,2540,254,254,254", "--kd", "2000,2000,2000,200,200,200",
                "--no-feedforward", "--servo", "ideal")
    assert r.exit_code == 1
    doc = json.loads(r.stdout)
    assert not doc["axes"]["x"]["following_ok"] and doc["axes"]["x"]["following_contact_min_force_n"] < 0
    y = doc["axes"]["y"]
    assert not y["following_ok"] and y["following_lag_m"] > 2540 * 0.05 / 2000
    assert 127.0 < y["following_force_n"] < 150.0
    assert any("contact not kept while the port recedes" in f for f in doc["failures"])


def test_suggest_names_the_two_bounds_that_contradict():
    r = run("impedance-check", "--plant", DECOUPLED, "--suggest", "--port-accel-mm-s2", "1,400,16")
    assert r.exit_code == 1
    line = next(x for x in r.output.splitlines() if "contradict by" in x)
    assert line.startswith("FAIL  y: contact stability") and "following lag needs b_d <=" in line


def test_latched_judges_the_force_only():
    """§5.2's tracking speeds while latched: the lag is no criterion, the force is, against 300 N."""
    r = run("impedance-check", "--plant", DECOUPLED, "--suggest", "--latched", "--port-speed-mm-s", "0,100,80",
            "--port-accel-mm-s2", "0,100,64", "--json")
    doc = json.loads(r.stdout)
    assert doc["following"]["force_budget_n"] == 300.0 and doc["following"]["latched"] is True
    assert r.exit_code == 0, r.output


@pytest.mark.parametrize("args,text", [
    (["--port-speed-mm-s", "1,2"], "--port-speed-mm-s"), (["--port-accel-mm-s2", "-1"], "--port-accel-mm-s2"),
    (["--port-speed-mm-s", "nan"], "--port-speed-mm-s"), (["--force-budget-n", "0"], "--force-budget-n"),
    (["--write", "--gains", "g.toml", "--no-feedforward"], "--no-feedforward"),
])
def test_bad_following_options_exit_2_in_one_line(args, text, tmp_path):
    r = run("impedance-check", *args)
    assert r.exit_code == 2, r.output
    assert text in r.output and "Traceback" not in r.output and len(r.output.strip().splitlines()) == 1
