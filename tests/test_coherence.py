"""Gain files stay coherent and bad physics is a failure."""

from __future__ import annotations

import json
import shutil

from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.gainfile.update import dependents
from umbilical_design.verify import check_files

from tests.conftest import REPO


def run(*args):
    return CliRunner().invoke(main, list(args))


def test_dependents_are_transitive():
    assert dependents("hydraulic") == ["impedance", "adaptive", "following", "docking", "certificate"]
    assert dependents("impedance") == ["adaptive", "following", "docking", "certificate"]
    assert dependents("adaptive") == ["docking", "certificate"] and dependents("limits") == ["docking", "certificate"]
    # the two proofs do not depend on each other
    assert dependents("docking") == [] and dependents("certificate") == []


def test_step_by_step_route_ends_in_a_file_that_passes(tmp_path):
    g = str(tmp_path / "g.toml")
    r = run("place-poles", "--gains", g)
    assert r.exit_code == 0 and "wrote [limits], [rates], [runtime]" in r.output
    assert run("impedance-check", "--gains", g, "--suggest", "--write").exit_code == 0
    r = run("simulate-adaptive", "--gains", g, "--write", "--quiet")
    assert r.exit_code == 0, r.output
    report = check_files([g], require_docking=False)      # (the docking proof is the route's next step)
    assert report.exit_code == 0, report.summary()
    failed = {c.name for c in check_files([g]).files[0].checks if not c.ok}
    assert failed == {"docking.proven"}                   # the default gate: not proven until it is


def test_replacing_a_section_removes_what_was_proven_against_it(tmp_path):
    g = tmp_path / "g.toml"
    shutil.copy(REPO / "examples" / "gains.toml", g)
    r = run("place-poles", "--gains", str(g), "--omega-nc-ratio", "0.9")
    assert r.exit_code == 0, r.output
    assert "removed [impedance], [adaptive]" in r.output and "impedance-check --gains" in r.output
    gf = load_gainfile(g)
    assert gf.impedance is None and gf.adaptive is None and gf.hydraulic is not None
    report = check_files([str(g)])
    failed = {c.name for c in report.files[0].checks if not c.ok}
    assert failed == {"sections.complete", "docking.proven"}      # not 14 "edited by hand" failures


def test_rewriting_an_identical_section_keeps_the_others(tmp_path):
    g = tmp_path / "g.toml"
    shutil.copy(REPO / "examples" / "gains.toml", g)
    r = run("place-poles", "--gains", str(g))
    assert r.exit_code == 0 and "removed" not in r.output
    assert check_files([str(g)]).exit_code == 0


def test_impedance_check_does_not_ignore_a_missing_gain_file(tmp_path):
    r = run("impedance-check", "--gains", str(tmp_path / "missing.toml"))
    assert r.exit_code == 2 and "does not exist" in r.output
    r = run("simulate-adaptive", "--gains", str(tmp_path / "missing.toml"), "--quiet")
    assert r.exit_code == 2 and "does not exist" in r.output


def test_huge_gamma_is_a_failure_with_the_numbers():
    r = run("simulate-adaptive", "--gamma1", "1e12", "--quiet")
    assert r.exit_code == 1, r.output
    assert "non-finite state from t = " in r.output and "Traceback" not in r.output
    doc = json.loads(run("simulate-adaptive", "--gamma1", "1e12", "--quiet", "--json").stdout)
    assert doc["failures"] and doc["failures"][0].startswith("non-finite")


def test_moving_port_that_loses_contact_is_a_failure():
    r = run("simulate-adaptive", "--scenario", "moving-port", "--port-speed-m-s", "0.1", "--quiet")
    assert r.exit_code == 1, r.output
    assert "FAIL adaptive: contact lost at t = " in r.output


def test_default_moving_port_keeps_contact_and_reports_the_baseline():
    r = run("simulate-adaptive", "--scenario", "moving-port", "--quiet")
    assert r.exit_code == 0, r.output
    assert "note baseline" in r.output and "contact lost" in r.output   # the non-adaptive law separates


def test_force_over_the_limit_is_a_failure():
    """f_r = 290 N on a 1e5 N/m port: the adaptive force peaks at 329 N against the 300 N limit."""
    r = run("simulate-adaptive", "--fr", "290", "--ke", "1e5", "--quiet")
    assert r.exit_code == 1, r.output
    assert "exceeds the force limit 300 N" in r.output


def test_desired_force_options_are_checked_against_the_limit():
    for cmd in (["impedance-check", "--fr", "1e9"], ["simulate-adaptive", "--fr", "1e9", "--quiet"],
                ["impedance-check", "--fr", "300"], ["impedance-check", "--fr", "-5"]):
        r = run(*cmd)
        assert r.exit_code == 2, (cmd, r.output)
        assert "limits.contact_force_limit_n = 300 N" in r.output


def test_write_refuses_a_proof_check_gains_cannot_rerun(tmp_path):
    g = str(tmp_path / "g.toml")
    assert run("place-poles", "--gains", g).exit_code == 0
    for extra, why in ((["--scenario", "moving-port"], "static-port"), (["--servo", "ideal"], "--servo hydraulic"),
                       (["--dt", "0.001"], "force-loop period"), (["--force-noise-n", "0"], "sensor noise")):
        r = run("simulate-adaptive", "--gains", g, "--write", "--quiet", *extra)
        assert r.exit_code == 2 and why in r.output, (extra, r.output)
