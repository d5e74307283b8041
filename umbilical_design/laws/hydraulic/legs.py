"""The six hydraulic legs at a pose: each leg's stiffness from its own chamber volumes, and the
valve's operating point that gravity sets (paper eqs. 19-27 with the errata of docs/errata.md).

Per leg (piston position y = l - l_min from the retracted end of the usable stroke):

- stiffness K = beta_e (A1^2/V1 + A2^2/V2) for the single-rod cylinder (erratum to eq. 19), or
  K = 4 beta_e A1^2 / V_t (eq. 26's symmetric cylinder, V_t = V1 + V2 at that position);
- the load pressure that holds the static leg force f0 (eq. 19): p_L0 = f0 / A1;
- the valve's small-signal flow gain about null at that load (eq. 20): q_L / x_v =
  C_d w sqrt((p_s - sign(x_v) p_L0)/rho), with the guarded compensation h(p_L0) of eqs. 22-23
  in front of it when fitted; the two directions differ, so the linear model takes their mean
  (the first-harmonic gain of a small oscillation about null). With compensation, and
  p_L0 inside the guard, both directions give the no-load gain exactly. That is the symmetric
  cylinder's law (``cylinder_model = "symmetric"``); the single-rod leg as built
  (``"asymmetric"``, the coupled proof's truth) gets :meth:`LegModel.single_rod_gain_factor`
  instead: its two lands' flows at the chambers' holding pressures, through both areas;
- the load-pressure law p_L' = (K/A1^2) (q_L - A1 l' - k_ce p_L), which with K = 4 beta_e A1^2/V_t
  is eq. 21 and gives the per-leg model of ``hydraulic.servo`` (omega_h^2 = K/m) exactly.

The valve and compensation laws are the package's own (``hydraulic.valve``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .servo import chamber_volumes_m3
from .valve import FlowCompensation, ValveModel
from ...plant.file import Plant

Array = npt.NDArray[np.float64]
FLOW_DIRECTIONS = (None, "extend", "retract", "mean", "symmetric-law")
"""The legs' flow gain in :class:`LegModel`: 'extend', 'retract', 'mean': the single-rod leg's own
(:meth:`LegModel.single_rod_gain_factor`); 'symmetric-law': eq. 20's load-flow law, the two
directions' mean (``dynamics.nonlinear``'s legs); None: 'mean' for the asymmetric (single-rod)
cylinder, 'symmetric-law' for the symmetric one."""


def leg_stiffness_n_per_m(plant: Plant, positions_m: Array, cylinder_model: str = "asymmetric") -> Array:
    """Hydraulic stiffness of each leg [N/m] at piston positions [m] from the retracted end."""
    c, beta = plant.cylinder, plant.fluid.bulk_modulus_pa
    a1, a2 = c.cap_area_m2, c.rod_side_area_m2
    out = np.empty(len(positions_m))
    for i, y in enumerate(positions_m):
        v1, v2 = chamber_volumes_m3(plant, float(y))
        if cylinder_model == "asymmetric":
            out[i] = beta * (a1 * a1 / v1 + a2 * a2 / v2)
        else:
            out[i] = 4.0 * beta * a1 * a1 / (v1 + v2)
    return out


def flow_gain_factor(plant: Plant, load_pressure_pa: float, compensated: bool) -> float:
    """Small-signal load-flow gain about null at p_L, relative to the no-load k_q (eq. 24),
    averaged over the two directions of the spool (see the module notes). Negative when
    p_L is beyond p_s in one direction (the flow reverses: the valve cannot hold the load)."""
    return LegModel(plant, cylinder_model="asymmetric", compensated=compensated).flow_gain_factor(load_pressure_pa)


@dataclass(frozen=True)
class LegOperatingPoint:
    """The six legs at one pose, held at rest against gravity (arrays of 6, SI)."""

    lengths_m: Array
    positions_m: Array             # from the retracted end of the usable stroke
    stiffness_n_per_m: Array       # K per leg
    static_force_n: Array          # f0 = J^-T G
    load_pressure_pa: Array        # p_L0 = f0 / A1
    load_pressure_ratio: Array     # p_L0 / p_s
    velocity_gain: Array           # k_sh at this operating point [(m/s)/V]
    pressure_decay_per_s: Array    # K k_ce / A1^2 [1/s]
    within_stroke: bool


class LegModel:
    """The legs' hydraulic constants of one plant, precomputed (the valve, the compensation,
    areas, k_ce), for :meth:`operating_point` at many poses."""

    def __init__(self, plant: Plant, *, cylinder_model: str, compensated: bool,
                 flow_direction: str | None = None) -> None:
        c, v = plant.cylinder, plant.valve
        if flow_direction not in FLOW_DIRECTIONS:
            raise ValueError(f"flow_direction must be one of {FLOW_DIRECTIONS}, got {flow_direction!r}")
        self.plant, self.cylinder_model, self.compensated = plant, cylinder_model, compensated
        # the single-rod leg as built has its own flow gain; an oscillation through null sees the mean
        if flow_direction is None:
            flow_direction = "mean" if cylinder_model == "asymmetric" else "symmetric-law"
        self.flow_direction = flow_direction
        self.valve = ValveModel.from_plant(plant)
        self.comp = FlowCompensation.from_plant(plant) if compensated else None
        self.a1 = c.cap_area_m2
        self.k_sh0 = self.valve.spool_gain_m_per_v * self.valve.flow_gain_m2_s / self.a1
        k_c = 0.0 if compensated else v.flow_pressure_coefficient_m3_per_s_pa
        self.k_ce = k_c + c.internal_leakage_m3_per_s_pa + 0.5 * c.external_leakage_m3_per_s_pa
        self.leakage = c.total_leakage_m3_per_s_pa
        self.viscous = c.viscous_friction_n_s_per_m
        self.p_s = plant.supply.supply_pressure_pa

    def flow_gain_factor(self, load_pressure_pa: float) -> float:
        kq0 = self.valve.flow_gain_m2_s
        total = 0.0
        for s in (1.0, -1.0):
            x = s * 1e-6 * self.plant.valve.spool_stroke_m
            h = self.comp.gain(s * self.plant.valve.input_max_v, load_pressure_pa) if self.comp is not None else 1.0
            total += h * self.valve.load_flow(x, load_pressure_pa) / x / kq0
        return 0.5 * total

    def single_rod_gain_factor(self, positions_m: Array, static_force_n: Array, direction: str = "mean") -> Array:
        """The single-rod leg's small-signal flow gain about null, relative to the no-load k_q of
        the symmetric law (eq. 24), per leg at piston ``positions_m`` [m] holding
        ``static_force_n`` [N] (the proof's truth; ``sim.world``'s legs have exactly this law).

        At rest with the spool at null the chambers hold p1 + p2 = p_s + p_r and A1 p1 - A2 p2 =
        f0 (``dynamics.chamber_legs.hold_pressures``). A spool step x then feeds BOTH chambers
        through their own lands, q1 = q2 = C_d w x sqrt(2 dp / rho), dp = p_s - p1 extending and
        p1 - p_r retracting, and the force rate is F' = beta (A1/V1 + A2/V2) q - K l' with K =
        beta (A1^2/V1 + A2^2/V2): the one-state law p_L' = (K/A1^2) (k_q g x - A1 l') with

            g = sqrt(2 dp / p_s) * A1 (A1/V1 + A2/V2) / (A1^2/V1 + A2^2/V2).

        The area factor is 1 for equal areas and 1.27 at mid-stroke for a 0.54 area ratio: the
        rod side's smaller volume stiffens the response to flow as much as to motion. The
        symmetric law (k_q sqrt((p_s -+ p_L)/rho), one land in series with the other) misses it:
        on the section 5 rig it put the loop's flow gain 1.0 where the legs have 1.0-1.5, and a
        loop proven at 0.22 damping limit-cycled at 11 Hz (a 1.37x gain has it unstable).

        The two directions differ (the land drops p_s - p1 and p1 - p_r): ``direction`` 'extend'
        or 'retract' is the small signal about a leg moving that way (the approach moves every
        leg one way), 'mean' their mean, what an oscillation through null sees. The runtime's
        compensation h(p_L) (p_L = p1 - p2) makes each land's factor exactly 1 beyond its
        deadband (h = sqrt(p_s / (2 dp)) at these pressures); inside it -- the small signal --
        the lands are uncompensated. With compensation the factor is therefore the larger of
        the two regimes' (the lands' and 1), times the area factor: the coupled loop loses
        damping as its flow gain grows (the three-state loop's gain margin).
        """
        c, v = self.plant.cylinder, self.plant.valve
        a1, a2 = c.cap_area_m2, c.rod_side_area_m2
        ps, pr = self.plant.supply.supply_pressure_pa, self.plant.supply.return_pressure_pa
        pos = np.clip(np.asarray(positions_m, dtype=float), 0.0, c.stroke_m)
        v1 = c.dead_volume_cap_m3 + a1 * pos
        v2 = c.dead_volume_rod_m3 + a2 * (c.stroke_m - pos)
        area = a1 * (a1 / v1 + a2 / v2) / (a1 * a1 / v1 + a2 * a2 / v2)
        p1 = (np.asarray(static_force_n, dtype=float) + a2 * (ps + pr)) / (a1 + a2)
        ext = np.sqrt(2.0 * np.maximum(ps - p1, 0.0) / ps)
        ret = np.sqrt(2.0 * np.maximum(p1 - pr, 0.0) / ps)
        lands = {"extend": ext, "retract": ret, "mean": 0.5 * (ext + ret)}[direction]
        if self.comp is not None:
            lands = np.maximum(lands, 1.0)
        return area * lands

    def stiffness(self, lengths_m: Array, length_min_m: float) -> Array:
        pos = np.clip(np.asarray(lengths_m) - length_min_m, 0.0, self.plant.cylinder.stroke_m)
        return leg_stiffness_n_per_m(self.plant, pos, self.cylinder_model)

    def operating_point(self, lengths_m: Array, static_force_n: Array, *, length_min_m: float,
                        length_max_m: float) -> LegOperatingPoint:
        lengths = np.asarray(lengths_m, dtype=float)
        k = self.stiffness(lengths, length_min_m)
        p_l = np.asarray(static_force_n, dtype=float) / self.a1
        if self.flow_direction != "symmetric-law":
            factors = self.single_rod_gain_factor(lengths - length_min_m, static_force_n, self.flow_direction)
        else:
            factors = np.array([self.flow_gain_factor(float(p)) for p in p_l])
        inside = bool(np.all(lengths >= length_min_m - 1e-12) and np.all(lengths <= length_max_m + 1e-12))
        return LegOperatingPoint(lengths_m=lengths, positions_m=lengths - length_min_m, stiffness_n_per_m=k,
                                 static_force_n=np.asarray(static_force_n, dtype=float), load_pressure_pa=p_l,
                                 load_pressure_ratio=p_l / self.p_s, velocity_gain=self.k_sh0 * factors,
                                 pressure_decay_per_s=k * self.k_ce / (self.a1 * self.a1), within_stroke=inside)
