"""Each :class:`~.config.RuntimeConfig` field as a serialised value: its JSON type, its fixed
array length, its bounds, its unit and meaning -- one spec per field, in field order.

The spec is what the JSON route shares between its three users: the exporter writes each value
as its spec says (:mod:`.config_json`), the strict reader refuses any value its spec does not
accept, and the JSON Schema shipped with the package is generated from it
(``app.export.runtime_schema``), so the schema and the reader cannot disagree.

Where the bounds come from:

- a field copied from one gain-file key (its ``source`` metadata is exactly ``[section] key``
  or ``[plant.section] key``) takes that key's declared bounds and choices (``core.schema``);
- a field computed from keys has the bound :data:`DERIVED_BOUNDS` states, each with the
  reason it follows from config.py's formula and the keys' bounds;
- any other field has no bound (its type and length only).
"""

from __future__ import annotations

import dataclasses
import math
import re
import typing
from dataclasses import dataclass

from ..gainfile.file import DESIGN_SECTIONS
from ..plant.file import Plant
from .config import FORCE_SENSORS, RuntimeConfig

__all__ = ["ARRAY_LENGTHS", "DERIVED_BOUNDS", "FieldSpec", "INFINITY", "field_specs"]

INFINITY = "inf"
"""How +infinity is written (JSON has no such number): only where a field's spec allows it."""

ARRAY_LENGTHS: dict[str, int] = {
    "base_joints_m": 18, "platform_joints_m": 18, "observer_coefficients": 15, "body_cog_m": 3,
    "body_inertia_kg_m2": 9, "gravity_m_s2": 3, "vision_camera_position_m": 3, "vision_camera_rotation_rad": 3,
    "vision_laser_offsets_m": 6, "vision_port_in_target_m": 3, "impedance_mass": 6, "impedance_damping": 6,
    "impedance_stiffness": 6, "impedance_desired_force": 6, "latched_mass_kg": 3, "latched_damping_n_s_per_m": 3,
    "latched_damping_hf_n_s_per_m": 3, "front_cog_m": 3, "front_inertia_kg_m2": 6, "force_plate_m": 3,
    "connector_face_m": 3, "loop_poles_re": 3, "loop_poles_im": 3,
}
"""The fixed length of every array (tuple) field: the C struct's array sizes."""

DERIVED_BOUNDS: dict[str, tuple[dict[str, float], str]] = {
    "servo_period_s": ({"gt": 0.0}, "1 / [rates] servo_hz, servo_hz > 0"),
    "force_period_s": ({"gt": 0.0}, "1 / [rates] force_hz, force_hz > 0"),
    "follow_fraction": ({"gt": 0.0, "le": 1.0}, "min(1, a ratio of two positive periods)"),
    "watchdog_gain": ({"gt": 0.0, "le": 1.0}, "min(1, a ratio of two positive times)"),
    "pressure_max_pa": ({"gt": 0.0}, "the sum of two positive pressures"),
    "tracker_speed_max_m_s": ({"gt": 0.0}, "the larger of two positive speeds"),
    "pin_reach_m": ({"ge": 0.0}, "[plant.docking] pin_length_m > 0, or 0"),
    "withdraw_speed_m_s": ({"gt": 0.0}, "one of two positive speeds"),
    "lateral_bandwidth_rad_s": ({"gt": 0.0}, "a positive bandwidth times a positive fraction"),
    "tracking_accel_max_m_s2": ({"gt": 0.0}, "the smaller of [limits] tracking_accel_max_m_s2 > 0 and the legs' "
                                "lateral capacity, which check-gains' limits.lateral_capacity holds > 0"),
    "insertion_speed_m_s": ({"gt": 0.0, "le": 1.0}, "[plant.compliance] insertion_speed_m_s in (0, 1], "
                            "or +inf (compliance disabled)"),
    "search_speed_m_s": ({"ge": 0.0, "le": 1.0}, "[plant.compliance] insertion_speed_m_s in (0, 1], or 0"),
}
"""The bound of each computed field, and why config.py's formula and its keys' bounds imply it."""

INFINITE_ALLOWED = frozenset({"insertion_speed_m_s"})
"""The fields that may be +inf (config.py: ``(disabled: inf)``), written :data:`INFINITY`."""

CHOICES: dict[str, tuple[str, ...]] = {"force_sensor": FORCE_SENSORS}
"""The accepted strings of a text field that comes from no gain-file key."""

_KINDS = {"float": "number", "int": "integer", "bool": "boolean", "str": "string", "tuple": "number"}
_BOUND_KEYS = ("gt", "ge", "lt", "le")
_EXACT_SOURCE = re.compile(r"\[(plant\.)?(\w+)\] (\w+)")


@dataclass(frozen=True)
class FieldSpec:
    """One field as the JSON route writes and reads it.

    Attributes
    ----------
    name
        The field's name (the JSON key).
    kind
        'number', 'integer', 'boolean' or 'string' (of each element, for an array).
    length
        The array's fixed length; None: a scalar.
    unit, source, doc
        The field's metadata (config.py).
    bounds
        {'gt' | 'ge' | 'lt' | 'le': value} of each element.
    choices
        The accepted strings of a text field, else None.
    infinite
        +inf accepted (written :data:`INFINITY`).
    bounds_from
        Where the bounds come from ('' when there are none).
    """

    name: str
    kind: str
    length: int | None
    unit: str
    source: str
    doc: str
    bounds: dict[str, float]
    choices: tuple[str, ...] | None
    infinite: bool
    bounds_from: str

    def accepted(self) -> str:
        """The accepted values in words (an error message's tail)."""
        what = {"number": "a finite number", "integer": "an integer", "boolean": "true or false",
                "string": "a string"}[self.kind]
        if self.length is not None:
            what = f"a list of {self.length} finite numbers"
        if self.choices:
            return "must be one of " + ", ".join(repr(c) for c in self.choices)
        text = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}
        parts = [f"{text[k]} {v:g}" for k, v in self.bounds.items()]
        unit = f" [{self.unit}]" if self.unit not in ("-", "1") else ""
        inf = f', or "{INFINITY}" (+infinity)' if self.infinite else ""
        return "must be " + what + (" " + " and ".join(parts) if parts else "") + unit + inf

    def check(self, value: float) -> bool:
        """Whether one number (an element, for an array) is within the bounds."""
        b = self.bounds
        return not (("gt" in b and not value > b["gt"]) or ("ge" in b and not value >= b["ge"])
                    or ("lt" in b and not value < b["lt"]) or ("le" in b and not value <= b["le"]))


def _section_metadata(section: str, key: str, plant: bool) -> dict | None:
    """The declared metadata of a gain-file key (``[plant.section] key`` when ``plant``)."""
    if plant:
        hints = typing.get_type_hints(Plant)
        cls = hints.get(section)
    else:
        cls = DESIGN_SECTIONS.get(section)
    if cls is None or not dataclasses.is_dataclass(cls):
        return None
    for f in dataclasses.fields(cls):
        if f.name == key:
            return dict(f.metadata) if "kind" in f.metadata else None
    return None


def _spec(f: dataclasses.Field) -> FieldSpec:
    kind = _KINDS[f.type]
    length = ARRAY_LENGTHS[f.name] if f.type == "tuple" else None
    meta = f.metadata
    bounds: dict[str, float] = {}
    choices = CHOICES.get(f.name)
    bounds_from = ""
    exact = _EXACT_SOURCE.fullmatch(meta["source"])
    declared = _section_metadata(exact.group(2), exact.group(3), bool(exact.group(1))) if exact else None
    if f.name in DERIVED_BOUNDS:
        bounds, bounds_from = dict(DERIVED_BOUNDS[f.name][0]), DERIVED_BOUNDS[f.name][1]
    elif declared is not None:
        bounds = {k: float(declared[k]) for k in _BOUND_KEYS if declared.get(k) is not None}
        choices = choices or declared.get("choices") or None
        bounds_from = f"the gain file's {meta['source']}" if bounds or choices else ""
    if choices:
        bounds_from = bounds_from or "config.py"
    return FieldSpec(name=f.name, kind=kind, length=length, unit=meta["unit"], source=meta["source"], doc=meta["doc"],
                     bounds=bounds, choices=tuple(choices) if choices else None, infinite=f.name in INFINITE_ALLOWED,
                     bounds_from=bounds_from)


def field_specs() -> tuple[FieldSpec, ...]:
    """The spec of every :class:`~.config.RuntimeConfig` field, in field order.

    Returns
    -------
    tuple of FieldSpec

    Examples
    --------
    >>> spec = {s.name: s for s in field_specs()}
    >>> spec["servo_period_s"].accepted()
    'must be a finite number > 0 [s]'
    >>> spec["base_joints_m"].length
    18
    """
    return _SPECS


_SPECS = tuple(_spec(f) for f in dataclasses.fields(RuntimeConfig))
assert not set(ARRAY_LENGTHS) - {s.name for s in _SPECS}, "ARRAY_LENGTHS names a field RuntimeConfig lacks"
assert all(math.isfinite(v) for s in _SPECS for v in s.bounds.values())
