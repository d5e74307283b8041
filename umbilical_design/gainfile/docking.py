"""Gain-file section ``[docking]``: the docking simulation that proved the
file -- ``simulate-docking``'s scenario run with the runtime on this very file -- bound to its
inputs.

What it holds: the scenario (its name, duration and the SHA-256 of its whole definition as the
tool ran it), the seed, the world and its integration (``sim.world``, RK4 substeps per servo
tick), the sensors simulated (the SHA-256 of their settings, the force sensor read), the
SHA-256 of every input the run depends on -- the ``[plant]`` copy (the rig's physics, the
sensors' noise, the geometry) and the other design sections (the gains, limits, rates and
runtime settings the controller ran) --, the run's figures (phases, convergence, tracking
errors, how long the §5.3 gate held the advance, the pins' lateral error at chamfer entry
against the capture width, the time to dock, peak contact force and wrench, latch, insertion,
home) and the names of its criteria, all of which held (a failing run is never written).
``result_sha256`` seals the whole section.

How it binds (``verify.docking``, every check-gains run and the runtime's activation): the
input digests are recomputed from the file, so a result carried over from another file or left
from before a change of any section or of the plant fails as *stale*; the seal is recomputed,
so a figure edited by hand fails as *edited*; the stored figures are held to the file's
``[limits]``. None of that re-runs the simulation: a deliberately recomputed seal over invented
figures passes it. ``check-gains --full`` re-runs the simulation from the file
(``sim.docking_proof``) and compares every figure; the report says plainly which of the two
was done.

A gain file without ``[docking]`` was never docked in simulation: the runtime accepts it (the
docking simulation runs the runtime on it to make the proof), check-gains fails it (criterion
``docking.proven``) and names the step that writes it: ``simulate-docking --gains FILE --write``
(``design`` runs it by default). Digests use :func:`canonical_sha256`, which does not depend on
the TOML layout or on whether a number was written as an integer.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, fields
from typing import Any

from ..core.schema import check_bounds, param, section_to_dict
from ..core.errors import GainFileError

WORLDS = ("world",)
"""The worlds a docking proof may be made in: 'world' (``sim.world``: legs with chambers, the pin
in the holes, the compliant port mount); the reference plant (``sim.reference_plant``: a spring along x) proves nothing."""

FORCE_SENSORS = ("plate",)
"""The force sensors a proof may read: the rig's force plate (Fig. 19c), never the ideal one."""


def _error(field: str, value: object, accepted: str) -> GainFileError:
    return GainFileError(field, value, accepted)


def _sha(doc: str) -> Any:
    return param(unit="", doc=f"SHA-256 of {doc} (:func:`canonical_sha256`)", kind=str)


@dataclass(frozen=True, kw_only=True)
class DockingSection:
    """The docking simulation that proved the file, bound to its inputs (see the module notes)."""

    scenario: str = param(unit="", doc="simulate-docking's scenario (section 5.3: inserting)", kind=str)
    scenario_sha256: str = _sha("the scenario's whole definition (verify.docking_scenarios) as run")
    mode: str = param(unit="", doc="'dock': approach, insert, latch, follow, undock, return; 'track': track only",
                      kind=str, choices=("dock", "track"))
    duration_s: float = param(unit="s", doc="the scenario's duration (the run ends earlier once home)", gt=0)
    seed: int = param(unit="", doc="seed of every sensor's noise and dropouts", kind=int, ge=0)
    world: str = param(unit="", doc="the plant physics simulated (sim.world)", kind=str, choices=WORLDS)
    world_substeps: int = param(unit="", doc="classical RK4 steps per servo tick (the valves exact between)",
                                kind=int, ge=1, le=1000)
    force_sensor: str = param(unit="", doc="what the runtime's force input read", kind=str, choices=FORCE_SENSORS)
    sensors_sha256: str = _sha("the sensor settings simulated (verify.sensor_settings.SensorSettings)")
    plant_sha256: str = _sha("the [plant] copy")
    sections_sha256: str = _sha("every other design section of the file (the gains the runtime ran)")
    simulated_s: float = param(unit="s", doc="simulated time: the run ends once home after the undock", gt=0)
    phases: str = param(unit="", doc="the runtime's phases entered: 'phase@t_s; ...'", kind=str)
    final_phase: str = param(unit="", doc="the runtime's phase at the end", kind=str)
    converged_t_s: float = param(unit="s", doc="y and z errors under the far threshold from here", ge=0)
    latched: bool = param(unit="", doc="the docking device latched", kind=bool)
    inserted: bool = param(unit="", doc="the pin reached full insertion", kind=bool)
    returned_home: bool = param(unit="", doc="back home at the end (sim.docking_result.HOME_TOLERANCE_M)", kind=bool)
    peak_contact_force_n: float = param(unit="N", doc="largest contact-force magnitude", ge=0)
    peak_contact_wrench: tuple[float, ...] = param(unit="N | N m", doc="the contact wrench at that peak "
                                                   "(fx, fy, fz, mx, my, mz, on the port)", kind=list, length=6)
    force_criterion_n: float = param(unit="N", doc="the scenario's contact-force criterion (Fig. 20c)", gt=0)
    tracking_error_rms_m: tuple[float, ...] = param(unit="m", doc="y, z error RMS after convergence", kind=list,
                                                    length=2, ge=0)
    tracking_error_max_m: tuple[float, ...] = param(unit="m", doc="y, z largest |error| after convergence",
                                                    kind=list, length=2, ge=0)
    gate_hold_s: float = param(unit="s", doc="how long the runtime's section 5.3 gate held the approach's advance "
                               "(the tracked y, z error at or above its threshold)", ge=0)
    capture_error_m: float = param(unit="m", doc="the pins' lateral error at chamfer entry: the larger pin's offset "
                                   "from its hole's axis when its tip reached the port's face (sim.capture; 0 in a "
                                   "'track' run, which never docks)", ge=0)
    capture_width_m: float = param(unit="m", doc="the chamfers' capture width: [plant.docking] hole_clearance_m + "
                                   "chamfer_width_m", gt=0)
    time_to_dock_s: float = param(unit="s", doc="from the dock request to the latch (0 in a 'track' run)", ge=0)
    criteria: str = param(unit="", doc="the run's criteria, every one of which held (comma-separated)", kind=str)
    result_sha256: str = _sha("every other field of this section (the seal)")

    def __post_init__(self) -> None:
        check_bounds(self, "docking.", _error)

    def unsealed(self) -> dict[str, Any]:
        """Every field but the seal, as the file holds it."""
        d = section_to_dict(self)
        d.pop("result_sha256")
        return d

    def seal(self) -> str:
        """The seal this section's other fields give."""
        return canonical_sha256(self.unsealed())


def _canonical(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, (int, float)):
        v = float(obj)
        return v if math.isfinite(v) else repr(v)
    if hasattr(obj, "__dataclass_fields__"):
        return {f.name: _canonical(getattr(obj, f.name)) for f in fields(obj)}
    raise TypeError(f"not canonicalisable: {type(obj).__name__}")  # pragma: no cover - programming error


def canonical_sha256(obj: Any) -> str:
    """SHA-256 of ``obj`` (dicts, lists, numbers, strings, dataclasses) as canonical JSON: keys
    sorted, every number as its float (so 0 and 0.0 agree, as TOML reads them back), non-finite
    numbers by name. Independent of TOML layout and of the order a dict was filled in."""
    text = json.dumps(_canonical(obj), sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode("ascii")).hexdigest()


__all__ = ["DockingSection", "FORCE_SENSORS", "WORLDS", "canonical_sha256"]
