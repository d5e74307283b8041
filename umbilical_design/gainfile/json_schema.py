"""The JSON Schema (draft 2020-12) of the gain file, from the same declarations as its loader
(``umbilical_design/data/schema/gainfile.schema.json`` is this). Its ``[plant]`` copy is a plant
file (the plant schema's properties); its design sections hold every key (no defaults)."""

from __future__ import annotations

from typing import Any

from ..core.json_schema import DRAFT, section_schema
from ..plant.file import plant_keys
from ..plant.json_schema import plant_required, plant_section_schemas
from .file import DESIGN_SECTIONS, GAIN_SCHEMA
from .sections import SectionProvenance

GAINFILE_SCHEMA_ID = "urn:umbilical-design:schema:gainfile"


def gainfile_json_schema() -> dict[str, Any]:
    """The gain file's JSON Schema."""
    prov_props: dict[str, Any] = {
        "tool_version": {"type": "string", "description": "umbilical-design version that wrote the file"},
        "plant_sha256": {"type": "string", "pattern": "^[0-9a-f]{64}$",
                         "description": "SHA-256 of the plant file's bytes the design used"},
        "plant_source": {"type": "string", "description": "where that plant file was read from"},
        "plant_defaults": {"type": "array", "minItems": 1, "uniqueItems": True,
                           "items": {"enum": plant_keys()},
                           "description": "the plant keys the plant file left out and its loader filled from "
                                          "their declared defaults (absent: none)"},
    }
    for name in DESIGN_SECTIONS:
        prov_props[name] = section_schema(SectionProvenance, with_defaults=False,
                                          title=f"who wrote [{name}], and when")
    props: dict[str, Any] = {
        "schema": {"const": GAIN_SCHEMA, "description": "the gain-file format"},
        "provenance": {"type": "object", "properties": prov_props,
                       "required": ["tool_version", "plant_sha256", "plant_source"], "additionalProperties": False},
        "plant": {"type": "object", "description": "a full copy of the plant the design used",
                  "properties": plant_section_schemas(), "required": plant_required(), "additionalProperties": False},
    }
    for name, cls in DESIGN_SECTIONS.items():
        props[name] = section_schema(cls, with_defaults=False)
    return {"$schema": DRAFT, "$id": GAINFILE_SCHEMA_ID, "title": f"umbilical-design gain file ({GAIN_SCHEMA})",
            "description": "Written by the design commands; check-gains re-derives every figure. Sections other "
                           "than provenance and plant are optional at load; check-gains decides what is complete.",
            "type": "object", "properties": props, "required": ["schema", "provenance", "plant"],
            "additionalProperties": False}
