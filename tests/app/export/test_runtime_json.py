"""`umbilical-design export GAINS --format json`: the runtime's configuration of a verified gain
file, valid against the JSON Schema the package ships (which equals what the generator emits);
a one-field change fails the schema and the runtime's reader alike; a file the activation
would refuse is refused (exit 1, the checks); bad arguments exit 2 in one line; writes are
atomic."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
import subprocess
import sys
import tomllib

import jsonschema
import pytest
import tomli_w
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.app.export.runtime_json import export_runtime_json
from umbilical_design.app.export.runtime_schema import runtime_config_schema, schema_text, shipped_schema_text
from umbilical_design.core import atomic
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import RuntimeConfig
from umbilical_design.runtime.config_json import ConfigDocumentError, document, read_document

from tests.conftest import REPO

PAIRS = {"table1": (REPO / "examples" / "gains.toml", REPO / "examples" / "plant.toml"),
         "section5": (REPO / "examples" / "section5" / "gains.toml", REPO / "examples" / "section5" / "plant.toml")}
SHIPPED, PLANT = PAIRS["table1"]


@pytest.fixture(scope="module")
def validator():
    schema = json.loads(shipped_schema_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.fixture(scope="module")
def exports():
    """name -> the export of each shipped gain file (the activation's gate run on each)."""
    out = {}
    for name, (gains, plant) in PAIRS.items():
        data = gains.read_bytes()
        out[name] = export_runtime_json(load_gainfile(gains), source=str(gains),
                                        sha256=hashlib.sha256(data).hexdigest(), tool_version="test",
                                        plant_file=(plant.read_bytes(), str(plant)))
    return out


def test_the_shipped_schema_is_what_the_generator_emits():
    assert shipped_schema_text() == schema_text(), ("the shipped schema is stale: run "
                                                    "`python -m umbilical_design.app.export.runtime_schema`")


def test_the_schema_requires_every_field_and_nothing_else(validator):
    s = runtime_config_schema()
    config = s["properties"]["config"]
    names = [f.name for f in dataclasses.fields(RuntimeConfig)]
    assert s["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert config["required"] == names == list(config["properties"]) and len(names) == 128
    assert s["additionalProperties"] is config["additionalProperties"] is s["properties"]["header"][
        "additionalProperties"] is False
    p = config["properties"]
    assert p["servo_period_s"]["exclusiveMinimum"] == 0.0 and "[unit: s]" in p["servo_period_s"]["description"]
    assert p["base_joints_m"]["minItems"] == p["base_joints_m"]["maxItems"] == 18
    assert p["observer_pole"]["minimum"] == 0.0 and p["observer_pole"]["exclusiveMaximum"] == 1.0
    assert p["force_sensor"]["enum"] == ["plate", "contact"] and p["sensor_fault_ticks"]["type"] == "integer"


@pytest.mark.parametrize("name", list(PAIRS))
def test_both_shipped_gain_files_export_and_validate(validator, exports, name):
    gains, plant = PAIRS[name]
    r = exports[name]
    assert r.ok, r.error_line()
    doc = json.loads(r.text)
    validator.validate(doc)
    h = doc["header"]
    assert h["gain_file_sha256"] == hashlib.sha256(gains.read_bytes()).hexdigest()
    assert h["plant_sha256"] == hashlib.sha256(plant.read_bytes()).hexdigest()  # the plant it was designed from
    assert h["verification"]["checks_passed"] == len(h["verification"]["checks"]) == len(r.checks) > 100
    assert read_document(r.text).config == RuntimeConfig.from_gain_file(load_gainfile(gains))


def test_a_config_with_infinity_validates(validator, exports):
    cfg = dataclasses.replace(read_document(exports["table1"].text).config, insertion_speed_m_s=math.inf)
    validator.validate(document(cfg, package_version="t", gain_file_sha256="a" * 64, plant_sha256="b" * 64,
                                checks=["c"]))


def _edit(path, value=None, delete=False):
    def edit(doc):
        *head, last = path
        obj = doc
        for k in head:
            obj = obj[k]
        if delete:
            del obj[last]
        else:
            obj[last] = value
    return edit


MUTATIONS = {
    "missing field": _edit(("config", "k_df"), delete=True),
    "missing header key": _edit(("header", "plant_sha256"), delete=True),
    "wrong type": _edit(("config", "k_df"), "300"),
    "bool for a number": _edit(("config", "omega_h_rad_s"), True),
    "number for a bool": _edit(("config", "decoupled"), 1),
    "float for an integer": _edit(("config", "sensor_fault_ticks"), 2.5),
    "out of bound": _edit(("config", "observer_pole"), 1.0),
    "array element out of bound": _edit(("config", "impedance_mass", 2), 0.0),
    "array too short": _edit(("config", "gravity_m_s2"), [0.0, 0.0]),
    "infinity where none is allowed": _edit(("config", "k_df"), "inf"),
    "unknown choice": _edit(("config", "force_sensor"), "both"),
    "extra config key": _edit(("config", "k_dff"), 1.0),
    "extra header key": _edit(("header", "exported_utc"), "now"),
    "extra top key": _edit(("comment",), "x"),
    "wrong schema version": _edit(("header", "schema_version"), 2),
    "wrong format": _edit(("header", "format"), "other"),
    "not SI": _edit(("header", "units"), "mm"),
    "not passed": _edit(("header", "verification", "passed"), False),
    "bad digest": _edit(("header", "gain_file_sha256"), "ABC"),
}


@pytest.mark.parametrize("name", list(MUTATIONS))
def test_a_one_field_change_fails_the_schema_and_the_reader(validator, exports, name):
    doc = json.loads(exports["table1"].text)
    bad = copy.deepcopy(doc)
    MUTATIONS[name](bad)
    assert list(validator.iter_errors(bad)), f"the schema accepts: {name}"
    with pytest.raises(ConfigDocumentError):
        read_document(json.dumps(bad))


# -- the command ---------------------------------------------------------------------------------

def run(*args):
    return CliRunner().invoke(main, ["export", *map(str, args)])


def test_the_command_writes_the_export_atomically_and_says_what_it_checked(tmp_path, validator, exports):
    out = tmp_path / "runtime.json"
    r = run(SHIPPED, "--format", "json", "--plant", PLANT, "--out", out)
    assert r.exit_code == 0, r.output
    from umbilical_design.core.version import __version__

    written, library = json.loads(out.read_text()), json.loads(exports["table1"].text)
    library["header"]["package_version"] = __version__
    assert written == library and out.read_text().endswith("}\n")
    assert "passes all 127 activation checks; 128 runtime-config fields" in r.output and f"wrote {out}" in r.output
    validator.validate(json.loads(out.read_text()))


def test_without_out_the_json_is_stdout_and_the_report_stderr():
    r = CliRunner().invoke(main, ["export", str(SHIPPED), "--format", "json", "--plant", str(PLANT),
                                  "--force-sensor", "contact"])
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["config"]["force_sensor"] == "contact" and "activation checks" in r.stderr


def _failing(tmp_path):
    doc = tomllib.loads(SHIPPED.read_text())
    doc["hydraulic"]["k_df"] *= 1.01                      # within its schema; no longer the design's gain
    p = tmp_path / "gains.toml"
    p.write_text(tomli_w.dumps(doc))
    return p


def test_a_file_the_activation_refuses_exits_1_with_the_checks_and_writes_nothing(tmp_path):
    out = tmp_path / "runtime.json"
    out.write_text("previous\n")
    r = run(_failing(tmp_path), "--format", "json", "--plant", PLANT, "--out", out)
    assert r.exit_code == 1, r.output
    err = r.output.strip().splitlines()[-1]
    assert err.startswith("Error: ") and "activation checks: hydraulic.gains" in err and "nothing written" in err
    assert "FAIL hydraulic.gains" in r.output
    assert out.read_text() == "previous\n" and sorted(p.name for p in tmp_path.iterdir()) == ["gains.toml",
                                                                                              "runtime.json"]


def test_the_export_refuses_exactly_what_the_activation_refuses(tmp_path):
    """One gate for both routes: the gain-file route stays as strict, the export applies the same."""
    from umbilical_design.core.errors import GainFileError
    from umbilical_design.runtime import Controller

    gf = load_gainfile(_failing(tmp_path))
    r = export_runtime_json(gf, source="gains.toml", sha256="0" * 64, tool_version="test",
                            plant_file=(PLANT.read_bytes(), str(PLANT)))
    names = [c.name for c in r.failed]
    assert not r.ok and "hydraulic.gains" in names
    with pytest.raises(GainFileError) as exc:
        Controller(gf, plant=str(PLANT))
    assert exc.value.value == ", ".join(names) and f"fails {len(names)} check-gains criteria" in str(exc.value)


def test_an_incomplete_file_exits_2_in_one_line(tmp_path):
    doc = tomllib.loads(SHIPPED.read_text())
    del doc["adaptive"], doc["provenance"]["adaptive"]
    p = tmp_path / "gains.toml"
    p.write_text(tomli_w.dumps(doc))
    r = run(p, "--format", "json", "--plant", PLANT)
    assert r.exit_code == 2 and "missing section(s)" in r.output and len(r.output.strip().splitlines()) == 1, r.output


def test_an_interrupted_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    out = tmp_path / "runtime.json"
    out.write_text("previous\n")

    def full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "fsync", full)
    r = run(SHIPPED, "--format", "json", "--plant", PLANT, "--out", out)
    assert r.exit_code == 2 and "No space left on device" in r.output
    assert out.read_text() == "previous\n" and [p.name for p in tmp_path.iterdir()] == ["runtime.json"]


def test_no_traceback_from_the_installed_command(tmp_path):
    for args, code in ((["--format", "json", "--update-rate", "5"], 2), (["--format", "json", "--force-sensor", "x"], 2),
                       (["--format", "json", "--plant", str(PLANT), "--out", str(tmp_path)], 2),
                       (["--format", "json"], 2), (["--format", "json", "--plant", str(tmp_path / "none.toml")], 2)):
        p = subprocess.run([sys.executable, "-m", "umbilical_design.app.cli", "export", str(SHIPPED), *args],
                           capture_output=True, text=True, timeout=300)
        assert p.returncode == code, p.stderr
        assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr


def test_json_and_c_need_the_rigs_plant_file(tmp_path):
    """The export's consumer runs on the numbers without checking them: the gain file is checked
    against the rig's plant file, as the runtime's activation is; without --plant, exit 2; with
    another rig's plant file, exit 1 naming the provenance checks, nothing written."""
    for fmt in ("json", "c"):
        r = run(SHIPPED, "--format", fmt, "--out", tmp_path / ("x.json" if fmt == "json" else ""))
        assert r.exit_code == 2 and f"--plant: required for --format {fmt}" in r.output, r.output
    other = REPO / "examples" / "section5" / "plant.toml"
    r = run(SHIPPED, "--format", "json", "--plant", other, "--out", tmp_path / "x.json")
    assert r.exit_code == 1 and "provenance.plant_sha256" in r.output, r.output
    assert not (tmp_path / "x.json").exists()
    r = run(SHIPPED, "--format", "ros2-admittance", "--update-rate", "500", "--plant", PLANT)
    assert r.exit_code == 2 and "only for --format json and c" in r.output, r.output
