"""A signed attestation of check-gains' verdict: what the CI gate signs, what the rig verifies.

``check-gains --plant PLANT --sign KEY GAINS`` writes ``GAINS.att`` when GAINS passes; the
runtime (``Controller.from_gain_file(GAINS, trusted_keys=[...])``) activates the file only if
the attestation verifies with one of its trusted public keys and says that exactly these bytes
passed this package version's gate against the rig's plant file.

The ``.att`` file is JSON (UTF-8)::

    {"payload": {"schema": "umbilical-design.attestation/1",
                 "gains_sha256": "<64 hex>",      the gain file's bytes
                 "plant_sha256": "<64 hex>",      the plant file's bytes (--plant)
                 "package_version": "0.1.0",      the umbilical-design that checked it
                 "verdict": "pass",
                 "checks": 124,                   how many criteria passed
                 "gate": "check-gains --plant"},  the gate's options (--full: the proof re-run)
     "public_key_sha256": "<64 hex>",             the signer's raw 32-byte key, hashed
     "signature": "<base64>"}                     Ed25519 over canonical(payload)

``canonical(payload)`` is ``json.dumps(payload, sort_keys=True, separators=(",", ":"),
ensure_ascii=True)`` encoded as ASCII: the signature covers every payload field, the schema
included; the key's digest outside it only names the key (a wrong one fails the signature).

Keys (``umbilical-design keygen``): the private key is PKCS #8 PEM, unencrypted, written 0600;
the public key is SubjectPublicKeyInfo PEM. ``cryptography`` is imported only here, when a key
or an attestation is used.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

from ..core.atomic import create_new
from ..core.errors import WHOLE_FILE, GainFileError, ParameterError
from ..core.safe_input import InputRefused, read_regular_file
from ..core.version import __version__

__all__ = ["ATTESTATION_SCHEMA", "ATTESTATION_SUFFIX", "Attested", "AttestationError", "attestation_bytes",
           "attestation_path", "canonical", "generate_key_pair", "load_private_key", "load_public_key",
           "verify_attestation", "write_key_pair"]

ATTESTATION_SCHEMA = "umbilical-design.attestation/1"
ATTESTATION_SUFFIX = ".att"
MAX_ATTESTATION_BYTES = 64 * 1024       # a real one is ~600 bytes: anything larger is not one
PAYLOAD_KEYS = {"schema": str, "gains_sha256": str, "plant_sha256": str, "package_version": str,
                "verdict": str, "checks": int, "gate": str}


def _sign_with(gains_path) -> str:
    return f"`umbilical-design check-gains --plant PLANT --sign KEY {Path(gains_path).name}` on the CI"


class AttestationError(GainFileError):
    """The attestation is missing, unreadable, not signed by a trusted key, or does not vouch
    for this gain file (its bytes, this package version, a passing verdict). One line."""


def _refuse(path: str | Path, why: str) -> AttestationError:
    return AttestationError("attestation", WHOLE_FILE, why, path=str(path))


def attestation_path(gains_path: str | Path) -> Path:
    """``GAINS.att``: the attestation beside a gain file."""
    return Path(str(gains_path) + ATTESTATION_SUFFIX)


def canonical(payload: dict) -> bytes:
    """The bytes the signature covers (sorted keys, no spaces, ASCII)."""
    return json.dumps(payload, sort_keys=True, separators=(",", ":"), ensure_ascii=True).encode("ascii")


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _raw(public_key) -> bytes:
    from cryptography.hazmat.primitives import serialization

    return public_key.public_bytes(serialization.Encoding.Raw, serialization.PublicFormat.Raw)


# -- keys --------------------------------------------------------------------------------------
def generate_key_pair() -> tuple[bytes, bytes]:
    """A new Ed25519 key pair: (private key PKCS #8 PEM, public key SubjectPublicKeyInfo PEM)."""
    from cryptography.hazmat.primitives import serialization
    from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PrivateKey

    key = Ed25519PrivateKey.generate()
    private = key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                serialization.NoEncryption())
    public = key.public_key().public_bytes(serialization.Encoding.PEM,
                                           serialization.PublicFormat.SubjectPublicKeyInfo)
    return private, public


def write_key_pair(folder: str | Path, name: str = "ci") -> tuple[Path, Path]:
    """Write a new key pair as ``folder/NAME.key`` (0600) and ``folder/NAME.pub``; the folder is
    made if missing. Neither file is overwritten, and on a failure neither is left.

    Raises
    ------
    ParameterError
        A file already exists, ``name`` is not a plain file name, or the write failed (one line
        naming the path).
    """
    if not name or name in (".", "..") or "/" in name or os.sep in name or "\x00" in name:
        raise ParameterError("--name", name, "a plain file name (no folder separators)")
    folder = Path(folder)
    key_path, pub_path = folder / f"{name}.key", folder / f"{name}.pub"
    for p in (key_path, pub_path):
        if os.path.lexists(p):
            raise ParameterError("--out", str(folder), f"{p} already exists: keygen never overwrites a key "
                                 "(remove it, or choose another --out or --name)")
    private, public = generate_key_pair()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        create_new(key_path, private, 0o600)
        try:
            create_new(pub_path, public, 0o644)
        except BaseException:
            key_path.unlink(missing_ok=True)
            raise
    except FileExistsError as exc:
        raise ParameterError("--out", str(folder), f"{exc.filename or folder} already exists: keygen never "
                             "overwrites a key") from None
    except OSError as exc:
        raise ParameterError("--out", str(folder), f"{exc.filename or folder}: {exc.strerror or exc}; no key "
                             "was written") from None
    return key_path, pub_path


def load_private_key(path: str | Path):
    """The Ed25519 private key of a PEM file (``keygen``'s ``.key``).

    Raises
    ------
    ParameterError
        Unreadable, or not an unencrypted Ed25519 private key in PEM (``--sign`` named).
    """
    from cryptography.hazmat.primitives import serialization
    from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PrivateKey

    try:
        data = read_regular_file(path, max_bytes=MAX_ATTESTATION_BYTES, kind="a key file")
    except InputRefused as exc:
        raise ParameterError("--sign", str(path), str(exc)) from None
    try:
        key = serialization.load_pem_private_key(data, password=None)
    except (ValueError, TypeError) as exc:
        raise ParameterError("--sign", str(path), f"not an unencrypted private key in PEM ({exc}); "
                             "`umbilical-design keygen --out DIR` makes one") from None
    if not isinstance(key, Ed25519PrivateKey):
        raise ParameterError("--sign", str(path), f"a {type(key).__name__}, not an Ed25519 private key")
    return key


def load_public_key(source: str | Path | bytes):
    """An Ed25519 public key: a path to a PEM file, PEM bytes, or the raw 32 bytes.

    Raises
    ------
    ParameterError
        Unreadable, or not an Ed25519 public key (``trusted_keys`` named).
    """
    from cryptography.hazmat.primitives import serialization
    from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PublicKey

    if isinstance(source, (bytes, bytearray, memoryview)):
        data, where = bytes(source), "(bytes)"
        if len(data) == 32:
            return Ed25519PublicKey.from_public_bytes(data)
    elif isinstance(source, (str, Path)):
        where = str(source)
        try:
            data = read_regular_file(source, max_bytes=MAX_ATTESTATION_BYTES, kind="a key file")
        except InputRefused as exc:
            raise ParameterError("trusted_keys", where, str(exc)) from None
    else:
        raise ParameterError("trusted_keys", type(source).__name__, "a path to a public key file (PEM), PEM bytes "
                             "or the raw 32 bytes")
    try:
        key = serialization.load_pem_public_key(data)
    except (ValueError, TypeError) as exc:
        raise ParameterError("trusted_keys", where, f"not a public key in PEM ({exc}); keygen's .pub is one") from None
    if not isinstance(key, Ed25519PublicKey):
        raise ParameterError("trusted_keys", where, f"a {type(key).__name__}, not an Ed25519 public key")
    return key


# -- signing -----------------------------------------------------------------------------------
def attestation_bytes(gains: bytes, plant: bytes, private_key, *, checks: int, gate: str = "check-gains --plant",
                      verdict: str = "pass") -> bytes:
    """The ``.att`` document (JSON, newline-terminated) signing ``gains``' verdict against ``plant``."""
    payload = {"schema": ATTESTATION_SCHEMA, "gains_sha256": _sha256(gains), "plant_sha256": _sha256(plant),
               "package_version": __version__, "verdict": verdict, "checks": int(checks), "gate": gate}
    signature = private_key.sign(canonical(payload))
    doc = {"payload": payload, "public_key_sha256": _sha256(_raw(private_key.public_key())),
           "signature": base64.b64encode(signature).decode("ascii")}
    return (json.dumps(doc, indent=1, sort_keys=True) + "\n").encode("ascii")


# -- verifying ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Attested:
    """A verified attestation: what it vouches for (every field signed, the key trusted)."""

    path: str
    gains_sha256: str
    plant_sha256: str
    package_version: str
    verdict: str
    checks: int
    gate: str
    public_key_sha256: str


def _parse(data: bytes, path: Path) -> tuple[dict, bytes, str]:
    try:
        doc = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as exc:
        raise _refuse(path, f"not an attestation (not JSON: {exc})") from None
    if not isinstance(doc, dict) or set(doc) != {"payload", "public_key_sha256", "signature"}:
        raise _refuse(path, "not an attestation: the keys must be payload, public_key_sha256 and signature")
    payload = doc["payload"]
    if not isinstance(payload, dict) or set(payload) != set(PAYLOAD_KEYS):
        raise _refuse(path, f"not an attestation: the payload's keys must be {', '.join(sorted(PAYLOAD_KEYS))}")
    for key, kind in PAYLOAD_KEYS.items():
        if type(payload[key]) is not kind:
            raise _refuse(path, f"payload.{key} must be a {kind.__name__}")
    if payload["schema"] != ATTESTATION_SCHEMA:
        raise _refuse(path, f"schema {payload['schema']!r}: this runtime reads {ATTESTATION_SCHEMA!r}")
    if not isinstance(doc["signature"], str) or not isinstance(doc["public_key_sha256"], str):
        raise _refuse(path, "signature and public_key_sha256 must be strings")
    try:
        signature = base64.b64decode(doc["signature"], validate=True)
    except (binascii.Error, ValueError):
        raise _refuse(path, "signature is not base64") from None
    return payload, signature, doc["public_key_sha256"]


def verify_attestation(gains: bytes, trusted_keys, *, gains_path: str | Path,
                       attestation: str | Path | None = None, gate: str | None = None,
                       sign_with: str | None = None, otherwise: str = "or activate with plant=THE_RIG_PLANT_FILE"
                       ) -> Attested:
    """Verify the attestation of the gain file ``gains`` (its bytes, read from ``gains_path``).

    ``attestation``: its path (default ``GAINS.att``). ``trusted_keys``: the public keys the
    rig trusts (paths, PEM bytes or raw 32 bytes; :func:`load_public_key`). Refused: a missing
    or malformed file, a signature by none of the trusted keys (or over other bytes), a
    different gain file (its SHA-256), another package version (a different version may check
    differently: the file must be checked and signed again with this one), a verdict other
    than 'pass'; with ``gate``, an attestation of another gate (a gain file's attestation is not
    a runtime-config JSON's). ``sign_with`` and ``otherwise`` name, in the refusals, the command
    that signs the file and the other way to activate it.

    Raises
    ------
    AttestationError
        One line naming the attestation and what to do.
    ParameterError
        A trusted key is unreadable or not an Ed25519 public key; none is given.
    """
    from cryptography.exceptions import InvalidSignature

    path = attestation_path(gains_path) if attestation is None else Path(attestation)
    how = sign_with or _sign_with(gains_path)
    keys = [load_public_key(k) for k in (trusted_keys or ())]
    if not keys:
        raise ParameterError("trusted_keys", list(trusted_keys or ()), "at least one public key (keygen's .pub)")
    if not os.path.lexists(path):
        raise _refuse(path, f"no attestation: run {how} (it writes "
                            f"{attestation_path(Path(gains_path).name)} when the file passes) and copy it beside the "
                            f"file on the rig; {otherwise}")
    try:
        data = read_regular_file(path, max_bytes=MAX_ATTESTATION_BYTES, kind="an attestation")
    except InputRefused as exc:
        raise _refuse(path, str(exc)) from None
    payload, signature, key_digest = _parse(data, path)
    message = canonical(payload)
    signer = None
    for key in keys:
        try:
            key.verify(signature, message)
        except InvalidSignature:
            continue
        signer = _sha256(_raw(key))
        break
    if signer is None:
        known = key_digest in {_sha256(_raw(k)) for k in keys}
        raise _refuse(path, (f"the signature does not verify with the trusted key {key_digest[:16]}...: the "
                             "attestation was altered after signing") if known else
                      (f"signed by key {key_digest[:16]}..., not one of the {len(keys)} trusted key(s) "
                       f"({', '.join(_sha256(_raw(k))[:16] + '...' for k in keys)}); sign with a trusted key"))
    sha = _sha256(gains)
    if payload["gains_sha256"] != sha:
        raise _refuse(path, f"{Path(gains_path).name} has SHA-256 {sha[:16]}..., the attestation signs {payload['gains_sha256'][:16]}"
                            f"...: the file changed after it was checked; check and sign it again ({how})")
    if payload["package_version"] != __version__:
        raise _refuse(path, f"signed by umbilical-design {payload['package_version']}, this runtime is {__version__}: "
                            f"another version may check differently; check and sign it again with {__version__} "
                            f"({how})")
    if gate is not None and payload["gate"] != gate:
        raise _refuse(path, f"an attestation of {payload['gate']!r}, not of {gate!r}: sign this file with {how}")
    if payload["verdict"] != "pass":
        raise _refuse(path, f"the signed verdict is {payload['verdict']!r}, not 'pass': the runtime runs only a file "
                            "that passed the gate")
    return Attested(path=str(path), gains_sha256=sha, plant_sha256=payload["plant_sha256"],
                    package_version=payload["package_version"], verdict=payload["verdict"], checks=payload["checks"],
                    gate=payload["gate"], public_key_sha256=signer)
