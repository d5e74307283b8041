"""The leg observer's pole chosen together with omega_nc for the design set's coupled scenarios.

Criterion (the worst coupled margin): on each kept scenario of the design set (``choices``'
screen of the vertices, and the :data:`SCREEN_KEEP` worst of the other scenarios screened at the
plant's point on the binding poses), the robustness sweep's ``coupled`` evaluation (the runtime's decoupling D(q) and leg
observer built from the nominal plant, the truth perturbed; ``robustness.evaluations``) gives
the least damping and the slowest decay rate over the workspace grid; the scenario's margin
is the lesser of

- least damping - ``workspace.min_coupled_damping``, and
- (decay rate - sigma_min) / sigma_min (``design.coupled.decay``: a slow real pole has
  damping 1, so the damping alone lets the choice sit on the edge where a real pole crosses
  into the right half plane),

both dimensionless, and the criterion is the least over the scenarios.

Variables: the observer's z-plane pole p in [0, :data:`POLE_MAX`] and omega_nc / omega_h in
[``RATIO_FLOOR``, the rig's limit / omega_h]. Search (``scipy.optimize``): a coarse grid, then
Nelder-Mead (bounded) from its best point, both on an active set of grid poses (the worst found
so far: each full evaluation is a 217-pose eigen-analysis of a 48-state loop), the truths' open
loops built once per pose set (``workspace.with_gains`` re-derives the law for each omega_nc); the optimum is
re-judged on the whole grid and, while the whole grid is worse than the active set by more than
:data:`ACTIVE_TOLERANCE`, its worst poses join the set and the search is re-run (the max-min
over a finite grid converges when the set holds the binding poses).

The sampled loop is the proof's: with ``[workspace] compute_delay_ticks`` of compute delay.
The plant's ``[runtime] observer_pole`` is the starting value; the choice is the gain file's
``[hydraulic] observer_pole`` and ``omega_nc_rad_s`` when it holds (``choices``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...plant.file import LoadedPlant

POLE_MAX = 0.9
"""Slowest observer pole tried (z = 0.9: a time constant of ten servo periods; slower poles
leave the legs' state estimate lagging the acceleration feedback the three-state law needs)."""

POLE_GRID = (0.0, 0.3, 0.5, 0.6, 0.65, 0.7, 0.8)
"""The coarse grid's poles (denser where the shipped rigs' optima lie, by the pole's effect
on the loop's slowest mode)."""

RATIO_POINTS = 3
"""The coarse grid's omega_nc points, evenly spaced over the bounds."""

NELDER_MEAD_EVALUATIONS = 25
"""Nelder-Mead's budget of points per round (2-d, from the grid's best point: two dozen reach a
few 1e-3 of the margin; the rounds go on from where the last ended)."""

ACTIVE_POSES = 6
"""Grid poses added to the active set per scenario and round (the worst by the margin)."""

ACTIVE_TOLERANCE = 1e-3
"""Whole grid vs active set agreement on the margin at the optimum that ends the rounds."""

ROUNDS = 3
"""Active-set rounds at most."""

SCREEN_KEEP = 2
"""The design set's other scenarios (its random ones) kept in the search, the worst of a screen at
the plant's point (``choose_observer``'s ``screen_rows``)."""


@dataclass(frozen=True)
class _Hydraulic:
    """What the coupled evaluation reads of a [hydraulic] section, for a candidate omega_nc."""

    decoupling: str
    compensated: bool
    omega_h_rad_s: float
    zeta_h: float
    k_sh: float
    k_df: float
    k_vf: float
    k_af: float


class _Gains:
    def __init__(self, plant, hydraulic):
        self.plant, self.hydraulic = plant, hydraulic


@dataclass(frozen=True)
class CoupledPoint:
    """The worst coupled margin of one (observer pole, omega_nc) over the kept scenarios."""

    observer_pole: float
    omega_nc_rad_s: float
    margin: float
    least_damping: float          # at the scenario giving the margin
    decay_rate_rad_s: float
    scenario: str
    binding: str                  # 'coupled.damping' or 'coupled.decay_rate'

    def text(self, need: float, sigma_min: float) -> str:
        return (f"observer pole {self.observer_pole:.3f}, omega_nc {self.omega_nc_rad_s:.2f} rad/s: least damping "
                f"{self.least_damping:.4g} (>= {need:g}), slowest decay {self.decay_rate_rad_s:.4g} rad/s (>= "
                f"{sigma_min:.3g}) on {self.scenario}: margin {self.margin:+.4g} ({self.binding})")

    def to_json(self) -> dict[str, Any]:
        return {"observer_pole": self.observer_pole, "omega_nc_rad_s": self.omega_nc_rad_s, "margin": self.margin,
                "least_damping": self.least_damping, "decay_rate_rad_s": self.decay_rate_rad_s,
                "scenario": self.scenario, "binding": self.binding}


@dataclass(frozen=True)
class ObserverChoice:
    """The best (observer pole, omega_nc) for the kept scenarios, and the plant's own."""

    best: CoupledPoint
    plant: CoupledPoint                # the plant's observer pole at the robust choice's omega_nc
    required_min_damping: float
    required_min_decay_rate_rad_s: float
    bounds: tuple[tuple[float, float], tuple[float, float]]   # (pole), (omega_nc [rad/s])
    evaluations: int                   # scenario evaluations (a grid pose set each)
    active_poses: int

    @property
    def feasible(self) -> bool:
        return self.best.margin >= 0.0

    @property
    def improves(self) -> bool:
        return self.best.margin > self.plant.margin

    def lines(self) -> list[str]:
        need, smin = self.required_min_damping, self.required_min_decay_rate_rad_s
        (plo, phi), (wlo, whi) = self.bounds
        out = [f"observer   the plant's pole: {self.plant.text(need, smin)}",
               f"           best over observer pole [{plo:g}, {phi:g}] x omega_nc [{wlo:.2f}, {whi:.2f}] rad/s (grid + "
               f"Nelder-Mead, {self.evaluations} scenario evaluations): {self.best.text(need, smin)}"]
        if not self.feasible:
            out.append(f"           INFEASIBLE under the dispersions: floor {self.best.margin:+.4g} "
                       f"({self.best.binding} on {self.best.scenario})")
        else:
            out.append("           there the coupled damping and decay rate hold on the kept scenarios")
        return out

    def to_json(self) -> dict[str, Any]:
        (plo, phi), (wlo, whi) = self.bounds
        return {"best": self.best.to_json(), "plant_observer_pole": self.plant.to_json(),
                "feasible": self.feasible, "improves": self.improves,
                "required_min_damping": self.required_min_damping,
                "required_min_decay_rate_rad_s": self.required_min_decay_rate_rad_s,
                "bounds": {"observer_pole": [plo, phi], "omega_nc_rad_s": [wlo, whi]},
                "criterion": "min over the kept scenarios of min(least damping - required, "
                             "(decay rate - sigma_min) / sigma_min)",
                "evaluations": self.evaluations, "active_poses": self.active_poses}


class _Problem:
    """The worst coupled margin as a function of (pole, omega_nc) on a set of grid poses."""

    def __init__(self, loaded: LoadedPlant, dispersions, design_set, rows, delay_ticks: int | None = None):
        from ...design.coupled.decay import required_decay_rate_rad_s
        from ...design.servo.flow_gain import placed_servo_model
        from ...design.servo.three_state import RigLimits
        from ...robustness.truth import make_truth

        self.loaded, self.dispersions, self.design_set, self.rows = loaded, dispersions, design_set, tuple(rows)
        self.delay_ticks = delay_ticks          # None: the plant's [workspace] compute_delay_ticks
        plant = loaded.plant
        self.servo = placed_servo_model(plant)
        self.limits = RigLimits.from_plant(plant)
        self.truths = [make_truth(plant, i, design_set.scenario(i), 0) for i in self.rows]
        self.need = plant.workspace.min_coupled_damping
        self.sigma_min = required_decay_rate_rad_s(plant)
        grid = plant.workspace.offsets()
        self.grid = grid
        self.active = [set() for _ in self.rows]          # indices into the grid, per scenario
        self.evaluations = 0
        self._ctx: dict[float, Any] = {}
        self._shared: dict = {}        # the nominal decoupling law: the same for every omega_nc
        self._stacks: dict = {}        # the truths' open loops per (scenario, poses), for any gains

    def context(self, omega_nc_rad_s: float):
        from ...design.servo.three_state import place_three_state
        from ...robustness.context import SweepContext, select_evaluations

        key = round(float(omega_nc_rad_s), 9)
        if key not in self._ctx:
            s = self.servo
            d = place_three_state(s, omega_nc_rad_s=key, limits=self.limits)
            h = _Hydraulic(decoupling=self.loaded.plant.design.decoupling, compensated=s.compensated,
                           omega_h_rad_s=float(s.omega_h_rad_s), zeta_h=float(s.zeta_h), k_sh=float(s.k_sh),
                           k_df=float(d.k_df), k_vf=float(d.k_vf), k_af=float(d.k_af))
            self._ctx[key] = SweepContext(gains=_Gains(self.loaded.plant, h), plant=self.loaded.plant,
                                          dispersions=self.dispersions, seed=self.design_set.seed,
                                          evaluations=select_evaluations(("coupled",)), cache=self._shared)
        return self._ctx[key]

    def _margin(self, outcomes) -> tuple[float, str]:
        dm = outcomes["coupled.damping"].margin
        sm = outcomes["coupled.decay_rate"].margin / self.sigma_min
        return (dm, "coupled.damping") if dm <= sm else (sm, "coupled.decay_rate")

    def point(self, pole: float, omega_nc_rad_s: float, *, full: bool = False):
        """(CoupledPoint, per scenario the grid indices ordered worst first when ``full``)."""
        from ...robustness.evaluations import coupled_outcomes

        ctx = self.context(omega_nc_rad_s)
        worst, order = None, []
        for k, truth in enumerate(self.truths):
            idx = np.arange(len(self.grid)) if full else np.array(sorted(self.active[k]))
            key = (k, tuple(idx))
            outcomes, res = coupled_outcomes(ctx, truth, observer_pole=pole, delay_ticks=self.delay_ticks,
                                             offsets=self.grid[idx],
                                             stack=self._stacks.get(key))
            if not full:
                self._stacks[key] = res.stack
            self.evaluations += 1
            m, which = self._margin(outcomes)
            if full:
                per = [min(r.damping - self.need, (r.decay_rate_rad_s - self.sigma_min) / self.sigma_min)
                       for r in res.records]
                order.append(idx[np.argsort(per)])
            if worst is None or m < worst.margin:
                worst = CoupledPoint(observer_pole=float(pole), omega_nc_rad_s=float(omega_nc_rad_s), margin=float(m),
                                     least_damping=float(outcomes["coupled.damping"].metrics["least_damping"]),
                                     decay_rate_rad_s=float(outcomes["coupled.decay_rate"].metrics["decay_rate_rad_s"]),
                                     scenario=self.design_set.labels[self.rows[k]], binding=which)
        return worst, order

    def screen(self, pole: float, omega_nc_rad_s: float, candidates) -> list[tuple[int, float]]:
        """(row, margin) of each candidate row at one point, on the active poses of every scenario
        kept so far (where the kept ones bind: a screen, not a proof)."""
        from ...robustness.evaluations import coupled_outcomes
        from ...robustness.truth import make_truth

        ctx = self.context(omega_nc_rad_s)
        poses = self.grid[np.array(sorted(set().union(*self.active)))]
        out = []
        for i in candidates:
            outcomes, _ = coupled_outcomes(ctx, make_truth(self.loaded.plant, i, self.design_set.scenario(i), 0),
                                           observer_pole=pole, delay_ticks=self.delay_ticks, offsets=poses)
            self.evaluations += 1
            out.append((int(i), self._margin(outcomes)[0]))
        return out

    def add_rows(self, rows) -> None:
        from ...robustness.truth import make_truth

        for i in rows:
            self.rows += (int(i),)
            self.truths.append(make_truth(self.loaded.plant, int(i), self.design_set.scenario(int(i)), 0))
            self.active.append(set())

    def add_active(self, order) -> bool:
        grew = False
        for k, o in enumerate(order):
            before = len(self.active[k])
            self.active[k].update(int(i) for i in o[:ACTIVE_POSES])
            grew |= len(self.active[k]) > before
        return grew


def choose_observer(loaded: LoadedPlant, dispersions, design_set, rows, *, omega_bounds_rad_s: tuple[float, float],
                    omega_nc_rad_s: float, screen_rows=(), screen_keep: int = 0,
                    delay_ticks: int | None = None) -> ObserverChoice:
    """The best (observer pole, omega_nc) over ``rows`` of ``design_set`` (module docstring);
    ``omega_nc_rad_s``: the robust choice's, at which the plant's own pole is reported.
    ``screen_rows``: further rows screened at the plant's point on the active poses, the
    ``screen_keep`` worst of them joining ``rows`` (a random scenario that combines several
    parameters' ends can be worse than any one-parameter vertex). ``delay_ticks``: the sampled
    loop's compute delay (default the plant's ``[workspace] compute_delay_ticks``)."""
    from scipy.optimize import minimize

    prob = _Problem(loaded, dispersions, design_set, rows, delay_ticks)
    wlo, whi = omega_bounds_rad_s
    plant_pole = float(loaded.plant.runtime.observer_pole)
    own, order = prob.point(plant_pole, omega_nc_rad_s, full=True)
    prob.add_active(order)
    extra = [i for i in screen_rows if i not in prob.rows]
    if extra and screen_keep > 0:
        worst = sorted(prob.screen(plant_pole, omega_nc_rad_s, extra), key=lambda t: t[1])[:screen_keep]
        prob.add_rows(i for i, _ in worst)
        own, order = prob.point(plant_pole, omega_nc_rad_s, full=True)
        prob.add_active(order)
    # the unit box: pole / POLE_MAX, (omega_nc - wlo) / (whi - wlo)
    def unbox(x):
        u = np.clip(x, 0.0, 1.0)
        return float(u[0] * POLE_MAX), float(wlo + u[1] * (whi - wlo))

    ratios = np.linspace(0.0, 1.0, RATIO_POINTS)
    x_own = np.array([plant_pole / POLE_MAX, (omega_nc_rad_s - wlo) / (whi - wlo) if whi > wlo else 0.0])
    best = own
    x0 = None
    for _ in range(ROUNDS):
        def neg(x):
            return -prob.point(*unbox(x))[0].margin

        if x0 is None:          # the coarse grid, omega_nc outermost (the open loops are shared by its poles)
            seeds = sorted([(neg(np.array((p / POLE_MAX, r))), (p / POLE_MAX, r)) for r in ratios for p in POLE_GRID]
                           + [(neg(x_own), tuple(x_own))])
            x0 = np.array(seeds[0][1])
        f0 = neg(x0)
        simplex = np.array([x0, x0 + [0.04 if x0[0] < 0.5 else -0.04, 0.0], x0 + [0.0, 0.15 if x0[1] < 0.5 else -0.15]])
        res = minimize(neg, x0, method="Nelder-Mead", bounds=[(0.0, 1.0), (0.0, 1.0)],
                       options={"xatol": 2e-3, "fatol": 1e-4, "maxfev": NELDER_MEAD_EVALUATIONS,
                                "initial_simplex": simplex})
        x = np.clip(res.x, 0.0, 1.0) if res.fun <= f0 else x0
        active = -neg(x)
        best, order = prob.point(*unbox(x), full=True)
        x0 = x
        if active - best.margin <= ACTIVE_TOLERANCE or not prob.add_active(order):
            break
    if own.margin > best.margin:
        best = own
    return ObserverChoice(best=best, plant=own, required_min_damping=prob.need,
                          required_min_decay_rate_rad_s=prob.sigma_min, bounds=((0.0, POLE_MAX), (wlo, whi)),
                          evaluations=prob.evaluations, active_poses=sum(len(a) for a in prob.active))
