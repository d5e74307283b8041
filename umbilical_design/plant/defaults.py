"""The plant file's defaults: what the loader fills in for the keys a file leaves out.

Every key of a plant section that a rig engineer need not set first declares a ``default`` (and
its reason) with :func:`~umbilical_design.core.schema.param`: the shipped rig's value
(``data/rig.toml``), or a :func:`~umbilical_design.core.schema.derived` rule over other keys
of the same file where that is the physics (the leg's full length from its stroke, the force
plate's anti-aliasing corner from the force rate). :func:`fill_defaults` completes a parsed
document before the strict section loader sees it, so a file that sets every key loads
exactly as it always did, and the keys it filled are returned (the gain file records them).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from ..core.errors import ParameterError
from ..core.schema import NO_DEFAULT, Derived, coerce_value


def declared(sections: Mapping[str, type]) -> dict[str, dataclasses.Field]:
    """Every declared key of ``sections`` as ``"section.key"`` -> its field, in file order."""
    return {f"{name}.{f.name}": f for name, cls in sections.items() for f in dataclasses.fields(cls)}


def required_keys(sections: Mapping[str, type]) -> list[str]:
    """The ``"section.key"`` names without a default: what a plant file must set."""
    return [k for k, f in declared(sections).items() if f.metadata.get("default", NO_DEFAULT) is NO_DEFAULT]


def fill_defaults(doc: Mapping[str, Any], sections: Mapping[str, type]) -> tuple[dict[str, Any], tuple[str, ...]]:
    """``doc`` with every absent key that has a default filled in, and the keys filled.

    Value defaults first, then the derived ones, each from its inputs as the file gives them or
    as filled (in rounds, so a rule may read another default). A section the file leaves out is
    filled only when none of its keys is required (otherwise the strict loader names it
    missing); a section that is not a table, and unknown keys, are left for the loader to refuse.

    Raises
    ------
    ParameterError
        A derived default's input is out of its declared range (named, as the loader would).
    """
    out: dict[str, Any] = dict(doc)
    fields = declared(sections)
    filled: list[str] = []
    pending: list[str] = []
    for name, cls in sections.items():
        table = doc.get(name)
        own = [f for f in dataclasses.fields(cls)]
        if table is None:
            if any(f.metadata.get("default", NO_DEFAULT) is NO_DEFAULT for f in own):
                continue
            table = {}
        if not isinstance(table, Mapping):
            continue
        table = dict(table)
        for f in own:
            if f.name in table:
                continue
            d = f.metadata.get("default", NO_DEFAULT)
            if d is NO_DEFAULT:
                continue
            if isinstance(d, Derived):
                pending.append(f"{name}.{f.name}")
            else:
                table[f.name] = list(d) if isinstance(d, tuple) else d
                filled.append(f"{name}.{f.name}")
        out[name] = table
    while pending:
        ready = [k for k in pending if all(_present(out, i) for i in fields[k].metadata["default"].inputs)]
        if not ready:        # an input missing altogether: the loader names it
            break
        for key in ready:
            rule: Derived = fields[key].metadata["default"]
            args = [coerce_value(i, _get(out, i), fields[i].metadata, ParameterError) for i in rule.inputs]
            section, name = key.split(".", 1)
            value = rule.compute(*args)
            out[section][name] = list(value) if isinstance(value, tuple) else value
            filled.append(key)
            pending.remove(key)
    order = list(fields)
    return out, tuple(sorted(filled, key=order.index))


def _present(doc: Mapping[str, Any], key: str) -> bool:
    section, name = key.split(".", 1)
    table = doc.get(section)
    return isinstance(table, Mapping) and name in table


def _get(doc: Mapping[str, Any], key: str) -> Any:
    section, name = key.split(".", 1)
    return doc[section][name]


def default_text(field: dataclasses.Field) -> str:
    """A field's default in words: the value and its reason, or the derived rule."""
    d = field.metadata.get("default", NO_DEFAULT)
    if d is NO_DEFAULT:
        return "required"
    if isinstance(d, Derived):
        return f"derived: {d.rule}"
    return f"{format_value(d)} ({field.metadata['why']})"


def format_value(value: Any) -> str:
    """A value as TOML writes it (``true``, ``0.05``, ``[1.0, 2.0]``, ``"hold"``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, float):
        return repr(value)
    return str(value)
