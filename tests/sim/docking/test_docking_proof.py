"""The docking proof: `design` runs simulate-docking's inserting as its last
proving step, the gain file binds the result to its inputs ([docking]), check-gains checks the
binding and `--full` re-runs it; the step-by-step route's `simulate-docking --write`; the run
ending once home; one seed, one JSON byte for byte.

The mechanism is tested apart from the verdict on the shipped design: ``docked`` is proven on
``gentle_scenario`` (the proof's scenario replaced for the test by ``proof_scenario``), on the
shipped rig without LVDT noise; a failing proof is a short variant that cannot get home."""

from __future__ import annotations

import copy
import json
import tomllib

import numpy as np
import pytest
import tomli_w
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.gainfile.file import load_gainfile, parse_gainfile_bytes
from umbilical_design.verify import check_bytes

from tests.conftest import gentle_scenario

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def _failed(report) -> set[str]:
    return {c.name for c in report.checks if not c.ok}


def _bytes(doc) -> bytes:
    return tomli_w.dumps(doc).encode()


# -- the binding --------------------------------------------------------------------------------
def test_a_docked_file_is_bound_and_says_it_was_not_re_run(docked, proof_scenario):
    path, doc, plant = docked
    d = doc["docking"]
    assert d["scenario"] == "inserting" and d["world"] == "world" and d["force_sensor"] == "plate" and d["seed"] == 0
    assert d["returned_home"] and d["final_phase"] == "preparation" and "returned_home" in d["criteria"]
    r = run("check-gains", "--plant", plant, path)
    assert r.exit_code == 0, r.output
    assert f"{path}: docking: bound, not re-run (use --full)" in r.output
    out = json.loads(run("check-gains", "--json", path).output)
    assert out["files"][0]["docking"] == {"present": True, "re_run": False, "status": "bound, not re-run (use --full)"}
    names = {c["name"] for c in out["files"][0]["checks"]}
    assert {"docking.proven", "docking.inputs", "docking.seal", "docking.criteria", "docking.scenario",
            "docking.sensors"} <= names and "docking.rerun" not in names


def test_full_re_runs_the_proof_and_reproduces_it_exactly(docked, proof_scenario):
    path, _, _ = docked
    out = json.loads(run("check-gains", "--full", "--json", path).output)
    f = out["files"][0]
    assert f["ok"] and f["docking"]["re_run"] is True
    rerun = next(c for c in f["checks"] if c["name"] == "docking.rerun")
    assert rerun["ok"] and "reproduces the stored result exactly" in rerun["message"]


@pytest.mark.parametrize("field, value", [("peak_contact_force_n", 1.0), ("tracking_error_max_m", [0.001, 0.001]),
                                          ("returned_home", False), ("phases", "approach@0.020000"), ("seed", 3)])
def test_a_figure_edited_by_hand_breaks_the_seal(docked, field, value):
    doc = copy.deepcopy(docked[1])
    doc["docking"][field] = value
    failed = _failed(check_bytes(_bytes(doc), "edited.toml", coupled=False))
    assert "docking.seal" in failed


def test_a_stored_capture_beyond_the_chamfers_fails_the_criteria_even_resealed(docked, proof_scenario):
    """A [docking] section whose pins entered the chamfers 9 mm off (the capture 8.5 mm), sealed
    again: the seal holds, docking.criteria does not; so does one whose capture width is not the
    plant's clearance + chamfer."""
    from umbilical_design.gainfile.docking import DockingSection

    for field, value, says in (("capture_error_m", 0.009, "over the capture width"),
                               ("capture_width_m", 0.0100, "is not the [plant.docking] copy's")):
        doc = copy.deepcopy(docked[1])
        doc["docking"][field] = value
        doc["docking"]["criteria"] += ", pins_captured"      # (docked is a track run: it never docks)
        doc["docking"]["result_sha256"] = DockingSection(**{**doc["docking"], "result_sha256": "0" * 64}).seal()
        report = check_bytes(_bytes(doc), "forged.toml", coupled=False)
        assert _failed(report) == {"docking.criteria"}
        assert says in next(c for c in report.checks if c.name == "docking.criteria").message


def test_a_stale_result_fails_the_binding(docked, proof_scenario):
    """A change of any input since the run: here the rig's name (which no other check holds)
    and the impedance (which others do): the docking result no longer binds."""
    doc = copy.deepcopy(docked[1])
    doc["plant"]["rig"] = "another rig"
    assert _failed(check_bytes(_bytes(doc), "renamed.toml", coupled=False)) == {"docking.inputs"}
    doc = copy.deepcopy(docked[1])
    doc["limits"]["tracking_error_far_m"] *= 1.001
    assert "docking.inputs" in _failed(check_bytes(_bytes(doc), "stale.toml", coupled=False))


def test_a_section_copied_from_another_file_is_stale(docked, designed):
    doc = copy.deepcopy(designed[1])
    doc["docking"] = docked[1]["docking"]
    doc["provenance"]["docking"] = docked[1]["provenance"]["docking"]
    assert "docking.inputs" in _failed(check_bytes(_bytes(doc), "copied.toml", coupled=False))


def test_a_changed_scenario_or_sensors_make_the_result_stale(docked, monkeypatch):
    """The binding of the scenario and the sensors is the gate's and the runtime's (verify.docking)."""
    from umbilical_design.core.errors import GainFileError
    from umbilical_design.runtime import Controller
    from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides

    monkeypatch.setitem(SCENARIOS, "inserting", with_overrides(gentle_scenario(), undock_t_s=4.5))
    assert _failed(check_bytes(docked[0].read_bytes(), "g.toml", coupled=False)) == {"docking.scenario"}
    monkeypatch.setitem(SCENARIOS, "inserting", gentle_scenario())
    doc = copy.deepcopy(docked[1])
    doc["plant"]["sensors"]["lvdt_bias_m"] += 1e-6                  # the plant declares other sensors now
    doc = rebound(doc)
    assert _failed(check_bytes(_bytes(doc), "g.toml", coupled=False)) == {"docking.sensors"}
    with pytest.raises(GainFileError, match="docking.sensors"):
        gf = parse_gainfile_bytes(_bytes(doc))
        Controller(gf, plant=gf.plant)


def rebound(doc):
    """``doc`` with its [docking] digests recomputed and re-sealed (the package's own functions)."""
    import dataclasses

    from umbilical_design.gainfile.file import input_digests

    gf = parse_gainfile_bytes(_bytes(doc))
    digests = input_digests(gf)
    doc["docking"].update(digests, result_sha256=dataclasses.replace(gf.docking, **digests).seal())
    return doc


def test_the_runtime_refuses_a_forged_result_and_an_unproven_file_unless_asked(docked, designed, proof_scenario):
    from umbilical_design.core.errors import GainFileError
    from umbilical_design.runtime import Controller

    gf = load_gainfile(designed[0])
    with pytest.raises(GainFileError, match="docking.proven") as exc:
        Controller(gf, plant=gf.plant)        # no [docking]: not proven
    assert "not proven: no [docking] section" in str(exc.value) and "simulate-docking --gains FILE --write" in str(exc.value)
    Controller(gf, plant=gf.plant, allow_unproven=True)     # the docking simulation's way in
    doc = copy.deepcopy(docked[1])
    doc["docking"]["peak_contact_force_n"] = 0.5
    with pytest.raises(GainFileError, match="docking.seal"):
        forged = parse_gainfile_bytes(_bytes(doc))
        Controller(forged, plant=forged.plant)


def test_a_file_without_docking_fails_check_gains_naming_the_step(designed):
    path, _ = designed
    for args in ([], ["--full"]):
        r = run("check-gains", *args, path)
        assert r.exit_code == 1
        assert "FAIL  docking.proven  docking proof present: not proven: no [docking] section" in r.output
        assert "simulate-docking --gains FILE --write" in r.output
        assert f"{path}: docking: not proven: no [docking] section" in r.output
    r = run("check-gains", "--allow-unproven", path)  # accepted, and said
    assert r.exit_code == 0 and f"{path}: docking: NOT proven: no [docking] section; accepted with --allow-unproven" in r.output
    assert run("check-gains", "--allow-unproven", "--full", path).exit_code == 1     # --full requires the proof
    r = run("check-gains", "--no-coupled", path)     # the per-leg criteria only
    assert r.exit_code == 0 and "docking: not required (--no-coupled" in r.output
    assert "# [docking]: NOT proven" in path.read_text()


# -- the step-by-step route ---------------------------------------------------------------------
def test_step_by_step_route_ends_with_simulate_docking_write(docked, proof_scenario, tmp_path):
    plant = docked[2]
    g = tmp_path / "g.toml"
    assert run("place-poles", "--plant", plant, "--gains", g).exit_code == 0
    assert run("impedance-check", "--plant", plant, "--gains", g, "--suggest", "--write").exit_code == 0
    assert run("simulate-adaptive", "--plant", plant, "--gains", g, "--write", "--quiet").exit_code == 0
    assert run("check-gains", "--plant", plant, "--full", g).exit_code == 1          # not docked yet
    r = run("simulate-docking", "--plant", plant, "--gains", g, "--write", "--quiet")
    assert r.exit_code == 0, r.output
    assert f"wrote [docking] to {g}" in r.output
    r = run("check-gains", "--plant", plant, "--full", g)
    assert r.exit_code == 0 and "reproduces the stored result exactly" in r.output, r.output
    # the same sections and plant as `design` wrote: the same proof, figure for figure
    assert load_gainfile(g).docking.unsealed() | {"sections_sha256": ""} == \
        load_gainfile(docked[0]).docking.unsealed() | {"sections_sha256": ""}
    # replacing a section it was proven with removes it, naming the step to rerun
    r = run("place-poles", "--plant", plant, "--gains", g, "--omega-nc-ratio", "0.9")
    assert r.exit_code == 0, r.output
    assert "removed [impedance], [adaptive], [following], [docking]" in r.output
    assert f"simulate-docking --gains {g} --write" in r.output
    assert load_gainfile(g).docking is None


@pytest.mark.parametrize("extra", [["--duration", "5"], ["--scenario", "tracking"], ["--force-sensor", "contact"],
                                   ["--world", "reference"], ["--vision-noise-px", "0"]])
def test_write_binds_only_the_shipped_proof(extra, docked, tmp_path):
    r = run("simulate-docking", "--gains", docked[0], "--write", "--quiet", *extra)
    assert r.exit_code == 2 and "--write: the docking proof is --scenario inserting as shipped" in r.output
    r = run("simulate-docking", "--write", "--quiet")
    assert r.exit_code == 2 and "--gains FILE" in r.output


def test_write_writes_nothing_when_the_run_fails(designed, monkeypatch, tmp_path):
    from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides

    monkeypatch.setitem(SCENARIOS, "inserting", with_overrides(gentle_scenario(), duration_s=1.0))
    g = tmp_path / "g.toml"
    g.write_bytes(designed[0].read_bytes())
    r = run("simulate-docking", "--gains", g, "--write", "--quiet")
    assert r.exit_code == 1 and f"nothing written to {g}" in r.output
    assert g.read_bytes() == designed[0].read_bytes()


# -- design -------------------------------------------------------------------------------------
def test_design_prove_docking_binds_it(docked, proof_scenario, tmp_path):
    r = run("design", "--plant", docked[2], "--out", tmp_path, "--quiet", "--prove-docking")
    assert r.exit_code == 0, r.output
    assert "docking    inserting (section 5.3, seed 0, plate sensor)" in r.output and "bound into [docking]" in r.output
    gf = load_gainfile(tmp_path / "gains.toml")
    assert gf.docking is not None and gf.docking.unsealed() == load_gainfile(docked[0]).docking.unsealed()
    doc = json.loads((tmp_path / "design.json").read_text())
    assert doc["simulate_docking"]["scenario"] == "inserting" and all(c["ok"] for c in doc["simulate_docking"]["criteria"])
    for name in ("docking_inserting.csv", "docking_inserting_position.png", "docking_inserting_error.png",
                 "docking_inserting_force.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    assert "# [docking]: NOT proven" not in (tmp_path / "gains.toml").read_text()


def test_design_fails_plainly_when_the_docking_fails_and_writes_nothing(docked, monkeypatch, tmp_path):
    from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides

    monkeypatch.setitem(SCENARIOS, "inserting", with_overrides(gentle_scenario(), duration_s=3.0))  # never home
    existing = tmp_path / "g.toml"
    existing.write_bytes(docked[0].read_bytes())
    r = run("design", "--plant", docked[2], "--out", tmp_path / "out", "--gains", existing, "--quiet",
            "--prove-docking")
    assert r.exit_code == 1
    line = r.output.strip().splitlines()[-1]
    assert "step 5 (simulate-docking --scenario inserting) failed: returned_home (approach against" in line
    assert "no gain file written" in line
    assert existing.read_bytes() == docked[0].read_bytes()
    assert not (tmp_path / "out" / "gains.toml").exists() and not list((tmp_path / "out").glob("*.png"))


def test_design_without_the_proof_says_so_in_the_output_and_the_file(tmp_path):
    r = run("design", "--out", tmp_path, "--no-prove-docking", "--json")
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["simulate_docking"] == {"skipped": "not run (design --no-prove-docking)",
                                                        "docking_proven": False}
    r = run("design", "--out", tmp_path, "--no-prove-docking")
    assert r.exit_code == 0 and "docking    NOT proven (not run: --no-prove-docking)" in r.output
    assert "FAILS the default gate (check-gains exits 1" in r.output
    assert run("check-gains", tmp_path / "gains.toml").exit_code == 1          # as it says
    text = (tmp_path / "gains.toml").read_text()
    assert "# [docking]: NOT proven" in text and "[docking]\n" not in text
    assert "docking" not in tomllib.loads(text)


def test_design_proves_the_shipped_rig_docking_by_default(tmp_path):
    """The shipped design docks (step 6 of design): the proof runs
    without being asked for, passes every criterion, and the file carries it."""
    r = run("design", "--out", tmp_path, "--quiet")
    assert r.exit_code == 0, r.output
    assert "docking    inserting (section 5.3, seed 0, plate sensor)" in r.output and "bound into [docking]" in r.output
    gf = load_gainfile(tmp_path / "gains.toml")
    assert gf.docking is not None and gf.docking.latched and gf.docking.peak_contact_force_n <= 150.0
    assert "pins_captured" in gf.docking.criteria and gf.docking.capture_error_m <= gf.docking.capture_width_m == 0.0085
    assert "# [docking]: NOT proven" not in (tmp_path / "gains.toml").read_text()


# -- the run: its end, its determinism ----------------------------------------------------------
def test_the_run_ends_once_home_after_the_undock(docked):
    from umbilical_design.sim.docking_job import HOME_HOLD_S, run_docking

    gf = load_gainfile(docked[0])
    sc = gentle_scenario()
    short = run_docking(gf, sc)
    whole = run_docking(gf, sc, end_at_home=False)
    home_t = short.phase_times["preparation"]
    assert len(short.data) == round((home_t + HOME_HOLD_S) * 500) + 1 < len(whole.data) == round(sc.duration_s * 500)
    assert short.ok and whole.ok and short.returned_home and whole.returned_home
    assert np.array_equal(short.data, whole.data[:len(short.data)], equal_nan=True)   # the same run, cut short
    assert "home after the undock, the scenario has nothing left to do" in short.summary()


def test_one_seed_gives_one_json_byte_for_byte(gains_path):
    args = ["simulate-docking", "--gains", str(gains_path), "--scenario", "tracking", "--duration", "3",
            "--seed", "7", "--json", "--quiet", "--no-timing"]
    a, b = (CliRunner().invoke(main, args) for _ in range(2))
    assert a.exit_code in (0, 1) and a.stdout_bytes == b.stdout_bytes
    assert json.loads(a.stdout)["realtime_factor"] is None
    timed = json.loads(CliRunner().invoke(main, args[:-1]).stdout)
    untimed = json.loads(a.stdout)
    assert timed["realtime_factor"] > 0 and {**timed, "realtime_factor": None} == untimed
    other = CliRunner().invoke(main, [*args[:8], "8", *args[9:]])
    assert other.stdout_bytes != a.stdout_bytes              # the seed does reach the sensors
    # another process, another string-hash seed: the same bytes
    import os
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-m", "umbilical_design.app.cli", *args], capture_output=True,
                       env=dict(os.environ, PYTHONHASHSEED="123"))
    assert p.returncode == a.exit_code and p.stdout == a.stdout_bytes


def test_write_refuses_another_plant_before_running(docked, tmp_path):
    r = run("simulate-docking", "--plant", tmp_path / "none.toml", "--gains", docked[0], "--write", "--quiet")
    assert r.exit_code == 2
    other = tmp_path / "rig.toml"
    from umbilical_design.plant.file import shipped_plant_bytes

    other.write_bytes(shipped_plant_bytes())
    r = run("simulate-docking", "--plant", other, "--gains", docked[0], "--write", "--quiet")
    assert r.exit_code == 2 and "--write: " in r.output and "differs from the plant" in r.output


def test_the_proof_runs_the_scenario_fitted_to_its_plant_and_binds_the_fitted_digest(docked, monkeypatch):
    """A proof scenario whose port stands outside the rig's box (z 120 mm, the box +-100 mm):
    the proof runs it fitted (z 90 mm, the 10 mm margin), the section's digest is the fitted
    scenario's, and check-gains' scenario check recomputes that same fit."""
    from umbilical_design.gainfile.file import build_gainfile
    from umbilical_design.plant.file import load_plant
    from umbilical_design.sim.docking_proof import docking_checks, proof_scenario, prove_docking, scenario_sha256
    from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides

    path, _, plant_path = docked
    gf = load_gainfile(path)
    outside = with_overrides(gentle_scenario(), port_start_m=(0.2, 0.0, 0.12))
    monkeypatch.setitem(SCENARIOS, "inserting", outside)
    fit = proof_scenario(gf.plant)
    assert fit.fitted.port_start_m == pytest.approx((0.2, 0.0, 0.09)) and fit.changes
    proof = prove_docking(gf)
    assert proof.ok, proof.failure_text()
    assert proof.run.scenario == fit.fitted and proof.run.scenario_fit == fit
    assert proof.section.scenario_sha256 == scenario_sha256(fit.fitted) != scenario_sha256(outside)
    again = build_gainfile(load_plant(plant_path), {**gf.sections, "docking": proof.section},
                           command="test", tool_version="0.1.0", created_utc="2026-01-01T00:00:00Z")
    checks, status = docking_checks(again, full=True)          # check-gains --full: re-runs the fitted scenario
    assert all(c.ok for c in checks), [c.message for c in checks if not c.ok]
    from umbilical_design.verify import verify_gainfile

    bound = {c.name: c for c in verify_gainfile(again, coupled=False)}       # the gate's and the runtime's binding
    assert bound["docking.scenario"].ok and bound["docking.criteria"].ok, bound["docking.criteria"].message
    assert status["re_run"] and "reproduces the stored result exactly" in status["status"]
