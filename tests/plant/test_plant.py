"""Plant-file loading: strict, every key walked, cross-field physics checked."""

from __future__ import annotations

import dataclasses
import math

import pytest
from click.testing import CliRunner

from umbilical_design.plant import file as plant_mod
from umbilical_design.app.cli import main
from umbilical_design.core.errors import ParameterError
from umbilical_design.core.schema import has_default
from umbilical_design.plant.file import load_plant, parse_plant_bytes, plant_from_dict, shipped_plant_bytes

from tests.conftest import REPO

SECTIONS = list(plant_mod._SECTIONS.items())
ALL_KEYS = [(name, f.name, f.metadata) for name, cls in SECTIONS for f in dataclasses.fields(cls)]
REQUIRED_KEYS = [(s, k, m) for s, k, m in ALL_KEYS if not has_default(m)]


@pytest.fixture()
def plant_doc(plant_doc):
    """The shipped plant file with every optional section written out (at its default), so the
    schema walks below reach their keys too."""
    from umbilical_design.core.schema import section_to_dict

    for name, default in plant_mod.OPTIONAL_SECTIONS.items():
        plant_doc.setdefault(name, section_to_dict(default))
    return plant_doc


def test_an_optional_section_left_out_takes_its_default(plant_doc):
    """[following] may be left out: the §5 defaults apply, and the plant's dict (a gain
    file's [plant] copy) leaves it out again, so older files stay byte-reproducible."""
    del plant_doc["following"]
    p = plant_mod.plant_from_dict(plant_doc)
    assert p.following == plant_mod.OPTIONAL_SECTIONS["following"]
    assert p.docking.pin_length_m == 0.097 and p.following.port_speed_m_s[1:3] == (0.05, 0.04)
    assert "following" not in p.to_dict()
    changed = p.replace(following=dataclasses.replace(p.following, pin_clear_margin_m=0.02))
    assert changed.to_dict()["following"]["pin_clear_margin_m"] == 0.02


def test_example_plant_is_the_shipped_rig():
    assert (REPO / "examples" / "plant.toml").read_bytes() == shipped_plant_bytes()


def test_shipped_rig_matches_table_1(plant):
    c = plant.cylinder
    assert c.piston_diameter_m == 0.040 and c.rod_diameter_m == 0.028
    assert c.stroke_m == pytest.approx(2 * 0.196)
    # erratum (docs/errata.md): l_max - l0 = 2*196 mm + 25 mm
    assert c.extended_length_m - c.retracted_length_m == pytest.approx(0.392 + 0.025, abs=1e-12)
    assert c.rod_side_area_m2 / c.cap_area_m2 == pytest.approx(0.51, abs=0.001)
    assert plant.supply.supply_pressure_pa == 14e6


@pytest.mark.parametrize("section,key,meta", REQUIRED_KEYS, ids=[f"{s}.{k}" for s, k, _ in REQUIRED_KEYS])
def test_every_missing_required_key_is_named(plant_doc, section, key, meta):
    del plant_doc[section][key]
    with pytest.raises(ParameterError) as exc:
        plant_from_dict(plant_doc)
    assert exc.value.field == f"{section}.{key}"
    assert "missing" in str(exc.value)


@pytest.mark.parametrize("section,key,meta", ALL_KEYS, ids=[f"{s}.{k}" for s, k, _ in ALL_KEYS])
def test_every_wrong_type_is_named(plant_doc, section, key, meta):
    plant_doc[section][key] = [1, 2] if meta["kind"] is str else "twelve"
    with pytest.raises(ParameterError) as exc:
        plant_from_dict(plant_doc)
    assert exc.value.field == f"{section}.{key}"


NUMERIC = [(s, k, m) for s, k, m in ALL_KEYS if m["kind"] is float]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("section,key,meta", NUMERIC, ids=[f"{s}.{k}" for s, k, _ in NUMERIC])
def test_every_non_finite_value_is_named(plant_doc, section, key, meta, bad):
    plant_doc[section][key] = bad
    with pytest.raises(ParameterError) as exc:
        plant_from_dict(plant_doc)
    assert exc.value.field == f"{section}.{key}"
    assert "finite" in str(exc.value)


BOUNDED = [(s, k, m) for s, k, m in NUMERIC if m["gt"] is not None or m["ge"] is not None]


@pytest.mark.parametrize("section,key,meta", BOUNDED, ids=[f"{s}.{k}" for s, k, _ in BOUNDED])
def test_every_value_below_range_is_named(plant_doc, section, key, meta):
    low = meta["gt"] if meta["gt"] is not None else meta["ge"]
    plant_doc[section][key] = low - 1.0 if meta["gt"] is None else low  # ge: below; gt: at the bound
    with pytest.raises(ParameterError) as exc:
        plant_from_dict(plant_doc)
    assert exc.value.field == f"{section}.{key}"
    assert "must be" in str(exc.value)


def test_unknown_key_and_section_are_named(plant_doc):
    plant_doc["cylinder"]["piston_diameter_mm"] = 40
    with pytest.raises(ParameterError, match=r"cylinder\.piston_diameter_mm.*unknown key"):
        plant_from_dict(plant_doc)
    del plant_doc["cylinder"]["piston_diameter_mm"]
    plant_doc["valves"] = {}
    with pytest.raises(ParameterError, match=r"valves.*unknown key"):
        plant_from_dict(plant_doc)


@pytest.mark.parametrize("section,key,value,match", [
    ("cylinder", "rod_diameter_m", 0.040, "below cylinder.piston_diameter_m"),
    ("cylinder", "rod_diameter_m", 0.050, "below cylinder.piston_diameter_m"),
    ("cylinder", "extended_length_m", 1.5, "must equal"),
    ("cylinder", "extended_length_m", 1.1, "must exceed"),
    ("cylinder", "design_position_m", 0.5, "stroke_m"),
    ("cylinder", "dead_volume_cap_m3", 0.0, "> 0"),
    ("supply", "supply_pressure_pa", 0.0, "> 0"),
    ("supply", "return_pressure_pa", 14e6, "below supply.supply_pressure_pa"),
    ("valve", "rated_pressure_drop_pa", 20e6, "must not exceed"),
    ("fluid", "bulk_modulus_pa", -7e8, "> 1e\\+06"),
    ("design", "cylinder_model", "double", "one of"),
])
def test_physically_impossible_values(plant_doc, section, key, value, match):
    plant_doc[section][key] = value
    with pytest.raises(ParameterError, match=match):
        plant_from_dict(plant_doc)


def test_schema_and_encoding():
    with pytest.raises(ParameterError, match="schema"):
        parse_plant_bytes(shipped_plant_bytes().replace(b"umbilical-plant/1", b"umbilical-plant/9"))
    with pytest.raises(ParameterError, match="UTF-8"):
        parse_plant_bytes(b"\xff\xfe schema")
    with pytest.raises(ParameterError, match="valid TOML"):
        parse_plant_bytes(b"[cylinder\n")


def test_load_plant_records_sha256(tmp_path):
    p = tmp_path / "rig.toml"
    p.write_bytes(shipped_plant_bytes())
    loaded = load_plant(p)
    import hashlib
    assert loaded.sha256 == hashlib.sha256(shipped_plant_bytes()).hexdigest()
    assert loaded.plant == load_plant(None).plant
    with pytest.raises(ParameterError, match="cannot be read"):
        load_plant(tmp_path / "missing.toml")


@pytest.mark.parametrize("mutation", [
    lambda d: d["cylinder"].pop("load_mass_kg"),
    lambda d: d["cylinder"].__setitem__("load_mass_kg", -3.0),
    lambda d: d["valve"].__setitem__("input_max_v", "ten"),
    lambda d: d["supply"].__setitem__("supply_pressure_pa", float("nan")),
])
def test_cli_bad_plant_exits_2_with_one_line(write_plant, plant_doc, mutation):
    mutation(plant_doc)
    path = write_plant(plant_doc)
    result = CliRunner().invoke(main, ["place-poles", "--plant", str(path)])
    assert result.exit_code == 2, result.output
    lines = [ln for ln in result.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("Error: ")
    assert "Traceback" not in result.output


LISTS = [(s, k, m) for s, k, m in ALL_KEYS if m["kind"] is list]


@pytest.mark.parametrize("section,key,meta", LISTS, ids=[f"{s}.{k}" for s, k, _ in LISTS])
def test_every_list_checks_length_and_elements(plant_doc, section, key, meta):
    good = list(plant_doc[section][key])
    plant_doc[section][key] = good[:-1]
    with pytest.raises(ParameterError) as exc:
        plant_from_dict(plant_doc)
    assert exc.value.field == f"{section}.{key}" and f"{meta['length']} finite numbers" in str(exc.value)
    plant_doc[section][key] = good[:2] + [math.nan] + good[3:]
    with pytest.raises(ParameterError) as exc:
        plant_from_dict(plant_doc)
    assert exc.value.field == f"{section}.{key}[2]"


def test_environment_range_order(plant_doc):
    plant_doc["environment"]["stiffness_min"][0] = 2e5
    with pytest.raises(ParameterError, match=r"stiffness_min\[0\].*must not exceed"):
        plant_from_dict(plant_doc)
