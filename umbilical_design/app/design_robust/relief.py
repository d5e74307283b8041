"""What would relieve a binding criterion: finite-difference sensitivities of its margin with
respect to the plant's physical parameters, and the change each would need, checked by a re-run.

For each parameter p the margin m (``omega.Margin``, normalised) is re-evaluated at p (1 + h)
and p (1 - h) (h = :data:`STEP`), omega_nc kept at the same fraction of the rig's omega_h;
the better side gives the slope dm/d(ln p). The change that would bring m to zero is the
linear extrapolation -m / slope (capped at :data:`MAX_FACTOR` either way), refined by secant
steps while the re-run is still short, and the criterion is evaluated again at that change: the relief is stated with the margin the re-run gives, so a
non-linear criterion's extrapolation is never taken on trust.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Callable

from ...plant.file import LoadedPlant, Plant

STEP = 0.1
"""Relative finite-difference step (10 %: the criteria are eigenvalue margins on a grid of
poses, smooth on that scale; a smaller step resolves the grid's worst-pose switching instead)."""

RELIEF_TOLERANCE = 1e-9
"""A re-run margin this close to zero counts as relieved (the step's rounding; the criterion
itself is judged by the design when the plant file is changed)."""

MAX_FACTOR = 4.0
"""Largest change proposed (x4 or /4): beyond it the parameter is another rig, not a change."""


def _body(p: Plant, f: float) -> Plant:
    from ...robustness.truth import perturbed_body

    return p.replace(body=perturbed_body(p.body, platform_mass=f, payload_mass=1.0, inertia=1.0))


PARAMETERS: tuple[tuple[str, str, Callable[[Plant], float], Callable[[Plant, float], Plant]], ...] = (
    ("cylinder.load_mass_kg", "kg", lambda p: p.cylinder.load_mass_kg,
     lambda p, f: p.replace(cylinder=replace(p.cylinder, load_mass_kg=p.cylinder.load_mass_kg * f))),
    ("cylinder.piston_diameter_m", "m", lambda p: p.cylinder.piston_diameter_m,
     lambda p, f: p.replace(cylinder=replace(p.cylinder, piston_diameter_m=p.cylinder.piston_diameter_m * f))),
    ("supply.supply_pressure_pa", "Pa", lambda p: p.supply.supply_pressure_pa,
     lambda p, f: p.replace(supply=replace(p.supply, supply_pressure_pa=p.supply.supply_pressure_pa * f))),
    ("valve.rated_flow_m3_per_s", "m^3/s", lambda p: p.valve.rated_flow_m3_per_s,
     lambda p, f: p.replace(valve=replace(p.valve, rated_flow_m3_per_s=p.valve.rated_flow_m3_per_s * f))),
    ("valve.natural_frequency_hz", "Hz", lambda p: p.valve.natural_frequency_hz,
     lambda p, f: p.replace(valve=replace(p.valve, natural_frequency_hz=p.valve.natural_frequency_hz * f))),
    ("fluid.bulk_modulus_pa", "Pa", lambda p: p.fluid.bulk_modulus_pa,
     lambda p, f: p.replace(fluid=replace(p.fluid, bulk_modulus_pa=p.fluid.bulk_modulus_pa * f))),
    ("body.mass_kg", "kg", lambda p: p.body.mass_kg, _body),
    ("rates.servo_hz", "Hz", lambda p: p.rates.servo_hz,
     lambda p, f: p.replace(rates=replace(p.rates, servo_hz=p.rates.servo_hz * f))),
)
"""(name, unit, value, plant with the value times f) of the parameters the relief tries."""


@dataclass(frozen=True)
class Relief:
    """One parameter's effect on the binding margin."""

    parameter: str
    unit: str
    value: float
    slope: float                 # d margin / d ln(parameter), on the better side
    proposed: float | None       # the value that brings the margin to zero (None: no effect)
    achieved_margin: float | None   # the margin re-evaluated there

    @property
    def relieves(self) -> bool:
        return self.achieved_margin is not None and self.achieved_margin >= -RELIEF_TOLERANCE

    def text(self) -> str:
        if self.proposed is None:
            return f"{self.parameter}: no effect within +-{STEP:.0%}"
        verb = "relieves it" if self.relieves else f"re-run margin {self.achieved_margin:+.3g}, not enough"
        return f"{self.parameter} {self.value:.3g} -> {self.proposed:.3g} {self.unit} ({verb})"

    def to_json(self) -> dict[str, Any]:
        return {"parameter": self.parameter, "unit": self.unit, "value": self.value,
                "slope_per_ln": self.slope, "proposed": self.proposed,
                "achieved_margin": self.achieved_margin, "relieves": self.relieves}


def find_relief(loaded: LoadedPlant, margin_of: Callable[[LoadedPlant], float], base_margin: float,
                parameters=PARAMETERS) -> tuple[Relief, ...]:
    """The relief of every parameter of ``parameters`` (default :data:`PARAMETERS`: (name,
    unit, value, scaled plant) each) for the criterion ``margin_of`` (the binding criterion's
    margin on a plant), best (largest re-run margin) first."""
    out = []
    for name, unit, value, scaled in parameters:
        def m(f: float) -> float:
            try:
                return float(margin_of(replace(loaded, plant=scaled(loaded.plant, f))))
            except ValueError:          # the changed rig is not a physical one (the plant's own checks)
                return -math.inf
        up, down = m(1 + STEP), m(1 - STEP)
        s_up = (up - base_margin) / math.log(1 + STEP)
        s_down = (down - base_margin) / math.log(1 - STEP)
        slope, best = (s_up, up) if up >= down else (s_down, down)
        if not math.isfinite(slope) or abs(slope) < 1e-9 or best <= base_margin:
            out.append(Relief(name, unit, value(loaded.plant), 0.0, None, None))
            continue
        ln_f, got = _secant(m, base_margin, slope)
        out.append(Relief(name, unit, value(loaded.plant), slope, value(loaded.plant) * math.exp(ln_f), got))
    return tuple(sorted(out, key=lambda r: -(r.achieved_margin if r.achieved_margin is not None else -math.inf)))


def _secant(m: Callable[[float], float], base_margin: float, slope: float) -> tuple[float, float]:
    """(ln f, margin at f) of the change that brings the margin to zero: the linear step from
    the slope, then up to :data:`SECANT_STEPS` secant steps through the last two re-runs while
    the margin is still short (a criterion curving away from its slope), each within
    +-ln :data:`MAX_FACTOR`, the secant's aimed :data:`AIM` of the shortfall past zero (a root
    approached from the short side only ever nears it); the best re-run is kept."""
    cap = math.log(MAX_FACTOR)
    aim = AIM * abs(base_margin)
    x0, m0 = 0.0, base_margin
    x1 = max(-cap, min(cap, -base_margin / slope))     # exact for a criterion linear in ln p
    m1 = m(math.exp(x1))
    best = (x1, m1)
    for _ in range(SECANT_STEPS):
        if m1 >= -RELIEF_TOLERANCE or not math.isfinite(m1) or m1 <= m0 or abs(x1) >= cap - 1e-12:
            break
        x0, m0, x1 = x1, m1, max(-cap, min(cap, x1 + (aim - m1) * (x1 - x0) / (m1 - m0)))
        m1 = m(math.exp(x1))
        if m1 > best[1]:
            best = (x1, m1)
    return best


SECANT_STEPS = 3
"""Secant steps after the linear one (each one re-run of the criterion per parameter)."""

AIM = 0.01
"""The margin each step aims at, as a fraction of the base shortfall past zero."""


@dataclass(frozen=True)
class CombinedRelief:
    """Every effective parameter changed at once: the least-norm step in ln(parameters) that
    the linearised margin says closes it (dm = slope . dln p = -m), re-run."""

    changes: tuple[tuple[str, str, float, float], ...]     # (parameter, unit, value, proposed)
    achieved_margin: float

    @property
    def relieves(self) -> bool:
        return self.achieved_margin >= -RELIEF_TOLERANCE

    def text(self, shown: int = 3) -> str:
        """The ``shown`` largest changes (the rest are named by count: --json has them all)."""
        big = sorted(self.changes, key=lambda c: -abs(math.log(c[3] / c[2])))
        parts = ", ".join(f"{n.split('.')[-1]} {v:.3g} -> {p:.3g} {u}" for n, u, v, p in big[:shown])
        rest = f" and {len(big) - shown} smaller" if len(big) > shown else ""
        verdict = "relieves it" if self.relieves else f"re-run margin {self.achieved_margin:+.3g}, not enough"
        return f"together: {parts}{rest} ({verdict})"

    def to_json(self) -> dict[str, Any]:
        return {"changes": [{"parameter": n, "unit": u, "value": v, "proposed": p} for n, u, v, p in self.changes],
                "achieved_margin": self.achieved_margin, "relieves": self.relieves}


def combined_relief(loaded: LoadedPlant, margin_of: Callable[[LoadedPlant], float], base_margin: float,
                    reliefs: tuple[Relief, ...], parameters=PARAMETERS) -> CombinedRelief | None:
    """The least-norm combined change of the parameters with an effect (None: none has one)."""
    eff = [r for r in reliefs if r.proposed is not None]
    if not eff:
        return None
    slopes = [r.slope for r in eff]
    norm2 = sum(x * x for x in slopes)
    steps = [max(-math.log(MAX_FACTOR), min(math.log(MAX_FACTOR), -base_margin * x / norm2)) for x in slopes]
    by_name = {name: scaled for name, _, _, scaled in parameters}
    plant = loaded.plant
    try:
        for r, d in zip(eff, steps):
            plant = by_name[r.parameter](plant, math.exp(d))
        m = float(margin_of(replace(loaded, plant=plant)))
    except ValueError:          # the changed rig is not a physical one (the plant's own checks)
        m = -math.inf
    return CombinedRelief(tuple((r.parameter, r.unit, r.value, r.value * math.exp(d)) for r, d in zip(eff, steps)), m)
