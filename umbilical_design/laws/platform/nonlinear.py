"""The nonlinear coupled plant: eq. 14's platform on six valve-cylinder legs.

State x (30) = [q (6), q' (6), p_L (6) [Pa], y (6), y' (6)] with y the spool position in volts
(x_v = k_sv y). Per leg:

    p_L' = (K(l) / A1^2) (q_L(x_v, p_L) - A1 l' - c_tc p_L)   K(l) from the chambers at the piston
    f    = A1 p_L - B_p l'                                    (eq. 19; viscous friction)
    y''  = w_v^2 (u* - y) - 2 z_v w_v y'                      (the valve's dynamics; or y = u*)

with q_L the valve's load flow of eq. 20 (``ValveModel.load_flow``) and q'' from eq. 14
(``PlatformDynamics``). Written once: :meth:`CoupledPlant.rates` with the configuration's
terms given (:meth:`CoupledPlant.frozen`). :meth:`CoupledPlant.derivatives` evaluates them at the
state, with u* from a callable given the legs' l, l', l'' and p_L (a law in closed loop: the
finite-difference linearisation of the coupled design's tests); ``sim.reference_plant`` holds
them over each tick with the command held (the reference docking plant, the cross-check of
``sim.world``'s chamber-pressure plant).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import numpy.typing as npt

from ...plant.file import Plant
from ..hydraulic.legs import LegModel
from .rigid_body import PlatformDynamics

Array = npt.NDArray[np.float64]
Control = Callable[[Array, Array, Array, Array], Array]
External = Callable[[Array], None]


@dataclass(frozen=True)
class FrozenTerms:
    """eq. 14's and the legs' configuration-dependent terms at one state: J = dl/dq, J^T, M(q)^-1,
    C q' + G [N, N m], and each leg's oil stiffness over A1^2, K(l) / A1^2 [Pa/m^3]."""

    jacobian: Array
    jacobian_t: Array
    mass_inverse: Array
    free: Array
    stiffness: Array


class CoupledPlant:
    """Right-hand side of the nonlinear coupled plant (see the module notes)."""

    def __init__(self, plant: Plant, *, cylinder_model: str = "asymmetric", ideal_valve: bool = False,
                 dynamics: PlatformDynamics | None = None) -> None:
        self.plant = plant
        self.dyn = dynamics or PlatformDynamics.from_plant(plant)
        self.stewart = self.dyn.stewart
        self.legs = LegModel(plant, cylinder_model=cylinder_model, compensated=False)
        self.ideal_valve = ideal_valve
        self.a1 = plant.cylinder.cap_area_m2
        self.k_sv = self.legs.valve.spool_gain_m_per_v
        self.w_v = 2.0 * np.pi * plant.valve.natural_frequency_hz
        self.z_v = plant.valve.damping_ratio

    def rest_state(self, pose: Array) -> Array:
        """The state at rest at ``pose`` with the legs' p_L holding the weight and the spools at the
        (tiny) opening that feeds the leakage there."""
        pose = np.asarray(pose, dtype=float)
        f0 = self.dyn.static_leg_forces(pose)
        p_l = f0 / self.a1
        x = np.zeros(30)
        x[:6], x[12:18] = pose, p_l
        x[18:24] = [self.hold_command(p) for p in p_l]
        return x

    def hold_command(self, p_load_pa: float) -> float:
        """Spool position [V] whose load flow feeds the leakage c_tc p_L (no motion)."""
        need = self.legs.leakage * p_load_pa
        sign = 1.0 if need >= 0.0 else -1.0
        kq = self.legs.valve.load_flow(sign * self.k_sv, p_load_pa) * sign     # flow per volt, that way
        return need / kq if kq != 0.0 else 0.0

    def frozen(self, q: Array, qd: Array) -> FrozenTerms:
        """The configuration-dependent terms at (q, q'), held over a tick by the reference plant."""
        d = self.dyn
        s = d.state(q, qd)
        j = s.jacobian
        k = self.legs.stiffness(self.stewart.inverse(q), self.stewart.length_min_m) / self.a1**2
        return FrozenTerms(jacobian=j, jacobian_t=j.T, mass_inverse=np.linalg.inv(d.mass_matrix(q, s)),
                           free=d.bias(q, qd, s) + d.gravity_force(q, s), stiffness=k)

    def rates(self, terms: FrozenTerms, qd: Array, p_l: Array, spool: Array,
              external: External | None = None) -> tuple[Array, Array, Array]:
        """(q'', p_L', l') with the terms held: eq. 14 with the legs' force A1 p_L - B_p l' (plus
        ``external(gen)``, which adds an external generalised force in place), and the load
        pressures' rate from eq. 20's flow through the spools at ``spool`` [V] (six legs at once,
        ``ValveModel.load_flow`` vectorised)."""
        a1, vm = self.a1, self.legs.valve
        ld = terms.jacobian @ qd
        gen = terms.jacobian_t @ (a1 * p_l - self.legs.viscous * ld) - terms.free
        if external is not None:
            external(gen)
        qdd = terms.mass_inverse @ gen
        # q_L = C_d w k_sv y sign(d) sqrt(|d|), d = (p_s - sign(y) p_L) / rho
        drop = (vm.supply_pressure_pa - np.where(spool >= 0.0, p_l, -p_l)) * (1.0 / vm.density_kg_per_m3)
        q_l = vm.discharge_coefficient * vm.area_gradient_m * self.k_sv * spool * np.sign(drop) * np.sqrt(np.abs(drop))
        return qdd, terms.stiffness * (q_l - a1 * ld - self.legs.leakage * p_l), ld

    def spool_rates(self, u: Array, y: Array, yd: Array) -> Array:
        """y'' of the six valves' second-order dynamics under the command u* [V/s^2]."""
        return self.w_v**2 * (u - y) - 2.0 * self.z_v * self.w_v * yd

    def derivatives(self, x: Array, control: Control) -> tuple[Array, Array]:
        """(x', u*) at state x, with u* = control(l, l', l'', p_L) [V]; every term at x."""
        q, qd, p_l, y, yd = x[:6], x[6:12], x[12:18], x[18:24], x[24:30]
        terms = self.frozen(q, qd)
        qdd, _, ld = self.rates(terms, qd, p_l, y)        # the mechanics do not depend on the spool
        ldd = terms.jacobian @ qdd + self.dyn.leg_acceleration_bias(q, qd)
        u = np.asarray(control(self.stewart.inverse(q), ld, ldd, p_l), dtype=float)
        _, p_rate, _ = self.rates(terms, qd, p_l, u if self.ideal_valve else y)
        out = np.empty(30)
        out[:6], out[6:12], out[12:18] = qd, qdd, p_rate
        if self.ideal_valve:
            out[18:30] = 0.0
        else:
            out[18:24] = yd
            out[24:30] = self.spool_rates(u, y, yd)
        return out, u
