"""Input files bounded before they are read: regular files only, a size cap, TOML whose
parse cannot hang or recurse without bound.

- :func:`read_regular_file` opens with ``O_NONBLOCK`` (a FIFO without a writer does not block
  the open), refuses anything ``fstat`` does not call a regular file (FIFOs, devices such as
  ``/dev/zero``, directories, sockets) and reads at most the cap plus one byte.
- :func:`loads_toml` refuses, before parsing, a dotted key of more than ``MAX_KEY_PARTS`` parts:
  the standard library's ``tomllib`` checks every prefix of a dotted key against every other
  (quadratic in its length: a 98 kB key of 49 000 parts takes about 30 s), and no plant or gain
  file has keys deeper than 3. Nesting deeper than the interpreter's recursion limit is refused
  by name instead of raising ``RecursionError``.

Every refusal is a :class:`InputRefused` whose message is one line, ready to be prefixed with
the field or file name.

:func:`load_toml_input` is the one strict loader of the package's TOML input files that are
either given on the command line or shipped (the plant file, the dispersion file): a
:class:`~umbilical_design.core.errors.ParameterError` naming the option and path when the file cannot
be read, naming the file when its bytes are not bounded TOML (exit 2 at the CLI); the document,
its bytes and their SHA-256 otherwise. What the document must hold is the caller's schema.
"""

from __future__ import annotations

import hashlib
import os
import re
import stat
import tomllib
from pathlib import Path
from typing import Any, NamedTuple

from .errors import WHOLE_FILE, ParameterError

MAX_FILE_BYTES = 1_000_000
"""Size cap of a plant or gain file [bytes]: the shipped files are 8-20 kB."""

MAX_KEY_PARTS = 64
"""Most parts a dotted TOML key may have (plant and gain files use at most 3; a line of prose in a comment stays far below)."""

_KEY_RUN = re.compile(r"[A-Za-z0-9_\-\"' \t.]+")


class InputRefused(ValueError):
    """A file that is not read (or not parsed), with the reason in words."""


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"  # pragma: no cover - other kinds are platform-specific


def read_regular_file(path: str | Path, *, max_bytes: int = MAX_FILE_BYTES, kind: str = "a plant or gain file") -> bytes:
    """The bytes of ``path`` if it is a regular file of at most ``max_bytes`` bytes (``kind``:
    what such a file is, for the message).

    Raises
    ------
    InputRefused
        Not a regular file, too large, or unreadable (the OS's reason).
    """
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise InputRefused(f"cannot be read ({exc.strerror or exc})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise InputRefused(f"is {_kind(st.st_mode)}, not a regular file")
        if st.st_size > max_bytes:
            raise InputRefused(f"is {st.st_size} bytes; {kind} is at most {max_bytes} bytes")
        chunks, total = [], 0
        while total <= max_bytes:
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
        if total > max_bytes:  # grew while being read
            raise InputRefused(f"is more than {max_bytes} bytes; {kind} is at most {max_bytes} bytes")
        return b"".join(chunks)
    except OSError as exc:
        raise InputRefused(f"cannot be read ({exc.strerror or exc})") from None
    finally:
        os.close(fd)


def loads_toml(data: bytes, *, max_bytes: int = MAX_FILE_BYTES, kind: str = "a plant or gain file") -> dict[str, Any]:
    """Parse UTF-8 TOML bytes with the bounds above (``kind``: what the file is, for the message).

    Raises
    ------
    InputRefused
        Too large, not UTF-8, a dotted key of more than ``MAX_KEY_PARTS`` parts, nested too
        deeply, or invalid TOML (tomllib's first line, which gives line and column).
    """
    if len(data) > max_bytes:
        raise InputRefused(f"is {len(data)} bytes; {kind} is at most {max_bytes} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputRefused(f"is not UTF-8 text (byte {exc.start})") from None
    for run in _KEY_RUN.finditer(text):
        dots = run.group().count(".")
        if dots >= MAX_KEY_PARTS:
            line = text.count("\n", 0, run.start()) + 1
            raise InputRefused(f"has a dotted key of more than {MAX_KEY_PARTS} parts (line {line}); "
                               f"{kind} nests at most 3 deep")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputRefused(f"is not valid TOML ({str(exc).splitlines()[0] if str(exc) else 'parse error'})") from None
    except RecursionError:
        raise InputRefused(f"is nested too deeply to be {kind}") from None
    except ValueError as exc:  # an integer of more than 4300 digits
        raise InputRefused(f"holds a number too long to read ({str(exc).split(':')[0]})") from None


class TomlInput(NamedTuple):
    """A TOML input file read by :func:`load_toml_input`.

    Attributes
    ----------
    doc
        The parsed document (not yet checked against any schema).
    data
        Its bytes.
    source
        The path as given, or the shipped file's name in angle brackets.
    sha256
        The SHA-256 of ``data`` (hex).
    """

    doc: dict[str, Any]
    data: bytes
    source: str
    sha256: str


def shipped_bytes(resource: str) -> bytes:
    """The bytes of a file shipped in the package (``resource`` relative to ``umbilical_design``,
    e.g. ``"data/rig.toml"``)."""
    from importlib import resources          # (tempfile, shutil, random: not at every start-up)

    return resources.files("umbilical_design").joinpath(resource).read_bytes()


def parse_toml_input(data: bytes, *, source: str, kind: str = "a plant or gain file") -> dict[str, Any]:
    """``data`` parsed by :func:`loads_toml`.

    Parameters
    ----------
    data
        UTF-8 TOML bytes.
    source
        The file's name, for the message.
    kind
        What the file is, for the message (``"a dispersion file"``).

    Returns
    -------
    dict
        The document.

    Raises
    ------
    ParameterError
        One line naming ``source``: too large, not UTF-8, too deep, or invalid TOML (line, column).

    Examples
    --------
    >>> parse_toml_input(b"a = 1", source="x.toml")
    {'a': 1}
    >>> parse_toml_input(b"a = [1", source="x.toml")
    Traceback (most recent call last):
    ...
    umbilical_design.core.errors.ParameterError: x.toml: is not valid TOML (Unclosed array (at end of document))
    """
    try:
        return loads_toml(data, kind=kind)
    except InputRefused as exc:
        raise ParameterError(source, WHOLE_FILE, str(exc)) from None


def top_table(doc: Any, *, source: str) -> dict[str, Any]:
    """``doc`` if it is a table (a TOML document's top level), else a ParameterError naming ``source``."""
    if not isinstance(doc, dict):
        raise ParameterError(source, type(doc).__name__, "must be a TOML table")
    return doc


def known_keys(doc: dict[str, Any], allowed) -> None:
    """A ParameterError naming the first key of ``doc`` that is not in ``allowed`` (listed, sorted)."""
    for key in doc:
        if key not in allowed:
            raise ParameterError(key, doc[key], "unknown key; accepted keys: " + ", ".join(sorted(allowed)))


def load_toml_input(path: str | Path | None, *, option: str, shipped: str, shipped_source: str,
                    kind: str = "a plant or gain file") -> TomlInput:
    """Read and parse a TOML input file strictly: ``path``, or the shipped file when it is None.

    Parameters
    ----------
    path
        The file given (a regular file of at most ``MAX_FILE_BYTES``), or None.
    option
        The command-line option that names it (``"--plant"``), for the message.
    shipped
        The shipped file, relative to the package (``"data/rig.toml"``).
    shipped_source
        The name the shipped file goes by (``"<shipped rig>"``).
    kind
        What the file is, for the messages (``"a dispersion file"``).

    Returns
    -------
    TomlInput

    Raises
    ------
    ParameterError
        ``option = path``: not a regular file, too large or unreadable (the OS's reason); or
        ``path``: not bounded, valid UTF-8 TOML. Always one line.

    Examples
    --------
    >>> load_toml_input(None, option="--plant", shipped="data/rig.toml", shipped_source="<shipped rig>").source
    '<shipped rig>'
    >>> load_toml_input("/nonexistent.toml", option="--plant", shipped="data/rig.toml", shipped_source="<rig>")
    Traceback (most recent call last):
    ...
    umbilical_design.core.errors.ParameterError: --plant = '/nonexistent.toml': cannot be read (No such file or directory)
    """
    if path is None:
        data, source = shipped_bytes(shipped), shipped_source
    else:
        source = str(path)
        try:
            data = read_regular_file(path, kind=kind)
        except InputRefused as exc:
            raise ParameterError(option, Path(source), str(exc)) from None
    doc = parse_toml_input(data, source=source, kind=kind)
    return TomlInput(doc=doc, data=data, source=source, sha256=hashlib.sha256(data).hexdigest())
