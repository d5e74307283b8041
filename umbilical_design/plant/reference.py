"""``docs/plant-reference.md``, generated from the plant sections' declarations: every key with
its unit, bounds, default (and its reason) and meaning. ``tests/plant/test_reference.py`` fails
when the committed page drifts from the declarations; ``python -m umbilical_design.app.generated``
rewrites it."""

from __future__ import annotations

import dataclasses
from typing import Any

from ..core.schema import NO_DEFAULT, Derived
from .defaults import format_value, required_keys
from .file import _SECTIONS, PLANT_SCHEMA


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def bounds_text(meta: Any) -> str:
    """A field's accepted values in words: ``> 0, < 2``; ``6 numbers, each >= 0``; ``"hold", "retract"``."""
    kind = meta["kind"]
    if meta["choices"]:
        return ", ".join(f'"{c}"' for c in meta["choices"])
    parts = [f"{op} {meta[k]:g}" for k, op in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")) if meta[k] is not None]
    rng = ", ".join(parts)
    if kind is list:
        n = f"{meta['length']} numbers" if meta["length"] is not None else "a list of numbers"
        return n + (f", each {rng}" if rng else "")
    if kind is bool:
        return "true, false"
    if kind is int:
        return "integer" + (f", {rng}" if rng else "")
    if kind is str:
        return "text"
    return rng or "any finite number"


def default_cell(meta: Any) -> str:
    """The default column: **required**, the value and its reason, or the derived rule."""
    d = meta.get("default", NO_DEFAULT)
    if d is NO_DEFAULT:
        return "**required**"
    if isinstance(d, Derived):
        return f"derived: {d.rule}"
    return f"`{format_value(d)}`: {meta['why']}"


def reference_markdown() -> str:
    """The plant-file reference page (Markdown)."""
    total = sum(len(dataclasses.fields(c)) for c in _SECTIONS.values())
    required = required_keys(_SECTIONS)
    derived = sum(1 for c in _SECTIONS.values() for f in dataclasses.fields(c)
                  if isinstance(f.metadata.get("default"), Derived))
    out = [
        "# Plant-file reference",
        "",
        "<!-- Generated from the declarations in umbilical_design/plant/sections/ by "
        "umbilical_design.plant.reference; do not edit: run `python -m umbilical_design.app.generated`. -->",
        "",
        f"Every key of a plant file (`schema = \"{PLANT_SCHEMA}\"`, with `rig` and `description`), section by "
        "section, in file order. SI units throughout; a unit `a | b` is the translational | rotational one of "
        "a six-axis list (x, y, z, roll, pitch, yaw).",
        "",
        f"Of the {total} keys, {len(required)} are **required**: the cylinder, supply, valve, loop rates, Stewart "
        "geometry and moving body, what `umbilical-design init` writes. The loader fills every other key a file "
        f"leaves out from its default: the shipped rig's value (`umbilical_design/data/rig.toml`, whose comments "
        f"give the full reasoning) or, for {derived} keys, a rule derived from other keys of the same file. A "
        "section may be left out when none of its keys is required. A gain file designed from a plant file "
        "lists the keys it left to their defaults (`provenance.plant_defaults`), and its `[plant]` copy holds "
        "every value used. Cross-field rules (e.g. the rod below the bore) are checked on load and named in "
        "the error.",
        "",
    ]
    for name, cls in _SECTIONS.items():
        summary = " ".join((cls.__doc__ or "").strip().split("\n\n")[0].split())
        out += [f"## [{name}]", "", summary, "", "| key | unit | accepted | default | meaning |", "|---|---|---|---|---|"]
        for f in dataclasses.fields(cls):
            m = f.metadata
            out.append("| " + " | ".join(_cell(x) for x in (
                f"`{f.name}`", m["unit"] or "-", bounds_text(m), default_cell(m), m["doc"])) + " |")
        out.append("")
    return "\n".join(out)
