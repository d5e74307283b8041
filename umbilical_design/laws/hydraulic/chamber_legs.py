"""The six single-rod valve-cylinder legs with their two chamber pressures (paper eqs. 15-18),
vectorised over the legs, with the friction and end cushions the linear model leaves out.

Per leg, piston position y = l - l_min from the retracted end of the usable stroke (as
``dynamics.legs``), chamber volumes V1 = V1_0 + A1 y, V2 = V2_0 + A2 (L - y) following the
piston (``hydraulic.servo.chamber_volumes_m3``), q1 the valve's flow into chamber 1 and q2 its
flow out of chamber 2 (eqs. 15-16, ``ValveModel.chamber_flows_array``, laminar below
``docking.valve_laminar_drop_pa`` across a land so that the pressures' rate stays bounded as a
chamber nears supply or return):

    p1' = beta / V1 (q1 - A1 l' - c_ic (p1 - p2) - c_ec p1)          (eq. 17)
    p2' = beta / V2 (A2 l' - q2 + c_ic (p1 - p2) - c_ec p2)          (eq. 18)
    f   = A1 p1 - A2 p2 - B_p l' - F_c tanh(l' / v_s) + f_cushion    (erratum to eq. 19 (docs/errata.md))

Coulomb friction is the smooth F_c tanh(l'/v_s) (no stick-slip state: the integrator sees no
discontinuity; below v_s it acts as a viscous F_c / v_s). Each end cushion (half of
``cylinder.cushion_length_m`` beyond either end of the usable stroke) is a spring k_c delta plus a
damper whose coefficient grows linearly from 0 at its start to b_c where it is fully entered
(the cushion's throttle closing), so the force is continuous in the state.

Energy (every term a rate [W], summed over the legs, for :class:`~umbilical_design.sim.world`'s
balance): the supply's power p_s q_s - p_r q_r, the valve's throttling loss (supply power minus
p1 q1 - p2 q2), the leakage loss c_ic (p1 - p2)^2 + c_ec (p1^2 + p2^2), the friction and cushion
losses; the oil stores sum V p^2 / (2 beta), and because eqs. 17-18 take beta constant with V
moving, p1 q1 - p2 q2 equals the piston's work plus that store's rate plus the leakage only up to
the compressibility term -(A1 p1^2 - A2 p2^2) l' / (2 beta) (a fraction p / (2 beta) of the
piston's work, about 1 % at 14 MPa), which is returned separately.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .servo import chamber_volumes_m3
from .valve import ValveModel
from ...core.ops import NUMPY_OPS
from ...plant.file import Plant
from .legs import leg_stiffness_n_per_m

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class LegRates:
    """The legs' right-hand side at one state (six-vectors; the powers summed over the legs)."""

    force_n: Any                  # along each leg, pushing the platform away from the base
    p1_rate_pa_s: Any
    p2_rate_pa_s: Any
    supply_power_w: Any           # p_s q_s - p_r q_r, the hydraulic power in
    valve_loss_w: Any             # throttling in the valve's lands
    leakage_loss_w: Any
    friction_loss_w: Any          # viscous and Coulomb
    cushion_loss_w: Any
    compressibility_w: Any        # -(A1 p1^2 - A2 p2^2) l' / (2 beta): see the module notes


class ChamberLegs:
    """The legs' hydraulic and friction laws for one plant (constants precomputed).

    Parameters
    ----------
    plant
        Supplies ``[cylinder]``, ``[fluid]``, ``[supply]``, ``[valve]`` and ``[docking]``'s
        Coulomb friction and cushions.
    length_min_m
        Leg length at the retracted end of the usable stroke (``Stewart.length_min_m``).
    """

    def __init__(self, plant: Plant, length_min_m: float) -> None:
        c, d = plant.cylinder, plant.docking
        self.plant = plant
        self.valve = ValveModel.from_plant(plant)
        self.k_sv = self.valve.spool_gain_m_per_v
        self.a1, self.a2 = c.cap_area_m2, c.rod_side_area_m2
        self.beta = plant.fluid.bulk_modulus_pa
        self.c_ic, self.c_ec = c.internal_leakage_m3_per_s_pa, c.external_leakage_m3_per_s_pa
        self.viscous = c.viscous_friction_n_s_per_m
        self.coulomb, self.v_s = d.coulomb_friction_n, d.friction_velocity_m_s
        self.stroke = c.stroke_m
        self.cushion_half = 0.5 * c.cushion_length_m
        self.k_cushion, self.b_cushion = d.cushion_stiffness_n_per_m, d.cushion_damping_n_s_per_m
        self.length_min_m = float(length_min_m)
        self.laminar_pa = d.valve_laminar_drop_pa

    # -- pieces (numpy arrays, or CasADi columns with ops = CASADI_OPS) -------------------------
    def volumes(self, lengths_m, ops=NUMPY_OPS):
        """V1, V2 [m^3] at the leg lengths (the piston's position follows the leg)."""
        return chamber_volumes_m3(self.plant, lengths_m - self.length_min_m)

    def cushion_force(self, lengths_m, rates_m_s, ops=NUMPY_OPS):
        """(force along the leg [N], its damping loss [W], its spring's store [J]) per leg."""
        y = lengths_m - self.length_min_m
        lo, hi = ops.fmax(-y, 0.0), ops.fmax(y - self.stroke, 0.0)
        half = max(self.cushion_half, 1e-12)
        b = self.b_cushion * (ops.fmin(lo / half, 1.0) + ops.fmin(hi / half, 1.0))
        force = self.k_cushion * (lo - hi) - b * rates_m_s
        return force, b * rates_m_s * rates_m_s, 0.5 * self.k_cushion * (lo * lo + hi * hi)

    def hold_pressures(self, static_force_n: Array) -> tuple[Array, Array, Array]:
        """(p1, p2 [Pa], spool [V]) holding the static leg forces at rest: A1 p1 - A2 p2 = f0
        with p1 + p2 = p_s + p_r (the valve's two flows equal, exact without external leakage)
        and the spool feeding the cross-piston leakage into chamber 1."""
        f0 = np.asarray(static_force_n, dtype=float)
        ps, pr = self.valve.supply_pressure_pa, self.valve.return_pressure_pa
        p1 = (f0 + self.a2 * (ps + pr)) / (self.a1 + self.a2)
        p2 = ps + pr - p1
        leak = self.c_ic * (p1 - p2) + self.c_ec * p1
        sign = np.where(leak >= 0.0, 1.0, -1.0)
        per_m = self.valve.chamber_flows_array(sign, p1, p2, laminar_pa=self.laminar_pa)[0] * sign
        spool = np.where(per_m != 0.0, leak / np.where(per_m != 0.0, per_m, 1.0), 0.0) / self.k_sv
        return p1, p2, spool

    # -- the law ---------------------------------------------------------------------------------
    def rates(self, lengths_m, rates_m_s, spool_v, p1, p2, input_max_v: float, ops=NUMPY_OPS) -> LegRates:
        """The module's law at one state; the spool [V] is clipped to +-``input_max_v`` (its stroke)."""
        ld = rates_m_s
        x_v = self.k_sv * ops.fmax(ops.fmin(spool_v, input_max_v), -input_max_v)
        q1, q2, supply, loss = self.valve.chamber_flows_array(x_v, p1, p2, ops=ops, laminar_pa=self.laminar_pa)
        v1, v2 = self.volumes(lengths_m, ops)
        cross = self.c_ic * (p1 - p2)
        p1d = self.beta / v1 * (q1 - self.a1 * ld - cross - self.c_ec * p1)
        p2d = self.beta / v2 * (self.a2 * ld - q2 + cross - self.c_ec * p2)
        coul = self.coulomb * ops.tanh(ld / self.v_s)
        f_cush, cush_loss, _ = self.cushion_force(lengths_m, ld, ops)
        force = self.a1 * p1 - self.a2 * p2 - self.viscous * ld - coul + f_cush
        return LegRates(
            force_n=force, p1_rate_pa_s=p1d, p2_rate_pa_s=p2d,
            supply_power_w=ops.sum(supply), valve_loss_w=ops.sum(loss),
            leakage_loss_w=ops.sum(cross * (p1 - p2) + self.c_ec * (p1 * p1 + p2 * p2)),
            friction_loss_w=ops.sum(self.viscous * ld * ld + coul * ld),
            cushion_loss_w=ops.sum(cush_loss),
            compressibility_w=ops.sum(-(self.a1 * p1 * p1 - self.a2 * p2 * p2) * ld) / (2.0 * self.beta))

    def stored_energy_j(self, lengths_m, p1, p2, ops=NUMPY_OPS):
        """(the oil's compression store sum V p^2 / (2 beta), the cushions' springs) [J]."""
        v1, v2 = self.volumes(lengths_m, ops)
        _, _, cush = self.cushion_force(lengths_m, 0.0 * lengths_m, ops)
        return ops.sum(v1 * p1 * p1 + v2 * p2 * p2) / (2.0 * self.beta), ops.sum(cush)

    def small_signal_stiffness(self, lengths_m: Array) -> Array:
        """d f / d l at blocked ports (q = 0, no leakage) [N/m]: beta (A1^2/V1 + A2^2/V2), the
        single-rod stiffness of ``dynamics.legs`` (the erratum to eq. 19)."""
        return leg_stiffness_n_per_m(self.plant, np.asarray(lengths_m) - self.length_min_m, "asymmetric")
