"""Small validators shared by the parameter dataclasses (one place for the messages)."""

from __future__ import annotations

import math
from typing import Any

from .errors import ParameterError


def require_finite(prefix: str, obj: Any, *names: str) -> None:
    """Raise :class:`ParameterError` unless every named attribute is a finite real number."""
    for name in names:
        value = getattr(obj, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(f"{prefix}{name}", value, "must be a real number")
        if not math.isfinite(value):
            raise ParameterError(f"{prefix}{name}", value, "must be finite")


def require_positive(prefix: str, obj: Any, *names: str) -> None:
    """Raise unless every named attribute is finite and > 0."""
    require_finite(prefix, obj, *names)
    for name in names:
        value = getattr(obj, name)
        if value <= 0:
            raise ParameterError(f"{prefix}{name}", value, "must be > 0")


def require_nonnegative(prefix: str, obj: Any, *names: str) -> None:
    """Raise unless every named attribute is finite and >= 0."""
    require_finite(prefix, obj, *names)
    for name in names:
        value = getattr(obj, name)
        if value < 0:
            raise ParameterError(f"{prefix}{name}", value, "must be >= 0")


def require_range(prefix: str, obj: Any, name: str, low: float, high: float, *,
                  low_open: bool = False, high_open: bool = False) -> None:
    """Raise unless ``low <= value <= high`` (with optional open ends)."""
    require_finite(prefix, obj, name)
    value = getattr(obj, name)
    below = value <= low if low_open else value < low
    above = value >= high if high_open else value > high
    if below or above:
        lb = "(" if low_open else "["
        hb = ")" if high_open else "]"
        raise ParameterError(f"{prefix}{name}", value, f"must be in {lb}{low:g}, {high:g}{hb}")
