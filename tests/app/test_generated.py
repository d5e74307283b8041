"""The generated files (the JSON Schemas shipped in the package, docs/plant-reference.md) equal
what the declarations generate, and the schemas accept the shipped files and refuse a one-field
mutation of each kind (wrong type, out of bounds, unknown key)."""

from __future__ import annotations

import copy
import json
import tomllib
from importlib import resources

import pytest

from umbilical_design.app.generated import GAINFILE_SCHEMA_FILE, PLANT_SCHEMA_FILE, generated_files, target
from umbilical_design.plant.starter import starter_text

from tests.conftest import REPO
from tests.json_schema_subset import errors

PLANT_FILES = ["examples/plant.toml", "examples/section5/plant.toml", "examples/undecoupled/plant.toml"]
GAIN_FILES = ["examples/gains.toml", "examples/section5/gains.toml", "examples/undecoupled/per_leg_only.toml"]


def _shipped_schema(name: str) -> dict:
    return json.loads(resources.files("umbilical_design").joinpath(name).read_text(encoding="utf-8"))


@pytest.mark.parametrize("name", sorted(generated_files()))
def test_every_generated_file_is_committed_as_generated(name):
    assert target(name).read_bytes() == generated_files()[name], (
        f"{name} differs from what the declarations generate: run `python -m umbilical_design.app.generated` "
        "and commit the result")


def test_the_schemas_are_package_data():
    pyproject = tomllib.loads((REPO / "pyproject.toml").read_text())
    globs = pyproject["tool"]["setuptools"]["package-data"]["umbilical_design"]
    assert "data/schema/*.json" in globs
    for name in (PLANT_SCHEMA_FILE, GAINFILE_SCHEMA_FILE):
        assert _shipped_schema(name)["$schema"] == "https://json-schema.org/draft/2020-12/schema"


@pytest.mark.parametrize("path", PLANT_FILES)
def test_the_shipped_plant_files_validate(path):
    doc = tomllib.loads((REPO / path).read_text())
    assert errors(doc, _shipped_schema(PLANT_SCHEMA_FILE)) == []


def test_the_starter_plant_file_validates():
    assert errors(tomllib.loads(starter_text()), _shipped_schema(PLANT_SCHEMA_FILE)) == []


@pytest.mark.parametrize("path", GAIN_FILES)
def test_the_shipped_gain_files_validate(path):
    doc = tomllib.loads((REPO / path).read_text())
    assert errors(doc, _shipped_schema(GAINFILE_SCHEMA_FILE)) == []


MUTATIONS = [
    ("wrong type", ("cylinder", "piston_diameter_m"), "forty mm", "not of type number"),
    ("wrong type (bool for a number)", ("sensors", "force_noise_n"), True, "not of type number"),
    ("wrong type (float for an integer)", ("runtime", "sensor_fault_ticks"), 3.5, "not of type integer"),
    ("out of bounds (exclusive)", ("cylinder", "piston_diameter_m"), 0.0, "exclusiveMinimum"),
    ("out of bounds (inclusive)", ("valve", "discharge_coefficient"), 1.5, "maximum"),
    ("out of bounds (list item)", ("docking", "port_mass"), [20.0, 20.0, -1.0, 0.5, 0.5, 0.5], "exclusiveMinimum"),
    ("wrong length", ("body", "cog_m"), [0.2, 0.0], "fewer than 3"),
    ("not a choice", ("runtime", "safe_stop"), "panic", "accepted"),
    ("unknown key", ("vision", "zoom_factor"), 2.0, "unknown key"),
]


@pytest.mark.parametrize("what,where,value,expect", MUTATIONS, ids=[m[0] for m in MUTATIONS])
def test_a_one_field_mutation_of_a_plant_file_fails(plant_doc, what, where, value, expect):
    schema = _shipped_schema(PLANT_SCHEMA_FILE)
    section, key = where
    plant_doc[section][key] = value
    found = errors(plant_doc, schema)
    assert len(found) == 1 and found[0].startswith(f"{section}.{key}") and expect in found[0], found


def test_a_plant_file_without_a_required_key_or_section_fails(plant_doc):
    schema = _shipped_schema(PLANT_SCHEMA_FILE)
    doc = copy.deepcopy(plant_doc)
    del doc["valve"]["input_max_v"]
    assert errors(doc, schema) == ["valve: required key 'input_max_v' missing"]
    del plant_doc["supply"]
    assert errors(plant_doc, schema) == ["(root): required key 'supply' missing"]
    del plant_doc["sensors"]                       # every key defaulted: the section may go
    assert errors(plant_doc, schema) == ["(root): required key 'supply' missing"]


GAIN_MUTATIONS = [
    ("wrong type", ("hydraulic", "k_df"), "big", "not of type number"),
    ("unknown key", ("impedance", "colour"), "red", "unknown key"),
    ("bad digest", ("provenance", "plant_sha256"), "abc", "does not match"),
    ("unknown defaulted key", ("provenance", "plant_defaults"), ["sensors.nonsense"], "accepted"),
    ("a plant-copy key out of bounds", ("plant", "cylinder"), None, "exclusiveMinimum"),
]


@pytest.mark.parametrize("what,where,value,expect", GAIN_MUTATIONS, ids=[m[0] for m in GAIN_MUTATIONS])
def test_a_one_field_mutation_of_a_gain_file_fails(what, where, value, expect):
    schema = _shipped_schema(GAINFILE_SCHEMA_FILE)
    doc = tomllib.loads((REPO / "examples" / "gains.toml").read_text())
    section, key = where
    if section == "plant":
        doc["plant"]["cylinder"]["stroke_m"] = -0.1
    else:
        doc[section][key] = value
    found = errors(doc, schema)
    assert len(found) == 1 and expect in found[0], found


def test_the_gain_files_design_sections_hold_every_key():
    """The gain file has no defaults: a design section's key left out fails its schema."""
    schema = _shipped_schema(GAINFILE_SCHEMA_FILE)
    doc = tomllib.loads((REPO / "examples" / "gains.toml").read_text())
    del doc["runtime"]["force_timeout_s"]            # a plant default, but not in a gain file
    assert errors(doc, schema) == ["runtime: required key 'force_timeout_s' missing"]
