"""The robust design's choices, each with the criterion that bounds it.

- omega_nc (``omega.choose_omega``): the widest the rig delivers whose coupled proof holds on
  the nominal rig AND on the design set's coupled scenarios (the robustness sweep's own
  ``coupled`` evaluation on each: the runtime's decoupling and observer built from the nominal
  plant, the truth perturbed). Which scenarios: the design set's vertices of the parameters that
  evaluation reads, screened once at the rig's limit; the :data:`COUPLED_KEEP` worst are kept in
  the search (each evaluation is a 217-pose eigen-analysis). When no omega_nc holds them, the one
  with the largest worst-case margin is chosen (``scipy.optimize.minimize_scalar``, bounded:
  the margin is a continuous function of one variable) and the floor is reported.
- the leg observer's pole with omega_nc (``observer.choose_observer``: the design set's worst
  coupled margin, damping and decay rate). Written into [hydraulic] (``observer_pole``,
  ``omega_nc_rad_s``) when it holds the kept scenarios and the nominal design holds at it
  (place-poles' limits and coupled proof with that pole); otherwise (lexicographic, as for
  omega_nc: feasibility, then bandwidth) the floor is reported and the plant's pole and the
  omega_nc above are kept;
- the proven contact-stiffness range per axis: the plant's range times the dispersion's softest
  and stiffest port (``port_stiffness_factor``'s support), the top end with the plant's
  ``impedance.suggest_margin`` above it (the margin the design already keeps on b_d);
- the following case the impedance is designed for: the design set's largest vision latency and
  x sway speed; each axis's m_d stays the plant's, b_d and k_d are impedance-check --suggest's
  for that range and case (the least b_d contact needs, the stiffer k_d following needs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ...plant.file import LoadedPlant
from .design_set import DesignSet, draw_design_set, worst_case
from .omega import Margin, OmegaChoice, RATIO_FLOOR, binding, choose_omega, place_margins

COUPLED_KEEP = 2
"""Worst coupled scenarios kept in the omega_nc search (the screen's order is kept at every
omega_nc tried: the driver is the bulk modulus, whose low end binds throughout)."""

COUPLED_PARAMETERS = ("bulk_modulus_factor", "platform_mass_factor", "payload_mass_factor", "platform_inertia_factor",
                      "internal_leakage_factor", "external_leakage_m3_per_s_pa", "valve_frequency_factor",
                      "viscous_friction_factor")
"""What the coupled evaluation reads of a scenario (``robustness.evaluations``' truth plant)."""


class _Gains:
    """What the robustness evaluations read of a gain file, for a candidate design."""

    def __init__(self, plant, hydraulic):
        self.plant, self.hydraulic = plant, hydraulic


def _coupled_outcomes(loaded: LoadedPlant, design_set: DesignSet, dispersions, place, rows) -> list[tuple[int, dict]]:
    """(row, the robustness ``coupled`` evaluation's outcomes) on those rows."""
    from ...design.servo.section import hydraulic_section_from_design
    from ...robustness.context import SweepContext, select_evaluations
    from ...robustness.evaluations import _coupled
    from ...robustness.truth import make_truth

    gains = _Gains(loaded.plant, hydraulic_section_from_design(place.design, loaded.plant))
    ctx = SweepContext(gains=gains, plant=loaded.plant, dispersions=dispersions, seed=design_set.seed,
                       evaluations=select_evaluations(("coupled",)))
    return [(i, _coupled(ctx, make_truth(loaded.plant, i, design_set.scenario(i), 0))) for i in rows]


def _coupled_margins(loaded: LoadedPlant, design_set: DesignSet, dispersions, place, rows) -> list[tuple[int, float]]:
    """(row, the lesser of least damping - required and (decay rate - sigma_min) / sigma_min)."""
    from ...design.coupled.decay import required_decay_rate_rad_s

    smin = required_decay_rate_rad_s(loaded.plant)
    return [(i, min(o["coupled.damping"].margin, o["coupled.decay_rate"].margin / smin))
            for i, o in _coupled_outcomes(loaded, design_set, dispersions, place, rows)]


@dataclass(frozen=True)
class RobustChoices:
    """What the robust design chose (``design.run_design``'s ``choices``)."""

    omega: OmegaChoice
    design_set: DesignSet
    dispersions: Any
    stiffness_factor: tuple[float, float]       # softest, stiffest port x the plant's range
    stiffness_margin: float
    vision_latency_s: float
    sway_speed_m_s: float
    coupled_rows: tuple[int, ...]
    coupled_screen: tuple[tuple[str, float], ...]
    x_top_factor: float = math.inf          # x's top end, bounded by simulate-adaptive's settling (step 3)
    delayed_damping: float | None = None    # the nominal rig's sampled proof with one tick of compute delay
    floor: tuple[float, float] | None = None  # (omega_nc, margin) of the largest worst-case coupled margin
    ratio_floor: float = RATIO_FLOOR
    observer: Any = None                    # observer.ObserverChoice: the observer pole with omega_nc
    observer_place: Any = None              # place-poles at the observer choice's (pole, omega_nc) when applied
    observer_pole: float | None = None      # the leg observer's pole written into [hydraulic]
    observer_kept: str = ""                 # why the observer choice was not applied ("" when it was)

    @property
    def place(self):
        return self.observer_place if self.observer_place is not None else self.omega.place

    def axes(self, axes):
        lo, hi = self.stiffness_factor
        top = hi * (1.0 + self.stiffness_margin)
        out = tuple(replace(a, k_e_min=a.k_e_min * min(lo, 1.0),
                            k_e_max=a.k_e_max * max(min(top, self.x_top_factor) if n == 0 else top, 1.0),
                            k_e_nominal=a.k_e_nominal) for n, a in enumerate(axes))
        return out

    def case(self, case):
        speed = list(case.speed)
        speed[0] = max(abs(speed[0]), self.sway_speed_m_s)
        return replace(case, speed=tuple(speed), vision_latency_s=max(case.vision_latency_s, self.vision_latency_s))

    def lines(self) -> list[str]:
        o = self.omega
        lo, hi = self.stiffness_factor
        ds = self.design_set
        out = [f"robust     design set: {len(ds.labels)} scenarios ({ds.random_size} random, seed {ds.seed:#x}, and "
               f"{len(ds.labels) - ds.random_size} vertices) of {self.dispersions.source}",
               f"           {o.bound_text()}"]
        for m in o.extra:
            out.append(f"           design set: {m.text()}{'' if m.margin >= 0 else ': NOT MET'}")
        if not o.feasible or any(m.margin < 0 for m in o.extra):
            worst = binding(o.extra) if o.extra else o.active
            out.append(f"           INFEASIBLE under the dispersions: {worst.name} = {worst.value:.4g} against "
                       f"{worst.limit:.4g}")
            if self.floor is not None:
                w, m = self.floor
                out.append(f"           floor over omega_nc in [{self.ratio_floor:g} omega_h, the rig's limit] (bounded "
                           f"search): margin {m:+.4g} at {w:.2f} rad/s; omega_nc kept at {o.omega_nc_rad_s:.2f} rad/s "
                           f"(no omega_nc makes it hold, so the bandwidth is kept)")
        out.append(f"           contact stiffness range: the plant's x [{lo:g}, {hi * (1 + self.stiffness_margin):.4g}] "
                   f"(port_stiffness_factor's support, top end +{self.stiffness_margin:.0%} margin)")
        if self.x_top_factor < hi * (1 + self.stiffness_margin):
            out.append(f"           x: top end x{self.x_top_factor:.3g} only, bounded by simulate-adaptive (step 3: the "
                       f"paper scenario settles within 1 % of f_r); x{hi * (1 + self.stiffness_margin):.3g} needs a "
                       f"b_d the force loop does not settle with: INFEASIBLE, floor x{self.x_top_factor:.3g}")
        if self.delayed_damping is not None:
            need = self.omega.place.loaded.plant.workspace.min_coupled_damping
            ok = self.delayed_damping >= need
            out.append(f"           coupled with one tick of compute delay (read, compute, write within the period), "
                       f"nominal rig: least damping {self.delayed_damping:.4g} against {need:g}"
                       + ("" if ok else ": NOT MET (a figure: the gate's proof has [workspace] compute_delay_ticks "
                                        f"= {self.omega.place.loaded.plant.workspace.compute_delay_ticks})"))
        if self.observer is not None:
            out += self.observer.lines()
            if self.observer_place is not None:
                out.append(f"           written: [hydraulic] observer_pole = {self.observer_pole:.3f} and omega_nc_rad_s = "
                           f"{self.place.design.omega_nc_rad_s:.2f} (both bounded by the worst coupled margin over "
                           f"the kept scenarios above)")
            else:
                out.append(f"           written: [hydraulic] observer_pole = {self.observer_pole:.3f} (the plant's "
                           f"[runtime] value) with omega_nc above: {self.observer_kept}")
        out.append(f"           following designed for vision latency {self.vision_latency_s * 1e3:.0f} ms and x sway "
                   f"{self.sway_speed_m_s * 1e3:.2f} mm/s (the design set's worst)")
        return out

    def to_json(self) -> dict[str, Any]:
        lo, hi = self.stiffness_factor
        return {"design_set": {**self.design_set.to_json(), "dispersions": self.dispersions.source,
                               "dispersions_sha256": self.dispersions.sha256},
                "omega_nc": self.omega.to_json(),
                "coupled_screen": [{"scenario": s, "margin": m} for s, m in self.coupled_screen],
                "stiffness_range_factor": [lo, hi * (1 + self.stiffness_margin)],
                "stiffness_range_bound": "port_stiffness_factor support x (1 + impedance.suggest_margin)",
                "x_stiffness_top_factor": min(self.x_top_factor, hi * (1 + self.stiffness_margin)),
                "x_stiffness_top_bound": ("simulate-adaptive settling (step 3)" if self.x_top_factor <
                                          hi * (1 + self.stiffness_margin) else "the range above"),
                "coupled_delayed_least_damping": self.delayed_damping,
                "coupled_floor": None if self.floor is None else {"omega_nc_rad_s": self.floor[0],
                                                                  "margin": self.floor[1]},
                "observer": None if self.observer is None else self.observer.to_json(),
                "observer_pole_written": self.observer_pole,
                "observer_applied": self.observer_place is not None,
                "observer_kept_reason": self.observer_kept or None,
                "following_vision_latency_s": self.vision_latency_s,
                "following_sway_speed_m_s": self.sway_speed_m_s,
                "following_bound": "the design set's largest vision_latency_s and sway_speed_m_s"}


def choose_robust(loaded: LoadedPlant, dispersions) -> RobustChoices:
    """The robust choices for ``loaded`` under ``dispersions`` (module docstring)."""
    from scipy.optimize import minimize_scalar

    from ...design.servo.place import OmegaRequest, run_place_poles

    ds = draw_design_set(dispersions)
    vertices = [i for i in range(ds.random_size, len(ds.labels))
                if ds.labels[i].split(" = ")[0] in COUPLED_PARAMETERS]
    from .rig import rig_omega

    top = rig_omega(loaded)                         # the rig's own limit (or its refusal): the screen's design
    screen = sorted(_coupled_margins(loaded, ds, dispersions, top.place, vertices), key=lambda t: t[1])
    keep = tuple(i for i, _ in screen[:COUPLED_KEEP])

    def extra(place) -> tuple[Margin, ...]:
        from ...design.coupled.decay import required_decay_rate_rad_s

        outs = _coupled_outcomes(loaded, ds, dispersions, place, keep)
        need, smin = loaded.plant.workspace.min_coupled_damping, required_decay_rate_rad_s(loaded.plant)
        i, o = min(outs, key=lambda t: t[1]["coupled.damping"].margin)
        j, q = min(outs, key=lambda t: t[1]["coupled.decay_rate"].margin)
        m, d = o["coupled.damping"].margin, q["coupled.decay_rate"].margin
        return (Margin(f"coupled.damping[{ds.labels[i]}]", m + need, need, "", m),
                Margin(f"coupled.decay_rate[{ds.labels[j]}]", d + smin, smin, "rad/s", d / smin, display="rad/s"))

    omega = choose_omega(loaded, extra=extra)
    floor = None
    if not omega.feasible:
        # no omega_nc holds the design set. The floor (the largest worst-case margin) is found by
        # a bounded search over [RATIO_FLOOR omega_h, the rig's limit] and reported; the design
        # keeps the rig's own (nominally proven) omega_nc: a move that cannot make the
        # criterion hold buys nothing for the bandwidth it costs (lexicographic: feasibility,
        # then bandwidth).
        omega_h = top.place.design.servo.omega_h_rad_s

        def neg_worst(w: float) -> float:
            return -binding(extra(run_place_poles(loaded, OmegaRequest(rad_s=float(w))))).margin

        res = minimize_scalar(neg_worst, bounds=(RATIO_FLOOR * omega_h, top.upper_rad_s), method="bounded",
                              options={"xatol": 0.02 * top.upper_rad_s})
        ms = extra(top.place)
        floor = (float(res.x), float(-res.fun))
        omega = replace(top, feasible=False, extra=ms, active=binding(place_margins(top.place) + ms),
                        evaluations=top.evaluations + omega.evaluations + int(res.nfev))
    from .observer import SCREEN_KEEP, choose_observer

    observer = choose_observer(loaded, dispersions, ds, keep, omega_nc_rad_s=omega.omega_nc_rad_s,
                               omega_bounds_rad_s=(RATIO_FLOOR * top.place.design.servo.omega_h_rad_s, top.upper_rad_s),
                               screen_rows=range(ds.random_size), screen_keep=SCREEN_KEEP)
    obs_place, pole, kept = _apply_observer(loaded, observer)
    lo_k = worst_case(dispersions, "port_stiffness_factor", high=False)
    hi_k = worst_case(dispersions, "port_stiffness_factor") * (1 + loaded.plant.impedance.suggest_margin)
    # x keeps the plant's k_d: a stiffer one lets the paper scenario settle with a wider range
    # but loses contact on the design set's adaptive runs (60 of 92 at 6.6 kN/m)
    place = omega.place if obs_place is None else obs_place
    x_top = _x_top_factor(loaded, place, lo_k, hi_k, vision_latency_s=_largest(ds, "vision_latency_s", 0.0))
    return RobustChoices(omega=omega, design_set=ds, dispersions=dispersions, x_top_factor=x_top,
                         delayed_damping=delayed_proof(loaded, place, pole), floor=floor, observer=observer,
                         observer_place=obs_place, observer_pole=pole, observer_kept=kept,
                         stiffness_factor=(worst_case(dispersions, "port_stiffness_factor", high=False),
                                           worst_case(dispersions, "port_stiffness_factor")),
                         stiffness_margin=loaded.plant.impedance.suggest_margin,
                         vision_latency_s=float(np.max(ds.values[:, ds.names.index("vision_latency_s")]))
                         if "vision_latency_s" in ds.names else loaded.plant.following.vision_latency_s,
                         sway_speed_m_s=float(np.max(ds.values[:, ds.names.index("sway_speed_m_s")]))
                         if "sway_speed_m_s" in ds.names else 0.0,
                         coupled_rows=keep, coupled_screen=tuple((ds.labels[i], m) for i, m in screen))


OBSERVER_GATE = ("hydraulic.", "coupled.", "runtime.sampled_loop")
"""The check-gains criteria the observer choice's [hydraulic] section must pass on the nominal rig
before it is written (the servo's: the coupled proof, the LVDT noise on the valves and the plate,
the compensation deadband it derives, the per-leg sampled loop). The search's criterion is the
design set's coupled margin only: a fast (deadbeat) pole can win it and pass the LVDT noise to the
valves beyond their range."""


def _apply_observer(loaded: LoadedPlant, observer) -> tuple[Any, float, str]:
    """(place-poles at the observer choice, its pole, "") when the choice holds the kept scenarios,
    improves on the plant's pole and the nominal design at it passes :data:`OBSERVER_GATE`; else
    (None, the plant's pole, why not)."""
    from ...design.servo.place import OmegaRequest, run_place_poles
    from ...design.servo.section import hydraulic_section_from_design
    from ...gainfile.file import build_gainfile
    from ...verify import verify_gainfile

    plant_pole = float(loaded.plant.runtime.observer_pole)
    if not observer.feasible:
        return None, plant_pole, (f"the choice does not hold the kept scenarios (floor {observer.best.margin:+.4g}): "
                                  "feasibility first, then bandwidth")
    if not observer.improves:
        return None, plant_pole, "the plant's pole is the best found"
    b = observer.best
    place = run_place_poles(loaded, OmegaRequest(rad_s=b.omega_nc_rad_s), observer_pole=b.observer_pole)
    w = place.coupled
    if not place.feasible or (w is not None and not w.ok):
        why = "; ".join(place.design.violations) or (f"the nominal coupled proof fails there (least damping "
                                                     f"{w.min_least_damping:.4g})")
        return None, plant_pole, f"the nominal design does not hold at the choice: {why}"
    p = loaded.plant
    h = hydraulic_section_from_design(place.design, p, observer_pole=b.observer_pole)
    gf = build_gainfile(loaded, {"hydraulic": h, "limits": p.limits, "rates": p.rates, "runtime": p.runtime},
                        command="design --robust (observer choice)", tool_version="")
    failed = [c for c in verify_gainfile(gf, require_docking=False) if not c.ok and c.name.startswith(OBSERVER_GATE)]
    if failed:
        return None, plant_pole, (f"the nominal design at the choice fails {failed[0].name} ({failed[0].message})"
                                  + (f" and {len(failed) - 1} more" if len(failed) > 1 else ""))
    return place, float(b.observer_pole), ""


def _largest(ds: DesignSet, name: str, default: float) -> float:
    return float(np.max(ds.values[:, ds.names.index(name)])) if name in ds.names else default


X_TOP_TOLERANCE = 0.02
"""Relative tolerance of x's top stiffness factor (bisection; 2 %: finer than the dispersion's spread)."""


def _x_top_factor(loaded: LoadedPlant, place, lo: float, hi: float, *, vision_latency_s: float,
                  k_d: float | None = None) -> float:
    """The largest factor f <= ``hi`` on x's top stiffness for which design steps 2 and 3 hold:
    impedance-check --suggest's b_d for [k_min lo, k_max f] and the paper scenario's settling
    with it (the same calls as the design's steps). Bisection: settling is monotone in b_d, b_d
    in f. inf when ``hi`` itself holds (x needs no bound of its own)."""
    from ...design.impedance.check import axes_from_plant
    from ...design.impedance.following import FollowingCase
    from ...design.impedance.following_check import suggest_axis
    from ...design.impedance.stability import ServoTF
    from ...design.single_axis.adaptive_job import SCENARIOS, run_adaptive

    plant = loaded.plant
    d = place.design
    s = d.servo
    servo = ServoTF.three_state(s.omega_h_rad_s, s.zeta_h, s.k_sh, d.k_df, d.k_vf, d.k_af)
    case = FollowingCase.from_plant(plant)
    case = replace(case, vision_latency_s=max(case.vision_latency_s, vision_latency_s))
    x = axes_from_plant(plant)[0]
    if k_d is not None:
        x = x.with_impedance(k_d=k_d)

    def ok(f: float) -> bool:
        spec = suggest_axis(replace(x, k_e_min=x.k_e_min * min(lo, 1.0), k_e_max=x.k_e_max * f), 0, servo, case,
                            margin=plant.impedance.suggest_margin, check_ideal=True).spec
        run = run_adaptive(SCENARIOS["paper"], m_d=spec.m_d, b_d=spec.b_d, k_d=spec.k_d, servo=servo,
                           adaptive=plant.adaptive, dt_s=1.0 / plant.rates.force_hz, seed=0,
                           force_noise_n=plant.sensors.force_noise_n, position_noise_m=plant.sensors.lvdt_noise_m)
        return run.metrics.settling_time_s is not None

    if ok(hi):
        return math.inf
    a, b = 1.0, hi
    if not ok(a):
        return 1.0
    while b - a > X_TOP_TOLERANCE * a:
        m = 0.5 * (a + b)
        a, b = (m, b) if ok(m) else (a, m)
    return a


def delayed_proof(loaded: LoadedPlant, place, observer_pole: float) -> float:
    """The least sampled damping of the coupled proof (``dynamics.workspace.prove_workspace``'s
    model and grid) with one tick of compute delay (``dynamics.sampled``, ``delay_ticks=1``)."""
    from ...design.coupled.coupled import CoupledModel
    from ...laws.platform.decoupling import LegSpaceDecoupling
    from ...design.coupled.sampled import runtime_sampling
    from ...design.coupled.workspace import analyse_workspace

    plant, d = loaded.plant, place.design
    s = d.servo
    dec = (LegSpaceDecoupling(plant, omega_nom_rad_s=s.omega_h_rad_s, k_sh=s.k_sh)
           if plant.design.decoupling == "leg-space-mass" else None)
    model = CoupledModel(plant, d.gains, cylinder_model="asymmetric", compensated=s.compensated,
                         valve_dynamics=True, decoupling=dec)
    res = analyse_workspace(plant, d.gains, model=model,
                            sampled=(*runtime_sampling(s.omega_h_rad_s, s.zeta_h, s.k_sh, plant, observer_pole), 1))
    return float(min(r.sampled_least_damping for r in res.records))
