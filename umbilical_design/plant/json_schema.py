"""The JSON Schema (draft 2020-12) of the plant file, from the sections' declarations
(``umbilical_design/data/schema/plant.schema.json`` is this, written by
``python -m umbilical_design.app.generated``)."""

from __future__ import annotations

from typing import Any

from ..core.json_schema import DRAFT, section_schema
from ..core.schema import NO_DEFAULT
from .file import _SECTIONS, PLANT_SCHEMA

PLANT_SCHEMA_ID = "urn:umbilical-design:schema:plant"


def plant_section_schemas() -> dict[str, Any]:
    """The plant file's top-level properties: ``schema``, ``rig``, ``description`` and every section."""
    props: dict[str, Any] = {
        "schema": {"const": PLANT_SCHEMA, "description": "the plant-file format"},
        "rig": {"type": "string", "description": "the rig's name"},
        "description": {"type": "string", "description": "one line on the rig"},
    }
    for name, cls in _SECTIONS.items():
        props[name] = section_schema(cls, with_defaults=True)
    return props


def plant_required() -> list[str]:
    """Top-level keys a plant file must hold: the header and every section with a required key."""
    import dataclasses

    return ["schema", "rig", "description"] + [
        name for name, cls in _SECTIONS.items()
        if any(f.metadata.get("default", NO_DEFAULT) is NO_DEFAULT for f in dataclasses.fields(cls))]


def plant_json_schema() -> dict[str, Any]:
    """The plant file's JSON Schema."""
    return {"$schema": DRAFT, "$id": PLANT_SCHEMA_ID, "title": f"umbilical-design plant file ({PLANT_SCHEMA})",
            "description": "One rig, SI units (key names carry the unit). Keys with a default may be left out: "
                           "the loader fills them (docs/plant-reference.md). Cross-field rules are the loader's.",
            "type": "object", "properties": plant_section_schemas(), "required": plant_required(),
            "additionalProperties": False}
