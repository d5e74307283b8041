"""THE gain-file schema: dataclasses, strict load, atomic dump, provenance.

A gain file is TOML, one per rig, written only by the design commands and read only through
this module. Layout (schema ``umbilical-gains/3``)::

    schema = "umbilical-gains/3"
    [provenance]            tool version, plant SHA-256 and source; per section: command, UTC time
    [plant]                 a full copy of the plant file the design used (so the file verifies alone)
    [hydraulic]             three-state design and its evidence (place-poles)
    [impedance]             target impedance per axis, environment range, verdict evidence (impedance-check)
    [adaptive]              estimator gains, bounds, initial estimates, the simulation that proved them
    [limits], [rates]       operating limits and loop rates the runtime enforces (from the plant file)
    [runtime]               the runtime controller's observer, staleness, rate limits, safe stop (plant file)

Schema 2 added [runtime]; schema 3 replaced the SHA-256 binding the [adaptive] evidence to its inputs
by a re-simulation in check-gains (and stores the start position). Older files are refused with
a pointer to ``design``. Every section
but ``provenance`` and ``plant`` is optional at load; ``check-gains`` decides what a complete
file needs. Unknown schema versions, unknown sections and unknown keys are refused by name.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING, Any, Union

from ._schema import check_bounds, load_section, param, section_to_dict
from .atomic import write_bytes_atomic
from .errors import WHOLE_FILE, GainFileError, ParameterError
from .gainfile_following import FollowingSection, following_section_from_check
from .parameters import AdaptiveParams
from .plant import Limits, LoadedPlant, Plant, Rates, RuntimeSettings, plant_from_dict
from .safe_input import MAX_FILE_BYTES

if TYPE_CHECKING:      # (types only: these design jobs sit a layer below and import heavy libraries)
    from .gainfile_update import UpdateResult
    from .hydraulic.three_state import ThreeStateDesign
    from .impedance.check import ImpedanceCheck
    from .sim.adaptive_job import AdaptiveRun

GAIN_SCHEMA = "umbilical-gains/3"


@dataclass(frozen=True, kw_only=True)
class SectionProvenance:
    """Who wrote a section, and when."""

    command: str = param(unit="", doc="the command line that wrote the section", kind=str)
    created_utc: str = param(unit="", doc="ISO-8601 UTC time of writing", kind=str)
    tool_version: str = param(unit="", doc="umbilical-design version", kind=str)


@dataclass(frozen=True, kw_only=True)
class HydraulicSection:
    """Three-state design of one actuator (all six legs share it) and its evidence."""

    cylinder_model: str = param(unit="", doc="omega_h model", kind=str, choices=("symmetric", "asymmetric"))
    compensated: bool = param(unit="", doc="h(p_L) applied; the model's k_ce then excludes k_c", kind=bool)
    omega_h_rad_s: float = param(unit="rad/s", doc="hydraulic natural frequency", gt=0)
    zeta_h: float = param(unit="1", doc="hydraulic damping ratio", ge=0)
    k_sh: float = param(unit="(m/s)/V", doc="open-loop velocity gain", gt=0)
    omega_nc_rad_s: float = param(unit="rad/s", doc="integrated frequency of eq. 41", gt=0)
    k_df: float = param(unit="V/m", doc="position feedback gain", gt=0)
    k_vf: float = param(unit="V/(m/s)", doc="velocity feedback gain")
    k_af: float = param(unit="V/(m/s^2)", doc="acceleration feedback gain")
    poles_re: tuple[float, ...] = param(unit="rad/s", doc="real parts of eig(A - B K_f)", kind=list, length=3)
    poles_im: tuple[float, ...] = param(unit="rad/s", doc="imaginary parts of eig(A - B K_f)", kind=list, length=3)
    routh_stable: bool = param(unit="", doc="full Routh-Hurwitz verdict", kind=bool)
    bandwidth_rad_s: float = param(unit="rad/s", doc="-3 dB bandwidth predicted", gt=0)
    overshoot_pct: float = param(unit="%", doc="unit-step overshoot predicted", ge=0)
    rise_time_s: float = param(unit="s", doc="10-90 % rise time predicted", gt=0)
    settling_time_s: float = param(unit="s", doc="2 % settling time predicted", gt=0)
    reference_step_m: float = param(unit="m", doc="step for which the command was checked", gt=0)
    peak_command_v: float = param(unit="V", doc="largest |u| for that step", ge=0)
    input_max_v: float = param(unit="V", doc="valve command saturation", gt=0)
    compensation_guard_fraction: float = param(unit="1", doc="epsilon of the h(p_L) guard", gt=0, lt=1)
    compensation_deadband_v: float = param(unit="V", doc="|u| below which h = 1", ge=0)
    decoupling: str = param(unit="", doc="'leg-space-mass': u = l'/k_sh + D(q)(v - l'/k_sh), D = omega_h^2 K_h(q)^-1 M_l(q) "
                            "(dynamics.decoupling; omega_h above normalises to the design mass); 'none': u = v",
                            kind=str, choices=("none", "leg-space-mass"))

    def __post_init__(self) -> None:
        check_bounds(self, "hydraulic.", _gain_error)


def _six(unit: str, doc: str, **bounds: float) -> Any:
    return param(unit=unit, doc=doc + " (x, y, z, roll, pitch, yaw)", kind=list, length=6, **bounds)


@dataclass(frozen=True, kw_only=True)
class ImpedanceSection:
    """Target impedance per Cartesian axis, the environment range it is proven for, and the
    evidence of the three verdicts (impedance-check --write; proven with the hydraulic servo)."""

    servo_check: str = param(unit="", doc="servo model(s) the contact check used", kind=str, choices=("both",))
    servo_omega_nc_rad_s: float = param(unit="rad/s", doc="omega_nc of the three-state servo in the check", gt=0)
    mass: tuple[float, ...] = _six("kg | kg m^2", "m_d", gt=0)
    damping: tuple[float, ...] = _six("N s/m | N m s/rad", "b_d", ge=0)
    stiffness: tuple[float, ...] = _six("N/m | N m/rad", "k_d", gt=0)
    stiffness_min: tuple[float, ...] = _six("N/m | N m/rad", "lowest k_e proven for", gt=0)
    stiffness_max: tuple[float, ...] = _six("N/m | N m/rad", "highest k_e proven for", gt=0)
    environment_damping: tuple[float, ...] = _six("N s/m | N m s/rad", "b_e proven for", ge=0)
    environment_mass: tuple[float, ...] = _six("kg | kg m^2", "m_e proven for", ge=0)
    desired_force: tuple[float, ...] = _six("N | N m", "f_r")
    zeta_d: tuple[float, ...] = _six("1", "b_d / (2 sqrt(m_d k_d))", ge=0)
    bound_min_zeta_d: tuple[float, ...] = _six("1", "eq. 54 bound at stiffness_max", ge=0)
    frequency_margin: tuple[float, ...] = _six("1", "exact eq. 53 margin, worst over the range (>= 0 passes)")
    contact_min_ideal: tuple[float, ...] = _six("1", "least penetration / step, ideal servo (>= 0 passes)")
    contact_min_hydraulic: tuple[float, ...] = _six("1", "least penetration / step, hydraulic servo (>= 0 passes)")
    suggested: bool = param(unit="", doc="b_d chosen by --suggest", kind=bool)
    suggest_margin: float = param(unit="1", doc="margin --suggest applied", ge=0)

    def __post_init__(self) -> None:
        check_bounds(self, "impedance.", _gain_error)


@dataclass(frozen=True, kw_only=True)
class AdaptiveSection(AdaptiveParams):
    """The estimator of eqs. 78-82 on the insertion axis x, and the simulation that proved it.
    Its gains, bounds and gating are the law's own :class:`~umbilical_design.parameters.AdaptiveParams`
    fields (declared once, there); the section adds the initial estimates and the evidence."""

    k_e_initial: float = param(unit="N/m", doc="initial stiffness estimate", gt=0)
    x_e_initial: float = param(unit="m", doc="initial port-position estimate (from the origin below)")
    desired_force_n: float = param(unit="N", doc="f_r", gt=0)
    origin: str = param(unit="", doc="where x is measured from", kind=str)
    control_period_s: float = param(unit="s", doc="estimator period in the proving simulation", gt=0)
    scenario: str = param(unit="", doc="scenario simulated", kind=str)
    scenario_k_e_n_per_m: float = param(unit="N/m", doc="true k_e of the scenario", gt=0)
    scenario_x_e_m: float = param(unit="m", doc="true x_e of the scenario (from the origin)")
    x_start_m: float = param(unit="m", doc="connector position at the start of the simulation (from the origin)")
    duration_s: float = param(unit="s", doc="simulated time", gt=0)
    servo: str = param(unit="", doc="servo model simulated", kind=str, choices=("ideal", "hydraulic", "nonlinear"))
    impedance_m_d: float = param(unit="kg", doc="x-axis m_d of the simulated loop", gt=0)
    impedance_b_d: float = param(unit="N s/m", doc="x-axis b_d of the simulated loop", ge=0)
    impedance_k_d: float = param(unit="N/m", doc="x-axis k_d of the simulated loop", gt=0)
    force_noise_n: float = param(unit="N", doc="force-sensor noise simulated", ge=0)
    position_noise_m: float = param(unit="m", doc="position noise simulated", ge=0)
    seed: int = param(unit="", doc="noise seed", kind=int, ge=0)
    final_force_n: float = param(unit="N", doc="contact force at the end of the simulation")
    settling_time_s: float = param(unit="s", doc="time to within 1 % of f_r", ge=0)
    lyapunov_initial: float = param(unit="N^2 s", doc="V(0)", ge=0)
    lyapunov_final: float = param(unit="N^2 s", doc="V at the end", ge=0)

    def __post_init__(self) -> None:
        check_bounds(self, "adaptive.", _gain_error)
        AdaptiveParams.__post_init__(self)       # the law's cross-field rule (k_e~ bounds ordered)


def _gain_error(field: str, value: object, accepted: str) -> GainFileError:
    return GainFileError(field, value, accepted)


# name -> dataclass of every optional design section, in file order
DESIGN_SECTIONS: dict[str, type] = {"hydraulic": HydraulicSection, "impedance": ImpedanceSection,
                                    "adaptive": AdaptiveSection, "limits": Limits, "rates": Rates,
                                    "runtime": RuntimeSettings, "following": FollowingSection}
"""Every design section, in file order. A complete gain file (what ``design`` writes and
``check-gains`` requires) has all of them."""

DesignSection = Union[HydraulicSection, ImpedanceSection, AdaptiveSection, Limits, Rates, RuntimeSettings,
                      FollowingSection]
"""Any one of :data:`DESIGN_SECTIONS`' dataclasses."""


@dataclass(frozen=True, kw_only=True)
class GainFile:
    """A parsed gain file."""

    schema: str
    tool_version: str
    plant_sha256: str
    plant_source: str
    plant: Plant
    sections: dict[str, DesignSection]
    section_provenance: dict[str, SectionProvenance]

    @property
    def hydraulic(self) -> HydraulicSection | None:
        return self.sections.get("hydraulic")

    @property
    def impedance(self) -> ImpedanceSection | None:
        return self.sections.get("impedance")

    @property
    def adaptive(self) -> AdaptiveSection | None:
        return self.sections.get("adaptive")

    @property
    def limits(self) -> Limits | None:
        return self.sections.get("limits")

    @property
    def rates(self) -> Rates | None:
        return self.sections.get("rates")

    @property
    def runtime(self) -> RuntimeSettings | None:
        return self.sections.get("runtime")

    @property
    def following(self) -> FollowingSection | None:
        return self.sections.get("following")

    @property
    def missing_sections(self) -> list[str]:
        return [n for n in DESIGN_SECTIONS if n not in self.sections]

    def to_dict(self) -> dict[str, Any]:
        """TOML-ready dict in the canonical key order."""
        prov: dict[str, Any] = {"tool_version": self.tool_version,
                                "plant_sha256": self.plant_sha256,
                                "plant_source": self.plant_source}
        for name in DESIGN_SECTIONS:
            if name in self.section_provenance:
                prov[name] = section_to_dict(self.section_provenance[name])
        out: dict[str, Any] = {"schema": self.schema, "provenance": prov,
                               "plant": self.plant.to_dict()}
        for name in DESIGN_SECTIONS:
            if name in self.sections:
                out[name] = section_to_dict(self.sections[name])
        return out

    def dumps(self) -> str:
        import tomli_w

        header = ("# umbilical-design gain file. Written by the design commands; do not edit by hand:\n"
                  "# `umbilical-design check-gains` re-derives every figure and flags edited evidence.\n")
        return header + tomli_w.dumps(self.to_dict())


def _is_sha256(text: str) -> bool:
    return len(text) == 64 and all(c in "0123456789abcdef" for c in text)


def gainfile_from_dict(doc: Any, *, path: str | None = None) -> GainFile:
    """Build a :class:`GainFile` strictly from a parsed TOML document."""
    def fail(field: str, value: object, accepted: str) -> GainFileError:
        return GainFileError(field, value, accepted, path=path)

    if not isinstance(doc, dict):
        raise fail("(file)", type(doc).__name__, "must be a TOML table")
    schema = doc.get("schema")
    if isinstance(schema, str) and schema.startswith("umbilical-plant/"):
        raise fail("schema", schema, "this is a plant file, not a gain file: give it as --plant FILE; "
                   "a gain file is written by `umbilical-design design`")
    if schema in ("umbilical-gains/1", "umbilical-gains/2"):
        raise fail("schema", schema, f"written by an older umbilical-design (before [runtime] or the re-simulated "
                   f"[adaptive] proof); this tool reads {GAIN_SCHEMA!r}: rerun `umbilical-design design`")
    if schema != GAIN_SCHEMA:
        raise fail("schema", schema, f"unknown gain-file schema; this tool reads {GAIN_SCHEMA!r}")
    allowed = {"schema", "provenance", "plant", *DESIGN_SECTIONS}
    for key in doc:
        if key not in allowed:
            raise fail(key, doc[key] if not isinstance(doc[key], dict) else "(table)",
                       "unknown section; accepted: " + ", ".join(sorted(allowed)))
    prov = doc.get("provenance")
    if not isinstance(prov, dict):
        raise fail("provenance", prov, "missing section" if prov is None else "must be a table")
    for key in prov:
        if key not in ("tool_version", "plant_sha256", "plant_source", *DESIGN_SECTIONS):
            raise fail(f"provenance.{key}", prov[key], "unknown key")
    for key in ("tool_version", "plant_sha256", "plant_source"):
        if not isinstance(prov.get(key), str):
            raise fail(f"provenance.{key}", prov.get(key), "missing; must be a string" if key not in prov else "must be a string")
    if not _is_sha256(prov["plant_sha256"]):
        raise fail("provenance.plant_sha256", prov["plant_sha256"], "must be 64 lowercase hex digits")
    if "plant" not in doc:
        raise fail("plant", None, "missing section")
    try:
        plant = plant_from_dict(doc["plant"], source="plant")
    except ParameterError as exc:
        field = exc.field if exc.field.startswith("plant") else f"plant.{exc.field}"
        raise fail(field, exc.value, exc.accepted) from None
    sections: dict[str, DesignSection] = {}
    section_prov: dict[str, SectionProvenance] = {}
    for name, cls in DESIGN_SECTIONS.items():
        if name in doc:
            try:
                try:
                    sections[name] = load_section(cls, doc[name], f"{name}.", fail)
                except ParameterError as exc:  # a cross-field rule of a section shared with the plant file
                    raise fail(exc.field, exc.value, exc.accepted) from None
                if name not in prov:
                    raise fail(f"provenance.{name}", None, "missing; every design section needs its provenance")
                section_prov[name] = load_section(SectionProvenance, prov[name], f"provenance.{name}.", fail)
            except GainFileError as exc:
                if exc.path is None:
                    raise fail(exc.field, exc.value, exc.accepted) from None
                raise
        elif name in prov:
            raise fail(f"provenance.{name}", "(table)", f"provenance for a missing [{name}] section")
    return GainFile(schema=schema, tool_version=prov["tool_version"],
                    plant_sha256=prov["plant_sha256"], plant_source=prov["plant_source"],
                    plant=plant, sections=sections, section_provenance=section_prov)


def parse_gainfile_bytes(data: bytes, *, path: str | None = None) -> GainFile:
    """Parse gain-file bytes strictly; every failure is a one-line :class:`GainFileError`."""
    from .safe_input import InputRefused, loads_toml

    try:
        doc = loads_toml(data, max_bytes=MAX_FILE_BYTES)
    except InputRefused as exc:
        raise GainFileError("(file)", WHOLE_FILE, str(exc), path=path) from None
    return gainfile_from_dict(doc, path=path)


def load_gainfile(path: str | Path) -> GainFile:
    """Read (a regular file within the size cap) and strictly parse a gain file."""
    from .safe_input import InputRefused, read_regular_file

    p = str(path)
    try:
        data = read_regular_file(path, max_bytes=MAX_FILE_BYTES)
    except InputRefused as exc:
        raise GainFileError("(file)", WHOLE_FILE, str(exc), path=p) from None
    return parse_gainfile_bytes(data, path=p)


def utc_now() -> str:
    return datetime.now(timezone.utc).replace(microsecond=0).isoformat().replace("+00:00", "Z")


def update_section(path: str | Path, loaded: LoadedPlant, name: str, section: DesignSection, *,
                   command: str, tool_version: str, created_utc: str | None = None) -> GainFile:
    """:func:`update_design_section`, returning only the gain file written."""
    return update_design_section(path, loaded, name, section, command=command, tool_version=tool_version,
                                 created_utc=created_utc).gainfile


def update_design_section(path: str | Path, loaded: LoadedPlant, name: str, section: DesignSection, *,
                          command: str, tool_version: str, created_utc: str | None = None) -> UpdateResult:
    """Write or update one design section of the gain file at ``path``, atomically.

    An existing file must parse (a malformed one, or a file that is not a gain file, is never
    overwritten) and must have been designed from the same plant; otherwise
    :class:`GainFileError` is raised and nothing is written. Sections proven against the one
    replaced are removed, the plant copies ([limits], [rates], [runtime]) filled in
    (:mod:`.gainfile_update`); returns an :class:`~.gainfile_update.UpdateResult`.
    """
    from .gainfile_update import UpdateResult, check_gains_target, merge_section

    if name not in DESIGN_SECTIONS or not isinstance(section, DESIGN_SECTIONS[name]):
        raise TypeError(f"not a design section: {name}")  # pragma: no cover - programming error
    p = Path(path)
    check_gains_target(p, plant_path=None if loaded.source.startswith("<") else loaded.source)
    sections: dict[str, DesignSection] = {}
    section_prov: dict[str, SectionProvenance] = {}
    if p.exists():
        old = load_gainfile(p)
        if old.plant != loaded.plant:
            raise GainFileError(
                "plant", loaded.source,
                f"differs from the plant the existing file {p} was designed from ({old.plant_source}); "
                "write a new gain file or rerun `umbilical-design design`", path=str(p))
        sections, section_prov = dict(old.sections), dict(old.section_provenance)
    sections, removed, added = merge_section(sections, name, section, loaded.plant)
    when = created_utc or utc_now()
    for sec in (name, *added):
        section_prov[sec] = SectionProvenance(command=command, created_utc=when, tool_version=tool_version)
    for sec in removed:
        section_prov.pop(sec, None)
    gf = GainFile(schema=GAIN_SCHEMA, tool_version=tool_version, plant_sha256=loaded.sha256,
                  plant_source=loaded.source, plant=loaded.plant,
                  sections={n: sections[n] for n in DESIGN_SECTIONS if n in sections},
                  section_provenance=section_prov)
    write_bytes_atomic(p, gf.dumps().encode("utf-8"))
    return UpdateResult(gainfile=gf, removed=removed, added=added)


def build_gainfile(loaded: LoadedPlant, sections: dict[str, DesignSection], *, command: str, tool_version: str,
                   created_utc: str | None = None) -> GainFile:
    """A gain file in memory from its design sections (all written by one command)."""
    for name, section in sections.items():
        if name not in DESIGN_SECTIONS or not isinstance(section, DESIGN_SECTIONS[name]):
            raise TypeError(f"not a design section: {name}")  # pragma: no cover - programming error
    when = created_utc or utc_now()
    prov = {name: SectionProvenance(command=command, created_utc=when, tool_version=tool_version)
            for name in sections}
    return GainFile(schema=GAIN_SCHEMA, tool_version=tool_version, plant_sha256=loaded.sha256,
                    plant_source=loaded.source, plant=loaded.plant,
                    sections={n: sections[n] for n in DESIGN_SECTIONS if n in sections},
                    section_provenance=prov)


def write_gainfile(path: str | Path, gf: GainFile) -> None:
    """Write a whole gain file atomically."""
    write_bytes_atomic(path, gf.dumps().encode("utf-8"))


def hydraulic_section_from_design(design: ThreeStateDesign, plant: Plant, *,
                                  decoupling: str | None = None) -> HydraulicSection:
    """The [hydraulic] section of a :class:`~umbilical_design.hydraulic.three_state.ThreeStateDesign`
    (``decoupling``: the runtime's leg law, ``dynamics.decoupling``; default the plant's ``[design]``)."""
    s = design.servo
    return HydraulicSection(
        cylinder_model=s.cylinder_model, compensated=s.compensated,
        omega_h_rad_s=float(s.omega_h_rad_s), zeta_h=float(s.zeta_h), k_sh=float(s.k_sh),
        omega_nc_rad_s=float(design.omega_nc_rad_s), k_df=float(design.k_df),
        k_vf=float(design.k_vf), k_af=float(design.k_af),
        poles_re=tuple(float(p.real) for p in design.poles),
        poles_im=tuple(float(p.imag) for p in design.poles),
        routh_stable=bool(design.routh_stable), bandwidth_rad_s=float(design.bandwidth_rad_s),
        overshoot_pct=float(design.overshoot_pct), rise_time_s=float(design.rise_time_s),
        settling_time_s=float(design.settling_time_s),
        reference_step_m=float(design.reference_step_m),
        peak_command_v=float(design.peak_command_v), input_max_v=plant.valve.input_max_v,
        compensation_guard_fraction=plant.compensation.guard_fraction,
        compensation_deadband_v=plant.compensation.deadband_fraction * plant.valve.input_max_v,
        decoupling=plant.design.decoupling if decoupling is None else decoupling)




def impedance_section_from_check(check: ImpedanceCheck) -> ImpedanceSection:
    """The [impedance] section of an :class:`~umbilical_design.impedance.check.ImpedanceCheck`
    made with ``servo_mode = 'both'`` that passed."""
    a = check.axes

    def col(fn):
        return tuple(float(fn(v)) for v in a)

    return ImpedanceSection(
        servo_check=check.servo_mode, servo_omega_nc_rad_s=float(check.servo_omega_nc_rad_s),
        mass=col(lambda v: v.spec.m_d), damping=col(lambda v: v.spec.b_d),
        stiffness=col(lambda v: v.spec.k_d), stiffness_min=col(lambda v: v.spec.k_e_min),
        stiffness_max=col(lambda v: v.spec.k_e_max), environment_damping=col(lambda v: v.spec.b_e),
        environment_mass=col(lambda v: v.spec.m_e), desired_force=col(lambda v: v.spec.f_r),
        zeta_d=col(lambda v: v.zeta_d), bound_min_zeta_d=col(lambda v: v.bound_min_zeta_d),
        frequency_margin=col(lambda v: v.frequency_margin),
        contact_min_ideal=col(lambda v: v.contact_min_ideal),
        contact_min_hydraulic=col(lambda v: v.contact_min_hydraulic),
        suggested=bool(check.suggested), suggest_margin=float(check.margin))



ADAPTIVE_EVIDENCE = ("final_force_n", "settling_time_s", "lyapunov_initial", "lyapunov_final")
"""The [adaptive] fields check-gains re-simulates (every other field is an input of that run)."""


def adaptive_section_from_run(run: AdaptiveRun) -> AdaptiveSection:
    """The [adaptive] section of a settled :class:`~umbilical_design.sim.adaptive_job.AdaptiveRun`."""
    p, s, m = run.model.adaptive, run.scenario, run.metrics
    from .impedance.adaptive import ORIGIN

    fields = dict(
        gamma1=p.gamma1, gamma2=p.gamma2, stiffness_min=p.stiffness_min, stiffness_max=p.stiffness_max,
        contact_gate_n=p.contact_gate_n, freeze_out_of_contact=p.freeze_out_of_contact,
        k_e_initial=s.k_e_initial, x_e_initial=s.x_e_initial, desired_force_n=s.f_r_n, origin=ORIGIN,
        control_period_s=run.model.dt_s, scenario=s.name, scenario_k_e_n_per_m=s.k_e_n_per_m,
        scenario_x_e_m=s.x_e_m, x_start_m=s.x_start_m, duration_s=s.duration_s, servo=run.model.servo_name,
        impedance_m_d=run.model.m_d, impedance_b_d=run.model.b_d, impedance_k_d=run.model.k_d,
        force_noise_n=run.force_noise_n, position_noise_m=run.position_noise_m, seed=run.seed,
        final_force_n=m.final_force_n, settling_time_s=float(m.settling_time_s),
        lyapunov_initial=run.lyapunov_initial, lyapunov_final=run.lyapunov_final)
    return AdaptiveSection(**fields)


__all__ = ["GAIN_SCHEMA", "AdaptiveSection", "GainFile", "HydraulicSection", "ImpedanceSection",
           "SectionProvenance", "load_gainfile", "adaptive_section_from_run",
           "parse_gainfile_bytes", "gainfile_from_dict", "update_section",
           "hydraulic_section_from_design", "impedance_section_from_check", "build_gainfile",
           "write_gainfile", "FollowingSection", "following_section_from_check"]
