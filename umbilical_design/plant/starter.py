"""The starter plant file ``umbilical-design init`` writes: the keys a rig engineer must set,
pre-filled with the shipped rig's values and marked so, and nothing else.

Its sections are those with a required key (:func:`~.defaults.required_keys`): the cylinder,
the supply, the valve, the loop rates, the Stewart geometry and the moving body. Every other
key is left to the loader's declared default (:mod:`.defaults`); the keys of these sections
that have one are named in a comment under their section, so the engineer sees what else the
section holds. The text loads (:func:`~.file.plant_from_dict`) to the shipped rig but for
``rig`` and ``description``.
"""

from __future__ import annotations

import dataclasses
import textwrap

from ..core.safe_input import parse_toml_input
from ..core.schema import NO_DEFAULT
from .defaults import default_text, format_value
from .file import _SECTIONS, PLANT_SCHEMA, shipped_plant_bytes

STARTER_RIG = "my-rig"
STARTER_DESCRIPTION = "My rig: every value below is still the shipped rig's until set"

_HEADER = """\
# umbilical-design plant file: one rig, SI units throughout (the key names carry the unit).
#
# Written by `umbilical-design init`. It holds only the values a rig engineer must set -- the
# cylinder, the supply, the valve, the loop rates, the Stewart geometry and the moving body --
# and EVERY ONE IS STILL THE SHIPPED RIG'S VALUE (the paper's Table 1 cylinder at the 14 MPa
# supply of its section 5), marked "shipped rig" below: replace each with your rig's.
#
# Every other key (sensors, vision intrinsics, guide pins and chamfer friction, the docking
# scenario, compliance, following, limits, runtime, workspace, impedance targets ...) is left
# out: the loader fills it from its documented default, the shipped rig's value or a rule
# derived from the keys below. docs/plant-reference.md lists every key with its unit, bounds,
# default and reason; to override a default, add its section and key here. A gain file designed
# from this file lists the keys it left to their defaults (provenance.plant_defaults).
"""


def starter_text() -> str:
    """The starter plant file (UTF-8 TOML text)."""
    shipped = parse_toml_input(shipped_plant_bytes(), source="<shipped rig>")
    lines = [_HEADER, f'schema = "{PLANT_SCHEMA}"',
             f"rig = {format_value(STARTER_RIG)}                  # your rig's name (any text)",
             f"description = {format_value(STARTER_DESCRIPTION)}", ""]
    for name, cls in _SECTIONS.items():
        fields = dataclasses.fields(cls)
        required = [f for f in fields if f.metadata.get("default", NO_DEFAULT) is NO_DEFAULT]
        if not required:
            continue
        summary = " ".join((cls.__doc__ or name).strip().split("\n\n")[0].split())
        lines.extend(textwrap.wrap(summary, width=100, initial_indent="# ", subsequent_indent="# "))
        lines.append(f"[{name}]")
        width = max(len(f"{f.name} = {format_value(shipped[name][f.name])}") for f in required)
        for f in required:
            assignment = f"{f.name} = {format_value(shipped[name][f.name])}"
            unit = f" [{f.metadata['unit']}]" if f.metadata["unit"] not in ("", "1") else ""
            lines.append(f"{assignment:<{width}}  # shipped rig;{unit} {f.metadata['doc']}")
        rest = [f for f in fields if f not in required]
        if rest:
            lines.append("# left to their defaults (add the key to set it):")
            lines.extend(f"#   {f.name}: {default_text(f)}" for f in rest)
        lines.append("")
    return "\n".join(lines)


def starter_counts() -> tuple[int, int]:
    """(keys the starter file sets, keys a complete plant file has), ``schema``, ``rig`` and
    ``description`` counted in both."""
    required = sum(1 for cls in _SECTIONS.values() for f in dataclasses.fields(cls)
                   if f.metadata.get("default", NO_DEFAULT) is NO_DEFAULT)
    total = sum(len(dataclasses.fields(cls)) for cls in _SECTIONS.values())
    return required + 3, total + 3
