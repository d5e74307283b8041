"""A criterion as a person reads it: its label, its value and limit in engineering units, which
way the limit holds and the margin; or, for a flag or a structural check, the statement that
holds.

One formatting for every criterion list (check-gains, the docking run's verdicts, the sign-off
report): each layer declares its criteria's :class:`CriterionSpec` in a table next to them
(``verify.criteria``, ``sim.docking_result``), and every printer goes through :func:`describe`
and :func:`criterion_line`. Pure Python; values and limits arrive in SI.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .quantities import format_quantity, margin_si

__all__ = ["NUMERIC_SENSES", "CriterionSpec", "CriterionText", "criterion_line", "describe", "plain"]

NUMERIC_SENSES = ("<=", ">=", "<", ">", "in")
"""Senses with a margin (a limit to subtract from); "==" and "" are statements."""

_SIGN = {"<=": "≤", ">=": "≥", "<": "<", ">": ">"}


@dataclass(frozen=True)
class CriterionSpec:
    """What a criterion is.

    ``label``: what it holds, in words; ``unit``: the SI unit of its value and limit (a tuple:
    one per element of a list value; "" for a statement with no number); ``sense``: "<=",
    ">=", "<", ">", "in" (limit = [low, high]), "==" (equal to what it is compared with) or ""
    (a statement); ``ref``: the paper's equation or section, or "tool" for a criterion of this
    tool's own; ``display``: the display unit (``core.quantities.DISPLAY``), default the SI
    unit's engineering one; ``holds``: for a statement, what passing says ("every value finite")."""

    label: str
    unit: str | tuple[str, ...] = "1"
    sense: str = ""
    ref: str = "tool"
    display: str | None = None
    holds: str = ""


@dataclass(frozen=True)
class CriterionText:
    """One criterion's strings: ``value``, ``limit`` (with its sign: "≤ 7.00 mm") and ``margin``
    in display units ("—" where there is none); ``numeric``: it has a margin to show."""

    label: str
    value: str
    limit: str
    margin: str
    ok: bool
    numeric: bool


def plain(v: Any) -> str:
    """A value with no unit to convert: a count, a text, a flag, a digest (its first 12 hex digits)."""
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, (list, tuple)):
        if not v:
            return "none"
        if len(v) > 6:
            return ", ".join(plain(x) for x in v[:3]) + f", … ({len(v)} values)"
        return ", ".join(plain(x) for x in v)
    text = str(v)
    if len(text) == 64 and all(ch in "0123456789abcdef" for ch in text):
        return text[:12] + "…"
    return text if len(text) <= 40 else text[:37] + "…"


def _fmt(v: Any, spec: CriterionSpec) -> str:
    unit = spec.unit
    if unit in ("", "—"):
        return plain(v)
    if isinstance(unit, tuple):
        if isinstance(v, (list, tuple)) and len(v) == len(unit):
            return ", ".join(format_quantity(x, u) for x, u in zip(v, unit))
        return plain(v)
    return format_quantity(v, unit, display=spec.display)


def _margin(v: Any, limit: Any, spec: CriterionSpec) -> str | None:
    unit = spec.unit
    if unit in ("", "—") or spec.sense not in NUMERIC_SENSES:
        return None
    if isinstance(unit, tuple):
        if not (isinstance(v, (list, tuple)) and isinstance(limit, (list, tuple)) and len(v) == len(limit) == len(unit)):
            return None
        parts = [margin_si(a, b, spec.sense) for a, b in zip(v, limit)]
        if all(m is None for m in parts):
            return None
        return ", ".join("—" if m is None else format_quantity(m, u) for m, u in zip(parts, unit))
    m = margin_si(v, limit, spec.sense)
    return None if m is None else format_quantity(m, unit, display=spec.display)


def describe(spec: CriterionSpec, ok: bool, value: Any, limit: Any, *, axis: str | None = None) -> CriterionText:
    """The strings of one criterion judged ``ok`` with ``value`` against ``limit`` (SI)."""
    sign = _SIGN.get(spec.sense, "")
    lim = _fmt(limit, spec)
    margin = _margin(value, limit, spec)
    return CriterionText(label=spec.label + (f" ({axis})" if axis else ""), value=_fmt(value, spec),
                         limit=f"{sign} {lim}" if sign else lim, margin="—" if margin is None else margin,
                         ok=bool(ok), numeric=margin is not None)


def criterion_line(t: CriterionText, *, name: str | None = None, detail: str | None = None) -> str:
    """One console line: ``ok    tracking error y (near)  6.60 mm  ≤ 7.00 mm  margin 0.400 mm``
    for a criterion with a margin, ``ok    finite: every value finite`` for a statement
    (``detail``, default its value). ``name``: the criterion's name first (check-gains' lines,
    which a script greps); ``detail`` after a numeric line too, when given (a failure's reason)."""
    head = ("ok  " if t.ok else "FAIL") + "  " + (f"{name}  " if name else "")
    if t.numeric:
        text = f"{head}{t.label}  {t.value}  {t.limit}  margin {t.margin}"
        return text + (f": {detail}" if detail else "")
    return f"{head}{t.label}: {t.value if detail is None else detail}"
