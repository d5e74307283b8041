"""The docking run's criteria (``DockingRun.criteria``): each one's verdict, value and limit
(SI), and in :data:`CRITERIA` how it reads: its label, unit and sense (``core.criteria``), or
for a flag the statement that holds."""

from __future__ import annotations

from dataclasses import dataclass

from ..core.criteria import CriterionSpec, criterion_line, describe, plain

__all__ = ["CRITERIA", "Criterion"]

_S = CriterionSpec
CRITERIA: dict[str, CriterionSpec] = {
    "finite": _S("finite", "", "", "tool", holds="every value finite"),
    "port_path_within_workspace": _S("port path's excess over the proven workspace", "m", "<=", "tool"),
    "platform_within_workspace": _S("platform's excess over the proven workspace", "m", "<=", "tool"),
    "safe_stop_reached": _S("safe stop reached", "", "", "§4.6", holds="safe stop: {value}"),
    "peak_contact_force": _S("peak contact force", "N", "<=", "§5.3"),
    "reference_rate": _S("largest reference step in one tick", "m", "<=", "tool"),
    "reference_held": _S("reference travel over the safe stop's last second", "m", "<=", "§4.6"),
    "no_safe_stop": _S("no safe stop", "", "", "§5.3", holds="the runtime never stopped"),
    "converged": _S("converged", "s", "", "§5.3", holds="y and z errors under the thresholds from {value} on"),
    **{f"tracking_error_{a}_{w}": _S(f"tracking error {a} ({w})", "m", "<=", "§5.3") for a in "yz" for w in ("far", "near")},
    "pins_captured": _S("pins' lateral error at chamfer entry", "m", "<=", "§5.1"),
    "latched": _S("latched", "", "", "§5.3", holds="the connector latched"),
    "returned_home": _S("returned home", "", "", "§5.3", holds="home reached, in preparation"),
}
"""Each docking criterion's label, SI unit and sense (``core.criteria``): how its line reads. A
statement's ``holds`` says what passing means ({value}: the value in its unit)."""


@dataclass(frozen=True)
class Criterion:
    """One pass/fail criterion: its name, verdict, value and limit (SI); :data:`CRITERIA` says
    how it reads."""

    name: str
    ok: bool
    value: float | str | None
    limit: float | str | None

    def to_json(self) -> dict:
        return {"name": self.name, "ok": self.ok, "value": self.value, "limit": self.limit}

    def text(self):
        """Its strings in engineering units (``core.criteria.CriterionText``)."""
        spec = CRITERIA.get(self.name, CriterionSpec(self.name, "", ""))
        return describe(spec, self.ok, self.value, self.limit)

    def line(self) -> str:
        """``ok    tracking error y (near)  6.60 mm  ≤ 7.00 mm  margin 0.400 mm``, or for a
        statement ``ok    finite: every value finite`` (a failure: what it required, and what was)."""
        t = self.text()
        if t.numeric:
            return criterion_line(t)
        spec = CRITERIA.get(self.name, CriterionSpec(self.name, "", ""))
        if self.ok:
            detail = spec.holds.format(value=t.value) if spec.holds else t.value
        else:
            need = self.limit if isinstance(self.limit, str) else spec.holds if "{" not in spec.holds else None
            seen = None if self.value is None or isinstance(self.value, bool) else plain(self.value)
            detail = "not met" + (f": {need}" if need else "") + (f" ({seen})" if seen else "")
        return criterion_line(t, detail=detail)
