"""Gain file: strict schema, round trip, atomic section updates, provenance."""

from __future__ import annotations

import dataclasses
import tomllib

import pytest
import tomli_w

from umbilical_design.gainfile import file as gf
from umbilical_design.core.errors import GainFileError
from umbilical_design.design.servo.flow_gain import placed_servo_model
from umbilical_design.design.servo.section import hydraulic_section_from_design
from umbilical_design.design.servo.three_state import design_from_plant
from umbilical_design.plant.file import load_plant


@pytest.fixture()
def written(tmp_path):
    loaded = load_plant(None)
    s = placed_servo_model(loaded.plant)
    d = design_from_plant(loaded.plant, s, s.omega_h_rad_s)
    path = tmp_path / "gains.toml"
    gf.update_section(path, loaded, "hydraulic", hydraulic_section_from_design(d, loaded.plant),
                      command="umbilical-design place-poles --gains gains.toml", tool_version="0.1.0",
                      created_utc="2026-01-01T00:00:00Z")
    return path, loaded, d


def test_round_trip(written):
    path, loaded, d = written
    g = gf.load_gainfile(path)
    assert g.plant == loaded.plant
    assert g.plant_sha256 == loaded.sha256
    h = g.hydraulic
    assert (h.k_df, h.k_vf, h.k_af) == d.gains  # floats survive TOML exactly (repr round trip)
    assert g.section_provenance["hydraulic"].command.endswith("--gains gains.toml")
    assert gf.parse_gainfile_bytes(g.dumps().encode()) == g


HYD_KEYS = [f.name for f in dataclasses.fields(gf.HydraulicSection)]


@pytest.mark.parametrize("key", HYD_KEYS)
def test_every_hydraulic_key_missing_or_mistyped_is_named(written, key):
    path, _, _ = written
    doc = tomllib.loads(path.read_text())
    del doc["hydraulic"][key]
    with pytest.raises(GainFileError) as exc:
        gf.gainfile_from_dict(doc)
    assert exc.value.field == f"hydraulic.{key}"
    doc = tomllib.loads(path.read_text())
    doc["hydraulic"][key] = {"nested": 1}
    with pytest.raises(GainFileError) as exc:
        gf.gainfile_from_dict(doc)
    assert exc.value.field == f"hydraulic.{key}"


@pytest.mark.parametrize("mutate,field", [
    (lambda d: d.__setitem__("schema", "umbilical-gains/99"), "schema"),
    (lambda d: d.__setitem__("schema", "umbilical-gains/2"), "schema"),
    (lambda d: d.__setitem__("schema", "umbilical-plant/1"), "schema"),
    (lambda d: d.pop("provenance"), "provenance"),
    (lambda d: d["provenance"].__setitem__("plant_sha256", "xyz"), "provenance.plant_sha256"),
    (lambda d: d["provenance"].pop("hydraulic"), "provenance.hydraulic"),
    (lambda d: d.pop("plant"), "plant"),
    (lambda d: d["plant"]["cylinder"].__setitem__("load_mass_kg", -1.0), "plant.cylinder.load_mass_kg"),
    (lambda d: d["hydraulic"].__setitem__("omega_h_rad_s", float("nan")), "hydraulic.omega_h_rad_s"),
    (lambda d: d["hydraulic"].__setitem__("poles_re", [1.0, 2.0]), "hydraulic.poles_re"),
    (lambda d: d.__setitem__("impedence", {}), "impedence"),
])
def test_malformed_files_are_named(written, mutate, field):
    path, _, _ = written
    doc = tomllib.loads(path.read_text())
    mutate(doc)
    with pytest.raises(GainFileError) as exc:
        gf.parse_gainfile_bytes(tomli_w.dumps(doc).encode(), path="g.toml")
    assert exc.value.field == field
    assert str(exc.value).startswith("g.toml: ")


def test_unreadable_bytes(tmp_path):
    with pytest.raises(GainFileError, match="UTF-8"):
        gf.parse_gainfile_bytes(b"\xff\xfe")
    with pytest.raises(GainFileError, match="valid TOML"):
        gf.parse_gainfile_bytes(b"schema = ")
    with pytest.raises(GainFileError, match="at most"):
        gf.parse_gainfile_bytes(b"#" * (gf.MAX_FILE_BYTES + 1))
    with pytest.raises(GainFileError, match="cannot be read"):
        gf.load_gainfile(tmp_path / "none.toml")


def test_update_never_overwrites_a_malformed_file(tmp_path, written):
    _, loaded, d = written
    bad = tmp_path / "bad.toml"
    bad.write_text("schema = 'umbilical-gains/1'\n[hydraulic\n")
    before = bad.read_bytes()
    with pytest.raises(GainFileError):
        gf.update_section(bad, loaded, "hydraulic", hydraulic_section_from_design(d, loaded.plant),
                          command="x", tool_version="0.1.0")
    assert bad.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_update_refuses_another_plant(written, tmp_path):
    path, loaded, d = written
    other_plant = loaded.plant.replace(cylinder=dataclasses.replace(loaded.plant.cylinder, load_mass_kg=50.0))
    other = dataclasses.replace(loaded, plant=other_plant, sha256="0" * 64)
    before = path.read_bytes()
    with pytest.raises(GainFileError, match="differs from the plant"):
        gf.update_section(path, other, "hydraulic", hydraulic_section_from_design(d, other_plant),
                          command="x", tool_version="0.1.0")
    assert path.read_bytes() == before


def test_a_schema_1_file_points_to_design(written):
    path, _, _ = written
    doc = tomllib.loads(path.read_text())
    doc["schema"] = "umbilical-gains/1"
    with pytest.raises(GainFileError, match="older umbilical-design.*rerun `umbilical-design design`"):
        gf.parse_gainfile_bytes(tomli_w.dumps(doc).encode(), path="g.toml")
