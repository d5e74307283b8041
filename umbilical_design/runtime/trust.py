"""The activation's rule of trust: the plant is truth, or the file is signed.

Every number the runtime uses either is re-derived from the gain file by the activation's checks
(check-gains' criteria) or comes from the file's ``[plant]`` copy -- and some of those no check
re-derives (the camera, the lasers, the port in the target, the front part, the connector's face:
``verify.unchecked``). So the runtime activates a file only when the copy is known to be the
rig's:

- ``plant=``: the rig's plant file (a path: its SHA-256 against the provenance, its contents
  against the copy, the keys it leaves to defaults against the record -- check-gains ``--plant``'s
  checks), or a parsed plant (:class:`~umbilical_design.plant.file.LoadedPlant`: its SHA-256 and
  contents; :class:`~umbilical_design.plant.file.Plant`: its contents), as the docking
  simulation passes the plant it simulates;
- an attestation (``verify.attestation``), verified by ``Controller.from_gain_file`` against the
  file's bytes: check-gains ``--plant`` passed exactly these bytes, with this package version,
  against the plant file whose SHA-256 it signs (which must be the provenance's).

Both routes also run every check-gains criterion (:func:`~.activation.activation_checks`); only
``unverified_for_tests`` skips them all.
"""

from __future__ import annotations

from pathlib import Path

from ..core.errors import WHOLE_FILE, GainFileError
from ..gainfile.file import GainFile

__all__ = ["NO_TRUST", "refuse_untrusted"]

NO_TRUST = ("the runtime activates a gain file only against the rig's plant file or with a signed attestation: "
            "pass plant=THE_RIG_PLANT_FILE, or trusted_keys=[PUBLIC_KEY] with GAINS.att beside the file "
            "(`umbilical-design check-gains --plant PLANT --sign KEY GAINS` writes it on the CI); without them "
            "the [plant] copy's numbers that no check re-derives would be believed")


def _plant_checks(gains: GainFile, plant) -> tuple[list, tuple[bytes, str] | None]:
    """The checks of a parsed ``plant`` against the copy, or the plant file's (bytes, path)."""
    from ..core.errors import ParameterError
    from ..core.safe_input import InputRefused, read_regular_file
    from ..plant.file import LoadedPlant, Plant
    from ..verify.checks import Check

    if isinstance(plant, (str, Path)):
        try:
            return [], (read_regular_file(plant), str(plant))
        except InputRefused as exc:
            raise ParameterError("plant", str(plant), str(exc)) from None
    if isinstance(plant, LoadedPlant):
        out = [Check("provenance.plant_sha256", plant.sha256 == gains.plant_sha256, plant.sha256, gains.plant_sha256,
                     f"{plant.source} has SHA-256 {plant.sha256[:12]}..., the gain file was designed from "
                     f"{gains.plant_sha256[:12]}...")]
        plant, source = plant.plant, plant.source
    elif isinstance(plant, Plant):
        out, source = [], "the plant given"
    else:
        raise ParameterError("plant", type(plant).__name__, "a plant file's path, a LoadedPlant or a Plant")
    same = plant == gains.plant
    out.append(Check("provenance.plant_contents", same, source, "[plant] copy",
                     f"{source} is the gain file's [plant] copy" if same else
                     f"{source} differs from the gain file's [plant] copy"))
    return out, None


def refuse_untrusted(gains: GainFile, *, plant=None, attested=None, allow_unproven: bool = False) -> list:
    """Every activation check of ``gains`` against ``plant`` or under ``attested`` (a
    ``verify.attestation.Attested`` of the bytes ``gains`` was parsed from); returns them.
    ``allow_unproven``: a file without its docking proof is accepted (``runtime.activation``).

    Raises
    ------
    GainFileError
        Neither given (what to do, in one line); the attestation's plant is not the file's; a
        check fails (the checks named).
    ParameterError
        ``plant`` is unreadable or of another type.
    """
    from .activation import activation_checks

    if plant is None and attested is None:
        raise GainFileError("(file)", WHOLE_FILE, NO_TRUST)
    extra, plant_file = ([], None) if plant is None else _plant_checks(gains, plant)
    if attested is not None and attested.plant_sha256 != gains.plant_sha256:
        raise GainFileError("(file)", WHOLE_FILE, f"the attestation {attested.path} signs the plant file "
                            f"{attested.plant_sha256[:16]}..., the gain file was designed from "
                            f"{gains.plant_sha256[:16]}...: not the attestation of this file")
    checks = extra + list(activation_checks(gains, plant_file=plant_file, allow_unproven=allow_unproven))
    failed = [c for c in checks if not c.ok]
    if failed:
        names = ", ".join(c.name for c in failed)
        raise GainFileError("(file)", names, f"fails {len(failed)} check-gains criteria ({failed[0].name}: "
                            f"{failed[0].message}); the runtime runs only a verified gain file (run "
                            "`umbilical-design check-gains --plant PLANT` for the details)", path=None)
    return checks
