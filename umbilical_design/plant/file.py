"""Plant parameters of one rig: declared once (unit, meaning, bounds), loaded strictly from TOML.

The sections' dataclasses live in :mod:`.plant_sections` (re-exported here); this module
composes them into :class:`Plant` (``_SECTIONS``: the file's tables, in file order), parses
and loads the file.

The shipped rig (the paper's Table 1 cylinder with the 14 MPa supply of its §5) lives in
``umbilical_design/data/rig.toml`` and is byte-identical to ``examples/plant.toml``; every
quantity the paper leaves open has a documented value there, with its reasoning.

A plant file need set only the keys without a declared default (the cylinder, valve, supply,
geometry, moving body and loop rates: :func:`~.defaults.required_keys`); the loader fills the
rest from their declarations (:mod:`.defaults`: the shipped rig's values, or derived from other
keys) and says which it filled (:attr:`LoadedPlant.defaulted`). ``docs/plant-reference.md``
lists every key (:mod:`.reference`).

All values are SI. Names carry the unit.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..core.schema import check_bounds, load_section, param
from .sections.body import Body, Workspace
from .sections.docking import Docking  # noqa: I001 (the docking plant's section, sim.world)
from ..core.errors import WHOLE_FILE, ParameterError  # noqa: F401 (WHOLE_FILE re-exported)
from ..core.safe_input import known_keys, load_toml_input, parse_toml_input, shipped_bytes, top_table
from .sections.following import DEFAULT_FOLLOWING, Following
from .sections.compliance import DEFAULT_COMPLIANCE, Compliance
from .sections.adaptive import AdaptiveParams
from .sections.sensors import Sensors
from .sections.rig import (AXES, Compensation, Cylinder, DesignTargets, Environment, Fluid, ImpedanceTargets, Limits,
                           Rates, RuntimeSettings, SimulationDefaults, StewartGeometry, Supply, Valve)
from .sections.vision import Vision
from .reach import check_reach
from ..core.schema import section_to_dict
from .defaults import declared, fill_defaults, required_keys

PLANT_SCHEMA = "umbilical-plant/1"
SHIPPED_RIG = "data/rig.toml"   # the shipped rig, relative to the package (== examples/plant.toml)


_SECTIONS: dict[str, type] = {
    "cylinder": Cylinder,
    "fluid": Fluid,
    "supply": Supply,
    "valve": Valve,
    "compensation": Compensation,
    "design": DesignTargets,
    "environment": Environment,
    "impedance": ImpedanceTargets,
    "adaptive": AdaptiveParams,
    "simulation": SimulationDefaults,
    "sensors": Sensors,
    "limits": Limits,
    "rates": Rates,
    "runtime": RuntimeSettings,
    "stewart": StewartGeometry,
    "docking": Docking,
    "body": Body,
    "workspace": Workspace,
    "vision": Vision,
    "following": Following,
    "compliance": Compliance,
}
OPTIONAL_SECTIONS: dict[str, Any] = {"following": DEFAULT_FOLLOWING, "compliance": DEFAULT_COMPLIANCE}
"""Sections whose every key has a value default: :meth:`Plant.to_dict` leaves them out at it
(as plant files written before them did). Any section without a required key may be left out."""
LATER_KEYS: dict[str, Any] = {"workspace.from_mission": False}
"""Keys declared after plant and gain files were written, at the value every such file meant:
a file that leaves one out is not counted as leaving it to a default, and :meth:`Plant.to_dict`
leaves it out at that value (so the copies and digests of the gain files written before stay
theirs)."""


@dataclass(frozen=True, kw_only=True)
class Plant:
    """One rig: every parameter a design uses. Build it with :func:`load_plant`."""

    rig: str
    description: str
    cylinder: Cylinder
    fluid: Fluid
    supply: Supply
    valve: Valve
    compensation: Compensation
    design: DesignTargets
    environment: Environment
    impedance: ImpedanceTargets
    adaptive: AdaptiveParams
    simulation: SimulationDefaults
    sensors: Sensors
    limits: Limits
    rates: Rates
    runtime: RuntimeSettings
    stewart: StewartGeometry
    docking: Docking
    body: Body
    workspace: Workspace
    vision: Vision
    following: Following = DEFAULT_FOLLOWING
    compliance: Compliance = DEFAULT_COMPLIANCE

    def __post_init__(self) -> None:
        for i, axis in enumerate(AXES):
            nom = self.environment.stiffness_nominal[i]
            if abs(self.impedance.stiffness_estimate_error[i]) >= nom:
                raise ParameterError(f"impedance.stiffness_estimate_error[{i}]", self.impedance.stiffness_estimate_error[i],
                                     f"must be smaller in size than environment.stiffness_nominal[{i}] = {nom:g} ({axis}): "
                                     "the estimate k_e - dk_e must stay > 0")
        if self.limits.approach_speed_max_m_s > self.cylinder.max_speed_m_s:
            raise ParameterError("limits.approach_speed_max_m_s", self.limits.approach_speed_max_m_s,
                                 f"must not exceed cylinder.max_speed_m_s = {self.cylinder.max_speed_m_s:g} m/s")
        if self.limits.contact_force_limit_n <= self.impedance.desired_force[0]:
            raise ParameterError("limits.contact_force_limit_n", self.limits.contact_force_limit_n,
                                 f"must exceed impedance.desired_force[0] = {self.impedance.desired_force[0]:g} N")
        if self.runtime.force_timeout_s < 1.0 / self.rates.force_hz:
            raise ParameterError("runtime.force_timeout_s", self.runtime.force_timeout_s,
                                 f"must be at least one force period, 1/rates.force_hz = {1.0 / self.rates.force_hz:g} s")
        if self.sensors.force_filter_hz >= 0.5 * self.rates.servo_hz:
            raise ParameterError("sensors.force_filter_hz", self.sensors.force_filter_hz,
                                 f"must be below half rates.servo_hz, {0.5 * self.rates.servo_hz:g} Hz")
        if self.valve.rated_pressure_drop_pa > self.supply.supply_pressure_pa - self.supply.return_pressure_pa + 1e-9:
            raise ParameterError("valve.rated_pressure_drop_pa", self.valve.rated_pressure_drop_pa,
                                 f"must not exceed supply.supply_pressure_pa - supply.return_pressure_pa = "
                                 f"{self.supply.supply_pressure_pa - self.supply.return_pressure_pa:g} Pa")
        check_reach(self)           # the geometry within the platform's reach (plant.reach)

    def to_dict(self) -> dict[str, Any]:
        """The plant as a TOML-ready nested dict (the layout of the plant file)."""
        out: dict[str, Any] = {"schema": PLANT_SCHEMA, "rig": self.rig, "description": self.description}
        for name in _SECTIONS:
            if OPTIONAL_SECTIONS.get(name) == getattr(self, name):
                continue             # an optional section at its default: left out, as it loads back
            sec = section_to_dict(getattr(self, name))
            for key, value in LATER_KEYS.items():
                if key.split(".")[0] == name and sec.get(key.split(".")[1]) == value:
                    del sec[key.split(".")[1]]
            out[name] = sec
        return out

    def replace(self, **sections: Any) -> "Plant":
        """A copy with whole sections replaced (``plant.replace(cylinder=...)``)."""
        return dataclasses.replace(self, **sections)


_REQUIRED = frozenset(required_keys(_SECTIONS))


def plant_keys() -> list[str]:
    """Every ``"section.key"`` of a plant file's sections, in file order."""
    return list(declared(_SECTIONS))


def plant_from_dict(doc: Any, *, source: str = "plant") -> Plant:
    """Build a :class:`Plant` strictly from a parsed TOML document, absent keys filled from
    their declared defaults.

    Raises
    ------
    ParameterError
        Naming the first offending key, its value and the accepted range.
    """
    return plant_and_defaults(doc, source=source)[0]


def plant_and_defaults(doc: Any, *, source: str = "plant") -> tuple[Plant, tuple[str, ...]]:
    """:func:`plant_from_dict` and the ``"section.key"`` names it filled from their defaults
    (file order; empty for a file that sets every key)."""
    schema = top_table(doc, source=source).get("schema")
    if isinstance(schema, str) and schema.startswith("umbilical-gains/"):
        raise ParameterError(source, schema, "is a gain file, not a plant file: give it as --gains FILE "
                             "(or to check-gains), and the rig's plant file as --plant")
    known_keys(doc, {"schema", "rig", "description", *_SECTIONS})
    schema = doc.get("schema")
    if schema != PLANT_SCHEMA:
        raise ParameterError("schema", schema, f"must be {PLANT_SCHEMA!r}")
    for key in ("rig", "description"):
        if not isinstance(doc.get(key), str):
            raise ParameterError(key, doc.get(key), "must be a string")
    full, defaulted = fill_defaults(doc, _SECTIONS)
    defaulted = tuple(k for k in defaulted if k not in LATER_KEYS)
    try:
        sections = {}
        for name, cls in _SECTIONS.items():
            if name not in full:
                raise ParameterError(name, None, "missing section; a plant file must set its keys " + ", ".join(
                    f.name for f in dataclasses.fields(cls) if f"{name}.{f.name}" in _REQUIRED))
            sections[name] = load_section(cls, full[name], f"{name}.")
        return Plant(rig=doc["rig"], description=doc["description"], **sections), defaulted
    except ParameterError as exc:
        if exc.field in defaulted:   # a default the file did not write: say so
            raise ParameterError(exc.field, exc.value, exc.accepted + "; the file leaves it to its default "
                                 "(docs/plant-reference.md): set it") from None
        raise


def parse_plant_bytes(data: bytes, *, source: str = "plant") -> Plant:
    """Parse plant-file bytes (UTF-8 TOML) strictly, within the bounds of :mod:`.safe_input`."""
    return plant_from_dict(parse_toml_input(data, source=source), source=source)


@dataclass(frozen=True)
class LoadedPlant:
    """A plant with where it came from: the path (or ``<shipped>``) and the SHA-256 of its bytes."""

    plant: Plant
    source: str
    sha256: str
    defaulted: tuple[str, ...] = ()
    """The ``"section.key"`` names the file left out and the loader filled from their defaults."""


def shipped_plant_bytes() -> bytes:
    """Bytes of the rig shipped with the package."""
    return shipped_bytes(SHIPPED_RIG)


def load_plant(path: str | Path | None = None) -> LoadedPlant:
    """Load a plant file, or the shipped rig when ``path`` is None (read and parsed by
    ``safe_input.load_toml_input``, the package's one strict TOML loader; checked against
    ``PLANT_SCHEMA`` by :func:`plant_from_dict`).

    Raises
    ------
    ParameterError
        ``--plant = path``: not a regular file of at most 1 MB; the file: not UTF-8 TOML; or a
        missing section, an unknown key, a value outside its range (one line: field, value, range).
    """
    src = load_toml_input(path, option="--plant", shipped=SHIPPED_RIG, shipped_source="<shipped rig>")
    plant, defaulted = plant_and_defaults(src.doc, source=src.source)
    return LoadedPlant(plant=plant, source=src.source, sha256=src.sha256, defaulted=defaulted)


def default_plant() -> Plant:
    """The shipped rig."""
    return load_plant(None).plant


__all__ = ["AXES", "PLANT_SCHEMA", "AdaptiveParams", "Body", "Compensation", "Cylinder", "DesignTargets", "Environment",
           "Fluid", "ImpedanceTargets", "Limits", "LoadedPlant", "Plant", "Rates", "RuntimeSettings",
           "Sensors", "SimulationDefaults", "StewartGeometry", "Supply", "Valve", "Vision", "Workspace", "default_plant",
           "load_plant", "parse_plant_bytes", "plant_and_defaults", "plant_from_dict", "plant_keys", "shipped_plant_bytes"]
