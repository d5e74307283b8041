"""``certify``: the validation certificate of a gain file -- its parts, its section in the file,
the binding check-gains verifies, staleness when a section changes, exit codes.

The closed-loop docking runs take tens of seconds a sample; these tests replace the closed-loop
evaluation by a stand-in of the same shape (``fake_closed_loop``: fails when the bulk modulus is
below 0.8 x) so the certificate's own logic is tested in seconds. One test runs the real one.
"""

from __future__ import annotations

import json
import math
import shutil
from dataclasses import replace

import pytest

from .conftest import PROVEN

CHEAP_ONLY = ("contact", "adaptive")


def _fake_run(ctx, truth):
    from umbilical_design.robustness.closed_loop import FIGURES
    from umbilical_design.robustness.criteria import Outcome

    def figures(bad: bool) -> dict:
        out = {f: math.nan for f in FIGURES}
        out.update({"simulated_s": 10.0, "wall_s": 1.0, "cpu_s": 0.5, "criteria_failed": float(bad),
                    "fail.no_safe_stop": float(bad)})
        return out

    bad = truth["bulk_modulus_factor"] < 0.8
    return {"closed_loop.inserting": Outcome(ok=not bad, margin=-float(bad), metrics=figures(bad)),
            "closed_loop.following": Outcome(ok=True, margin=0.0, metrics=figures(False))}


@pytest.fixture()
def fake_closed_loop(monkeypatch):
    """The closed-loop evaluation replaced by :func:`_fake_run`, the cheap set cut to contact and adaptive."""
    from umbilical_design.robustness import closed_loop, context

    monkeypatch.setattr(closed_loop, "CLOSED_LOOP", replace(closed_loop.CLOSED_LOOP, run=_fake_run))
    real = context.select_evaluations
    monkeypatch.setattr(context, "select_evaluations", lambda names=None, **kw: real(CHEAP_ONLY if names is None
                                                                                     else names, **kw))


@pytest.fixture()
def gains(tmp_path):
    p = tmp_path / "gains.toml"
    shutil.copy(PROVEN, p)
    return p


def cli(*args):
    from click.testing import CliRunner

    from umbilical_design.app.cli import main

    return CliRunner().invoke(main, [*map(str, args)])


def certify(gains, *extra):
    return cli("certify", gains, "--jobs", 1, "--quiet", *extra)


def test_a_failing_design_gets_a_failed_certificate_stored_and_exit_1(fake_closed_loop, gains, tmp_path):
    r = certify(gains, "--cheap-samples", 20, "--docking-samples", 10, "--json", "--out", tmp_path / "out")
    assert r.exit_code == 1, (r.stderr, r.exception)
    doc = json.loads(r.stdout)
    assert doc["verdict"] == "fail" and doc["written"]
    cheap, dock = doc["cheap"], doc["docking"]
    assert cheap["samples"] == 20 and dock["samples"] == 10
    # the bound is the one the counts give (closed form with none, Clopper-Pearson with failures)
    from umbilical_design.numerics.failure_bound import failure_bound

    for part in (cheap, dock):
        assert part["bound"] == failure_bound(part["failures"], part["samples"], 0.95)
    assert dock["failures"] > 0 and dock["run_criteria_failures"] == {"inserting.no_safe_stop": dock["failures"]}
    assert dock["real_time_factor"] == pytest.approx(10.0) and dock["cpu_real_time_factor"] == pytest.approx(20.0)
    # one line on stderr with the numbers
    assert len(r.stderr.strip().splitlines()) == 1 and "exceeds the target 5 %" in r.stderr
    from umbilical_design.gainfile.file import load_gainfile

    cert = load_gainfile(gains).certificate
    assert cert is not None and cert.verdict == "fail" and cert.seed == doc["seed"] != 0
    assert cert.docking_failures == dock["failures"] and cert.cheap_samples == 20
    assert cert.seal() == cert.result_sha256
    assert "inserting: no_safe_stop" in cert.docking_run_failures
    assert "# [certificate]: FAILED" in gains.read_text()       # never reads as a pass
    assert (tmp_path / "out" / "certificate.json").exists()
    assert (tmp_path / "out" / "certificate_docking_samples.csv").read_text().count("\n") == 11


def test_a_passing_certificate_exits_0_and_check_gains_reads_the_binding(fake_closed_loop, gains, tmp_path,
                                                                         shipped_dispersions):
    from umbilical_design.robustness.dispersions import dispersions_from_dict

    # a narrow dispersion file the shipped design holds on (bulk modulus 0.95-1.05 x, nothing else)
    doc = {"schema": "umbilical-dispersions/1", "description": "narrow",
           "criteria": {"force_error_max_fraction": 0.1, "settling_time_max_s": 4.0},
           "parameters": {"bulk_modulus_factor": {"distribution": "uniform", "low": 0.95, "high": 1.05}}}
    import tomli_w

    narrow = tmp_path / "narrow.toml"
    narrow.write_text(tomli_w.dumps(doc))
    dispersions_from_dict(doc)
    r = certify(gains, "--dispersions", narrow, "--cheap-samples", 10, "--docking-samples", 5,
                "--epsilon-cheap", 0.5, "--epsilon-docking", 0.5)
    assert r.exit_code == 0, (r.stdout, r.stderr, r.exception)
    assert "PASS  cheap: 0 of 10" in r.stdout and "certificate: PASS" in r.stdout
    # check-gains: bound to the narrow file; against the shipped one a mismatched binding (exit 1)
    ok = cli("check-gains", "--no-coupled", "--json", "--dispersions", narrow, gains)
    checks = {c["name"]: c for c in json.loads(ok.stdout)["files"][0]["checks"]}
    for name in ("certificate.inputs", "certificate.dispersions", "certificate.seal", "certificate.bounds",
                 "certificate.verdict"):
        assert checks[name]["ok"], checks[name]
    assert ok.exit_code == 0, ok.stdout
    bad = cli("check-gains", "--no-coupled", gains)
    assert bad.exit_code == 1
    assert "FAIL  certificate.dispersions  " in bad.stdout and shipped_dispersions.sha256[:12] in bad.stdout


def test_the_binding_catches_an_edit_a_copy_and_a_changed_section(fake_closed_loop, gains, tmp_path):
    import tomllib

    import tomli_w

    r = certify(gains, "--cheap-samples", 6, "--docking-samples", 3)
    assert r.exit_code == 1
    text = gains.read_text()
    # a failed certificate edited to read as a pass: the seal and the bounds say otherwise
    doc = tomllib.loads(text)
    doc["certificate"]["verdict"] = "pass"
    edited = tmp_path / "edited.toml"
    edited.write_text(tomli_w.dumps(doc))
    out = cli("check-gains", "--no-coupled", edited).stdout
    assert "FAIL  certificate.seal  " in out and "FAIL  certificate.bounds  " in out
    # the certificate copied into another design's file: stale (digest prefixes shown)
    doc = tomllib.loads(text)
    doc["impedance"]["stiffness"] = [x * 1.01 for x in doc["impedance"]["stiffness"]]
    moved = tmp_path / "moved.toml"
    moved.write_text(tomli_w.dumps(doc))
    out = cli("check-gains", "--no-coupled", moved).stdout
    assert "FAIL  certificate.inputs  " in out and "stale certificate" in out
    # a design command that changes a section the certificate certified removes it, and says so
    from umbilical_design.gainfile.file import load_gainfile, update_design_section
    from umbilical_design.plant.file import LoadedPlant

    gf = load_gainfile(gains)
    loaded = LoadedPlant(plant=gf.plant, source=gf.plant_source, sha256=gf.plant_sha256)
    res = update_design_section(gains, loaded, "impedance", replace(gf.impedance, stiffness=tuple(
        1.01 * x for x in gf.impedance.stiffness)), command="test", tool_version="0")
    assert "certificate" in res.removed and load_gainfile(gains).certificate is None
    assert any("umbilical-design certify" in m for m in res.messages(gains))


def test_rewriting_the_docking_proof_keeps_the_certificate_and_its_binding(fake_closed_loop, gains):
    from umbilical_design.gainfile.file import load_gainfile, update_design_section
    from umbilical_design.gainfile.file import input_digests
    from umbilical_design.plant.file import LoadedPlant

    before = load_gainfile(gains)
    assert certify(gains, "--cheap-samples", 4, "--docking-samples", 2).exit_code == 1
    gf = load_gainfile(gains)
    # [certificate] is not an input of the docking proof's binding, nor [docking] of the certificate's
    assert input_digests(gf) == input_digests(before) and gf.docking == before.docking
    loaded = LoadedPlant(plant=gf.plant, source=gf.plant_source, sha256=gf.plant_sha256)
    update_design_section(gains, loaded, "docking", replace(gf.docking, seed=gf.docking.seed), command="t",
                          tool_version="0")
    assert load_gainfile(gains).certificate == gf.certificate


def test_check_gains_full_reruns_the_certificate_and_catches_a_changed_count(fake_closed_loop, gains, tmp_path,
                                                                            monkeypatch):
    assert certify(gains, "--cheap-samples", 5, "--docking-samples", 4).exit_code == 1
    monkeypatch.setattr("umbilical_design.app.cli.robustness._default_jobs", lambda: 1)
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.robustness.certificate_check import rerun_check
    from umbilical_design.robustness.dispersions import load_dispersions

    gf = load_gainfile(gains)
    disp = load_dispersions()
    ok = rerun_check(gf, disp, jobs=1, scheduler=None, gains_sha256="")
    assert ok.ok, ok.message
    assert "reproduces the stored certificate" in ok.message
    fudged = replace(gf, sections={**gf.sections, "certificate": replace(
        gf.certificate, docking_failures=gf.certificate.docking_failures - 1).sealed()})
    bad = rerun_check(fudged, disp, jobs=1, scheduler=None, gains_sha256="")
    assert not bad.ok and "docking_failures" in bad.message


@pytest.mark.parametrize("args,field", [
    (("--cheap-samples", 0), "--cheap-samples"), (("--epsilon-cheap", 1.5), "--epsilon-cheap"),
    (("--confidence", 1.0), "--confidence"), (("--seed", 0), "--seed"),
    (("--dispersions", "/nonexistent.toml"), "nonexistent")])
def test_bad_input_is_one_line_and_exit_2_and_leaves_the_file_untouched(gains, args, field):
    before = gains.read_bytes()
    r = certify(gains, *args)
    assert r.exit_code == 2, (r.stdout, r.stderr)
    assert field in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert gains.read_bytes() == before


def test_the_cli_default_seed_is_the_validation_seed_and_the_sizes_prove_the_targets():
    from umbilical_design.app.cli.certify import DEFAULT_SEED
    from umbilical_design.numerics.failure_bound import samples_needed
    from umbilical_design.robustness import certificate as c

    assert DEFAULT_SEED == c.VALIDATION_SEED and c.VALIDATION_SEED not in c.DESIGN_SEEDS
    assert c.DEFAULT_CHEAP_SAMPLES == samples_needed(c.DEFAULT_EPSILON_CHEAP, c.DEFAULT_CONFIDENCE)
    assert c.DEFAULT_DOCKING_SAMPLES == samples_needed(c.DEFAULT_EPSILON_DOCKING, c.DEFAULT_CONFIDENCE)


def test_the_docking_samples_are_the_first_cheap_samples_rigs_with_their_own_noise_seeds(proven,
                                                                                         shipped_dispersions):
    from umbilical_design.robustness.closed_loop import CLOSED_LOOP
    from umbilical_design.robustness.context import make_context, select_evaluations
    from umbilical_design.robustness.certificate import VALIDATION_SEED

    cheap = make_context(proven, proven.plant, shipped_dispersions, seed=VALIDATION_SEED,
                         evaluations=select_evaluations(CHEAP_ONLY))
    dock = make_context(proven, proven.plant, shipped_dispersions, seed=VALIDATION_SEED, evaluations=(CLOSED_LOOP,))
    seeds = set()
    for i in range(5):
        a, b = cheap.truth(i), dock.truth(i)
        assert a.values == b.values and a.noise_seed == b.noise_seed
        seeds.add(b.noise_seed)
    assert len(seeds) == 5


@pytest.mark.slow
def test_the_real_closed_loop_evaluation_runs_both_scenarios(proven, shipped_dispersions):
    """One dispersed sample through the real docking simulation (both scenarios, their figures)."""
    from umbilical_design.robustness.certificate import VALIDATION_SEED
    from umbilical_design.robustness.closed_loop import CLOSED_LOOP, RUN_CRITERIA
    from umbilical_design.robustness.context import make_context

    ctx = make_context(proven, proven.plant, shipped_dispersions, seed=VALIDATION_SEED, evaluations=(CLOSED_LOOP,))
    out = CLOSED_LOOP.run(ctx, ctx.truth(1))
    assert set(out) == {"closed_loop.inserting", "closed_loop.following"}
    for o in out.values():
        judged = [n for n in RUN_CRITERIA if not math.isnan(o.metrics[f"fail.{n}"])]
        assert "no_safe_stop" in judged and o.metrics["simulated_s"] > 0 and o.metrics["wall_s"] > 0
        assert 0 < o.metrics["cpu_s"]
        assert o.ok == (o.metrics["criteria_failed"] == 0) and o.margin == -o.metrics["criteria_failed"]
