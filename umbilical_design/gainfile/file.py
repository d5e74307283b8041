"""THE gain-file schema: dataclasses, strict load, atomic dump, provenance.

A gain file is TOML, one per rig, written only by the design commands and read only through
this module. Layout (schema ``umbilical-gains/4``)::

    schema = "umbilical-gains/4"
    [provenance]            tool version, plant SHA-256 and source, the plant keys left to their
                            defaults (plant_defaults, written only when there are any);
                            per section: command, UTC time
    [plant]                 a full copy of the plant file the design used (so the file verifies alone)
    [hydraulic]             three-state design and its evidence (place-poles)
    [impedance]             target impedance per axis, environment range, verdict evidence (impedance-check)
    [adaptive]              estimator gains, bounds, initial estimates, the simulation that proved them
    [limits], [rates]       operating limits and loop rates the runtime enforces (from the plant file)
    [runtime]               the runtime controller's observer, staleness, rate limits, safe stop (plant file)
    [following]             the port motion the impedance was designed to follow, its verdicts' evidence
    [docking]               the docking simulation that proved the file, bound to its inputs (gainfile_docking)
    [certificate]           the gains on a validation sample of the dispersions: bounds, verdict (gainfile.certificate)

The design sections' dataclasses and their builders live in :mod:`.gainfile_sections`
(re-exported here); this module composes them (``DESIGN_SECTIONS``), reads, writes and updates
the file.

Schema 2 added [runtime]; schema 3 replaced the SHA-256 binding the [adaptive] evidence to its inputs
by a re-simulation in check-gains (and stores the start position); schema 4 made the leg
observer's pole a designed value of [hydraulic] (schema 3's runtime ran the [runtime] copy's). Older files are refused with
a pointer to ``design``. Every section
but ``provenance`` and ``plant`` is optional at load; ``check-gains`` decides what a complete
file needs. Unknown schema versions, unknown sections and unknown keys are refused by name.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Union

from ..core.schema import check_bounds, load_section, param, section_to_dict
from ..core.atomic import write_bytes_atomic
from ..core.errors import WHOLE_FILE, GainFileError, ParameterError
from ..plant.sections.adaptive import AdaptiveParams
from ..plant.file import (OPTIONAL_SECTIONS, Limits, LoadedPlant, Plant, Rates, RuntimeSettings, plant_and_defaults,
                          plant_from_dict, plant_keys)  # noqa: F401 - plant_from_dict: re-exported
from ..core.safe_input import MAX_FILE_BYTES, InputRefused, loads_toml, read_regular_file
from .certificate import CertificateSection
from .docking import DockingSection, canonical_sha256
from .following import FollowingSection
from .sections import ADAPTIVE_EVIDENCE, AdaptiveSection, HydraulicSection, ImpedanceSection, SectionProvenance
from .update import UpdateResult, check_gains_target, merge_section

GAIN_SCHEMA = "umbilical-gains/4"


# name -> dataclass of every optional design section, in file order
DESIGN_SECTIONS: dict[str, type] = {"hydraulic": HydraulicSection, "impedance": ImpedanceSection,
                                    "adaptive": AdaptiveSection, "limits": Limits, "rates": Rates,
                                    "runtime": RuntimeSettings, "following": FollowingSection,
                                    "docking": DockingSection, "certificate": CertificateSection}
"""Every design section, in file order. A complete gain file (what ``design`` writes and
``check-gains`` requires) has all of them."""

PROOF_SECTIONS = ("docking", "certificate")
"""Sections the runtime does not need (:attr:`GainFile.missing_sections` leaves them out):
[docking] is made by running the runtime on the file (``gainfile_docking``); check-gains
requires it (``docking.proven``). [certificate] (``gainfile.certificate``) is the file's
validation on the dispersions, made by running it too; check-gains checks its binding."""

DesignSection = Union[HydraulicSection, ImpedanceSection, AdaptiveSection, Limits, Rates, RuntimeSettings,
                      FollowingSection, DockingSection, CertificateSection]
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
    plant_defaults: tuple[str, ...] = ()
    """The ``"section.key"`` names the plant file left out and its loader filled from their
    declared defaults (``plant.defaults``); the [plant] copy holds every value either way."""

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
    def docking(self) -> DockingSection | None:
        return self.sections.get("docking")

    @property
    def certificate(self) -> CertificateSection | None:
        return self.sections.get("certificate")

    @property
    def missing_sections(self) -> list[str]:
        return [n for n in DESIGN_SECTIONS if n not in self.sections and n not in PROOF_SECTIONS]

    def to_dict(self) -> dict[str, Any]:
        """TOML-ready dict in the canonical key order."""
        prov: dict[str, Any] = {"tool_version": self.tool_version,
                                "plant_sha256": self.plant_sha256,
                                "plant_source": self.plant_source}
        if self.plant_defaults:
            prov["plant_defaults"] = list(self.plant_defaults)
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
        if "docking" not in self.sections:
            header += ("# [docking]: NOT proven -- never docked in simulation; check-gains fails it, the runtime refuses it, until\n"
                       "# `umbilical-design simulate-docking --gains FILE --write` (or `umbilical-design design`).\n")
        cert = self.sections.get("certificate")
        if cert is not None and not cert.passed:
            header += ("# [certificate]: FAILED -- on its validation sample the failure-probability bound exceeds its\n"
                       "# target (verdict = \"fail\"); check-gains fails the file while it stands.\n")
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
    if schema == "umbilical-gains/3":
        raise fail("schema", schema, f"its leg observer runs the [runtime] copy's observer_pole; this tool reads "
                   f"{GAIN_SCHEMA!r}, whose [hydraulic] observer_pole is the designed one: rerun `umbilical-design design`")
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
        if key not in ("tool_version", "plant_sha256", "plant_source", "plant_defaults", *DESIGN_SECTIONS):
            raise fail(f"provenance.{key}", prov[key], "unknown key")
    for key in ("tool_version", "plant_sha256", "plant_source"):
        if not isinstance(prov.get(key), str):
            raise fail(f"provenance.{key}", prov.get(key), "missing; must be a string" if key not in prov else "must be a string")
    if not _is_sha256(prov["plant_sha256"]):
        raise fail("provenance.plant_sha256", prov["plant_sha256"], "must be 64 lowercase hex digits")
    plant_defaults = prov.get("plant_defaults", [])
    known = plant_keys()
    if (not isinstance(plant_defaults, list) or not plant_defaults and "plant_defaults" in prov
            or not all(isinstance(k, str) and k in known for k in plant_defaults)):
        raise fail("provenance.plant_defaults", plant_defaults, "must be a non-empty list of plant keys "
                   "(\"section.key\", as docs/plant-reference.md names them), or absent")
    if "plant" not in doc:
        raise fail("plant", None, "missing section")
    try:
        plant, defaulted = plant_and_defaults(doc["plant"], source="plant")
    except ParameterError as exc:
        field = exc.field if exc.field.startswith("plant") else f"plant.{exc.field}"
        raise fail(field, exc.value, exc.accepted) from None
    # the copy holds every value the design used: nothing of it is left to a default, except a
    # whole optional section a gain file written before the plant-file defaults may lack
    copied = doc["plant"]
    for key in defaulted:
        section = key.split(".")[0]
        if section not in OPTIONAL_SECTIONS or section in copied:
            raise fail(f"plant.{key}", None, "missing: the [plant] copy holds every value the design used "
                       "(rerun `umbilical-design design`)")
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
                    plant=plant, sections=sections, section_provenance=section_prov,
                    plant_defaults=tuple(plant_defaults))


def parse_gainfile_bytes(data: bytes, *, path: str | None = None) -> GainFile:
    """Parse gain-file bytes strictly; every failure is a one-line :class:`GainFileError`."""
    try:
        doc = loads_toml(data, max_bytes=MAX_FILE_BYTES)
    except InputRefused as exc:
        raise GainFileError("(file)", WHOLE_FILE, str(exc), path=path) from None
    return gainfile_from_dict(doc, path=path)


def load_gainfile(path: str | Path) -> GainFile:
    """Read (a regular file within the size cap) and strictly parse a gain file."""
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
    stored = sections.get(name)
    sections, removed, added = merge_section(sections, name, section, loaded.plant)
    kept = stored is not None and sections[name] is stored and name in section_prov
    when = created_utc or utc_now()
    for sec in ((() if kept else (name,)) + added):
        section_prov[sec] = SectionProvenance(command=command, created_utc=when, tool_version=tool_version)
    for sec in removed:
        section_prov.pop(sec, None)
    gf = GainFile(schema=GAIN_SCHEMA, tool_version=tool_version, plant_sha256=loaded.sha256,
                  plant_source=loaded.source, plant=loaded.plant,
                  sections={n: sections[n] for n in DESIGN_SECTIONS if n in sections},
                  section_provenance=section_prov, plant_defaults=loaded.defaulted)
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
                    section_provenance=prov, plant_defaults=loaded.defaulted)


def input_digests(gf: GainFile) -> dict[str, str]:
    """``plant_sha256`` and ``sections_sha256`` of ``gf`` as a proof section ([docking],
    [certificate]) must state them: the [plant] copy, and every design section but the proofs
    (file order)."""
    others = {name: section_to_dict(gf.sections[name]) for name in certified_sections(gf)}
    return {"plant_sha256": canonical_sha256(gf.plant.to_dict()), "sections_sha256": canonical_sha256(others)}


def certified_sections(gf: GainFile) -> list[str]:
    """The design sections a proof of ``gf`` is bound to: all but the proofs (file order)."""
    return [n for n in DESIGN_SECTIONS if n in gf.sections and n not in PROOF_SECTIONS]


binding_digests = input_digests
"""The digests a [certificate] of ``gf`` must state (the same binding as [docking]'s)."""


def write_gainfile(path: str | Path, gf: GainFile) -> None:
    """Write a whole gain file atomically."""
    write_bytes_atomic(path, gf.dumps().encode("utf-8"))


__all__ = ["ADAPTIVE_EVIDENCE", "binding_digests", "certified_sections", "AdaptiveSection", "CertificateSection", "DESIGN_SECTIONS", "DesignSection", "DockingSection",
           "FollowingSection", "PROOF_SECTIONS",
           "GAIN_SCHEMA", "GainFile", "HydraulicSection", "ImpedanceSection", "SectionProvenance",
           "build_gainfile", "gainfile_from_dict", "input_digests", "load_gainfile", "parse_gainfile_bytes", "update_design_section", "update_section", "utc_now",
           "write_gainfile"]
