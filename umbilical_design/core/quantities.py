"""Numbers a person reads: an SI value shown in the engineering unit a rig engineer uses
(mm, N, MPa, Hz), and a criterion's margin in that unit.

Pure Python (no numpy, no matplotlib): the console and the sign-off report format every
number through it, so the two agree. Every conversion is a fixed factor of the SI unit it is
given; a unit not listed here is shown as it is, in SI, and says so by its name. A caller may
ask for another display unit of the same quantity (:data:`DISPLAY`: a clock tolerance in ms,
an angular frequency kept in rad/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

__all__ = ["DISPLAY", "ENGINEERING", "EngineeringUnit", "engineering", "format_quantity", "margin_si"]


@dataclass(frozen=True)
class EngineeringUnit:
    """How a value in ``si`` is shown: multiplied by ``factor`` and labelled ``name``."""

    si: str
    name: str
    factor: float


ENGINEERING: dict[str, EngineeringUnit] = {u.si: u for u in (
    EngineeringUnit("m", "mm", 1e3),
    EngineeringUnit("m/s", "mm/s", 1e3),
    EngineeringUnit("m/s^2", "m/s²", 1.0),
    EngineeringUnit("N", "N", 1.0),
    EngineeringUnit("N/m", "N/mm", 1e-3),
    EngineeringUnit("N s/m", "N s/m", 1.0),
    EngineeringUnit("Pa", "MPa", 1e-6),
    EngineeringUnit("rad/s", "Hz", 1.0 / (2.0 * math.pi)),   # an angular frequency shown as a frequency
    EngineeringUnit("Hz", "Hz", 1.0),
    EngineeringUnit("s", "s", 1.0),
    EngineeringUnit("V", "V", 1.0),
    EngineeringUnit("V/V", "mV per V", 1e3),
    EngineeringUnit("kg", "kg", 1.0),
    EngineeringUnit("1", "", 1.0),
    EngineeringUnit("%", "%", 1.0),
)}
"""SI unit -> its engineering unit. "rad/s" is shown in Hz (divided by 2 pi); "1" is a ratio."""


DISPLAY: dict[tuple[str, str], EngineeringUnit] = {(u.si, u.name): u for u in (
    *ENGINEERING.values(),
    EngineeringUnit("m", "m", 1.0),
    EngineeringUnit("s", "ms", 1e3),
    EngineeringUnit("rad/s", "rad/s", 1.0),
    EngineeringUnit("1", "%", 100.0),
)}
"""(SI unit, display unit) -> the conversion, for a display other than :data:`ENGINEERING`'s."""


def engineering(unit_si: str, display: str | None = None) -> EngineeringUnit:
    """The engineering unit of ``unit_si`` (itself, factor 1, when none is listed); ``display``:
    that display unit instead (a pair :data:`DISPLAY` lacks is a programming error)."""
    if display is not None:
        try:
            return DISPLAY[(unit_si, display)]
        except KeyError:
            raise ValueError(f"no conversion from {unit_si!r} to {display!r}") from None
    return ENGINEERING.get(unit_si, EngineeringUnit(unit_si, unit_si, 1.0))


def _number(v: float, digits: int) -> str:
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "∞" if v > 0 else "−∞"
    if v == 0.0:
        return "0"
    mag = math.floor(math.log10(abs(v)))
    if -3 <= mag < 6:
        decimals = max(0, digits - 1 - mag)
        text = f"{v:.{decimals}f}"
    else:
        text = f"{v:.{digits - 1}e}"
    return text.replace("-", "−")


def format_quantity(value_si: Any, unit_si: str, *, digits: int = 3, display: str | None = None) -> str:
    """``value_si`` (SI, in ``unit_si``) in engineering units, ``digits`` significant figures:
    ``format_quantity(0.0066, "m") == "6.60 mm"``, ``format_quantity(1.4e7, "Pa") == "14.0 MPa"``.
    A list is shown element by element; a string or a boolean as it is; None as "—".
    ``display``: the display unit (:func:`engineering`), default the unit's engineering one."""
    if value_si is None:
        return "—"
    if isinstance(value_si, bool) or isinstance(value_si, str):
        return str(value_si)
    if isinstance(value_si, (list, tuple)):
        return "[" + ", ".join(format_quantity(v, unit_si, digits=digits, display=display) for v in value_si) + "]"
    try:
        v = float(value_si)
    except (TypeError, ValueError):
        return str(value_si)
    u = engineering(unit_si, display)
    text = _number(v * u.factor, digits)
    return f"{text} {u.name}" if u.name else text


def margin_si(value: Any, limit: Any, sense: str) -> float | None:
    """How far ``value`` is inside its limit, in the value's SI unit (negative: outside).

    ``sense``: "<=" (value at most limit: limit - value), ">=" (value at least limit:
    value - limit), "<" and ">" likewise, "in" (limit = [low, high]: the distance to the nearer
    end). None where there is no number to subtract (a flag, a text, a count of agreeing
    figures, an unbounded limit)."""
    try:
        if sense in ("<=", "<"):
            m = float(limit) - float(value)
        elif sense in (">=", ">"):
            m = float(value) - float(limit)
        elif sense == "in":
            lo, hi = (float(x) for x in limit)
            m = min(float(value) - lo, hi - float(value))
        else:
            return None
    except (TypeError, ValueError):
        return None
    return m if math.isfinite(m) else None
