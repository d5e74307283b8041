"""The list of the [plant] numbers the runtime reads is the runtime's: every [plant] key a
RuntimeConfig field names as its source is in it, and every [plant] value whose change changes
the configuration is in it (a perturbation of each leaf of the shipped file's copy)."""

from __future__ import annotations

import copy
import dataclasses
import re

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.plant.file import plant_and_defaults, plant_keys
from umbilical_design.runtime.config import RuntimeConfig, field_table
from umbilical_design.verify.fields import BOUNDED, NOT_REVERIFIED
from umbilical_design.verify.unchecked import RUNTIME_PLANT_FIELDS, unchecked_without_plant

from tests.conftest import REPO

FIELDS = set(RUNTIME_PLANT_FIELDS)


def test_every_plant_key_a_config_field_names_is_listed():
    named = set()
    for _, _, source, _ in field_table():
        for section, keys in re.findall(r"\[plant\.(\w+)\]((?:\s*\w+(?:\s*[,+-]\s*\w+)*)?)", source):
            for key in re.findall(r"[a-z_]+_(?:m|kg|pa|hz|n|s|rad|px|m2|m3|m_s|rad_s|kg_m2|m_s2|n_s_per_m)\b|"
                                  r"enabled|front_accelerometer|latched_\w+|tracker_discount|free_tracker_discount",
                                  keys):
                named.add(f"plant.{section}.{key}")
    keys = {f"plant.{k}" for k in plant_keys()}          # (not the derived ones: cap_area_m2 of the diameter)
    assert len(named & keys) > 30 and named & keys <= FIELDS, sorted((named & keys) - FIELDS)
    assert FIELDS <= keys, sorted(FIELDS - keys)


def _leaves(d, prefix=""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _leaves(v, f"{prefix}{k}.")
        else:
            yield prefix + k, v


def _bump(v):
    if isinstance(v, bool):
        return not v
    if isinstance(v, (int, float)):
        return v * 1.013 + (1e-3 if v == 0 else 0.0)
    if isinstance(v, list):
        return [_bump(x) for x in v]
    return v


def test_every_plant_value_that_changes_the_configuration_is_listed():
    for path in (REPO / "examples" / "gains.toml", REPO / "examples" / "section5" / "gains.toml"):
        gf = load_gainfile(path)
        base = RuntimeConfig.from_gain_file(gf)
        doc = gf.plant.to_dict()
        found = set()
        for key, value in _leaves(doc):
            if _bump(value) == value:
                continue
            d = copy.deepcopy(doc)
            *parents, leaf = key.split(".")
            t = d
            for p in parents:
                t = t[p]
            t[leaf] = _bump(value)
            try:
                plant, _ = plant_and_defaults(d, source="perturbed")
            except ValueError:
                continue                          # (not a valid plant alone: a consistency the loader holds)
            try:
                changed = RuntimeConfig.from_gain_file(dataclasses.replace(gf, plant=plant)) != base
            except (ValueError, ArithmeticError):
                changed = True
            if changed:
                found.add(f"plant.{key}")
        assert len(found) > 30 and found <= FIELDS, sorted(found - FIELDS)


def test_the_unchecked_are_those_no_check_holds_to_a_recomputation():
    unchecked = dict(unchecked_without_plant())
    for name in RUNTIME_PLANT_FIELDS:
        listed = any(name == k or name.startswith(k + ".") for k in (*NOT_REVERIFIED, *BOUNDED))
        assert (name in unchecked) == listed, name
    assert {"plant.vision.camera_position_m", "plant.vision.port_in_target_m", "plant.docking.connector_face_m",
            "plant.body.front_mass_kg"} <= set(unchecked)
    assert all(why and why != "as above" for why in unchecked.values())
