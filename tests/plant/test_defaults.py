"""The plant file's declared defaults: each is the shipped rig's value (or its derived rule gives
it), the loader fills exactly the keys a file leaves out, and a complete file loads as before."""

from __future__ import annotations

import dataclasses

import pytest

from umbilical_design.core.errors import ParameterError
from umbilical_design.core.schema import NO_DEFAULT, Derived, coerce_value
from umbilical_design.plant import file as plant_mod
from umbilical_design.plant.defaults import declared, fill_defaults, required_keys
from umbilical_design.plant.file import default_plant, load_plant, plant_and_defaults

from tests.conftest import REPO

FIELDS = declared(plant_mod._SECTIONS)
DEFAULTED = [k for k, f in FIELDS.items() if f.metadata["default"] is not NO_DEFAULT]
DERIVED = [k for k in DEFAULTED if isinstance(FIELDS[k].metadata["default"], Derived)]
REQUIRED = required_keys(plant_mod._SECTIONS)
ENGINEER_SECTIONS = {"cylinder", "supply", "valve", "rates", "stewart", "body"}


def _get(doc, key):
    s, k = key.split(".")
    return doc[s][k]


def test_the_required_keys_are_the_rig_engineers_sections():
    assert {k.split(".")[0] for k in REQUIRED} == ENGINEER_SECTIONS
    assert len(REQUIRED) + len(DEFAULTED) == len(FIELDS) == 183


@pytest.mark.parametrize("key", DEFAULTED)
def test_every_default_is_the_shipped_rigs_value_and_has_a_reason(plant_doc, key):
    meta = FIELDS[key].metadata
    d = meta["default"]
    if isinstance(d, Derived):
        value = d.compute(*[coerce_value(i, _get(plant_doc, i), FIELDS[i].metadata) for i in d.inputs])
        assert d.rule and all(i in FIELDS for i in d.inputs)
    else:
        assert meta["why"] and len(meta["why"].splitlines()) == 1
        value = d
    value = coerce_value(key, value, meta)   # within its own bounds
    if key in plant_mod.LATER_KEYS:          # declared after the file was written: the value it meant
        assert key.split(".")[1] not in plant_doc[key.split(".")[0]] and value == plant_mod.LATER_KEYS[key]
        return
    assert value == coerce_value(key, _get(plant_doc, key), meta), f"{key}: default differs from data/rig.toml"


@pytest.mark.parametrize("key", DEFAULTED)
def test_a_key_left_out_takes_its_default_and_is_named(plant_doc, key):
    s, k = key.split(".")
    plant_doc.setdefault(s, {})
    plant_doc[s].pop(k, None)
    plant, defaulted = plant_and_defaults(plant_doc)
    assert plant == default_plant()
    assert (key in defaulted) is (key not in plant_mod.LATER_KEYS)   # a later key left out is what files meant
    # only that key, unless its whole (optional) section was absent from the shipped file
    assert set(defaulted) <= {key} | {x for x in DEFAULTED if x.split(".")[0] in plant_mod.OPTIONAL_SECTIONS}


def test_only_the_required_keys_load_to_the_shipped_rig(plant_doc):
    minimal = {k: plant_doc[k] for k in ("schema", "rig", "description")}
    for key in REQUIRED:
        s, k = key.split(".")
        minimal.setdefault(s, {})[k] = plant_doc[s][k]
    plant, defaulted = plant_and_defaults(minimal)
    assert plant == default_plant()
    assert list(defaulted) == [k for k in DEFAULTED if k not in plant_mod.LATER_KEYS]   # every other key, in file order


def test_a_complete_file_loads_as_before_with_nothing_defaulted():
    loaded = load_plant(REPO / "examples" / "plant.toml")
    assert loaded.defaulted == () and loaded.plant == default_plant()
    import hashlib
    assert loaded.sha256 == hashlib.sha256((REPO / "examples" / "plant.toml").read_bytes()).hexdigest()


@pytest.mark.parametrize("path", ["examples/section5/plant.toml", "examples/undecoupled/plant.toml"])
def test_the_shipped_variants_leave_out_only_whole_optional_sections(path):
    for key in load_plant(REPO / path).defaulted:
        assert key.split(".")[0] in plant_mod.OPTIONAL_SECTIONS


def test_a_derived_default_follows_its_inputs(plant_doc):
    plant_doc["rates"]["force_hz"] = 200.0
    del plant_doc["sensors"]["force_filter_hz"], plant_doc["runtime"]["force_timeout_s"]
    del plant_doc["cylinder"]["extended_length_m"]
    plant_doc["cylinder"]["stroke_m"] = 0.3
    del plant_doc["cylinder"]["design_position_m"]
    plant, defaulted = plant_and_defaults(plant_doc)
    assert plant.sensors.force_filter_hz == pytest.approx(80.0, rel=1e-15)     # 0.4 x 200 Hz
    assert plant.runtime.force_timeout_s == pytest.approx(0.015, rel=1e-15)    # three force periods
    assert plant.cylinder.extended_length_m == pytest.approx(1.2 + 0.3 + 0.025, rel=1e-15)
    assert plant.cylinder.design_position_m == pytest.approx(0.15, rel=1e-15)
    assert {"sensors.force_filter_hz", "runtime.force_timeout_s", "cylinder.extended_length_m",
            "cylinder.design_position_m"} == set(defaulted)


def test_a_derived_default_with_a_bad_input_names_the_input(plant_doc):
    plant_doc["rates"]["force_hz"] = "fast"
    del plant_doc["sensors"]["force_filter_hz"]
    with pytest.raises(ParameterError) as exc:
        plant_and_defaults(plant_doc)
    assert exc.value.field == "rates.force_hz"


def test_a_default_out_of_its_range_says_it_is_a_default(plant_doc):
    """A 19 m retracted leg with a 5 m stroke: the derived full length, 24.025 m, is beyond the
    declared 20 m; the error names the key and says the file left it to its default."""
    plant_doc["cylinder"].update(retracted_length_m=19.0, stroke_m=5.0)
    del plant_doc["cylinder"]["extended_length_m"], plant_doc["cylinder"]["design_position_m"]
    with pytest.raises(ParameterError) as exc:
        plant_and_defaults(plant_doc)
    assert exc.value.field == "cylinder.extended_length_m"
    assert "leaves it to its default" in str(exc.value) and "\n" not in str(exc.value)


def test_a_section_with_required_keys_left_out_names_them(plant_doc):
    del plant_doc["supply"]
    with pytest.raises(ParameterError) as exc:
        plant_and_defaults(plant_doc)
    assert exc.value.field == "supply"
    assert "supply_pressure_pa" in str(exc.value) and "missing section" in str(exc.value)


def test_a_section_of_defaults_only_may_be_left_out(plant_doc):
    for name in ("sensors", "vision", "docking", "compliance", "following", "workspace", "runtime"):
        plant_doc.pop(name, None)
    plant, defaulted = plant_and_defaults(plant_doc)
    assert plant == default_plant()
    assert "docking.chamfer_width_m" in defaulted and "vision.focal_length_px" in defaulted


def test_fill_defaults_leaves_a_bad_table_and_unknown_keys_to_the_loader(plant_doc):
    plant_doc["sensors"] = 3
    plant_doc["vision"]["zoom"] = 2.0
    full, _ = fill_defaults(plant_doc, plant_mod._SECTIONS)
    assert full["sensors"] == 3 and full["vision"]["zoom"] == 2.0
    with pytest.raises(ParameterError):
        plant_and_defaults(plant_doc)


def test_the_sections_keep_no_dataclass_default():
    """Code that builds a section names every field: the defaults are the file loader's."""
    for cls in plant_mod._SECTIONS.values():
        for f in dataclasses.fields(cls):
            assert f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
