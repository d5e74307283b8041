"""Docking plants for the runtime controller. ``CoupledDockingPlant``: the platform of eq. 14 on
six nonlinear valve-cylinder legs (``dynamics``) -- the plant every closed-loop verdict of the
runtime is drawn on. ``DockingPlant``: a cheap stand-in (about 30x cheaper a tick) that only
feeds the controller a realistic measurement stream where the tick itself is measured (the
runtime tick benchmark, the tick-memory test): six independent valve-cylinder legs (the linear model
of eqs. 29-32, exact ZOH of the valve command at the servo rate) -- not the platform the leg
law's D(q) is computed for, so no closed-loop figure comes from it -- the Stewart kinematics, a
port that the connector pushes along x (a spring, eq. 55), a 100 Hz force sensor and 25 Hz
vision. It drives :class:`~umbilical_design.runtime.Controller` in closed loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..numerics.zoh import zoh
from ..numerics.integrate import rk4_step
from ..gainfile.file import GainFile
from ..design.servo.flow_gain import placed_servo_model
from ..laws.platform.stewart import Stewart
from ..laws.platform.nonlinear import CoupledPlant
from ..laws.vision.synthetic import frame_for_port


def _sense(plant, m, lengths, position) -> None:
    """LVDT lengths every tick, the force sensor at its rate (with noise), vision at its rate."""
    m.t_s = plant.t_s
    m.leg_lengths_m[:] = lengths
    if plant.k % plant.force_period == 0:
        plant.force[:] = 0.0
        plant.force[0] = plant.contact_force() + plant.rng.normal(0.0, plant.force_noise_n)
        lateral = getattr(plant, "lateral_force", None)
        if lateral is not None:
            plant.force[1:3] = lateral()
        plant.force_t = plant.t_s
    m.force_n[:] = plant.force
    m.force_t_s = plant.force_t
    if plant.k % plant.vision_period == 0:
        plant.offset[:] = plant.port_m - position
        plant.vision_t = plant.t_s
    m.port_offset_m[:] = plant.offset
    m.vision_t_s = plant.vision_t


@dataclass
class DockingPlant:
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
        _sense(self, m, self.legs[0], self.pose[:3])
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


class CoupledDockingPlant:
    """The docking plant on the coupled dynamics: eq. 14's platform (``[body]``, gravity) on six
    nonlinear valve-cylinder legs (``dynamics.nonlinear``: single-rod stiffness following the
    piston, eq. 20's load flow, the valve's dynamics), the same port spring, force sensor and
    vision as :class:`DockingPlant`, and the same interface, so it drives the runtime
    :class:`~umbilical_design.runtime.Controller` in closed loop unchanged.

    Integration: each 1/servo_hz tick is split into ``substeps`` RK4 steps (0.5 ms on the shipped
    rig: |lambda| dt = 0.63 for the 200 Hz valve) with the configuration-dependent matrices
    (M(q), J(q), C q' + G, leg stiffness) frozen at the tick's start -- the platform moves well
    under a millimetre in a tick -- and the valve, the flow and the pressures evaluated at every
    stage. The platform starts at rest at home, the legs' p_L holding its weight.

    ``raw_vision`` (default off, the processed offset only): at each
    vision sample the camera's image offset and roll and the three laser ranges of the true port
    from the true pose (``vision.synthetic.frame_for_port``, the target rolled by
    ``target_roll_rad``) go into the measurement too, so the runtime turns them into the port
    through eqs. 1-10 (the raw data win over ``port_offset_m``).
    """

    raw_vision = False
    target_roll_rad = 0.0                  # the target's roll in the image [rad], for raw_vision
    raw = (math.nan,) * 6                  # the last raw sample: x_d, y_d [px], gamma [rad], d1..d3 [m]

    def __init__(self, *, gains: GainFile, port_m, port_stiffness_n_per_m: float = 1.0e4,
                 force_noise_n: float = 0.0, pressure_sensors: bool = False, seed: int = 0,
                 substeps: int = 4, raw_vision: bool = False, target_roll_rad: float = 0.0,
                 port_motion=None, pin_stiffness_n_per_m: float = 0.0, pin_length_m: float = 0.097) -> None:
        """``port_motion``: t [s] -> the port's displacement (x, y, z) [m] from ``port_m`` (None:
        static), held over each tick; ``pin_stiffness_n_per_m``: the guide pin's lateral spring in
        y and z while it is in the hole (the connector's x beyond the port's less ``pin_length_m``;
        0: no lateral contact, as before)."""
        g = gains
        self.gains = g
        self.port_m = np.asarray(port_m, dtype=float)
        self.port_home_m = self.port_m.copy()
        self.port_motion = port_motion
        self.pin_stiffness_n_per_m, self.pin_length_m = pin_stiffness_n_per_m, pin_length_m
        self.port_stiffness_n_per_m = port_stiffness_n_per_m
        self.raw_vision, self.target_roll_rad = raw_vision, target_roll_rad
        self.force_noise_n, self.pressure_sensors, self.seed = force_noise_n, pressure_sensors, seed
        self.model = CoupledPlant(g.plant, cylinder_model="asymmetric")
        self.stewart = self.model.stewart
        self.dt = 1.0 / g.rates.servo_hz
        self.substeps = substeps
        self.rng = np.random.default_rng(seed)
        self.force_period = int(round(g.rates.servo_hz / g.rates.force_hz))
        self.vision_period = int(round(g.rates.servo_hz / g.rates.vision_hz))
        self.k = 0
        self.t_s = 0.0
        self.force = np.zeros(6)
        self.force_t = 0.0
        self.offset = np.zeros(3)
        self.vision_t = -np.inf
        self.x = self.model.rest_state(self.stewart.home)
        self._ldd = np.zeros(6)

    # -- the state as the runtime tests see it ---------------------------------------------------
    @property
    def pose(self) -> np.ndarray:
        return self.x[:6].copy()

    @pose.setter
    def pose(self, value) -> None:
        """Put the platform at rest at ``value`` (the legs holding it there)."""
        self.x = self.model.rest_state(np.asarray(value, dtype=float))
        self._ldd = np.zeros(6)

    @property
    def legs(self) -> np.ndarray:
        """3 x 6: leg lengths, rates and accelerations (a fresh array: writing to it changes nothing)."""
        q, qd = self.x[:6], self.x[6:12]
        j = self.stewart.jacobian(q)
        return np.vstack([self.stewart.inverse(q), j @ qd, self._ldd])

    def contact_force(self) -> float:
        pen = float(self.x[0] - self.port_m[0])
        return self.port_stiffness_n_per_m * pen if pen > 0 else 0.0

    def pin_in(self) -> bool:
        """The guide pin is in the hole (the connector's x beyond the port's less the pin)."""
        return bool(self.x[0] > self.port_m[0] - self.pin_length_m)

    def lateral_force(self) -> np.ndarray:
        """The pin's force on the port in y, z [N] (zero when it is out, or without a pin spring)."""
        if not self.pin_stiffness_n_per_m or not self.pin_in():
            return np.zeros(2)
        return self.pin_stiffness_n_per_m * (self.x[1:3] - self.port_m[1:3])

    def measure(self, m) -> None:
        """Fill a runtime Measurement with what the sensors see now (p_L: the legs' true load
        pressures where the sensors are fitted)."""
        _sense(self, m, self.stewart.inverse(self.x[:6]), self.x[:3])
        if self.pressure_sensors:
            m.load_pressures_pa[:] = self.x[12:18]
        if self.raw_vision:
            if self.k % self.vision_period == 0:
                self.raw = frame_for_port(self.gains.plant.vision, self.x[:6], self.port_m, gamma_rad=self.target_roll_rad)
            m.camera_target[:] = self.raw[:3]
            m.laser_ranges_m[:] = self.raw[3:]

    def step(self, valve_v) -> None:
        """Advance one servo period with the valve commands held."""
        mdl, d = self.model, self.model.dyn
        x = self.x
        q, qd = x[:6], x[6:12]
        s = d.state(q, qd)
        j = s.jacobian
        minv = np.linalg.inv(d.mass_matrix(q, s))
        free = d.bias(q, qd, s) + d.gravity_force(q, s)
        k_leg = mdl.legs.stiffness(self.stewart.inverse(q), self.stewart.length_min_m) / mdl.a1**2
        u = np.asarray(valve_v, dtype=float)
        a1, b, leak, k_sv = mdl.a1, mdl.legs.viscous, mdl.legs.leakage, mdl.k_sv
        vm = mdl.legs.valve
        # eq. 20 for the six legs at once (ValveModel.load_flow, vectorised): q_L = C_d w k_sv y
        # sign(d) sqrt(|d|), d = (p_s - sign(y) p_L) / rho
        c_q, p_s, inv_rho = vm.discharge_coefficient * vm.area_gradient_m * k_sv, vm.supply_pressure_pa, \
            1.0 / vm.density_kg_per_m3
        w2, zw2 = mdl.w_v**2, 2.0 * mdl.z_v * mdl.w_v
        if self.port_motion is not None:
            self.port_m = self.port_home_m + np.asarray(self.port_motion(self.t_s), dtype=float)
        k_port, x_port = self.port_stiffness_n_per_m, float(self.port_m[0])
        k_pin, p_yz, x_pin = self.pin_stiffness_n_per_m, self.port_m[1:3].copy(), x_port - self.pin_length_m
        jt = j.T

        def rhs(z):
            qd_, pl, y, yd = z[6:12], z[12:18], z[18:24], z[24:30]
            ld = j @ qd_
            gen = jt @ (a1 * pl - b * ld) - free
            pen = z[0] - x_port
            if pen > 0.0:
                gen[0] -= k_port * pen
            if k_pin and z[0] > x_pin:
                gen[1:3] -= k_pin * (z[1:3] - p_yz)
            out = np.empty(30)
            out[:6] = qd_
            out[6:12] = minv @ gen
            drop = (p_s - np.where(y >= 0.0, pl, -pl)) * inv_rho
            ql = c_q * y * np.sign(drop) * np.sqrt(np.abs(drop))
            out[12:18] = k_leg * (ql - a1 * ld - leak * pl)
            out[18:24] = yd
            out[24:30] = w2 * (u - y) - zw2 * yd
            return out

        h = self.dt / self.substeps
        for _ in range(self.substeps):
            x, k4 = rk4_step(rhs, x, h)
        self._ldd = j @ k4[6:12]
        self.x = x
        self.t_s += self.dt
        self.k += 1
