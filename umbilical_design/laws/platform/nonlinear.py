"""The nonlinear coupled plant: eq. 14's platform on six valve-cylinder legs.

State x (30) = [q (6), q' (6), p_L (6) [Pa], y (6), y' (6)] with y the spool position in volts
(x_v = k_sv y). Per leg:

    p_L' = (K(l) / A1^2) (q_L(x_v, p_L) - A1 l' - c_tc p_L)   K(l) from the chambers at the piston
    f    = A1 p_L - B_p l'                                    (eq. 19; viscous friction)
    y''  = w_v^2 (u* - y) - 2 z_v w_v y'                      (the valve's dynamics; or y = u*)

with q_L the valve's load flow of eq. 20 (``ValveModel.load_flow``) and q'' from eq. 14
(``PlatformDynamics``). The valve command u* comes from a callable given the legs' l, l', l''
and p_L, so the same plant runs a held command (the docking simulation) or a law in closed
loop (the tests' finite-difference linearisation).
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import numpy.typing as npt

from ...plant.file import Plant
from ..hydraulic.legs import LegModel
from .rigid_body import PlatformDynamics

Array = npt.NDArray[np.float64]
Control = Callable[[Array, Array, Array, Array], Array]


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

    def derivatives(self, x: Array, control: Control) -> tuple[Array, Array]:
        """(x', u*) at state x, with u* = control(l, l', l'', p_L) [V]."""
        q, qd, p_l, y, yd = x[:6], x[6:12], x[12:18], x[18:24], x[24:30]
        d, st = self.dyn, self.stewart
        s = d.state(q, qd)
        j = s.jacobian
        lengths = st.inverse(q)
        ld = j @ qd
        f = self.a1 * p_l - self.legs.viscous * ld
        rhs = j.T @ f - d.bias(q, qd, s) - d.gravity_force(q, s)
        qdd = np.linalg.solve(d.mass_matrix(q, s), rhs)
        ldd = j @ qdd + d.leg_acceleration_bias(q, qd, s)
        u = np.asarray(control(lengths, ld, ldd, p_l), dtype=float)
        spool = u if self.ideal_valve else y
        valve = self.legs.valve
        q_l = np.array([valve.load_flow(self.k_sv * v, p) for v, p in zip(spool, p_l)])
        k = self.legs.stiffness(lengths, st.length_min_m)
        out = np.empty(30)
        out[:6], out[6:12] = qd, qdd
        out[12:18] = k / self.a1**2 * (q_l - self.a1 * ld - self.legs.leakage * p_l)
        if self.ideal_valve:
            out[18:30] = 0.0
        else:
            out[18:24] = yd
            out[24:30] = self.w_v**2 * (u - y) - 2.0 * self.z_v * self.w_v * yd
        return out, u
