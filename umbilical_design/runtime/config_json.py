"""The runtime configuration as a JSON document, for a consumer outside Python (a PLC, a C++
controller) and for this runtime's JSON route (``Controller.from_runtime_config_json``).

The document is one object, ``{"header": {...}, "config": {...}}``:

- ``header``: the format name (:data:`FORMAT`) and its :data:`SCHEMA_VERSION`, the package
  version that wrote it, the units convention (``"SI"``: each field's unit is in the schema),
  the SHA-256 of the gain file it was exported from and of the plant file that file was
  designed from, the SHA-256 of the config object itself (:func:`config_sha256`), and the
  verification the gain file passed before the export (the runtime's activation gate: the
  names of its checks and their count);
- ``config``: every :class:`~.config.RuntimeConfig` field by name, in field order, as its
  :class:`~.config_spec.FieldSpec` says (arrays as lists, +inf as ``"inf"``).

Floats round-trip exactly: the writer prints each with Python's ``repr`` (the shortest text
that parses back to the same double) and the reader parses it back with ``float``.

:func:`read_document` reads a document strictly: unknown and missing keys, a wrong type or
length, a value out of its range, another format or schema version, duplicate keys, NaN and a
config that no longer matches its digest are each refused in one line naming the field, the
value and what is accepted. It trusts the exporter's verification (it has no gain file to
verify); the header it returns keeps that verification and the digests for provenance.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from pathlib import Path
from typing import Any, NamedTuple

from ..core.errors import WHOLE_FILE, ParameterError, one_line
from ..core.safe_input import MAX_FILE_BYTES, InputRefused, read_regular_file
from .config import RuntimeConfig
from .config_spec import INFINITY, FieldSpec, field_specs

__all__ = ["FORMAT", "GATE", "HEADER_KEYS", "JSON_GATE", "SCHEMA_VERSION", "ConfigDocumentError", "LoadedConfig",
           "config_sha256", "config_values", "document", "document_bytes", "document_text", "load_document", "read_document"]

FORMAT = "umbilical-runtime-config"
"""The document's format name (``header.format``)."""

SCHEMA_VERSION = 1
"""The layout this module writes and the only one it reads (``header.schema_version``)."""

GATE = "runtime-activation"
"""``header.verification.gate``: the gain file passed every check the runtime's activation
makes (``runtime.activation.activation_checks``: check-gains' criteria, the coupled proof
included) before it was exported."""

JSON_GATE = "export --format json --plant"
"""The gate an attestation of a runtime-config document names (``export --sign``): the gain
file it was made from passed the activation's checks against the rig's plant file."""

HEADER_KEYS = ("format", "schema_version", "package_version", "units", "gain_file_sha256", "plant_sha256",
               "config_sha256", "verification")
"""The header's keys, in the order written."""

VERIFICATION_KEYS = ("gate", "passed", "checks_passed", "checks")
"""``header.verification``'s keys, in the order written."""

SHA256 = re.compile(r"[0-9a-f]{64}")


class ConfigDocumentError(ParameterError):
    """A runtime-config document that cannot be read: the path, the field, the value and what
    is accepted, in one line (exit 2 at the CLI)."""

    def __init__(self, field: str, value: object, accepted: str, *, path: str | None = None) -> None:
        super().__init__(field, value, accepted)
        self.path = path
        if path is not None:
            head = "" if value is WHOLE_FILE else f"{self.args[0]}"
            self.args = (one_line(f"{path}: {head or accepted}"),)


class LoadedConfig(NamedTuple):
    """A document read back: the configuration, and the header it came with (provenance)."""

    config: RuntimeConfig
    header: dict[str, Any]


def _value(spec: FieldSpec, v: Any) -> Any:
    """One field's value in its canonical Python type (what the document holds)."""
    if spec.length is not None:
        return [float(x) for x in v]
    if spec.kind == "number":
        f = float(v)
        return INFINITY if spec.infinite and f == math.inf else f
    return {"integer": int, "boolean": bool, "string": str}[spec.kind](v)


def config_values(cfg: RuntimeConfig) -> dict[str, Any]:
    """Every field of ``cfg`` as the document's ``config`` object holds it, in field order.

    Raises
    ------
    ConfigDocumentError
        A value JSON cannot hold (NaN, or an infinity where the field allows none).
    """
    out = {}
    for spec in field_specs():
        out[spec.name] = v = _value(spec, getattr(cfg, spec.name))
        numbers = v if isinstance(v, list) else [v] if isinstance(v, float) else []
        if not all(math.isfinite(x) for x in numbers):
            raise ConfigDocumentError(f"config.{spec.name}", getattr(cfg, spec.name), spec.accepted())
    return out


def config_sha256(values: dict[str, Any]) -> str:
    """SHA-256 of a ``config`` object's canonical text: compact JSON (``","`` and ``":"``
    separators, ASCII), keys in field order, each value in its canonical type."""
    text = json.dumps(values, separators=(",", ":"), ensure_ascii=True, allow_nan=False)
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def document(cfg: RuntimeConfig, *, package_version: str, gain_file_sha256: str, plant_sha256: str,
             checks: list[str]) -> dict[str, Any]:
    """The document of ``cfg``, exported from a gain file that passed ``checks`` (their names).

    Parameters
    ----------
    cfg
        The configuration (``RuntimeConfig.from_gain_file`` of the verified file).
    package_version
        The version of the package that writes it.
    gain_file_sha256, plant_sha256
        The SHA-256 of the gain file's bytes, and the plant SHA-256 its provenance records.
    checks
        The names of the activation checks the gain file passed (every one of them).

    Returns
    -------
    dict
        ``{"header": ..., "config": ...}`` (write it with :func:`document_text`).

    Examples
    --------
    >>> from umbilical_design.gainfile.file import load_gainfile                    # doctest: +SKIP
    >>> cfg = RuntimeConfig.from_gain_file(load_gainfile("examples/gains.toml"))    # doctest: +SKIP
    >>> document(cfg, package_version="1.0", gain_file_sha256="0" * 64,            # doctest: +SKIP
    ...          plant_sha256="0" * 64, checks=["sections.complete"])["header"]["units"]
    'SI'
    """
    values = config_values(cfg)
    header = {"format": FORMAT, "schema_version": SCHEMA_VERSION, "package_version": package_version, "units": "SI",
              "gain_file_sha256": gain_file_sha256, "plant_sha256": plant_sha256,
              "config_sha256": config_sha256(values),
              "verification": {"gate": GATE, "passed": True, "checks_passed": len(checks), "checks": list(checks)}}
    return {"header": header, "config": values}


def document_text(doc: dict[str, Any]) -> str:
    """The document as written: indented JSON, ASCII, no NaN or infinity, a final newline."""
    return json.dumps(doc, indent=2, ensure_ascii=True, allow_nan=False) + "\n"


# -- reading -------------------------------------------------------------------------------------

def _pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise ConfigDocumentError(k, v, "a key given twice; each key once")
        out[k] = v
    return out


def _constant(name: str) -> float:
    raise ConfigDocumentError("(file)", WHOLE_FILE, f"holds {name}: not JSON (NaN and infinities are no numbers; "
                              "+inf is written \"inf\")")


def _keys(obj: Any, where: str, keys: tuple[str, ...]) -> None:
    if not isinstance(obj, dict):
        raise ConfigDocumentError(where, type(obj).__name__, "must be an object")
    for k in obj:
        if k not in keys:
            raise ConfigDocumentError(f"{where}.{k}" if where != "(document)" else k, obj[k],
                                      "unknown key; accepted keys: " + ", ".join(keys))
    for k in keys:
        if k not in obj:
            raise ConfigDocumentError(f"{where}.{k}" if where != "(document)" else k, None, "missing")


def _number(spec: FieldSpec, name: str, v: Any) -> float:
    if spec.infinite and v == INFINITY:
        return math.inf
    if isinstance(v, bool) or not isinstance(v, (int, float)) or (isinstance(v, int) and abs(v) > 2 ** 53):
        raise ConfigDocumentError(name, v, spec.accepted())
    f = float(v)
    if not (math.isfinite(f) and spec.check(f)):
        raise ConfigDocumentError(name, v, spec.accepted())
    return f


def _field(spec: FieldSpec, v: Any) -> Any:
    name = f"config.{spec.name}"
    if spec.length is not None:
        if not isinstance(v, list) or len(v) != spec.length:
            raise ConfigDocumentError(name, v, spec.accepted())
        return tuple(_number(spec, f"{name}[{i}]", x) for i, x in enumerate(v))
    if spec.kind == "number":
        return _number(spec, name, v)
    if spec.kind == "integer":
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not _number(spec, name, v).is_integer():
            raise ConfigDocumentError(name, v, spec.accepted())
        return int(v)
    if spec.kind == "boolean":
        if not isinstance(v, bool):
            raise ConfigDocumentError(name, v, spec.accepted())
        return v
    if not isinstance(v, str) or (spec.choices and v not in spec.choices):
        raise ConfigDocumentError(name, v, spec.accepted())
    return v


def _header(h: Any) -> dict[str, Any]:
    _keys(h, "header", HEADER_KEYS)
    if h["format"] != FORMAT:
        raise ConfigDocumentError("header.format", h["format"], f"must be {FORMAT!r}")
    if h["schema_version"] != SCHEMA_VERSION or isinstance(h["schema_version"], bool):
        raise ConfigDocumentError("header.schema_version", h["schema_version"],
                                  f"must be {SCHEMA_VERSION}: this runtime reads schema version {SCHEMA_VERSION} only "
                                  "(export the gain file again with this package)")
    if not isinstance(h["package_version"], str) or not h["package_version"]:
        raise ConfigDocumentError("header.package_version", h["package_version"], "must be a non-empty string")
    if h["units"] != "SI":
        raise ConfigDocumentError("header.units", h["units"], "must be 'SI'")
    for k in ("gain_file_sha256", "plant_sha256", "config_sha256"):
        if not isinstance(h[k], str) or not SHA256.fullmatch(h[k]):
            raise ConfigDocumentError(f"header.{k}", h[k], "must be 64 lower-case hexadecimal digits (a SHA-256)")
    ver = h["verification"]
    _keys(ver, "header.verification", VERIFICATION_KEYS)
    if ver["gate"] != GATE:
        raise ConfigDocumentError("header.verification.gate", ver["gate"], f"must be {GATE!r}")
    if ver["passed"] is not True:
        raise ConfigDocumentError("header.verification.passed", ver["passed"], "must be true: only a gain file that "
                                  "passed the activation's checks is exported")
    checks = ver["checks"]
    if not isinstance(checks, list) or not checks or not all(isinstance(c, str) and c for c in checks):
        raise ConfigDocumentError("header.verification.checks", checks, "must be a list of check names (at least "
                                  "one)")
    n = ver["checks_passed"]
    if isinstance(n, bool) or not isinstance(n, int) or n != len(checks):
        raise ConfigDocumentError("header.verification.checks_passed", n, f"must be the number of checks listed "
                                  f"({len(checks)})")
    return h


def read_document(data: bytes | str, *, source: str = "(document)") -> LoadedConfig:
    """The configuration and header of a document's text, read strictly.

    Parameters
    ----------
    data
        The document's bytes (UTF-8) or text.
    source
        Where it came from (the errors name it).

    Returns
    -------
    LoadedConfig

    Raises
    ------
    ConfigDocumentError
        Not JSON, another format or schema version, a key missing, unknown or given twice, a
        value of the wrong type or length or out of range, or a config that does not match
        ``header.config_sha256``: one line naming the field, the value and what is accepted.

    Examples
    --------
    >>> read_document('{"header": {}}', source="x.json")
    Traceback (most recent call last):
    ...
    umbilical_design.runtime.config_json.ConfigDocumentError: x.json: config = None: missing
    """
    try:
        text = data.decode("utf-8") if isinstance(data, bytes) else data
        doc = json.loads(text, object_pairs_hook=_pairs, parse_constant=_constant)
    except ConfigDocumentError as exc:
        raise ConfigDocumentError(exc.field, exc.value, exc.accepted, path=source) from None
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise ConfigDocumentError("(file)", WHOLE_FILE, f"not a JSON document (UTF-8): {one_line(str(exc), 120)}",
                                  path=source) from None
    try:
        _keys(doc, "(document)", ("header", "config"))
        header = _header(doc["header"])
        names = tuple(s.name for s in field_specs())
        _keys(doc["config"], "config", names)
        values = {s.name: _field(s, doc["config"][s.name]) for s in field_specs()}
        cfg = RuntimeConfig(**values)
        digest = config_sha256(config_values(cfg))
        if digest != header["config_sha256"]:
            raise ConfigDocumentError("header.config_sha256", header["config_sha256"],
                                      f"must be the config's SHA-256 ({digest}): the config was changed after the "
                                      "export; export the verified gain file again")
    except ConfigDocumentError as exc:
        raise ConfigDocumentError(exc.field, exc.value, exc.accepted, path=source) from None
    return LoadedConfig(config=cfg, header=header)


def load_document(path: str | Path) -> LoadedConfig:
    """:func:`read_document` of the file at ``path`` (a regular file of at most 1 MB).

    Parameters
    ----------
    path
        The JSON file (``umbilical-design export GAINS --format json``).

    Returns
    -------
    LoadedConfig

    Raises
    ------
    ConfigDocumentError
        Unreadable, or refused by :func:`read_document`.

    Examples
    --------
    >>> load_document("runtime.json").config.servo_period_s      # doctest: +SKIP
    0.002
    """
    return read_document(document_bytes(path), source=str(path))


def document_bytes(path: str | Path) -> bytes:
    """The bytes of the runtime-config file at ``path`` (a regular file of at most 1 MB): what
    :func:`read_document` reads and what an attestation signs.

    Raises
    ------
    ConfigDocumentError
        Unreadable (one line naming the path).
    """
    try:
        return read_regular_file(path, max_bytes=MAX_FILE_BYTES, kind="a runtime-config file")
    except (InputRefused, OSError) as exc:
        raise ConfigDocumentError("(file)", WHOLE_FILE, f"cannot be read: {exc}", path=str(path)) from None
