"""A measurement stream for the tick-memory test: six independent valve-cylinder legs (the linear
servo of eqs. 29-32, exact ZOH of the valve command at the servo rate), the Stewart kinematics,
a port face pushed along x (a spring), a 100 Hz force sensor and 25 Hz vision. About 30 times
cheaper a tick than ``sim.reference_plant.ReferencePlant``; not the platform the leg law's D(q)
is computed for, so no closed-loop figure comes from it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from umbilical_design.design.servo.flow_gain import placed_servo_model
from umbilical_design.gainfile.file import GainFile
from umbilical_design.laws.platform.stewart import Stewart
from umbilical_design.numerics.zoh import zoh
from umbilical_design.sim.reference_plant import sense


@dataclass
class LinearLegsPlant:
    """State of the simulated rig and port (SI)."""

    gains: GainFile
    port_m: np.ndarray                     # port position in {B}
    port_stiffness_n_per_m: float = 1.0e4
    force_noise_n: float = 0.0
    pressure_sensors: bool = False         # fill load_pressures_pa from the legs' motion
    seed: int = 0
    legs: np.ndarray = field(init=False)   # 3 x 6: l, l', l'' per leg
    t_s: float = field(init=False, default=0.0)

    def __post_init__(self) -> None:
        g = self.gains
        h = g.hydraulic
        servo = placed_servo_model(g.plant, cylinder_model=h.cylinder_model, compensated=h.compensated)
        self.stewart = Stewart.from_plant(g.plant)
        self.dt = 1.0 / g.rates.servo_hz
        self.phi, gam = zoh(servo.a_matrix, servo.b_matrix, self.dt)
        self.gam = gam[:, 0]
        self.legs = np.zeros((3, 6))
        self.legs[0] = self.stewart.inverse(self.stewart.home)
        self.pose = self.stewart.home.copy()
        self.rng = np.random.default_rng(self.seed)
        self.force_period = int(round(g.rates.servo_hz / g.rates.force_hz))
        self.vision_period = int(round(g.rates.servo_hz / g.rates.vision_hz))
        self.k = 0
        self.force = np.zeros(6)
        self.force_t = 0.0
        self.offset = np.zeros(3)
        self.vision_t = -np.inf
        c = g.plant.cylinder
        self._p_gain = (c.load_mass_kg / c.cap_area_m2, c.viscous_friction_n_s_per_m / c.cap_area_m2)

    def contact_force(self) -> float:
        pen = float(self.pose[0] - self.port_m[0])
        return self.port_stiffness_n_per_m * pen if pen > 0 else 0.0

    def measure(self, m) -> None:
        """Fill a runtime Measurement with what the sensors see now."""
        sense(self, m, self.legs[0], self.pose[:3])
        if self.pressure_sensors:
            # p_L that accelerates the load against the viscous friction (m a + B_p v = A p_L);
            # the contact force's share of each leg is left out
            ka, kv = self._p_gain
            m.load_pressures_pa[:] = ka * self.legs[2] + kv * self.legs[1]

    def step(self, valve_v: np.ndarray) -> None:
        """Advance one servo period with the valve commands held."""
        self.legs = self.phi @ self.legs + np.outer(self.gam, valve_v)
        r = self.stewart.forward(self.legs[0], self.pose, tol_m=1e-12)
        self.pose = r.pose
        self.t_s += self.dt
        self.k += 1
