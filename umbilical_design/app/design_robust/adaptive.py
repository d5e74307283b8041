"""The adaptive law's gains gamma1, gamma2 chosen for the design set.

The criteria: the robustness sweep's ``adaptive`` evaluation (``robustness.evaluations``: the
stored estimator and impedance on each scenario's port stiffness, position, sway and sensor
noise, the stored three-state gains on the scenario's servo), held to the dispersion file's
``[criteria]``; its three margins are normalised (settling by ``settling_time_max_s``, the
force error by the band ``force_error_max_fraction f_r``, the physics margin by f_r) so that
they compare, and a scenario's margin is the least of the three.

The constraint: the nominal paper scenario still passes check-gains' adaptive proof in every
criterion the gains move (``verify.adaptive``: ``adaptive.step_gain``, which implies
``adaptive.discrete_stability``; ``adaptive.physics``, ``adaptive.lyapunov``,
``adaptive.settled``), on the run design step 3 makes (``simulate-adaptive``'s paper scenario).

The search: ``scipy.optimize.minimize`` (Nelder-Mead, in log gamma: the gains act as rates)
maximising the least scenario margin over a screened subset: the design set evaluated once
with the plant's gains, the :data:`KEEP` worst scenarios kept (each evaluation is a 500-tick
simulation); the choice is then judged on the whole set and kept only when its worst margin
there is not below the plant's gains' and no criterion fails on more scenarios (the gains are
searched from :data:`BOX_DECADES` decades below the plant's up to the step-gain limit).

Not searched, and why:
- scenarios in which the connector never touches the port: before the first contact the
  estimator is frozen (``freeze_out_of_contact``), so no gain moves them; they are counted
  and named (``never_touched``) as bounded by the approach, not by the estimator;
- the stiffness bounds and the contact gate: the bounds only clip k_e~ (inside them it moves
  freely; check-gains holds them around the environment range); the gate sits between the
  sensor's noise and f_r (check-gains' ``adaptive.contact_gate``) and only delays when the
  estimator starts;
- ``freeze_out_of_contact``: the erratum to eq. 73 (the Lyapunov function can grow out of
  contact) is a property of the law, not a gain to trade for a margin.

The following proof (step 2, ``[following]``) takes the plant file's gamma2 for the estimator's
lag v / gamma2 on x; a larger chosen gamma2 only shortens that lag, so it stays conservative.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ...plant.file import LoadedPlant
from .design_set import DesignSet

KEEP = 6
"""Worst scenarios kept in the search (the screen with the plant's gains orders them)."""

BOX_DECADES = 2.0
"""The search box: each gain from 10^-BOX_DECADES x the plant's value up to the step-gain limit."""

MAX_EVALUATIONS = 60
"""Nelder-Mead's budget of objective evaluations (each KEEP simulations and one proof run)."""

STEP_GAIN_LIMIT = 1.0
"""check-gains' ``adaptive.step_gain``: (gamma1 x_max^2 + gamma2) dt <= 1."""

STEP_GAIN_TOLERANCE = 0.01
"""A choice within 1 % of the step-gain limit is reported as bounded by it (Nelder-Mead stops
within its own tolerance of a bound, not on it)."""

_INFEASIBLE = -1.0e3
"""Objective of a candidate that fails the nominal proof (below any scenario margin)."""


class _Gains:
    """What the robustness ``adaptive`` evaluation reads of a gain file, for a candidate."""

    def __init__(self, plant, hydraulic, adaptive, limits):
        self.plant, self.hydraulic, self.adaptive, self.limits = plant, hydraulic, adaptive, limits


@dataclass(frozen=True)
class ScenarioMargins:
    """One scenario's adaptive outcome, normalised (>= 0 holds)."""

    label: str
    settling: float
    force_error: float
    physics: float
    failures: tuple[str, ...]          # the criteria not met ('adaptive.settling', ...)
    touched: bool

    @property
    def least(self) -> float:
        return min(self.settling, self.force_error, self.physics)

    @property
    def binding(self) -> str:
        return min((("adaptive.settling", self.settling), ("adaptive.force_error", self.force_error),
                    ("adaptive.physics", self.physics)), key=lambda t: t[1])[0]


@dataclass(frozen=True)
class SetSummary:
    """The adaptive criteria over the whole design set for one pair of gains."""

    failures: dict[str, int]           # criterion -> scenarios not meeting it
    worst: ScenarioMargins             # the least margin among scenarios that made contact
    never_touched: tuple[str, ...]     # scenarios with no contact (gain-independent)

    def to_json(self) -> dict[str, Any]:
        return {"failures": dict(self.failures), "worst_scenario": self.worst.label,
                "worst_criterion": self.worst.binding, "worst_margin": self.worst.least,
                "never_touched": list(self.never_touched)}


@dataclass(frozen=True)
class AdaptiveChoice:
    """The chosen gains and why."""

    params: Any                         # plant.sections.adaptive.AdaptiveParams
    plant_params: Any
    before: SetSummary                  # the plant's gains on the whole design set
    after: SetSummary                   # the chosen gains on it
    subset: tuple[str, ...]
    subset_margin_before: float
    subset_margin_after: float
    bounds: dict[str, str]              # gain -> what bounds it
    evaluations: int
    kept_plant: bool                    # the search found nothing better on the whole set

    @property
    def feasible(self) -> bool:
        return self.after.worst.least >= 0 and not self.after.never_touched

    def lines(self) -> list[str]:
        p, q = self.params, self.plant_params
        b, a = self.before, self.after
        head = (f"           adaptive gains: gamma1 = {p.gamma1:.4g} 1/(m^2 s) ({self.bounds['gamma1']}), "
                f"gamma2 = {p.gamma2:.4g} 1/s ({self.bounds['gamma2']})")
        if self.kept_plant:
            head += f": the plant's (gamma1 {q.gamma1:g}, gamma2 {q.gamma2:g}) kept, no pair does better"
        out = [head,
               f"           adaptive search over {len(self.subset)} screened scenarios ({self.evaluations} "
               f"evaluations): least normalised margin {self.subset_margin_before:+.4g} with the plant's gains, "
               f"{self.subset_margin_after:+.4g} chosen",
               "           design set, adaptive criteria not met (plant's gains -> chosen): "
               + ", ".join(f"{k} {b.failures[k]} -> {a.failures[k]}" for k in a.failures)]
        if not self.feasible:
            w = a.worst
            out.append(f"           adaptive INFEASIBLE under the dispersions: floor {w.least:+.4g} "
                       f"({w.binding}, {w.label}, normalised)"
                       + (f"; the connector never touches the port on {len(a.never_touched)} (no gain moves "
                          f"those: the estimator is frozen until contact)" if a.never_touched else ""))
        return out

    def to_json(self) -> dict[str, Any]:
        p = self.params
        return {"gamma1": p.gamma1, "gamma2": p.gamma2, "bounds": dict(self.bounds),
                "plant_gamma1": self.plant_params.gamma1, "plant_gamma2": self.plant_params.gamma2,
                "kept_plant": self.kept_plant, "feasible": self.feasible, "subset": list(self.subset),
                "subset_margin_before": self.subset_margin_before, "subset_margin_after": self.subset_margin_after,
                "evaluations": self.evaluations, "before": self.before.to_json(), "after": self.after.to_json()}


def _normalised(outcomes: dict, label: str, crit, f_r: float, duration_s: float) -> ScenarioMargins:
    """The three margins of one ``adaptive`` evaluation, dimensionless. A run that ends outside
    the band (settling time infinite) is graded by how far outside: the settling margin the
    run's end would give, plus the force-error margin (continuous where a run settles at its
    last tick)."""
    s, e, p = (outcomes[f"adaptive.{n}"] for n in ("settling", "force_error", "physics"))
    band = crit.force_error_max_fraction * f_r
    t_max = crit.settling_time_max_s
    fe = e.margin / band if math.isfinite(e.margin) else -math.inf
    st = s.margin / t_max if math.isfinite(s.margin) else (t_max - duration_s) / t_max + min(fe, 0.0)
    ph = p.margin / f_r
    fails = tuple(f"adaptive.{n}" for n in ("settling", "force_error", "physics")
                  if not outcomes[f"adaptive.{n}"].ok)
    return ScenarioMargins(label, st, fe, ph, fails, touched=not p.metrics["peak_force_n"] <= 0.0)


class _Evaluator:
    """The adaptive evaluation of candidate gains on rows of the design set."""

    def __init__(self, loaded: LoadedPlant, dispersions, design_set: DesignSet, section, hydraulic):
        from ...robustness.context import SweepContext, select_evaluations
        from ...robustness.evaluations import truth_servo

        self.plant = loaded.plant
        self.section, self.hydraulic = section, hydraulic
        self.design_set, self.dispersions = design_set, dispersions
        self.gains = _Gains(self.plant, hydraulic, section, self.plant.limits)     # the candidate's
        self.ctx = SweepContext(gains=self.gains, plant=self.plant, dispersions=dispersions,
                                seed=design_set.seed, evaluations=select_evaluations(("adaptive",)))
        self.truths = [self.ctx.truth(i, design_set.values[i]) for i in range(len(design_set.labels))]
        self.servos = [truth_servo(self.ctx, t) for t in self.truths]     # the gains do not move them
        self.count = 0

    def rows(self, gamma1: float, gamma2: float, rows) -> list[ScenarioMargins]:
        from ...robustness.evaluations import adaptive_outcomes

        a = replace(self.section, gamma1=float(gamma1), gamma2=float(gamma2))
        self.gains.adaptive = a
        out = []
        with np.errstate(all="ignore"):
            for i in rows:
                out.append(_normalised(adaptive_outcomes(self.ctx, self.truths[i], self.servos[i]),
                                       self.design_set.labels[i],
                                       self.dispersions.criteria, a.desired_force_n, a.duration_s))
        self.count += 1
        return out

    def summary(self, gamma1: float, gamma2: float) -> tuple[SetSummary, list[ScenarioMargins]]:
        ms = self.rows(gamma1, gamma2, range(len(self.truths)))
        fails = {n: sum(n in m.failures for m in ms)
                 for n in ("adaptive.physics", "adaptive.force_error", "adaptive.settling")}
        touched = [m for m in ms if m.touched]
        worst = min(touched or ms, key=lambda m: m.least)
        return SetSummary(fails, worst, tuple(m.label for m in ms if not m.touched)), ms


def choose_adaptive(loaded: LoadedPlant, dispersions, design_set: DesignSet, run, hydraulic) -> AdaptiveChoice:
    """Choose gamma1, gamma2 for the design set (module docstring). ``run``: design step 3's
    paper-scenario run with the plant's gains (settled); ``hydraulic``: the [hydraulic] section
    of step 1's design (the servo the evaluation closes on each scenario's truth)."""
    from scipy.optimize import minimize

    from ...design.single_axis.adaptive_job import force_metrics, physics_failures, rerun_proving_simulation
    from ...design.single_axis.section import adaptive_section_from_run

    plant = loaded.plant
    own = plant.adaptive
    section = adaptive_section_from_run(run)
    ev = _Evaluator(loaded, dispersions, design_set, section, hydraulic)
    before, screen = ev.summary(own.gamma1, own.gamma2)
    order = sorted((i for i, m in enumerate(screen) if m.touched), key=lambda i: screen[i].least)
    keep = order[:KEEP]
    dt = run.model.dt_s
    x_max = plant.cylinder.stroke_m
    limit_n = plant.limits.contact_force_limit_n

    def proof_ok(g1: float, g2: float) -> bool:
        # check-gains' own re-run of the proof, from the section the candidate would write
        r = rerun_proving_simulation(replace(section, gamma1=float(g1), gamma2=float(g2)), run.model.servo)
        v = r["lyapunov"]
        return (force_metrics(r).settling_time_s is not None and float(v[-1]) <= float(v[0])
                and not physics_failures(r, force_limit_n=limit_n))

    def step_gain(g1: float, g2: float) -> float:
        return (g1 * x_max ** 2 + g2) * dt

    lo = np.log(np.array([own.gamma1, own.gamma2])) - BOX_DECADES * math.log(10.0)
    hi = np.log(np.array([STEP_GAIN_LIMIT / (dt * x_max ** 2), STEP_GAIN_LIMIT / dt]))
    cache: dict[tuple[float, float], float] = {}

    def objective(u) -> float:
        u = np.clip(np.asarray(u, dtype=float), lo, hi)
        g1, g2 = (float(v) for v in np.exp(u))
        key = (round(g1, 9), round(g2, 9))
        if key not in cache:
            over = step_gain(g1, g2) - STEP_GAIN_LIMIT
            if over > 0:
                cache[key] = _INFEASIBLE - over
            elif not proof_ok(g1, g2):
                cache[key] = _INFEASIBLE
            else:
                cache[key] = max(min(s.least for s in ev.rows(g1, g2, keep)), _INFEASIBLE / 2) if keep else 0.0
        return -cache[key]

    u0 = np.log(np.array([own.gamma1, own.gamma2]))
    start = -objective(u0)
    simplex = np.array([u0, u0 + [math.log(3.0), 0.0], u0 + [0.0, math.log(3.0)]])
    simplex = np.clip(simplex, lo, hi)
    res = minimize(objective, u0, method="Nelder-Mead", bounds=list(zip(lo, hi)),
                   options={"initial_simplex": simplex, "maxfev": MAX_EVALUATIONS, "xatol": 0.02, "fatol": 1e-4})
    u = np.clip(res.x, lo, hi)
    best = -objective(u)
    g1, g2 = (float(v) for v in np.exp(u))
    after, _ = ev.summary(g1, g2)
    kept = (best <= start or after.worst.least < before.worst.least or not proof_ok(g1, g2)
            or any(after.failures[k] > before.failures[k] for k in before.failures))
    if kept:
        g1, g2, after, best = own.gamma1, own.gamma2, before, start

    def bound(k: int) -> str:
        if kept:
            return "the plant file's"
        if step_gain(g1, g2) >= STEP_GAIN_LIMIT * (1 - STEP_GAIN_TOLERANCE):
            return "adaptive.step_gain (gamma1 x_max^2 + gamma2) dt <= 1"
        if u[k] <= lo[k] + 1e-6:
            return f"the search box's low end ({BOX_DECADES:g} decades below the plant's)"
        return f"the least design-set margin's optimum ({after.worst.binding}, {after.worst.label})"

    return AdaptiveChoice(params=replace(own, gamma1=g1, gamma2=g2), plant_params=own, before=before, after=after,
                          subset=tuple(design_set.labels[i] for i in keep), subset_margin_before=start,
                          subset_margin_after=best, bounds={"gamma1": bound(0), "gamma2": bound(1)},
                          evaluations=int(ev.count), kept_plant=kept)
