"""A verified gain file's runtime configuration as JSON: every number the runtime's tick reads
(:class:`~umbilical_design.runtime.config.RuntimeConfig`) for a controller outside Python, and
for the runtime's own JSON route (``Controller.from_runtime_config_json``).

The gain file must pass the gate the runtime's activation applies
(``runtime.activation.activation_checks``) before anything is written: the JSON route builds a
controller without re-verifying, so the export is where the verification happens, and the
document's header records it (the checks' names and count). The document's layout and its
strict reader are ``runtime.config_json``; its schema is :mod:`.runtime_schema`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ...core.errors import GainFileError, ParameterError
from ...gainfile.file import GainFile
from ...runtime.activation import activation_checks
from ...runtime.config import FORCE_SENSORS, RuntimeConfig
from ...runtime.config_json import document, document_text

__all__ = ["RuntimeJsonExport", "export_runtime_json"]


@dataclass(frozen=True)
class RuntimeJsonExport:
    """An export: the gate's checks and, when every one passed, the document.

    Attributes
    ----------
    source
        The gain file's path (for the messages).
    checks
        Every activation check of the gain file (``verify.checks.Check``).
    doc
        The document (``runtime.config_json.document``), or None when a check failed.
    """

    source: str
    checks: tuple[Any, ...]
    doc: dict[str, Any] | None

    @property
    def ok(self) -> bool:
        return self.doc is not None

    @property
    def failed(self) -> list[Any]:
        return [c for c in self.checks if not c.ok]

    @property
    def text(self) -> str:
        """The document as written (only for a passing export)."""
        if self.doc is None:
            raise ValueError("a refused export has no document")
        return document_text(self.doc)

    def error_line(self) -> str:
        """The failing checks' names in one line (their messages: :meth:`summary`)."""
        bad = self.failed
        return (f"fails {len(bad)} of the runtime's {len(self.checks)} activation checks: "
                + ", ".join(c.name for c in bad))

    def summary(self) -> str:
        """What was checked and what the document holds (or the failing checks)."""
        if not self.ok:
            return "\n".join([f"{self.source}: refused, the runtime's activation would refuse it:"]
                             + [f"FAIL {c.name}: {c.message}" for c in self.failed])
        h, n = self.doc["header"], len(self.doc["config"])
        return (f"{self.source}: passes all {h['verification']['checks_passed']} activation checks; "
                f"{n} runtime-config fields (SI), schema version {h['schema_version']}, "
                f"gain file SHA-256 {h['gain_file_sha256'][:12]}..., plant SHA-256 {h['plant_sha256'][:12]}...")


def export_runtime_json(gf: GainFile, *, source: str, sha256: str, tool_version: str,
                        plant_file: tuple[bytes, str], force_sensor: str = "plate") -> RuntimeJsonExport:
    """The runtime configuration of ``gf`` as a JSON document, if ``gf`` passes the activation's
    checks against the rig's plant file (as ``Controller.from_gain_file(plant=...)``: the runtime
    built from the JSON trusts the export, so every number it takes from the file's ``[plant]``
    copy is checked against the rig's plant file here).

    Parameters
    ----------
    gf
        The parsed gain file.
    source
        Its path (messages only).
    sha256
        The SHA-256 of its bytes (the header's ``gain_file_sha256``).
    tool_version
        This package's version (the header's ``package_version``).
    plant_file
        (bytes, path) of the rig's plant file: its SHA-256, contents and defaults against the
        gain file's provenance and copy (``check-gains --plant``).
    force_sensor
        The force input the controller reads: 'plate' (the rig's force plate) or 'contact'
        (as for ``Controller``); the other activation options are the runtime's defaults.

    Returns
    -------
    RuntimeJsonExport
        The checks, and the document when all of them pass.

    Examples
    --------
    >>> from umbilical_design.gainfile.file import load_gainfile                     # doctest: +SKIP
    >>> plant = (open("examples/plant.toml", "rb").read(), "examples/plant.toml")  # doctest: +SKIP
    >>> r = export_runtime_json(load_gainfile("examples/gains.toml"), source="g", sha256="0" * 64,
    ...                         tool_version="1", plant_file=plant)                 # doctest: +SKIP
    >>> r.ok, r.doc["header"]["verification"]["checks_passed"]                     # doctest: +SKIP
    (True, 124)
    """
    if force_sensor not in FORCE_SENSORS:
        raise ParameterError("force_sensor", force_sensor, "must be one of " + ", ".join(map(repr, FORCE_SENSORS)))
    missing = gf.missing_sections
    if missing:                                   # (as the activation: an incomplete file is no input)
        raise GainFileError("(file)", ", ".join(missing), "the runtime needs a complete gain file; missing "
                            "section(s)", path=source)
    checks = tuple(activation_checks(gf, plant_file=plant_file))
    if not all(c.ok for c in checks):
        return RuntimeJsonExport(source=source, checks=checks, doc=None)
    cfg = RuntimeConfig.from_gain_file(gf, force_sensor=force_sensor)
    doc = document(cfg, package_version=tool_version, gain_file_sha256=sha256, plant_sha256=gf.plant_sha256,
                   checks=[c.name for c in checks])
    return RuntimeJsonExport(source=source, checks=checks, doc=doc)
