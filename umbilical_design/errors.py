"""Domain errors. Every one is a ``ValueError`` whose message is one line naming the field,
the value and the accepted range, so the CLI can print it as is."""

from __future__ import annotations

import math


def _fmt(value: object) -> str:
    if isinstance(value, float):
        if math.isfinite(value):
            return f"{value:.6g}"
        return repr(value)
    return repr(value)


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
        super().__init__(f"{field} = {_fmt(value)}: {accepted}")


class GainFileError(UmbilicalError):
    """A gain file cannot be read, or is malformed (schema, keys, types, ranges)."""

    def __init__(self, field: str, value: object, accepted: str, *, path: str | None = None) -> None:
        self.field = field
        self.value = value
        self.accepted = accepted
        self.path = path
        where = f"{path}: " if path else ""
        super().__init__(f"{where}{field} = {_fmt(value)}: {accepted}")


class DesignError(UmbilicalError):
    """A design request the rig cannot deliver; the message gives the reason in numbers."""
