"""omega_nc backed off to what the rig delivers.

The criteria are the ones the design steps judge, evaluated by the same calls: place-poles'
limits (``hydraulic.place.run_place_poles``: valve bandwidth, valve-loop damping, input range)
and its coupled proof (``dynamics.workspace.prove_workspace``: the least damping over the
workspace grid as the runtime samples it, the slowest pole's decay rate, and the reference step
through the decoupling within the input range: check-gains' ``coupled.damping``,
``coupled.decay_rate`` and ``coupled.command_range``).

The search: the widest omega_nc in [``RATIO_FLOOR`` omega_h, min(request, rig limit)] whose
margins all hold. The request is tried first (it is the answer when it holds: the shipped rig
keeps its design); else a coarse descending grid finds a feasible point and Brent's method
(``scipy.optimize.brentq``, 1 % in omega_nc) the edge between it and the infeasible one above.
When none is feasible, the result names the binding criterion at the point of largest margin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

from ...design.servo.place import OmegaRequest, PlacePolesResult, run_place_poles
from ...plant.file import LoadedPlant

RATIO_FLOOR = 0.3
"""Lowest omega_nc / omega_h tried: the lowest ratio of the coupled design search's grid
(``dynamics.design_search``); below it the contact verdicts ask for b_d beyond the valve's reach."""

GRID = (0.85, 0.7, 0.55, 0.4)
"""Fractions of the upper end tried, descending, before the floor (a bracket for Brent)."""


@dataclass(frozen=True)
class Margin:
    """One criterion at one design: its value, its limit, and the margin (>= 0 holds),
    normalised by the limit so that margins of different units compare."""

    name: str
    value: float
    limit: float
    unit: str
    margin: float
    sense: str = ">="          # value >= limit holds, or '<='
    display: str | None = None  # the display unit if not the unit's engineering one (``core.quantities``)

    def text(self) -> str:
        """``coupled.damping = 0.120 (≥ 0.150, margin −0.0300)``: engineering units (``core.criteria``)."""
        from ...core.criteria import CriterionSpec, describe

        t = describe(CriterionSpec(self.name, self.unit or "1", self.sense, display=self.display), self.margin >= 0,
                     self.value, self.limit)
        return f"{self.name} = {t.value} ({t.limit}, margin {t.margin})"

    def to_json(self) -> dict[str, Any]:
        return {"criterion": self.name, "value": self.value, "limit": self.limit, "unit": self.unit,
                "sense": self.sense, "margin": self.margin}


def place_margins(place: PlacePolesResult) -> tuple[Margin, ...]:
    """The margins of a place-poles result: the per-leg limits and the coupled proof."""
    d, lim, w = place.design, place.limits, place.coupled
    out = [Margin("place.input_range", d.peak_command_v, lim.input_max_v, "V",
                  (lim.input_max_v - d.peak_command_v) / lim.input_max_v, "<="),
           Margin("place.valve_loop_damping", d.valve_loop_min_damping, lim.min_valve_loop_damping, "",
                  d.valve_loop_min_damping - lim.min_valve_loop_damping),
           Margin("place.valve_bandwidth", d.omega_nc_rad_s, lim.max_valve_bandwidth_fraction *
                  lim.valve_natural_frequency_rad_s, "rad/s",
                  1.0 - d.omega_nc_rad_s / (lim.max_valve_bandwidth_fraction * lim.valve_natural_frequency_rad_s),
                  "<=")]
    if w is not None:
        m = w.min_least_damping - w.required_min_damping
        if w.min_least_damping < 0:
            # unstable: the least damping saturates at -1; the growth rate of the fastest
            # unstable pole (per omega_h) keeps the margin graded for the relief's differences
            dt = 1.0 / place.loaded.plant.rates.servo_hz
            growth = max(max(r.max_real_part_rad_s for r in w.records),
                         max(math.log(max(r.sampled_radius or 0.0, 1e-300)) / dt for r in w.records))
            m = -w.required_min_damping - max(growth, 0.0) / place.design.servo.omega_h_rad_s
        out.append(Margin("coupled.damping", w.min_least_damping, w.required_min_damping, "", m))
        sigma, smin = w.min_decay_rate_rad_s, w.required_min_decay_rate_rad_s
        out.append(Margin("coupled.decay_rate", sigma, smin, "rad/s", (sigma - smin) / smin, display="rad/s"))
        peak = place.coupled_peak_command_v
        out.append(Margin("coupled.command_range", peak, lim.input_max_v, "V", (lim.input_max_v - peak) / lim.input_max_v,
                          "<="))
    return tuple(out)


def binding(margins) -> Margin:
    """The criterion with the least margin."""
    return min(margins, key=lambda m: m.margin)


@dataclass(frozen=True)
class OmegaChoice:
    """The chosen omega_nc and why."""

    place: PlacePolesResult
    requested_rad_s: float
    upper_rad_s: float              # min(request, the rig's per-leg limit)
    upper_reason: str
    feasible: bool
    active: Margin                  # the criterion that bounds the choice (least margin)
    evaluations: int
    extra: tuple[Margin, ...] = field(default=())   # margins of extra criteria (robust: the design set)

    @property
    def omega_nc_rad_s(self) -> float:
        return self.place.design.omega_nc_rad_s

    @property
    def backed_off(self) -> bool:
        return self.omega_nc_rad_s < self.requested_rad_s * (1 - 1e-9)

    def bound_text(self) -> str:
        w = self.omega_nc_rad_s
        if not self.backed_off:
            return f"omega_nc = {w:.2f} rad/s: the request ({self.requested_rad_s:.2f} rad/s) holds every criterion"
        if abs(w - self.upper_rad_s) <= 1e-6 * self.upper_rad_s and self.upper_reason != "request":
            return (f"omega_nc = {w:.2f} rad/s backed off from {self.requested_rad_s:.2f} rad/s to the rig's limit "
                    f"({self.upper_reason})")
        return (f"omega_nc = {w:.2f} rad/s backed off from {self.requested_rad_s:.2f} rad/s: bounded by "
                f"{self.active.text()}")

    def to_json(self) -> dict[str, Any]:
        return {"omega_nc_rad_s": self.omega_nc_rad_s, "requested_rad_s": self.requested_rad_s,
                "upper_rad_s": self.upper_rad_s, "upper_reason": self.upper_reason, "feasible": self.feasible,
                "backed_off": self.backed_off, "active_constraint": self.active.to_json(),
                "evaluations": self.evaluations, "design_set": [m.to_json() for m in self.extra]}


def choose_omega(loaded: LoadedPlant, *, extra: Callable[[PlacePolesResult], tuple[Margin, ...]] | None = None,
                 evaluate: Callable[[float], PlacePolesResult] | None = None) -> OmegaChoice:
    """The widest feasible omega_nc for ``loaded`` (module docstring). ``extra(place)`` adds
    criteria (the robust design's design-set margins) to the ones every design holds."""
    from scipy.optimize import brentq

    run = evaluate or (lambda w: run_place_poles(loaded, OmegaRequest(rad_s=w)))
    first = run_place_poles(loaded, OmegaRequest())
    requested = first.design.omega_nc_rad_s
    w_max, why = first.omega_nc_max_rad_s, first.omega_nc_limit
    upper, reason = (requested, "request") if requested <= w_max else (w_max * (1 - 1e-6), why)
    omega_h = first.design.servo.omega_h_rad_s
    cache: dict[float, tuple[PlacePolesResult, tuple[Margin, ...]]] = {}

    def at(w: float):
        if w not in cache:
            p = first if abs(w - requested) <= 1e-12 * requested else run(w)
            ms = place_margins(p) + (extra(p) if extra is not None else ())
            cache[w] = (p, ms)
        return cache[w]

    def g(w: float) -> float:
        return binding(at(w)[1]).margin

    def result(w: float, feasible: bool) -> OmegaChoice:
        p, ms = at(w)
        own = place_margins(p)
        return OmegaChoice(place=p, requested_rad_s=requested, upper_rad_s=upper, upper_reason=reason,
                           feasible=feasible, active=binding(ms), evaluations=len(cache), extra=ms[len(own):])

    if g(upper) >= 0:
        return result(upper, True)
    floor = RATIO_FLOOR * omega_h
    points = [upper * f for f in GRID if upper * f > floor] + [min(floor, upper)]
    prev = upper
    for w in points:
        if g(w) >= 0:
            edge = brentq(g, w, prev, xtol=0.01 * w, rtol=1e-3) if g(prev) < 0 else prev
            # brentq's root may sit on either side within its tolerance: one tolerance below
            w_ok = next((c for c in (edge, edge * 0.99) if g(c) >= 0), w)
            return result(w_ok, True)
        prev = w
    best = max(cache, key=g)
    return result(best, False)
