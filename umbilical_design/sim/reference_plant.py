"""The reference docking plant: a second, simpler writing of the docking plant, kept as a
deliberate cross-check of THE plant, ``sim.world.DockingWorld``, and as the runtime tests'
closed-loop rig.

:class:`ReferencePlant`: eq. 14's platform (``laws.platform.rigid_body.PlatformDynamics``, numpy)
on six valve-cylinder legs in load pressure p_L (``laws.platform.nonlinear.CoupledPlant``: the
single-rod stiffness following the piston, eq. 20's load flow, the valves' dynamics), a port
face the connector pushes along x (a spring) and an optional guide pin's lateral spring, a
100 Hz force sensor and 25 Hz vision. DockingWorld instead has chamber pressures p1, p2, Coulomb
friction, end cushions, the pins in chamfered holes and the compliant port; with those switched
off (a symmetric cylinder, no friction, no laminar region, no external leakage) the two agree to
1e-4 of the motion (``tests/sim/test_world_physics.py``,
``test_chamber_world_matches_the_p_l_plant_for_a_symmetric_cylinder``).

:class:`ReferenceWorld`: the reference plant in DockingWorld's interface, so the docking job runs
on it (``simulate-docking --world reference``: a cheaper run of the same harness, which proves
nothing -- a docking proof is made on DockingWorld only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..numerics.integrate import rk4_step
from ..gainfile.file import GainFile
from ..laws.platform.nonlinear import CoupledPlant
from ..laws.vision.synthetic import frame_for_port

__all__ = ["ReferencePlant", "ReferenceTruth", "ReferenceWorld", "sense"]


def sense(plant, m, lengths, position) -> None:
    """Fill the runtime Measurement ``m`` from an idealised plant's state: the LVDT lengths every
    tick, the force sensor at its rate (with noise), the port's offset from ``position`` at the
    vision rate."""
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


class ReferencePlant:
    """The reference docking plant (see the module notes): eq. 14's platform (``[body]``, gravity)
    on six nonlinear valve-cylinder legs (``laws.platform.nonlinear``), a port spring along x, a
    force sensor and vision; it drives the runtime :class:`~umbilical_design.runtime.Controller`
    in closed loop (``measure``, then ``step`` with the tick's valve commands).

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
        sense(self, m, self.stewart.inverse(self.x[:6]), self.x[:3])
        if self.pressure_sensors:
            m.load_pressures_pa[:] = self.x[12:18]
        if self.raw_vision:
            if self.k % self.vision_period == 0:
                self.raw = frame_for_port(self.gains.plant.vision, self.x[:6], self.port_m, gamma_rad=self.target_roll_rad)
            m.camera_target[:] = self.raw[:3]
            m.laser_ranges_m[:] = self.raw[3:]

    def step(self, valve_v) -> None:
        """Advance one servo period with the valve commands held: ``substeps`` RK4 steps of
        ``laws.platform.nonlinear.CoupledPlant.rates`` with the terms frozen at the tick's start."""
        mdl = self.model
        x = self.x
        terms = mdl.frozen(x[:6], x[6:12])
        u = np.asarray(valve_v, dtype=float)
        if self.port_motion is not None:
            self.port_m = self.port_home_m + np.asarray(self.port_motion(self.t_s), dtype=float)
        k_port, x_port = self.port_stiffness_n_per_m, float(self.port_m[0])
        k_pin, p_yz, x_pin = self.pin_stiffness_n_per_m, self.port_m[1:3].copy(), x_port - self.pin_length_m

        def rhs(z):
            def contact(gen):              # the port's spring along x, the pin's in y and z
                pen = z[0] - x_port
                if pen > 0.0:
                    gen[0] -= k_port * pen
                if k_pin and z[0] > x_pin:
                    gen[1:3] -= k_pin * (z[1:3] - p_yz)

            y, yd = z[18:24], z[24:30]
            out = np.empty(30)
            out[:6] = z[6:12]
            out[6:12], out[12:18], _ = mdl.rates(terms, z[6:12], z[12:18], y, contact)
            out[18:24] = yd
            out[24:30] = mdl.spool_rates(u, y, yd)
            return out

        h = self.dt / self.substeps
        for _ in range(self.substeps):
            x, k4 = rk4_step(rhs, x, h)
        self._ldd = terms.jacobian @ k4[6:12]
        self.x = x
        self.t_s += self.dt
        self.k += 1


@dataclass(frozen=True)
class ReferenceTruth:
    """A snapshot in the ``WorldTruth`` shape (SI, {B})."""

    t_s: float
    pose: np.ndarray
    twist: np.ndarray
    leg_lengths_m: np.ndarray
    load_pressures_pa: np.ndarray
    port_pose: tuple
    port_twist: tuple
    contact_wrench: np.ndarray
    plate_wrench: np.ndarray
    pin_depth_m: float
    latched: bool
    front_specific_force: None = None   # no accelerometer: the reference world reads as the contact sensor


class ReferenceWorld:
    """:class:`ReferencePlant` in the ``sim.world.DockingWorld`` interface, the port moved by a
    ``PortMotion`` (``simulate-docking --world reference``). Simplified: no pin or holes (the
    spring acts along x whatever the lateral offset), the latch closes once the connector is
    ``latch_depth_m`` past the port, the plate measures the contact force only.

    Parameters
    ----------
    plant, gains
        The rig (``gains.plant`` is used) and the gain file.
    port
        A ``PortMotion``: ``t_s -> (pose6, twist6)``.
    seed, settings
        Unused: the ``DockingWorld`` interface (the sensors carry the noise).
    port_stiffness_n_per_m, latch_depth_m
        The contact spring [N/m] and the penetration that latches [m].
    """

    def __init__(self, plant, gains: GainFile, *, port, seed: int = 0, settings=None,
                 port_stiffness_n_per_m: float = 2.0e4, latch_depth_m: float = 0.004) -> None:
        self.port = port
        self.rig = ReferencePlant(gains=gains, port_m=np.array(port(0.0)[0][:3]),
                                       port_stiffness_n_per_m=port_stiffness_n_per_m)
        self.dt_s = self.rig.dt
        self.latch_depth_m = latch_depth_m
        self._latched = False

    def release_latch(self) -> None:
        """Open the latch (the docking device's undock)."""
        self._latched = False
        self._released = True

    _released = False

    def step(self, valve_v) -> None:
        """Advance one tick holding the six valve commands [V]."""
        self.rig.port_m = np.array(self.port(self.rig.t_s)[0][:3])
        self.rig.step(valve_v)
        if not self._released and self.rig.x[0] - self.rig.port_m[0] >= self.latch_depth_m:
            self._latched = True

    def truth(self) -> ReferenceTruth:
        r = self.rig
        port_pose, port_twist = self.port(r.t_s)
        f = r.contact_force()
        wrench = np.zeros(6)
        wrench[0] = -f                           # on the connector, from the port
        q = r.x[:6].copy()
        return ReferenceTruth(t_s=r.t_s, pose=q, twist=r.x[6:12].copy(), leg_lengths_m=r.stewart.inverse(q),
                           load_pressures_pa=r.x[12:18].copy(), port_pose=port_pose, port_twist=port_twist,
                           contact_wrench=wrench, plate_wrench=-wrench,
                           pin_depth_m=float(q[0] - port_pose[0]), latched=self._latched)
