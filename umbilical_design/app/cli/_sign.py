"""check-gains ``--sign``: an attestation (``GAINS.att``, ``verify.attestation``) for each file
that passed, written atomically; nothing for a file that failed or changed while it was checked."""

from __future__ import annotations

import hashlib


def read_before(paths) -> dict[str, bytes | None]:
    """Each file's bytes before the check (None: unreadable; the report says why)."""
    from ...core.safe_input import InputRefused, read_regular_file

    out: dict[str, bytes | None] = {}
    for p in paths:
        try:
            out[p] = read_regular_file(p)
        except InputRefused:
            out[p] = None
    return out


def sign_passing(report, before: dict[str, bytes | None], *, plant_path: str, key, full: bool) -> dict[str, dict]:
    """Write ``FILE.att`` for every file of ``report`` that passed; returns per path
    ``{"attestation": path or None, "status": text}``.

    Raises
    ------
    WriteError
        An attestation could not be written (the path named; nothing half-written).
    """
    from ...core.atomic import write_bytes_atomic
    from ...core.errors import GainFileError
    from ...core.safe_input import InputRefused, read_regular_file
    from ...gainfile.file import parse_gainfile_bytes
    from ...verify.attestation import attestation_bytes, attestation_path

    try:
        plant = read_regular_file(plant_path)
    except InputRefused as exc:
        plant, plant_error = None, str(exc)
    gate = "check-gains --plant" + (" --full" if full else "")
    out: dict[str, dict] = {}
    for f in report.files:
        if not f.ok:
            out[f.path] = {"attestation": None, "status": "not signed: the file does not pass"}
            continue
        data = before.get(f.path)
        try:
            now = read_regular_file(f.path)
        except InputRefused:
            now = None
        if data is None or now != data:
            out[f.path] = {"attestation": None, "status": "not signed: the file changed while it was checked"}
            continue
        if plant is None:
            out[f.path] = {"attestation": None, "status": f"not signed: {plant_error}"}
            continue
        try:
            designed_from = parse_gainfile_bytes(data, path=f.path).plant_sha256
        except GainFileError as exc:            # (it passed: unreachable unless it changed)
            out[f.path] = {"attestation": None, "status": f"not signed: {exc}"}
            continue
        if hashlib.sha256(plant).hexdigest() != designed_from:
            out[f.path] = {"attestation": None, "status": f"not signed: {plant_path} changed while it was checked"}
            continue
        passed = sum(1 for c in f.checks if c.ok)
        att = attestation_path(f.path)
        write_bytes_atomic(att, attestation_bytes(data, plant, key, checks=passed, gate=gate))
        out[f.path] = {"attestation": str(att), "status": f"signed: {att} ({passed} checks, {gate})"}
    return out
