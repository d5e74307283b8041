"""Write the rig variants of docs/rig-variants.md: the shipped plant file with one field changed.

    python examples/variants/make_variants.py DIR

writes DIR/NAME.toml for every variant of :data:`VARIANTS`; each is then designed with
``umbilical-design design --plant DIR/NAME.toml --out OUT/NAME --quiet`` (``--nominal`` and
``--robust``). The edit is textual (the line ``key = value`` of the section), so every comment
and every other value of examples/plant.toml is kept as it is.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

PLANT = Path(__file__).resolve().parent.parent / "plant.toml"

VARIANTS: dict[str, tuple[str, str, str]] = {
    "bore-50mm": ("cylinder", "piston_diameter_m", "0.050"),
    "bore-63mm": ("cylinder", "piston_diameter_m", "0.063"),
    "supply-21mpa": ("supply", "supply_pressure_pa", "21.0e6"),
    "body-900kg": ("body", "mass_kg", "900.0"),
    "vision-15hz": ("rates", "vision_hz", "15.0"),
    "vision-latency-60ms": ("sensors", "vision_latency_s", "0.06"),
    "vision-latency-80ms": ("sensors", "vision_latency_s", "0.08"),
    "mount-stiff": ("docking", "mount_stiffness", "[1.0e5, 1.0e5, 1.0e5, 1.0e4, 1.0e4, 1.0e4]"),
}
"""name -> (section, key, the new value as TOML text)."""


def edit_field(text: str, section: str, key: str, value: str) -> str:
    """``text`` (a plant file) with ``[section] key`` set to ``value`` (TOML text); the line's
    trailing comment is dropped (it described the old value). Raises KeyError if absent."""
    head = re.search(rf"^\[{re.escape(section)}\]\s*$", text, flags=re.M)
    if head is None:
        raise KeyError(f"[{section}]")
    nxt = re.search(r"^\[", text[head.end():], flags=re.M)
    end = head.end() + (nxt.start() if nxt else len(text[head.end():]))
    body, n = re.subn(rf"^{re.escape(key)}\s*=.*$", f"{key} = {value}", text[head.end():end], count=1, flags=re.M)
    if n != 1:
        raise KeyError(f"[{section}] {key}")
    return text[:head.end()] + body + text[end:]


def main(out: str) -> None:
    base = PLANT.read_text(encoding="utf-8")
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    for name, (section, key, value) in VARIANTS.items():
        text = edit_field(base, section, key, value)
        text = text.replace('rig = "paper-table-1"', f'rig = "{name}"', 1)
        (folder / f"{name}.toml").write_text(text, encoding="utf-8")
        print(folder / f"{name}.toml")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: make_variants.py DIR")
    main(sys.argv[1])
