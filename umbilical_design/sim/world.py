"""The docking world: the whole plant ``simulate-docking`` closes the runtime's loop around.

Each part is a shared law of the package:

- the platform: eq. 14 with gravity (``dynamics.rigid_body.PlatformDynamics``: the ``[body]``,
  the legs' moving mass), the legs' geometry and J = dl/dq (``kinematics.stewart``);
- six single-rod valve-cylinder legs with chamber pressures p1, p2 (eqs. 15-18, V1, V2 following
  the piston), leakage, viscous and smooth Coulomb friction, end cushions
  (``dynamics.chamber_legs``), the valve's flows (``hydraulic.valve``);
- the servo valves' second-order dynamics y'' = w_v^2 (sat(u) - y) - 2 z_v w_v y' with the
  command saturated at +-u_max and the spool's opening at its stroke;
- the docking device: guide pins in chamfered holes, faces, latch (``sim.docking_device``,
  ``impedance.contact``); the port on its compliant mount whose base a ``PortMotion`` moves
  (``sim.port``);
- the force plate's reading: the contact wrench plus the inertial force and weight of the part in
  front of it (``[body]`` front_*), as the paper's Fig. 19c measures.

Integration (``sim.world_sx``): the plant's right-hand side is written once as CasADi expressions
from those laws and compiled to C (cached); each controller tick (1 / rates.servo_hz) holds the
six valve commands, integrates the valves' linear dynamics exactly (matrix exponential: the 200 Hz
valve sets no step limit) and the rest -- platform, port, pressures, contacts, energy accounts --
by ``settings.substeps`` classical RK4 steps, every stage with the spools' exact position, the
port mount's base on the Hermite curve through its pose and rate at the tick's ends, and every
configuration-dependent term (M(q), J(q), C q', G, the contact geometry) evaluated afresh. The
latch engages (and :meth:`DockingWorld.release_latch` opens it) between ticks.

Simplifications: the port's rotations on its mount are independent small-angle axes; the pins'
contact is evaluated at points of their axes (root, tip, bore mouth) with the pin's radius added,
so a pin tilted in its bore bears at its tip and at the mouth; the latch holds the relative pose
it engaged at (it does not draw the connector in); the legs' own weight and swing are left out as
in ``dynamics.rigid_body``; sensors are not here (``simulate-docking`` samples
:meth:`DockingWorld.truth`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ..laws.hydraulic.chamber_legs import ChamberLegs
from ..laws.platform.rigid_body import PlatformDynamics
from ..gainfile.file import GainFile
from ..plant.file import Plant
from . import world_sx as wsx
from .docking_device import DockingDevice
from .port import PortMotion, PortMount

Array = npt.NDArray[np.float64]


@dataclass(frozen=True, kw_only=True)
class WorldSettings:
    """How the world integrates and where it starts.

    Attributes
    ----------
    substeps
        RK4 steps per controller tick (4 at 500 Hz: 0.5 ms).
    start_pose
        The platform's pose at rest at t = 0 (x, y, z [m], roll, pitch, yaw [rad]); None: home.
    port_deflection
        The port's initial offset from its mount's base (6); None: at the base.
    """

    substeps: int = 4
    start_pose: tuple[float, ...] | None = None
    port_deflection: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.substeps, int) and 1 <= self.substeps <= 1000):
            raise ValueError(f"substeps must be an integer in [1, 1000], got {self.substeps!r}")


class EnergyAccount(NamedTuple):
    """The plant's energy since t = 0 [J]: what came in, what is stored now, what was lost.

    ``residual_j`` = hydraulic_in + port_work - compressibility - dissipated - (kinetic +
    potential - initial): zero for an exact integration of a consistent model."""

    hydraulic_in_j: float        # the supply's power p_s q_s - p_r q_r, integrated
    kinetic_j: float             # platform (eq. 14's M) and port, now
    potential_j: float           # gravity, oil compression, cushion, contact, latch and mount springs, now
    dissipated_j: float          # valves' throttling, leakage, friction, cushions, contacts, latch, mount, integrated
    port_work_j: float           # work the rocket's moving mount base did on the port's mount
    compressibility_j: float     # eqs. 17-18's constant-beta term (dynamics.chamber_legs), integrated
    initial_j: float             # kinetic + potential at t = 0
    residual_j: float
    dissipated_by: dict          # the dissipated energy per cause [J]


class WorldTruth(NamedTuple):
    """The world's true state after a tick (SI, base frame {B}; arrays are copies)."""

    t_s: float
    pose: Array                   # platform: x, y, z [m], roll, pitch, yaw [rad]
    twist: Array                  # its rates (m/s, rad/s of roll, pitch, yaw)
    leg_lengths_m: Array
    leg_velocities_m_s: Array
    chamber_pressures_pa: Array   # 6 x 2: p1 (cap side), p2 (rod side)
    load_pressures_pa: Array      # p1 - p2
    spool_v: Array                # the spools' positions in volts of command
    port_pose: Array              # the port frame {O} (its face's centre)
    port_twist: Array
    contact_wrench: Array         # on the connector from the port: N, and N m about the connector face's centre
    plate_wrench: Array           # the force plate on the part in front of it (N; N m about the plate's origin)
    pin_depth_m: float            # the shallower pin tip's depth past the port's face (<= 0 outside)
    latched: bool
    energy: EnergyAccount
    port_base_pose: Array         # the mount's base (PortMotion) now
    face_gap_m: float             # connector face to port face (0 at full insertion)
    leg_forces_n: Array           # each leg's force on the platform along its axis
    front_specific_force: Array   # a - g at the front part's centre of gravity, {B} [m/s^2] (its accelerometer)


def _slices() -> dict[str, slice]:
    out, start = {}, 0
    for key, n in wsx.OUT_FIELDS:
        out[key] = slice(start, start + n)
        start += n
    return out


_OUT_SLICES = _slices()


@functools.lru_cache(maxsize=8)
def _plant_functions(plant: Plant, dt_s: float, substeps: int) -> wsx.PlantFunctions:
    """The compiled plant of one rig, tick and sub-stepping (built once per process)."""
    dyn = PlatformDynamics.from_plant(plant)
    return wsx.build_functions(plant, dt_s=dt_s, substeps=substeps, dyn=dyn,
                               legs=ChamberLegs(plant, dyn.stewart.length_min_m), device=DockingDevice(plant),
                               mount=PortMount(plant))


class DockingWorld:
    """The docking plant (see the module notes).

    Parameters
    ----------
    plant
        The rig (with ``[body]`` and ``[docking]``).
    gains
        The gain file the runtime runs: its ``[rates]`` set the tick.
    port
        The port mount's base motion, t -> (pose6, twist6).
    seed
        Kept for the interface (the plant itself is deterministic; the sensors draw noise).
    settings
        Integration and start (``WorldSettings``).
    """

    def __init__(self, plant: Plant, gains: GainFile, *, port: PortMotion, seed: int = 0,
                 settings: WorldSettings | None = None) -> None:
        self.plant, self.gains, self.port_motion, self.seed = plant, gains, port, seed
        self.settings = settings or WorldSettings()
        rates = gains.rates or plant.rates
        self.dt_s = 1.0 / rates.servo_hz
        self.dyn = PlatformDynamics.from_plant(plant)
        self.stewart = self.dyn.stewart
        self.legs = ChamberLegs(plant, self.stewart.length_min_m)
        self.device = DockingDevice(plant)
        self.u_max = plant.valve.input_max_v
        self.functions = _plant_functions(plant, self.dt_s, self.settings.substeps)
        self._step = wsx.Caller(self.functions.step, wsx.STEP_IN, wsx.STEP_OUT)
        self._out = wsx.Caller(self.functions.outputs, wsx.OUT_IN, wsx.OUT_N)
        pose = np.asarray(self.settings.start_pose if self.settings.start_pose is not None else self.stewart.home,
                          dtype=float)
        p1, p2, spool = self.legs.hold_pressures(self.dyn.static_leg_forces(pose))
        self._hold = spool
        base, base_rate = self._port(0.0)
        x = np.zeros(wsx.N_STATE)
        x[0:6], x[12:18], x[18:24] = pose, p1, p2
        x[24:30] = base + (np.asarray(self.settings.port_deflection, dtype=float)
                           if self.settings.port_deflection is not None else 0.0)
        x[30:36] = base_rate
        self.x = x
        self.spool = spool.copy()
        self.spool_rate = np.zeros(6)
        self.t_s = 0.0
        self.k = 0
        self._base = (base, base_rate)
        self.latch = np.zeros(7)
        self.latch_armed = True
        self._truth: WorldTruth | None = None
        self._evaluate()
        self._initial_j = float(self._o[0] + self._o[1])

    def _port(self, t: float) -> tuple[Array, Array]:
        pose, rate = self.port_motion(t)
        pose, rate = np.asarray(pose, dtype=float), np.asarray(rate, dtype=float)
        if pose.shape != (6,) or rate.shape != (6,) or not math.isfinite(float(pose @ pose + rate @ rate)):
            raise ValueError(f"the port motion must give six finite numbers each for pose and rate at t = {t:g} s")
        return pose, rate

    def _evaluate(self) -> None:
        """Evaluate the outputs at the current state (once per tick)."""
        z = self._out.inp
        z[0:45], z[45:51], z[51:57], z[57:63], z[63:70] = self.x, self.spool, self._base[0], self._base[1], self.latch
        self._o = self._out().copy()

    def _field(self, name: str) -> Array:
        return self._o[_OUT_SLICES[name]]

    # -- the interface ------------------------------------------------------------------------------
    def hold_command(self) -> Array:
        """The valve commands [V] that hold the start pose at rest (feeding the leakage)."""
        return self._hold.copy()

    def step(self, valve_v) -> None:
        """Advance one controller tick holding the six valve commands [V] (saturated at +-u_max).

        Raises
        ------
        ValueError
            ``valve_v`` is not six finite numbers.
        FloatingPointError
            The state became non-finite (the caller reports it as a failed run).
        """
        u = np.asarray(valve_v, dtype=float)
        if u.shape != (6,) or not math.isfinite(float(u @ u)):
            raise ValueError(f"valve_v must be six finite numbers, got {valve_v!r}")
        t1 = (self.k + 1) * self.dt_s
        base1, rate1 = self._port(t1)
        z = self._step.inp
        z[0:45], z[45:51], z[51:57] = self.x, self.spool, self.spool_rate
        z[63:69], z[69:75], z[75:81], z[81:87], z[87:94] = self._base[0], self._base[1], base1, rate1, self.latch
        z[57:63] = np.clip(u, -self.u_max, self.u_max)
        out = self._step()
        if not math.isfinite(float(out.sum())):
            raise FloatingPointError(f"the docking plant's state became non-finite at t = {t1:.6g} s")
        new = out.copy()
        self.x, self.spool, self.spool_rate = new[0:45], new[45:51], new[51:57]
        self.k += 1
        self.t_s = t1
        self._base = (base1, rate1)
        self._truth = None
        self._evaluate()
        self._update_latch()

    def _update_latch(self) -> None:
        depth, gap = float(self._field("pin_depth")[0]), float(self._field("face_gap")[0])
        if self.latch[0] == 0.0 and self.latch_armed and self.device.can_latch(depth, gap):
            self.latch[0] = 1.0
            self.latch[1:] = self._field("latch_coords")          # its springs engage at rest: no jump
            self._evaluate()
        if not self.latch_armed and gap > 2.0 * self.device.latch_tolerance:
            self.latch_armed = True

    def release_latch(self) -> None:
        """Open the latch (undocking); it re-arms once the connector's face is back off the port's
        by twice the latch's tolerance. What its springs held is counted as dissipated."""
        if self.latch[0] != 0.0:
            before = float(self._o[1])
            self.latch[:] = 0.0
            self._evaluate()
            self.x[36 + wsx.ACCOUNTS.index("contact")] += before - float(self._o[1])
            self._evaluate()
        self.latch_armed = False
        self._truth = None

    @property
    def latched(self) -> bool:
        return bool(self.latch[0] != 0.0)

    def truth(self) -> WorldTruth:
        """The true state now (computed once per tick)."""
        if self._truth is None:
            self._truth = self._make_truth()
        return self._truth

    def _make_truth(self) -> WorldTruth:
        x, o = self.x.copy(), self._o.copy()
        acc = x[36:45].tolist()
        by = dict(zip(wsx.ACCOUNTS[3:], acc[3:]))
        diss = sum(acc[3:])
        kin, pot = float(o[0]), float(o[1])
        resid = acc[0] + acc[1] - acc[2] - diss - (kin + pot - self._initial_j)
        energy = EnergyAccount(acc[0], kin, pot, diss, acc[1], acc[2], self._initial_j, resid, by)
        p = x[12:24].reshape(2, 6)
        f = _OUT_SLICES
        return WorldTruth(
            t_s=self.t_s, pose=x[0:6], twist=x[6:12], leg_lengths_m=o[f["lengths"]], leg_velocities_m_s=o[f["rates"]],
            chamber_pressures_pa=p.T, load_pressures_pa=p[0] - p[1], spool_v=self.spool.copy(), port_pose=x[24:30],
            port_twist=x[30:36], contact_wrench=o[f["wrench"]], plate_wrench=o[f["plate"]],
            pin_depth_m=float(o[f["pin_depth"]][0]), latched=self.latched, energy=energy,
            port_base_pose=self._base[0].copy(), face_gap_m=float(o[f["face_gap"]][0]), leg_forces_n=o[f["forces"]],
            front_specific_force=o[f["accel"]])
