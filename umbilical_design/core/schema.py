"""Declared parameter schemas: one place for each field's unit, meaning and bounds.

A section of a TOML file is a frozen dataclass whose fields are declared with :func:`param`.
:func:`load_section` builds it strictly from a mapping (unknown keys, missing keys, wrong
types, non-finite or out-of-range values are refused by name) and :func:`check_bounds`
re-checks an instance built in code, so both routes share the same rules.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from typing import Any, TypeVar

from .errors import ParameterError

T = TypeVar("T")

ErrorFactory = Callable[[str, object, str], Exception]


class _NoDefault:
    """The marker of a field a file must set (no default)."""

    def __repr__(self) -> str:
        return "NO_DEFAULT"


NO_DEFAULT: Any = _NoDefault()
"""``param(default=...)`` of a field without a default: a file must set it."""


@dataclasses.dataclass(frozen=True)
class Derived:
    """A default computed from other keys of the same file, where that is the physics.

    ``inputs`` are ``"section.key"`` names; ``rule`` says the formula in words (the reference
    and the JSON Schema print it); ``compute`` takes the inputs' values, in order, checked
    against their own declarations.
    """

    rule: str
    inputs: tuple[str, ...]
    compute: Callable[..., Any]


def derived(rule: str, *inputs: str, compute: Callable[..., Any]) -> Derived:
    """A :class:`Derived` default: ``param(default=derived("2 x a.b", "a.b", compute=lambda b: 2 * b))``."""
    return Derived(rule=rule, inputs=inputs, compute=compute)


def param(*, unit: str, doc: str, gt: float | None = None, ge: float | None = None,
          lt: float | None = None, le: float | None = None,
          choices: tuple[str, ...] | None = None, kind: type = float,
          length: int | None = None, default: Any = NO_DEFAULT, why: str | None = None) -> Any:
    """Declare a parameter field.

    Parameters
    ----------
    unit
        SI unit in words (``"m"``, ``"Pa"``, ``"1"`` for dimensionless, ``""`` for text).
    doc
        One-line meaning.
    gt, ge, lt, le
        Bounds (strict and inclusive).
    choices
        Accepted strings for a text field.
    kind
        ``float``, ``int``, ``bool``, ``str`` or ``list`` (a list of floats; ``length`` fixes it).
    default
        What a loader that fills defaults (the plant file's) takes when a file leaves the key
        out: a value, or a :func:`derived` rule. The dataclass itself keeps no default (code
        that builds a section names every field). :data:`NO_DEFAULT`: the file must set it.
    why
        One line: where the default comes from (required with a value; a derived default's
        rule is its reason).
    """
    if default is not NO_DEFAULT and not isinstance(default, Derived) and not why:
        raise TypeError(f"param({doc!r}): a default needs its reason (why=...)")  # pragma: no cover
    meta = {"unit": unit, "doc": doc, "gt": gt, "ge": ge, "lt": lt, "le": le,
            "choices": choices, "kind": kind, "length": length, "default": default, "why": why}
    return dataclasses.field(metadata=meta)


def has_default(meta: Mapping[str, Any]) -> bool:
    """Whether a declared field has a default (a value or a derived rule)."""
    return meta.get("default", NO_DEFAULT) is not NO_DEFAULT


def accepted_range(meta: Mapping[str, Any]) -> str:
    """Human-readable accepted range of a declared field."""
    if meta["choices"]:
        return "must be one of " + ", ".join(repr(c) for c in meta["choices"])
    parts = []
    if meta["gt"] is not None:
        parts.append(f"> {meta['gt']:g}")
    if meta["ge"] is not None:
        parts.append(f">= {meta['ge']:g}")
    if meta["lt"] is not None:
        parts.append(f"< {meta['lt']:g}")
    if meta["le"] is not None:
        parts.append(f"<= {meta['le']:g}")
    unit = f" [{meta['unit']}]" if meta["unit"] not in ("", "1") else ""
    kind = {float: "a finite number", int: "an integer", bool: "true or false",
            str: "a string", list: "a list of finite numbers"}[meta["kind"]]
    if meta["kind"] is list and meta["length"] is not None:
        kind = f"a list of {meta['length']} finite numbers"
    return "must be " + kind + (" " + " and ".join(parts) if parts else "") + unit


def _check_number(name: str, value: Any, meta: Mapping[str, Any], err: ErrorFactory) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise err(name, value, accepted_range(meta))
    if isinstance(value, int) and abs(value) > 2**53:  # beyond float range (or exact float integers)
        raise err(name, value, accepted_range(meta) + " (an integer this large is out of range)")
    if not math.isfinite(value):
        raise err(name, value, accepted_range(meta))
    v = float(value)
    if ((meta["gt"] is not None and not v > meta["gt"])
            or (meta["ge"] is not None and not v >= meta["ge"])
            or (meta["lt"] is not None and not v < meta["lt"])
            or (meta["le"] is not None and not v <= meta["le"])):
        raise err(name, value, accepted_range(meta))
    return v


def coerce_value(name: str, value: Any, meta: Mapping[str, Any],
                 err: ErrorFactory = ParameterError) -> Any:
    """Check one value against its declaration and return it in its canonical type."""
    kind = meta["kind"]
    if kind is float:
        return _check_number(name, value, meta, err)
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise err(name, value, accepted_range(meta))
        _check_number(name, value, meta, err)
        return int(value)
    if kind is bool:
        if not isinstance(value, bool):
            raise err(name, value, accepted_range(meta))
        return value
    if kind is str:
        if not isinstance(value, str):
            raise err(name, value, accepted_range(meta))
        if meta["choices"] and value not in meta["choices"]:
            raise err(name, value, accepted_range(meta))
        return value
    if kind is list:
        if not isinstance(value, (list, tuple)):
            raise err(name, value, accepted_range(meta))
        if meta["length"] is not None and len(value) != meta["length"]:
            raise err(name, value, accepted_range(meta))
        return tuple(_check_number(f"{name}[{i}]", v, meta, err) for i, v in enumerate(value))
    raise TypeError(f"undeclared kind {kind!r}")  # pragma: no cover - programming error


def load_section(cls: type[T], mapping: Any, prefix: str,
                 err: ErrorFactory = ParameterError) -> T:
    """Build dataclass ``cls`` strictly from ``mapping`` (a TOML table).

    Raises ``err(field, value, accepted)`` for a table that is not a table, an unknown key, a
    missing key, a wrong type, a non-finite or an out-of-range value.
    """
    if not isinstance(mapping, Mapping):
        raise err(prefix.rstrip("."), type(mapping).__name__, "must be a table")
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    for key in mapping:
        if key not in fields:
            raise err(f"{prefix}{key}", mapping[key],
                      "unknown key; accepted keys: " + ", ".join(fields))
    values = {}
    for name, f in fields.items():
        if name not in mapping:
            raise err(f"{prefix}{name}", None, "missing; " + accepted_range(f.metadata))
        values[name] = coerce_value(f"{prefix}{name}", mapping[name], f.metadata, err)
    return cls(**values)


def check_bounds(obj: Any, prefix: str, err: ErrorFactory = ParameterError) -> None:
    """Re-check every declared field of a dataclass instance (for instances built in code)."""
    for f in dataclasses.fields(obj):
        if "kind" in f.metadata:
            coerce_value(f"{prefix}{f.name}", getattr(obj, f.name), f.metadata, err)


def section_to_dict(obj: Any) -> dict[str, Any]:
    """A dataclass section as a plain TOML-ready dict (tuples become lists)."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        out[f.name] = list(v) if isinstance(v, tuple) else v
    return out


def literal_defaults(cls: type) -> dict[str, Any]:
    """The declared value defaults of dataclass ``cls`` (derived ones left out), by field name."""
    out = {}
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        d = f.metadata.get("default", NO_DEFAULT)
        if d is not NO_DEFAULT and not isinstance(d, Derived):
            out[f.name] = d
    return out
