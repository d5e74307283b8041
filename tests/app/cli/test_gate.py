"""The CI gate: the forged [adaptive] proof and the consistent
[limits]/[runtime]/[plant] edit fail the gate exactly as docs/ci.md documents it for CI; the
hook passes the plant file; without --plant the report says the plant was not checked."""

from __future__ import annotations

import json
import re
import shlex
import tomllib

import tomli_w
from click.testing import CliRunner

from umbilical_design.app.cli import main

from tests.conftest import REPO

EXAMPLE = REPO / "examples" / "gains.toml"
PLANT = REPO / "examples" / "plant.toml"


def run(*args):
    return CliRunner().invoke(main, list(args))


def _readme_ci_command() -> list[str]:
    """The documented CI snippet (docs/ci.md, the sh block after the pre-commit one), as argv."""
    text = (REPO / "docs" / "ci.md").read_text()
    section = text[text.index("## pre-commit"):]
    block = re.search(r"```sh\n(.+?)\n```", section, re.S).group(1).strip()
    argv = shlex.split(block)
    assert argv[:2] == ["umbilical-design", "check-gains"] and "--plant" in argv
    return argv[1:]


def _gate(gain_path) -> tuple[int, str]:
    args = _readme_ci_command()
    args = [str(PLANT) if a == "rig/plant.toml" else a for a in args]
    args = [str(gain_path) if a == "rig/gains*.toml" else a for a in args]
    r = run(*args)
    return r.exit_code, r.output


def _write(tmp_path, doc, name="gains.toml"):
    p = tmp_path / name
    p.write_text(tomli_w.dumps(doc))
    return p


def test_the_shipped_file_passes_the_documented_gate():
    code, out = _gate(EXAMPLE)
    assert code == 0, out
    assert f"plant: checked against {PLANT}" in out


def test_forged_adaptive_proof_fails_the_gate(tmp_path):
    """gamma2 = 130 and k_e~(0) = 10 with the shipped evidence: passed 67 of 67 checks before."""
    doc = tomllib.loads(EXAMPLE.read_text())
    doc["adaptive"]["gamma2"] = 130.0
    doc["adaptive"]["k_e_initial"] = 10.0
    code, out = _gate(_write(tmp_path, doc))
    assert code == 1, out
    for name in ("adaptive.resimulated", "adaptive.step_gain", "adaptive.initial_estimate", "adaptive.physics"):
        assert f"FAIL  {name}  " in out, (name, out)
    assert "never" in out or "recomputation gives" in out


def test_contact_gate_of_10_kN_fails(tmp_path):
    doc = tomllib.loads(EXAMPLE.read_text())
    doc["adaptive"]["contact_gate_n"] = 10_000.0
    code, out = _gate(_write(tmp_path, doc))
    assert code == 1, out
    # the failed criterion in engineering units, its limit with its sense and the margin outside it
    assert ("FAIL  adaptive.contact_gate  contact gate between 3σ noise and f_r  10000 N  [0.150 N, 10.0 N]  "
            "margin −9990 N: ") in out, out


def _consistent_edit(doc):
    """[limits], [runtime], [rates] and the [plant] copy edited together, old hash kept."""
    for target in (doc, doc["plant"]):
        target["limits"]["contact_force_limit_n"] = 1e6
        target["limits"]["stroke_margin_m"] = 0.0
        target["limits"]["vision_timeout_s"] = 1e6
        target["runtime"]["force_timeout_s"] = 10.0
    doc["plant"]["supply"]["supply_pressure_pa"] = 21e6       # a 21 MPa "redesign"
    return doc


def test_consistent_limits_runtime_plant_edit_fails_the_gate(tmp_path):
    path = _write(tmp_path, _consistent_edit(tomllib.loads(EXAMPLE.read_text())))
    code, out = _gate(path)
    assert code == 1, out
    assert "FAIL  provenance.plant_contents  plant file = the gain file's [plant] copy: " in out, out


def test_without_plant_the_report_says_so(tmp_path):
    r = run("check-gains", str(EXAMPLE))
    assert r.exit_code == 0, r.output
    assert "plant: NOT checked against a source (no --plant)" in r.output
    doc = json.loads(run("check-gains", "--json", str(EXAMPLE)).output)
    assert doc["plant_checked"] is False and doc["plant"] is None and "NOT checked" in doc["plant_note"]
    doc = json.loads(run("check-gains", "--json", "--plant", str(PLANT), str(EXAMPLE)).output)
    assert doc["plant_checked"] is True and doc["plant"] == str(PLANT)


def test_pre_commit_hook_passes_the_plant_and_the_docs_pin_a_commit():
    hook = (REPO / ".pre-commit-hooks.yaml").read_text()
    assert re.search(r"^\s*args: \[--plant, plant\.toml\]$", hook, re.M), hook
    assert "entry: umbilical-design check-gains" in hook
    doc = (REPO / "docs" / "ci.md").read_text()
    revs = re.findall(r"^\s*rev: (\S+)", doc, re.M)
    assert len(revs) == 1 and re.fullmatch(r"[0-9a-f]{40}", revs[0]), revs   # a commit: no release tag is cut
    assert re.search(r"id: check-gains\n\s+args: \[--plant, ", doc)


def test_a_consistent_limits_edit_fails_even_without_plant(tmp_path):
    """Force limit 1e6 N, stroke margin 0, vision timeout 1e6 s in [limits] and the [plant] copy:
    each is held to a stated bound, so the file fails even when checked against itself."""
    doc = tomllib.loads(EXAMPLE.read_text())
    for target in (doc, doc["plant"]):
        target["limits"]["contact_force_limit_n"] = 1e6
        target["limits"]["stroke_margin_m"] = 0.0
        target["limits"]["vision_timeout_s"] = 1e6
    r = run("check-gains", str(_write(tmp_path, doc)))
    assert r.exit_code == 1, r.output
    for name in ("limits.force_reachable", "limits.stroke_margin", "limits.vision_timeout"):
        assert f"FAIL  {name}  " in r.output, name
