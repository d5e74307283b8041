"""The JSON Schema (draft 2020-12) of the runtime-config document, generated from the
:class:`~umbilical_design.runtime.config.RuntimeConfig` fields' specs
(``runtime.config_spec``: type, fixed array length, bounds, unit, source, meaning).

The package ships the generated text at :data:`SCHEMA_RESOURCE` (a test holds it equal to
:func:`schema_text`); regenerate it after changing a field with
``python -m umbilical_design.app.export.runtime_schema``.

What the schema cannot say and the runtime's reader also checks (``runtime.config_json``):
``header.verification.checks_passed`` equals the number of checks listed, and
``header.config_sha256`` is the SHA-256 of the config object's canonical text.
"""

from __future__ import annotations

import json
from importlib import resources
from typing import Any

from ...runtime.config_json import FORMAT, GATE, HEADER_KEYS, SCHEMA_VERSION, VERIFICATION_KEYS
from ...runtime.config_spec import INFINITY, FieldSpec, field_specs

__all__ = ["SCHEMA_RESOURCE", "runtime_config_schema", "schema_text", "shipped_schema_text"]

SCHEMA_RESOURCE = f"data/schema/runtime-config.v{SCHEMA_VERSION}.schema.json"
"""The shipped schema, relative to the ``umbilical_design`` package."""

_BOUND_KEYWORD = {"gt": "exclusiveMinimum", "ge": "minimum", "lt": "exclusiveMaximum", "le": "maximum"}
_SHA256 = {"type": "string", "pattern": "^[0-9a-f]{64}$"}


def _description(spec: FieldSpec) -> str:
    unit = "no unit" if spec.unit == "-" else f"unit: {spec.unit}"
    text = f"{spec.doc} [{unit}]. From the gain file: {spec.source}."
    if spec.bounds_from:
        text += f" Bounds: {spec.bounds_from}."
    if spec.infinite:
        text += f' "{INFINITY}": +infinity.'
    return text


def _scalar(spec: FieldSpec) -> dict[str, Any]:
    out: dict[str, Any] = {"type": spec.kind}
    if spec.choices:
        out["enum"] = list(spec.choices)
    out.update({_BOUND_KEYWORD[k]: v for k, v in spec.bounds.items()})
    return out


def _property(spec: FieldSpec) -> dict[str, Any]:
    head: dict[str, Any] = {"description": _description(spec), "x-unit": spec.unit}
    if spec.length is not None:
        return head | {"type": "array", "minItems": spec.length, "maxItems": spec.length, "items": _scalar(spec)}
    if spec.infinite:
        return head | {"anyOf": [_scalar(spec), {"const": INFINITY}]}
    return head | _scalar(spec)


def _header() -> dict[str, Any]:
    verification = {
        "type": "object", "additionalProperties": False, "required": list(VERIFICATION_KEYS),
        "description": "The checks the gain file passed before it was exported: every check the runtime's "
                       "activation makes (check-gains' criteria, the coupled proof included).",
        "properties": {
            "gate": {"const": GATE},
            "passed": {"const": True},
            "checks_passed": {"type": "integer", "minimum": 1, "description": "The number of checks listed."},
            "checks": {"type": "array", "minItems": 1,
                       "items": {"type": "string", "minLength": 1}, "description": "The checks' names."}}}
    props = {
        "format": {"const": FORMAT},
        "schema_version": {"const": SCHEMA_VERSION},
        "package_version": {"type": "string", "minLength": 1, "description": "The umbilical-design version that "
                            "exported the file."},
        "units": {"const": "SI", "description": "Every number in SI units; each field's unit is in its "
                  "description (and x-unit)."},
        "gain_file_sha256": _SHA256 | {"description": "SHA-256 of the gain file's bytes."},
        "plant_sha256": _SHA256 | {"description": "SHA-256 of the plant file the gain file was designed from (its "
                                   "provenance)."},
        "config_sha256": _SHA256 | {"description": "SHA-256 of the config object as compact ASCII JSON (',' and ':' "
                                    "separators), keys in the order of this schema."},
        "verification": verification,
    }
    assert tuple(props) == HEADER_KEYS
    return {"type": "object", "additionalProperties": False, "required": list(HEADER_KEYS), "properties": props}


def runtime_config_schema() -> dict[str, Any]:
    """The schema of the document ``export GAINS --format json`` writes.

    Returns
    -------
    dict
        The JSON Schema (draft 2020-12): every config field required, no other key accepted.

    Examples
    --------
    >>> s = runtime_config_schema()
    >>> s["properties"]["config"]["properties"]["servo_period_s"]["exclusiveMinimum"]
    0.0
    """
    specs = field_specs()
    config = {"type": "object", "additionalProperties": False, "required": [s.name for s in specs],
              "description": "Every number the runtime's tick reads (RuntimeConfig), by field name.",
              "properties": {s.name: _property(s) for s in specs}}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": f"urn:umbilical-design:runtime-config:v{SCHEMA_VERSION}",
        "title": f"umbilical-design runtime configuration, schema version {SCHEMA_VERSION}",
        "description": "The runtime controller's configuration exported from a verified gain file "
                       "(umbilical-design export GAINS --format json). SI units throughout.",
        "type": "object", "additionalProperties": False, "required": ["header", "config"],
        "properties": {"header": _header(), "config": config},
    }


def schema_text() -> str:
    """:func:`runtime_config_schema` as the shipped file's text (indented, ASCII, final newline)."""
    return json.dumps(runtime_config_schema(), indent=2, ensure_ascii=True, allow_nan=False) + "\n"


def shipped_schema_text() -> str:
    """The schema file the package ships (:data:`SCHEMA_RESOURCE`)."""
    return resources.files("umbilical_design").joinpath(SCHEMA_RESOURCE).read_text(encoding="utf-8")


def main() -> None:
    """Write :func:`schema_text` over the shipped file (atomically)."""
    from ...core.atomic import write_text_atomic

    target = resources.files("umbilical_design").joinpath(SCHEMA_RESOURCE)
    write_text_atomic(str(target), schema_text())
    print(f"wrote {target}")


if __name__ == "__main__":
    main()
