"""JSON Schema (draft 2020-12) of a declared section: the editor's view of the same declarations
:func:`~.schema.load_section` enforces (type, list length, bounds, choices, unknown keys).

What a schema cannot say -- the cross-field rules (``rod < bore``), the ``2**53`` integer cap,
a derived default's value -- stays with the loader; the schema says what an editor can check
key by key.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from .schema import NO_DEFAULT, Derived

DRAFT = "https://json-schema.org/draft/2020-12/schema"


def _bounds(meta: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, word in (("gt", "exclusiveMinimum"), ("ge", "minimum"), ("lt", "exclusiveMaximum"), ("le", "maximum")):
        if meta.get(key) is not None:
            out[word] = meta[key]
    return out


def field_schema(meta: Mapping[str, Any], *, with_default: bool) -> dict[str, Any]:
    """The schema of one declared field; ``with_default`` adds its default (and reason) when it
    has one (the plant file's loader fills it; the gain file's does not)."""
    kind = meta["kind"]
    unit = meta["unit"]
    text = meta["doc"] + (f" [{unit}]" if unit not in ("", "1") else "")
    out: dict[str, Any]
    if kind is float:
        out = {"type": "number", **_bounds(meta)}
    elif kind is int:
        out = {"type": "integer", **_bounds(meta)}
    elif kind is bool:
        out = {"type": "boolean"}
    elif kind is str:
        out = {"type": "string"}
        if meta["choices"]:
            out["enum"] = list(meta["choices"])
    elif kind is list:
        out = {"type": "array", "items": {"type": "number", **_bounds(meta)}}
        if meta["length"] is not None:
            out["minItems"] = out["maxItems"] = meta["length"]
    else:  # pragma: no cover - programming error
        raise TypeError(f"undeclared kind {kind!r}")
    default = meta.get("default", NO_DEFAULT)
    if with_default and isinstance(default, Derived):
        text += f". Default: derived, {default.rule}"
    elif with_default and default is not NO_DEFAULT:
        out["default"] = list(default) if isinstance(default, tuple) else default
        text += f". Default: {meta['why']}"
    out["description"] = text
    return out


def section_schema(cls: type, *, with_defaults: bool, title: str | None = None) -> dict[str, Any]:
    """The schema of a section dataclass: an object of exactly its declared keys; required are
    those without a default (every key when ``with_defaults`` is False)."""
    props = {}
    required = []
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        props[f.name] = field_schema(f.metadata, with_default=with_defaults)
        if not with_defaults or f.metadata.get("default", NO_DEFAULT) is NO_DEFAULT:
            required.append(f.name)
    out: dict[str, Any] = {"type": "object"}
    summary = " ".join((cls.__doc__ or "").strip().split("\n\n")[0].split())
    if title or summary:
        out["description"] = title or summary
    out["properties"] = props
    if required:
        out["required"] = required
    out["additionalProperties"] = False
    return out
