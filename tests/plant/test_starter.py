"""The starter plant file: exactly the required keys, each the shipped rig's value and marked so."""

from __future__ import annotations

import tomllib

from umbilical_design.plant import file as plant_mod
from umbilical_design.plant.defaults import required_keys
from umbilical_design.plant.file import default_plant, parse_plant_bytes
from umbilical_design.plant.starter import STARTER_RIG, starter_counts, starter_text


def test_the_starter_sets_exactly_the_required_keys():
    doc = tomllib.loads(starter_text())
    keys = [f"{s}.{k}" for s, table in doc.items() if isinstance(table, dict) for k in table]
    assert sorted(keys) == sorted(required_keys(plant_mod._SECTIONS))
    assert set(doc) - {"schema", "rig", "description"} == {"cylinder", "supply", "valve", "rates", "stewart", "body"}
    assert starter_counts() == (38 + 3, 183 + 3)


def test_the_starter_loads_to_the_shipped_rig_but_for_its_name():
    plant = parse_plant_bytes(starter_text().encode())
    assert plant.rig == STARTER_RIG
    assert plant.replace(rig="paper-table-1", description=default_plant().description) == default_plant()


def test_every_value_is_marked_as_the_shipped_rigs():
    for line in starter_text().splitlines():
        if "=" in line and not line.startswith("#") and line.split("=")[0].strip() not in ("schema", "rig",
                                                                                              "description"):
            assert "# shipped rig;" in line, line
    assert "left to their defaults" in starter_text()    # the sections say what else they hold
