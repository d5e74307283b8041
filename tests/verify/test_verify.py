"""check-gains: every deliberately broken file fails its check, by name."""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import pytest
import tomli_w
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.plant.file import shipped_plant_bytes
from umbilical_design.verify import check_files as check_proven
from umbilical_design.verify.criteria import check_text

from tests.conftest import REPO


def check_files(paths, **kw):
    """check-gains' library call accepting a file without its docking proof: ``designed`` is
    unproven (design --no-prove-docking) and these tests are about the other criteria."""
    return check_proven(paths, require_docking=False, **kw)


def _write(tmp_path, doc, name="g.toml"):
    p = tmp_path / name
    p.write_text(tomli_w.dumps(doc))
    return str(p)


def _failed(report):
    return {c.name for f in report.files for c in f.checks if not c.ok}


def test_designed_file_passes_every_check(designed):
    path, _ = designed
    report = check_files([str(path)])
    assert report.exit_code == 0, report.summary()
    names = {c.name for c in report.files[0].checks}
    for expected in ("sections.complete", "hydraulic.gains", "hydraulic.routh", "hydraulic.poles",
                     "impedance.eq54[x]", "impedance.frequency[x]", "impedance.contact_ideal[x]",
                     "impedance.contact_hydraulic[x]", "adaptive.bounds", "limits.force_above_fr",
                     "rates.order"):
        assert expected in names


def _set(doc, path, value):
    *head, last = path.split(".")
    node = doc
    for k in head:
        node = node[k]
    if callable(value):
        node[last] = value(node[last])
    else:
        node[last] = value


CRITERIA = [
    # (what is broken, edit, the check that must fail, other checks allowed to fail with it)
    # the compensation's deadband is 3 sigma of the noise's valve command through the gains
    # (verify.compensation_deadband): edited gains re-derive another one
    ("unstable gains", "hydraulic.k_af", -1.0, "hydraulic.routh",
     {"coupled.compensation_deadband", "coupled.damping", "coupled.decay_rate", "coupled.flow_gain", "coupled.plate_noise", "hydraulic.routh_evidence", "runtime.sampled_loop", "adaptive.resimulated", "adaptive.physics", "hydraulic.gains", "hydraulic.poles", "hydraulic.valve_loop_damping", "impedance.evidence[x]",
      "impedance.evidence[y]", "impedance.evidence[z]", "impedance.evidence[roll]", "impedance.evidence[pitch]",
      "impedance.evidence[yaw]", "impedance.contact_hydraulic[x]", "impedance.contact_hydraulic[y]",
      "impedance.contact_hydraulic[z]", "impedance.contact_hydraulic[roll]", "impedance.contact_hydraulic[pitch]",
      "impedance.contact_hydraulic[yaw]"}),
    ("a gain edited by hand", "hydraulic.k_df", lambda v: v * 1.01, "hydraulic.gains",
     {"coupled.compensation_deadband", "adaptive.resimulated", "adaptive.physics", "hydraulic.poles", "hydraulic.evidence", "hydraulic.command_range", "impedance.evidence[x]",
      "impedance.evidence[y]", "impedance.evidence[z]", "impedance.evidence[roll]", "impedance.evidence[pitch]",
      "impedance.evidence[yaw]"}),
    ("eq. 54 failing at the top of the range", "impedance.damping", lambda v: [300.0] + v[1:], "impedance.eq54[x]",
     {"impedance.frequency[x]", "impedance.contact_ideal[x]", "impedance.contact_hydraulic[x]", "impedance.evidence[x]",
      "adaptive.impedance", "following.evidence[x]"}),
    ("a force limit below f_r", "limits.contact_force_limit_n", 5.0, "limits.force_above_fr",
     {"limits.match_plant", "adaptive.physics", "coupled.plate_noise", "limits.tracking_accel_plate",
      "undock.relaxed_force", "undock.release_strike"}),
    ("stale hydraulic evidence", "hydraulic.bandwidth_rad_s", lambda v: v * 1.1, "hydraulic.evidence", set()),
    ("stale impedance evidence", "impedance.contact_min_hydraulic", lambda v: [v[0] + 0.1] + v[1:],
     "impedance.evidence[x]", set()),
    ("estimate bounds not containing the environment", "adaptive.stiffness_max", 5e4, "adaptive.bounds",
     {"adaptive.resimulated", "adaptive.physics"}),
    # 10 x the shipped loop's 19.8 Hz bandwidth is 198 Hz (190 Hz still runs the sampled loop stably)
    ("a servo loop too slow for its bandwidth", "rates.servo_hz", 190.0, "rates.servo_vs_bandwidth", {"rates.match_plant"}),
    ("a sampled loop unstable at the servo rate", "rates.servo_hz", 100.0, "runtime.sampled_loop",
     {"rates.match_plant", "rates.servo_vs_bandwidth"}),
    ("runtime settings edited by hand", "runtime.observer_pole", 0.5, "runtime.match_plant", set()),
    ("a force timeout shorter than a force period", "runtime.force_timeout_s", 0.005, "runtime.force_timeout",
     {"runtime.match_plant"}),
    ("a proven range narrower than the plant's", "impedance.stiffness_max", lambda v: [5e4] + v[1:],
     "impedance.range[x]", {"impedance.evidence[x]", "following.evidence[x]"}),
    ("Lyapunov evidence edited", "adaptive.lyapunov_initial", 1.0, "adaptive.resimulated", {"adaptive.lyapunov"}),
    ("an unsettled adaptive run", "adaptive.final_force_n", 8.0, "adaptive.settled", {"adaptive.resimulated"}),
    ("an adaptive gain edited by hand", "adaptive.gamma1", 200.0, "adaptive.resimulated", set()),
    ("the final force of the proof edited", "adaptive.final_force_n", lambda v: v * 1.001, "adaptive.resimulated",
     set()),
    ("a contact gate above f_r", "adaptive.contact_gate_n", 1e4, "adaptive.contact_gate", {"adaptive.resimulated"}),
    ("a contact gate in the noise", "adaptive.contact_gate_n", 0.1, "adaptive.contact_gate",
     {"adaptive.resimulated", "coupled.plate_noise"}),
    ("an initial stiffness estimate outside the environment", "adaptive.k_e_initial", 10.0,
     "adaptive.initial_estimate", {"adaptive.resimulated", "adaptive.physics"}),
    ("an estimator gain over one correction per tick", "adaptive.gamma2", 50.0, "adaptive.step_gain",
     {"adaptive.resimulated"}),
    ("a proof simulated without noise", "adaptive.force_noise_n", 0.0, "adaptive.noise", {"adaptive.resimulated"}),
    ("a proof at another rate", "adaptive.control_period_s", 0.001, "adaptive.rate", {"adaptive.resimulated"}),
    ("a proof of a moving port", "adaptive.scenario", "moving-port", "adaptive.scenario", set()),
]


@pytest.mark.parametrize("what,field,edit,check,allowed", CRITERIA, ids=[c[0] for c in CRITERIA])
def test_broken_file_fails_that_check(designed, tmp_path, what, field, edit, check, allowed):
    _, doc = designed
    doc = copy.deepcopy(doc)
    _set(doc, field, edit)
    report = check_files([_write(tmp_path, doc)])
    failed = _failed(report)
    assert report.exit_code == 1, report.summary()
    assert check in failed, (what, failed)
    assert failed <= {check} | allowed, (what, failed - {check} - allowed)
    # the failed check's line: its value, its limit with the sense and the margin in engineering
    # units where it has one (the report's strings), and always the gate's message
    c = next(x for x in report.files[0].checks if x.name == check)
    line = next(ln for ln in report.summary().splitlines() if f"FAIL  {check}  " in ln)
    t = check_text(c)
    assert c.message[:200] in line, (line, c.message)
    if t.numeric:
        assert f"  {t.value}  {t.limit}  margin {t.margin}: " in line, line


def test_a_retract_leaving_the_stroke_fails(designed, tmp_path):
    _, doc = designed
    doc = copy.deepcopy(doc)
    for sec in (doc["runtime"], doc["plant"]["runtime"]):
        sec["safe_stop"] = "retract"
        sec["retract_distance_m"] = 0.3          # beyond the 196 mm half-stroke
    report = check_files([_write(tmp_path, doc)])
    assert _failed(report) == {"runtime.retract"}
    # 50 mm stays in the stroke but leaves the 97 mm guide pin in its hole ([following])
    doc["runtime"]["retract_distance_m"] = doc["plant"]["runtime"]["retract_distance_m"] = 0.05
    report = check_files([_write(tmp_path, doc)])
    assert _failed(report) == {"runtime.retract_clears_pin"}
    doc["runtime"]["retract_distance_m"] = doc["plant"]["runtime"]["retract_distance_m"] = 0.12
    report = check_files([_write(tmp_path, doc)])
    assert report.exit_code == 0, report.summary()


def test_missing_section(designed, tmp_path):
    _, doc = designed
    doc = copy.deepcopy(doc)
    del doc["adaptive"]
    del doc["provenance"]["adaptive"]
    report = check_files([_write(tmp_path, doc)])
    assert report.exit_code == 1 and _failed(report) == {"sections.complete"}
    assert "[adaptive]" in report.summary()


@pytest.mark.parametrize("edit,field", [
    (lambda d: d.__setitem__("schema", "umbilical-gains/7"), "schema"),
    (lambda d: d["hydraulic"].__setitem__("k_df", float("nan")), "hydraulic.k_df"),
    (lambda d: d["plant"]["cylinder"].__setitem__("load_mass_kg", -1.0), "plant.cylinder.load_mass_kg"),
    (lambda d: d["impedance"].__setitem__("mass", [-5.0] * 6), "impedance.mass[0]"),
    (lambda d: d["rates"].__setitem__("vision_hz", 1000.0), "rates.force_hz"),
])
def test_malformed_files_exit_2_naming_the_field(designed, tmp_path, edit, field):
    _, doc = designed
    doc = copy.deepcopy(doc)
    edit(doc)
    report = check_files([_write(tmp_path, doc)])
    assert report.exit_code == 2
    assert field in report.files[0].error


def test_plant_provenance(designed, tmp_path):
    path, _ = designed
    plant = tmp_path / "rig.toml"
    plant.write_bytes(shipped_plant_bytes())
    assert check_files([str(path)], plant_path=str(plant)).exit_code == 0
    edited = re.sub(rb"(?m)^load_mass_kg = [0-9.]+", b"load_mass_kg = 120.0", shipped_plant_bytes())
    assert edited != shipped_plant_bytes()
    plant.write_bytes(edited)
    failed = _failed(check_files([str(path)], plant_path=str(plant)))
    assert failed == {"provenance.plant_sha256", "provenance.plant_contents"}


def test_cli_exit_codes_and_json(docked, proof_scenario, tmp_path):
    path, doc, _ = docked
    runner = CliRunner()
    r = runner.invoke(main, ["check-gains", str(path)])
    assert r.exit_code == 0 and "checks pass" in r.output
    bad = copy.deepcopy(doc)
    bad["limits"]["contact_force_limit_n"] = 5.0
    bad_path = _write(tmp_path, bad, "bad.toml")
    r = runner.invoke(main, ["check-gains", str(path), bad_path, "--json"])
    assert r.exit_code == 1
    out = json.loads(r.stdout)
    assert [f["ok"] for f in out["files"]] == [True, False]
    check = next(c for c in out["files"][1]["checks"] if c["name"] == "limits.force_above_fr")
    assert set(check) == {"name", "ok", "value", "limit", "message", "display"} and check["value"] == 5.0
    assert check["display"] == {"label": "contact-force limit above f_r", "value": "5.00 N", "limit": "> 10.0 N",
                                "margin": "−5.00 N"}
    garbage = tmp_path / "garbage.toml"
    garbage.write_bytes(b"\xff\xfe\x00")
    r = runner.invoke(main, ["check-gains", str(path), bad_path, str(garbage)])
    assert r.exit_code == 2 and "UNREADABLE" in r.output
    r = runner.invoke(main, ["check-gains", str(tmp_path / "missing.toml")])
    assert r.exit_code == 2


def test_example_gain_file_passes_and_is_reproducible(designed):
    """examples/gains.toml is what `design` produces on the shipped rig: the same keys in the
    same order, the same strings, the same numbers (to 1e-9 relative, across BLAS builds),
    provenance times and command lines aside."""
    import re
    import tomllib

    example = REPO / "examples" / "gains.toml"
    assert check_files([str(example)]).exit_code == 0
    fresh_text = designed[0].read_text()
    old_text = example.read_text()
    skip = re.compile(r"^(command|created_utc) = ")
    number = re.compile(r"-?\d+\.\d+(e[-+]?\d+)?|-?\d+e[-+]?\d+")

    def shape(text):
        # [docking] and its header note aside: `designed` is made without the docking proof (the
        # docking tests reproduce a [docking] section: check-gains --full)
        lines, table = [], ""
        for ln in text.splitlines():
            table = ln if ln.startswith("[") else table
            if not (skip.match(ln) or ln.startswith("# [docking]") or ln.startswith("# `umbilical-design simulate")
                    or table in ("[docking]", "[provenance.docking]")):
                lines.append(number.sub("#", ln))
        while lines and not lines[-1]:
            lines.pop()                  # (the blank line before the [docking] left out)
        return lines

    assert shape(fresh_text) == shape(old_text)

    def numbers(node, prefix=""):
        if isinstance(node, dict):
            for k, v in node.items():
                if k not in ("command", "created_utc"):
                    yield from numbers(v, f"{prefix}.{k}")
        elif isinstance(node, list):
            for i, v in enumerate(node):
                yield from numbers(v, f"{prefix}[{i}]")
        elif isinstance(node, float):
            yield prefix, node

    def without_docking(doc):
        doc.pop("docking", None)
        doc["provenance"].pop("docking", None)
        return doc

    a = dict(numbers(without_docking(tomllib.loads(fresh_text))))
    b = dict(numbers(without_docking(tomllib.loads(old_text))))
    assert a.keys() == b.keys()
    for k in a:
        assert a[k] == pytest.approx(b[k], rel=1e-9, abs=1e-12), k


def test_parallel_check_equals_serial_in_order(designed, tmp_path):
    """Many files go to worker processes; the report is the serial one, in the given order."""
    _, doc = designed
    good = _write(tmp_path, doc)
    paths = []
    for i in range(7):
        d = copy.deepcopy(doc)
        if i == 2:
            d["limits"]["contact_force_limit_n"] = 5.0          # a failing criterion
        if i == 4:
            d["hydraulic"]["k_df"] = "fast"                      # malformed
        p = tmp_path / f"g{i}.toml"
        p.write_text(Path(good).read_text() if i in (0, 6) else tomli_w.dumps(d))
        paths.append(str(p))
    paths.insert(3, str(tmp_path / "missing.toml"))              # unreadable
    serial = check_files(paths, jobs=1)
    parallel = check_files(paths, jobs=2)
    assert [f.path for f in parallel.files] == paths
    assert parallel.to_json() == serial.to_json()
    assert parallel.exit_code == serial.exit_code == 2
    assert [f.ok for f in parallel.files] == [True, True, False, False, True, False, True, True]
