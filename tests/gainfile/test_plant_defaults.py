"""provenance.plant_defaults: the plant keys a design's plant file left to their defaults,
recorded by the gain file (only when there are any), checked on load and by check-gains."""

from __future__ import annotations

import tomllib

import pytest
import tomli_w

from umbilical_design.core.errors import GainFileError
from umbilical_design.design.servo.flow_gain import placed_servo_model
from umbilical_design.design.servo.section import hydraulic_section_from_design
from umbilical_design.design.servo.three_state import design_from_plant
from umbilical_design.gainfile import file as gf
from umbilical_design.plant.file import load_plant
from umbilical_design.plant.starter import starter_text
from umbilical_design.verify.gainfile import verify_gainfile


def _write(tmp_path, loaded):
    s = placed_servo_model(loaded.plant)
    d = design_from_plant(loaded.plant, s, s.omega_h_rad_s)
    path = tmp_path / "gains.toml"
    gf.update_section(path, loaded, "hydraulic", hydraulic_section_from_design(d, loaded.plant),
                      command="test", tool_version="0.1.0", created_utc="2026-01-01T00:00:00Z")
    return path


@pytest.fixture()
def starter(tmp_path):
    plant = tmp_path / "plant.toml"
    plant.write_text(starter_text())
    loaded = load_plant(plant)
    return plant, loaded, _write(tmp_path, loaded)


def test_a_complete_plant_file_records_nothing(tmp_path):
    path = _write(tmp_path, load_plant(None))
    assert "plant_defaults" not in path.read_text()
    assert gf.load_gainfile(path).plant_defaults == ()


def test_the_starters_defaults_are_recorded_and_read_back(starter):
    plant, loaded, path = starter
    g = gf.load_gainfile(path)
    assert g.plant_defaults == loaded.defaulted and len(g.plant_defaults) == 182 - 38
    assert gf.parse_gainfile_bytes(g.dumps().encode()) == g
    # the [plant] copy holds every value, defaulted or not
    assert tomllib.loads(path.read_text())["plant"]["docking"]["chamfer_width_m"] == 0.008


def _check(plant, doc):
    g = gf.gainfile_from_dict(doc)
    checks = {c.name: c for c in verify_gainfile(g, plant_file=(plant.read_bytes(), str(plant)), coupled=False)}
    return checks["provenance.plant_defaults"]


def test_check_gains_passes_the_record_and_fails_an_edited_one(starter):
    plant, _, path = starter
    doc = tomllib.loads(path.read_text())
    assert _check(plant, doc).ok
    doc["provenance"]["plant_defaults"] = doc["provenance"]["plant_defaults"][1:]
    assert not _check(plant, doc).ok
    del doc["provenance"]["plant_defaults"]          # a record removed is not an old file's
    assert not _check(plant, doc).ok


@pytest.mark.parametrize("value,why", [([], "empty"), (["sensors.nonsense"], "unknown key"), ("sensors", "not a list")])
def test_a_malformed_record_is_refused_by_name(starter, value, why):
    _, _, path = starter
    doc = tomllib.loads(path.read_text())
    doc["provenance"]["plant_defaults"] = value
    with pytest.raises(GainFileError) as exc:
        gf.parse_gainfile_bytes(tomli_w.dumps(doc).encode())
    assert exc.value.field == "provenance.plant_defaults", why
