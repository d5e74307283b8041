"""Domain errors. Every one is a ``ValueError`` whose message is one line naming the field,
the value and the accepted range, so the CLI can print it as is."""

from __future__ import annotations

import math
import os
import reprlib
import unicodedata


MAX_LINE = 400
"""Longest error line the package prints [characters]: a file's strings are echoed truncated."""

_REPR = reprlib.Repr()
_REPR.maxlevel = 3
_REPR.maxstring = 80
_REPR.maxother = 80
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = 6


def escape_controls(text: str) -> str:
    """``text`` with control and format characters (C0, C1, DEL, bidi overrides) escaped as
    ``\\xNN`` / ``\\uNNNN``, so a file's strings cannot move the cursor or hide text."""
    out = []
    for ch in text:
        if unicodedata.category(ch) in ("Cc", "Cf", "Zl", "Zp"):
            code = ord(ch)
            out.append(f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}")
        else:
            out.append(ch)
    return "".join(out)


def one_line(text: str, limit: int = MAX_LINE) -> str:
    """``text`` escaped (see :func:`escape_controls`) and cut to ``limit`` characters."""
    text = escape_controls(str(text))
    return text if len(text) <= limit else text[: limit - 3] + "..."


class _WholeFile:
    """Sentinel value of an error about a whole file (the message is ``field: accepted``)."""

    def __repr__(self) -> str:
        return "(file)"


WHOLE_FILE = _WholeFile()


def _head(field: str, value: object) -> str:
    return field if value is WHOLE_FILE else f"{field} = {_fmt(value)}"


def _fmt(value: object) -> str:
    """A bounded, one-line rendering of a value from a file (depth, length and digits capped)."""
    if isinstance(value, bool):
        return repr(value)
    if isinstance(value, int):
        if value.bit_length() > 64:
            return f"an integer of {value.bit_length()} bits"
        return repr(value)
    if isinstance(value, float):
        if math.isfinite(value):
            return f"{value:.6g}"
        return repr(value)
    if isinstance(value, os.PathLike):      # a path the user gave: whole (the line's bound still holds)
        return one_line(repr(os.fspath(value)), MAX_LINE * 3 // 4)
    try:
        return one_line(_REPR.repr(value), 120)
    except (RecursionError, ValueError):  # pragma: no cover - reprlib bounds depth and digits
        return type(value).__name__


class UmbilicalError(ValueError):
    """Base class of the package's domain errors."""


class ParameterError(UmbilicalError):
    """A parameter is missing, malformed, non-finite or physically impossible.

    Parameters
    ----------
    field
        Dotted name of the parameter (``"cylinder.piston_diameter_m"``).
    value
        The offending value (or ``None`` when missing).
    accepted
        What would have been accepted, in words and numbers.
    """

    def __init__(self, field: str, value: object, accepted: str) -> None:
        self.field = field
        self.value = value
        self.accepted = accepted
        super().__init__(one_line(f"{_head(field, value)}: {accepted}"))


class GainFileError(UmbilicalError):
    """A gain file cannot be read, or is malformed (schema, keys, types, ranges)."""

    def __init__(self, field: str, value: object, accepted: str, *, path: str | None = None) -> None:
        self.field = field
        self.value = value
        self.accepted = accepted
        self.path = path
        if value is WHOLE_FILE and path:
            super().__init__(one_line(f"{path}: {accepted}"))
            return
        where = f"{path}: " if path else ""
        super().__init__(one_line(f"{where}{_head(field, value)}: {accepted}"))


class DesignError(UmbilicalError):
    """A design request the rig cannot deliver; the message gives the reason in numbers."""
