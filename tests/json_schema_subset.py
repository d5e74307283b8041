"""A validator for the subset of JSON Schema (draft 2020-12) the package's schemas use.

It refuses a schema keyword outside that subset, so a generator that starts emitting one fails
the tests until the validator learns it (the schemas stay checkable here without a dependency).
"""

from __future__ import annotations

import re
from typing import Any

ANNOTATIONS = {"$schema", "$id", "title", "description", "default"}
ASSERTIONS = {"type", "const", "enum", "properties", "required", "additionalProperties", "items", "minItems",
              "maxItems", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "pattern", "uniqueItems"}


def _type_ok(value: Any, t: str) -> bool:
    if t == "object":
        return isinstance(value, dict)
    if t == "array":
        return isinstance(value, list)
    if t == "string":
        return isinstance(value, str)
    if t == "boolean":
        return isinstance(value, bool)
    if t == "integer":
        return isinstance(value, int) and not isinstance(value, bool)
    if t == "number":
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    raise ValueError(f"type {t!r} outside the subset")


def errors(value: Any, schema: dict, path: str = "") -> list[str]:
    """Every violation of ``schema`` by ``value``, as ``"path: what"`` lines (empty: valid)."""
    unknown = set(schema) - ANNOTATIONS - ASSERTIONS
    if unknown:
        raise ValueError(f"{path or '(root)'}: schema keyword(s) outside the subset: {sorted(unknown)}")
    out: list[str] = []
    where = path or "(root)"
    if "type" in schema and not _type_ok(value, schema["type"]):
        return [f"{where}: {value!r} is not of type {schema['type']}"]
    if "const" in schema and value != schema["const"]:
        out.append(f"{where}: {value!r} is not {schema['const']!r}")
    if "enum" in schema and value not in schema["enum"]:
        out.append(f"{where}: {value!r} is not one of the {len(schema['enum'])} accepted")
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        for key, ok in (("minimum", lambda v, b: v >= b), ("maximum", lambda v, b: v <= b),
                        ("exclusiveMinimum", lambda v, b: v > b), ("exclusiveMaximum", lambda v, b: v < b)):
            if key in schema and not ok(value, schema[key]):
                out.append(f"{where}: {value!r} violates {key} {schema[key]!r}")
    if isinstance(value, str) and "pattern" in schema and not re.search(schema["pattern"], value):
        out.append(f"{where}: {value!r} does not match {schema['pattern']!r}")
    if isinstance(value, list):
        if "minItems" in schema and len(value) < schema["minItems"]:
            out.append(f"{where}: {len(value)} items, fewer than {schema['minItems']}")
        if "maxItems" in schema and len(value) > schema["maxItems"]:
            out.append(f"{where}: {len(value)} items, more than {schema['maxItems']}")
        if schema.get("uniqueItems") and len({repr(v) for v in value}) != len(value):
            out.append(f"{where}: items are not unique")
        if "items" in schema:
            for i, v in enumerate(value):
                out += errors(v, schema["items"], f"{path}[{i}]")
    if isinstance(value, dict):
        props = schema.get("properties", {})
        for key in schema.get("required", []):
            if key not in value:
                out.append(f"{where}: required key {key!r} missing")
        for key, v in value.items():
            sub = f"{path}.{key}" if path else key
            if key in props:
                out += errors(v, props[key], sub)
            elif schema.get("additionalProperties") is False:
                out.append(f"{sub}: unknown key")
    return out
