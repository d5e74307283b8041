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

Integration: each controller tick (1 / rates.servo_hz) holds the six valve commands; the valves'
linear dynamics are integrated exactly over it (the matrix exponential of the held input, so the
200 Hz valve sets no step limit), and the rest -- platform, port, pressures, contact, energy
accounts -- by ``settings.substeps`` classical RK4 steps per tick, every stage with the spool's
exact position at its time and every configuration-dependent matrix (M(q), J(q), C q', G)
evaluated afresh. The latch engages (and is released by :meth:`DockingWorld.release_latch`)
between ticks.

Speed (v1): the right-hand side is numpy, about 30 ms per tick -- far too slow for a 70 s run;
the CasADi-compiled step replaces it behind this same interface.

Simplifications (v1): the port's rotations on its mount are independent small-angle axes; the
pins' contact is evaluated at points of their axes (root, tip, bore mouth) with the pin's
radius added, so a pin tilted in its bore bears at its tip and at the mouth; the latch holds the
relative pose it engaged at (it does not draw the connector in); the legs' own weight and swing
are left out as in ``dynamics.rigid_body``; sensors are not here (``simulate-docking`` samples
:meth:`DockingWorld.truth`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ..dynamics.chamber_legs import ChamberLegs
from ..dynamics.params import inertia_matrix
from ..dynamics.rigid_body import PlatformDynamics, euler_rate_matrix_dot
from ..gainfile import GainFile
from ..plant import Plant
from .docking_device import DockingDevice, DeviceForces
from .port import PortMotion, PortMount

Array = npt.NDArray[np.float64]

# state layout
_Q, _QD, _P1, _P2, _PP, _PD, _ACC = slice(0, 6), slice(6, 12), slice(12, 18), slice(18, 24), slice(24, 30), \
    slice(30, 36), slice(36, 45)
_ACCOUNTS = ("hydraulic_in", "port_work", "compressibility", "valve", "leakage", "friction", "cushion",
             "contact", "mount")
_N = 45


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
        self.mount = PortMount(plant)
        self.u_max = plant.valve.input_max_v
        self._valve_zoh(plant)
        pose = np.asarray(self.settings.start_pose if self.settings.start_pose is not None else self.stewart.home,
                          dtype=float)
        f0 = self.dyn.static_leg_forces(pose)
        p1, p2, spool = self.legs.hold_pressures(f0)
        self._hold = spool
        base, base_rate = port(0.0)
        x = np.zeros(_N)
        x[_Q], x[_P1], x[_P2] = pose, p1, p2
        x[_PP] = np.asarray(base, dtype=float) + (np.asarray(self.settings.port_deflection, dtype=float)
                                                   if self.settings.port_deflection is not None else 0.0)
        x[_PD] = np.asarray(base_rate, dtype=float)
        self.x = x
        self.spool = spool.copy()
        self.spool_rate = np.zeros(6)
        self.t_s = 0.0
        self.k = 0
        self.latch_rest: Array | None = None
        self.latch_armed = True
        self._truth: WorldTruth | None = None
        self._initial = self._stored(x, float(self.t_s))

    # -- the valve: exact over a (sub)step ------------------------------------------------------
    def _valve_zoh(self, plant: Plant) -> None:
        from scipy.linalg import expm

        w, z = 2.0 * math.pi * plant.valve.natural_frequency_hz, plant.valve.damping_ratio
        a = np.array([[0.0, 1.0], [-w * w, -2.0 * z * w]])
        bvec = np.array([0.0, w * w])
        h = self.dt_s / self.settings.substeps
        self._zoh = {}
        for frac in (0.5, 1.0):
            m = np.zeros((3, 3))
            m[:2, :2], m[:2, 2] = a * frac * h, bvec * frac * h
            e = expm(m)
            self._zoh[frac] = (e[:2, :2], e[:2, 2])

    def _spool_at(self, y: Array, yd: Array, u: Array, frac: float) -> tuple[Array, Array]:
        phi, gam = self._zoh[frac]
        return phi[0, 0] * y + phi[0, 1] * yd + gam[0] * u, phi[1, 0] * y + phi[1, 1] * yd + gam[1] * u

    # -- the right-hand side ---------------------------------------------------------------------
    def _rhs(self, t: float, x: Array, spool: Array, *, full: bool = False):
        q, qd = x[_Q], x[_QD]
        d = self.dyn
        s = d.state(q, qd)
        j = s.jacobian
        lengths = self.stewart.inverse(q)
        ld = j @ qd
        legs = self.legs.rates(lengths, ld, spool, x[_P1], x[_P2], self.u_max)
        base, base_rate = self.port_motion(t)
        dev = self.device.evaluate(q, qd, s, x[_PP], x[_PD], latch_rest=self.latch_rest)
        q_mount, mount_loss, base_work = self.mount.force(x[_PP], x[_PD], np.asarray(base, dtype=float),
                                                          np.asarray(base_rate, dtype=float))
        rhs = j.T @ legs.force_n - d.bias(q, qd, s) - d.gravity_force(q, s) + dev.platform_q
        out = np.empty(_N)
        out[_Q] = qd
        out[_QD] = np.linalg.solve(d.mass_matrix(q, s), rhs)
        out[_P1], out[_P2] = legs.p1_rate_pa_s, legs.p2_rate_pa_s
        out[_PP] = x[_PD]
        out[_PD] = (dev.port_q + q_mount) / self.mount.mass
        out[_ACC] = (legs.supply_power_w, base_work, legs.compressibility_w, legs.valve_loss_w,
                     legs.leakage_loss_w, legs.friction_loss_w, legs.cushion_loss_w, dev.loss_w, mount_loss)
        if full:
            return out, s, legs, dev, lengths, ld
        return out

    def _stored(self, x: Array, t: float) -> tuple[float, float]:
        """(kinetic, potential) [J] at the state."""
        q, qd = x[_Q], x[_QD]
        kin, grav = self.dyn.energy(q, qd)
        lengths = self.stewart.inverse(q)
        fluid, cushion = self.legs.stored_energy_j(lengths, x[_P1], x[_P2])
        s = self.dyn.state(q, qd)
        dev = self.device.evaluate(q, qd, s, x[_PP], x[_PD], latch_rest=self.latch_rest)
        base, _ = self.port_motion(t)
        port_kin, mount = self.mount.stored_energy_j(x[_PP], x[_PD], np.asarray(base, dtype=float))
        return kin + port_kin, grav + fluid + cushion + dev.stored_j + mount

    # -- the interface ------------------------------------------------------------------------------
    def hold_command(self) -> Array:
        """The valve commands [V] that hold the start pose at rest (feeding the leakage)."""
        return self._hold.copy()

    def step(self, valve_v) -> None:
        """Advance one controller tick holding the six valve commands [V] (saturated at +-u_max).

        Raises
        ------
        FloatingPointError
            The state became non-finite (the caller reports it as a failed run).
        """
        u = np.clip(np.asarray(valve_v, dtype=float), -self.u_max, self.u_max)
        if u.shape != (6,) or not np.all(np.isfinite(u)):
            raise ValueError(f"valve_v must be six finite numbers, got {valve_v!r}")
        n = self.settings.substeps
        h = self.dt_s / n
        x, y, yd, t = self.x, self.spool, self.spool_rate, self.t_s
        for _ in range(n):
            y_half, _ = self._spool_at(y, yd, u, 0.5)
            y_end, yd_end = self._spool_at(y, yd, u, 1.0)
            k1 = self._rhs(t, x, y)
            k2 = self._rhs(t + 0.5 * h, x + 0.5 * h * k1, y_half)
            k3 = self._rhs(t + 0.5 * h, x + 0.5 * h * k2, y_half)
            k4 = self._rhs(t + h, x + h * k3, y_end)
            x = x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
            y, yd, t = y_end, yd_end, t + h
        if not np.all(np.isfinite(x)):
            raise FloatingPointError(f"the docking plant's state became non-finite at t = {t:.6g} s")
        self.k += 1
        self.t_s = self.k * self.dt_s
        self.x, self.spool, self.spool_rate = x, y, yd
        self._truth = None
        self._update_latch()

    def _update_latch(self) -> None:
        x = self.x
        q, qd = x[_Q], x[_QD]
        dev = self.device.evaluate(q, qd, self.dyn.state(q, qd), x[_PP], x[_PD], latch_rest=self.latch_rest)
        if self.latch_rest is None:
            if self.latch_armed and self.device.can_latch(dev):
                self.latch_rest = dev.latch_offset.copy()      # its springs engage at rest: no jump
        elif not self.latch_armed:
            self.latch_rest = None
        if not self.latch_armed and dev.face_gap_m > 2.0 * self.device.latch_tolerance:
            self.latch_armed = True

    def release_latch(self) -> None:
        """Open the latch (undocking); it re-arms once the connector's face is back off the port's
        by twice the latch's tolerance. What its springs held is counted as dissipated."""
        if self.latch_rest is not None:
            before = self._stored(self.x, self.t_s)[1]
            self.latch_rest = None
            self.x[_ACC][_ACCOUNTS.index("contact")] += before - self._stored(self.x, self.t_s)[1]
        self.latch_rest = None
        self.latch_armed = False
        self._truth = None

    @property
    def latched(self) -> bool:
        return self.latch_rest is not None

    def truth(self) -> WorldTruth:
        """The true state now (computed once per tick)."""
        if self._truth is None:
            self._truth = self._make_truth()
        return self._truth

    def _make_truth(self) -> WorldTruth:
        x, t = self.x, self.t_s
        out, s, legs, dev, lengths, ld = self._rhs(t, x, self.spool, full=True)
        kin, pot = self._stored(x, t)
        acc = dict(zip(_ACCOUNTS, x[_ACC]))
        by = {k: float(acc[k]) for k in ("valve", "leakage", "friction", "cushion", "contact", "mount")}
        diss = float(sum(by.values()))
        initial = self._initial[0] + self._initial[1]
        resid = acc["hydraulic_in"] + acc["port_work"] - acc["compressibility"] - diss - (kin + pot - initial)
        energy = EnergyAccount(hydraulic_in_j=float(acc["hydraulic_in"]), kinetic_j=kin, potential_j=pot,
                               dissipated_j=diss, port_work_j=float(acc["port_work"]),
                               compressibility_j=float(acc["compressibility"]), initial_j=initial,
                               residual_j=float(resid), dissipated_by=by)
        base, _ = self.port_motion(t)
        p1, p2 = x[_P1].copy(), x[_P2].copy()
        return WorldTruth(
            t_s=t, pose=x[_Q].copy(), twist=x[_QD].copy(), leg_lengths_m=lengths.copy(),
            leg_velocities_m_s=ld.copy(), chamber_pressures_pa=np.stack([p1, p2], axis=1),
            load_pressures_pa=p1 - p2, spool_v=self.spool.copy(), port_pose=x[_PP].copy(),
            port_twist=x[_PD].copy(), contact_wrench=dev.wrench.copy(),
            plate_wrench=self._plate_wrench(x, out[_QD], s, dev), pin_depth_m=dev.pin_depth_m,
            latched=self.latched, energy=energy, port_base_pose=np.asarray(base, dtype=float).copy(),
            face_gap_m=dev.face_gap_m, leg_forces_n=legs.force_n.copy())

    def _plate_wrench(self, x: Array, qdd: Array, s, dev: DeviceForces) -> Array:
        """What the force plate measures: the wrench it exerts on the part in front of it (docking
        device and connector), in {B}, moment about the plate's origin -- by Newton-Euler on that
        part, F = m_f (a_f - g) - F_contact, M = r x m_f (a_f - g) + I_f alpha + w x I_f w - M_contact.
        Pushing the port it reads the push (+x), plus the part's inertial force and weight (at
        rest, without contact: m_f |g| upwards); a tared plate subtracts its reading at rest."""
        b = self.plant.body
        q, qd = x[_Q], x[_QD]
        r = s.rotation
        c = q[:3]
        w = s.omega
        alpha = s.euler @ qdd[3:] + euler_rate_matrix_dot(q[4], q[5], qd[4], qd[5]) @ qd[3:]
        rho_f = r @ np.asarray(b.front_cog_m, dtype=float)
        plate = c + r @ np.asarray(b.force_plate_m, dtype=float)
        a_f = qdd[:3] + np.cross(alpha, rho_f) + np.cross(w, np.cross(w, rho_f))
        i_f = r @ inertia_matrix(b.front_inertia_kg_m2) @ r.T
        g = np.asarray(b.gravity_m_s2, dtype=float)
        inertial = b.front_mass_kg * (a_f - g)
        face_c = c + r @ self.device.face
        f_c, m_c = dev.wrench[:3], dev.wrench[3:]
        m_c_plate = m_c + np.cross(face_c - plate, f_c)
        force = inertial - f_c
        moment = np.cross(c + rho_f - plate, inertial) + i_f @ alpha + np.cross(w, i_f @ w) - m_c_plate
        return np.concatenate([force, moment])
