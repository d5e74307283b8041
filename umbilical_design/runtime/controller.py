"""The runtime controller (paper §4.6, Fig. 17): a 500 Hz position loop per actuator, a
100 Hz force loop and 25 Hz vision, run from one gain file.

``Controller.from_gain_file(path)`` validates the file once (through ``gainfile``: it must be
complete) and precomputes everything; ``tick(measurement)`` then returns the same
:class:`Command` object every call, filled in place. ``tick`` never raises: bad or stale data,
or anything unforeseen, takes it to the safe stop, which holds the reference along a
rate-limited path (it never commands a step).

Per tick:
1. screen the measurement (finite, fresh, legs inside the stroke margin, force under the limit,
   port not moving too fast relative to the connector);
2. forward kinematics from the leg lengths, warm-started from the last pose (optional);
3. the phase machine (§5.3);
4. the Cartesian reference: rate-limited tracking (preparation, returning, safe stop); in the
   approach, y and z track the port and x follows a quintic (eq. 87) re-planned when the port
   moves, only while the y, z errors are within the §5.3 thresholds; in docking and following,
   position-based impedance per axis (eq. 45, exact ZOH at the force rate) with the adaptive
   estimator (eqs. 78-82) along the insertion axis x;
5. inverse kinematics to six leg references;
6. per leg, the three-state law u = k_df (l_ref - l) - k_vf l' - k_af l'' (eq. 36) with l, l',
   l'' from a current-estimator observer on the gain file's servo model (eqs. 29-32, exact
   ZOH, poles at z = 0.3): differentiating a 500 Hz LVDT twice would not do -- with an
   alpha-beta-gamma filter the loop at omega_nc = omega_h limit-cycles -- while the observer
   keeps the sampled loop's spectral radius at that of exact state feedback (0.73); then the
   flow compensation h(p_L) (eqs. 22-23, guarded) where chamber pressures are fitted; the
   command saturated to the valve's range.

The laws are the package's own, called unchanged: ``hydraulic.three_state.three_state_command``,
``hydraulic.valve.FlowCompensation``, ``impedance.adaptive.AdaptiveEstimator``,
``kinematics.stewart``, ``trajectory.Quintic``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import lti
from ..errors import GainFileError
from ..gainfile import GainFile, load_gainfile
from ..hydraulic.three_state import three_state_command
from ..hydraulic.valve import FlowCompensation
from ..hydraulic.servo import servo_state_matrices
from ..impedance.adaptive import AdaptiveEstimator, AdaptiveParams, target_impedance_zoh
from ..kinematics.stewart import Stewart
from ..trajectory import Quintic
from .phases import Phase, PhaseMachine

ROT_SPEED_MAX = 0.2      # rad/s: rate limit of the orientation reference
ROT_ACCEL_MAX = 1.0      # rad/s^2
OBSERVER_POLE = 0.3      # z-plane pole (x3) of the leg-state observer: its error shrinks 3.3x a tick
FORCE_STALE_PERIODS = 3  # force older than this many force periods is stale


class Measurement:
    """What the machine measures, with timestamps [s]. Allocate once and refill every tick.

    leg_lengths_m: the six LVDT lengths; load_pressures_pa: p_L = p1 - p2 per leg (NaN where no
    pressure sensor is fitted); force_n: the contact force and moment the connector exerts on
    the port, in {B} (Fx, Fy, Fz, Mx, My, Mz); port_offset_m: the port minus the end-effector in
    {B} (eq. 10, from ``vision.pose``); latched: the docking device reports a latch; request:
    '', 'dock', 'undock', 'stop' or 'reset'.
    """

    __slots__ = ("t_s", "leg_lengths_m", "load_pressures_pa", "force_n", "force_t_s", "port_offset_m",
                 "vision_t_s", "latched", "request")

    def __init__(self) -> None:
        self.t_s = 0.0
        self.leg_lengths_m = np.zeros(6)
        self.load_pressures_pa = np.full(6, np.nan)
        self.force_n = np.zeros(6)
        self.force_t_s = 0.0
        self.port_offset_m = np.zeros(3)
        self.vision_t_s = -math.inf
        self.latched = False
        self.request = ""


class Command:
    """What the controller commands; the same object is refilled every tick."""

    __slots__ = ("valve_v", "phase", "leg_reference_m", "pose_reference", "pose_estimate", "fault",
                 "fk_iterations", "force_error_n", "k_e_estimate_n_per_m", "x_e_estimate_m")

    def __init__(self) -> None:
        self.valve_v = np.zeros(6)
        self.phase = Phase.PREPARATION
        self.leg_reference_m = np.zeros(6)
        self.pose_reference = np.zeros(6)
        self.pose_estimate = np.zeros(6)
        self.fault = ""
        self.fk_iterations = 0
        self.force_error_n = 0.0
        self.k_e_estimate_n_per_m = 0.0
        self.x_e_estimate_m = 0.0


def observer_gain(phi: np.ndarray, pole: float) -> np.ndarray:
    """Gain L of the current-estimator observer x^ = x- + L (l - C x-), x- = Phi x^ + Gamma u,
    placing eig((I - L C) Phi) at ``pole`` (three times), by Ackermann's formula on the dual
    pair (Phi^T, (C Phi)^T). C = [1, 0, 0]: the LVDT measures the length."""
    n = 3
    a = phi.T
    b = phi[0:1, :].T                      # (C Phi)^T
    ctrb = np.hstack([np.linalg.matrix_power(a, i) @ b for i in range(n)])
    coeff = np.poly([pole] * n)
    phi_a = sum(c * np.linalg.matrix_power(a, n - i) for i, c in enumerate(coeff))
    k = np.linalg.solve(ctrb, phi_a)[-1]   # last row of ctrb^-1 phi(A)
    return k


class Controller:
    """Runs one gain file. Build with :meth:`from_gain_file`."""

    def __init__(self, gains: GainFile, *, use_forward_kinematics: bool = True) -> None:
        missing = gains.missing_sections
        if missing:
            raise GainFileError("(file)", ", ".join(missing), "the runtime needs a complete gain file; "
                                "missing section(s)", path=None)
        plant, h, imp, ad, lim, rates = gains.plant, gains.hydraulic, gains.impedance, gains.adaptive, gains.limits, gains.rates
        self.gains = gains
        self.use_fk = use_forward_kinematics
        self.stewart = Stewart.from_plant(plant)
        self.limits, self.rates = lim, rates
        self.k = (h.k_df, h.k_vf, h.k_af)
        self.u_max = h.input_max_v
        self.comp = FlowCompensation.from_plant(plant) if h.compensated else None
        self.dt = 1.0 / rates.servo_hz
        self.dt_force = 1.0 / rates.force_hz
        # leg-state observer on the servo model of the gain file (eqs. 29-32), exact ZOH of u
        a_srv, b_srv = servo_state_matrices(h.omega_h_rad_s, h.zeta_h, h.k_sh)
        self.o_phi, o_gam = lti.zoh(a_srv, b_srv, self.dt)
        self.o_gam = o_gam[:, 0]
        self.o_l = observer_gain(self.o_phi, OBSERVER_POLE)
        # impedance filters per axis at the force rate (exact ZOH of eq. 45)
        self.f_phi = np.empty((6, 2, 2))
        self.f_gam = np.empty((6, 2))
        for i in range(6):
            self.f_phi[i], self.f_gam[i] = target_impedance_zoh(imp.mass[i], imp.damping[i], imp.stiffness[i],
                                                                self.dt_force)
        self.k_d = np.array(imp.stiffness)
        self.f_r = np.array(imp.desired_force)
        self.no_force = np.zeros(6)
        self.estimator = AdaptiveEstimator(
            AdaptiveParams(gamma1=ad.gamma1, gamma2=ad.gamma2, stiffness_min=ad.stiffness_min,
                           stiffness_max=ad.stiffness_max, contact_gate_n=ad.contact_gate_n,
                           freeze_out_of_contact=ad.freeze_out_of_contact),
            k_e_initial=ad.k_e_initial, x_e_initial=0.0, f_r=ad.desired_force_n)
        self.k_e_initial = ad.k_e_initial
        self.machine = PhaseMachine(tracking_error_far_m=lim.tracking_error_far_m,
                                    tracking_error_near_m=lim.tracking_error_near_m,
                                    near_distance_m=lim.near_distance_m, contact_gate_n=ad.contact_gate_n)
        self.v_lim = np.array([lim.approach_speed_max_m_s] * 3 + [ROT_SPEED_MAX] * 3)
        self.a_lim = np.array([lim.approach_accel_max_m_s2] * 3 + [ROT_ACCEL_MAX] * 3)
        self.cmd = Command()
        self._fk_buf = np.zeros(6)
        self.reset_state()

    @classmethod
    def from_gain_file(cls, path: str | Path, **kwargs) -> "Controller":
        """Load, validate (strictly, complete) and precompute. Raises GainFileError on a bad file."""
        return cls(load_gainfile(path), **kwargs)

    def reset_state(self) -> None:
        home = self.stewart.home
        self.pose = home.copy()          # estimate
        self.ref = home.copy()           # Cartesian reference
        self.vel = np.zeros(6)
        self.target = home.copy()
        self.xc = home.copy()            # impedance filter states (absolute)
        self.vc = np.zeros(6)
        self.x_hat = np.zeros((3, 6))     # observer states per leg: l, l', l''
        self.x_hat[0] = self.stewart.inverse(home)
        self.u_prev = np.zeros(6)
        self.l_ref = self.x_hat[0].copy()
        self.t_prev = math.nan
        self.force_t_prev = -math.inf
        self.vision_prev = (math.nan, np.zeros(3))
        self.port_speed = 0.0
        self.origin = 0.0
        self.quintic: Quintic | None = None
        self.quintic_target = math.nan
        self.quintic_vision_t = math.nan
        self.quintic_holding = False
        self.latch_x = 0.0
        self.phase_prev = Phase.PREPARATION

    # -- the tick -------------------------------------------------------------------------
    def tick(self, m: Measurement) -> Command:
        """One 500 Hz step. Never raises; returns the (reused) Command."""
        cmd = self.cmd
        try:
            fault = self._screen(m)
            self._estimate_pose(m, fault)
            phase = self._phases(m, fault)
            self._reference(m, phase)
            self._servo(m)
            cmd.phase = phase
            cmd.fault = self.machine.fault if phase == Phase.SAFE_STOP else ""
        except Exception as exc:  # noqa: BLE001 - the tick must never raise
            self._fail_safe(m, f"internal error: {type(exc).__name__}: {exc}")
        return cmd

    def _fail_safe(self, m: Measurement, reason: str) -> None:
        cmd = self.cmd
        try:
            t = float(m.t_s) if math.isfinite(float(m.t_s)) else 0.0
        except Exception:  # noqa: BLE001
            t = 0.0
        self.machine.fault = reason
        self.machine.go(t, Phase.SAFE_STOP, reason)
        # hold the legs: the reference stays where it was, the valves close
        cmd.valve_v[:] = 0.0
        cmd.phase = Phase.SAFE_STOP
        cmd.fault = reason

    def _screen(self, m: Measurement) -> str:
        t = float(m.t_s)
        if not math.isfinite(t):
            return "non-finite time stamp"
        l = m.leg_lengths_m
        if l.shape != (6,) or not np.all(np.isfinite(l)):
            return "non-finite or malformed leg lengths"
        if not self.stewart.within_stroke(l, self.limits.stroke_margin_m):
            i = int(np.argmax(np.maximum(self.stewart.length_min_m + self.limits.stroke_margin_m - l,
                                         l - self.stewart.length_max_m + self.limits.stroke_margin_m)))
            return f"leg {i + 1} at its stroke limit: {l[i]:.4f} m"
        f = m.force_n
        if f.shape != (6,) or not np.all(np.isfinite(f)) or not math.isfinite(float(m.force_t_s)):
            return "non-finite or malformed force"
        if t - float(m.force_t_s) > FORCE_STALE_PERIODS * self.dt_force:
            return f"stale force: {t - float(m.force_t_s):.3g} s old"
        fn = math.hypot(float(f[0]), float(f[1]), float(f[2]))
        if fn > self.limits.contact_force_limit_n:
            return f"contact force {fn:.4g} N over the limit {self.limits.contact_force_limit_n:g} N"
        if not np.all(np.isfinite(m.port_offset_m)) or not (math.isfinite(float(m.vision_t_s)) or m.vision_t_s == -math.inf):
            return "non-finite vision data"
        phase = self.machine.phase
        if phase in (Phase.APPROACH, Phase.DOCKING):
            if t - float(m.vision_t_s) > self.limits.vision_timeout_s:
                return f"vision lost for {t - float(m.vision_t_s):.3g} s (limit {self.limits.vision_timeout_s:g} s)"
            if self.port_speed > self.limits.relative_speed_max_m_s:
                return f"port moving at {self.port_speed:.3g} m/s (limit {self.limits.relative_speed_max_m_s:g} m/s)"
        p = np.asarray(m.load_pressures_pa)
        if p.shape != (6,):
            return "malformed load pressures"
        if m.request not in ("", "dock", "undock", "stop", "reset"):
            return f"unknown request {m.request!r}"
        return ""

    def _estimate_pose(self, m: Measurement, fault: str) -> None:
        cmd = self.cmd
        if fault:
            return
        if self.use_fk:
            r = self.stewart.forward(m.leg_lengths_m, self.pose, tol_m=1e-9, max_iter=6)
            cmd.fk_iterations = r.iterations
            if r.converged:
                self.pose[:] = r.pose
        else:
            self.pose[:] = self.ref
            cmd.fk_iterations = 0
        cmd.pose_estimate[:] = self.pose
        # the port's own speed in {B} (connector pose + offset) from successive vision samples
        tv = float(m.vision_t_s)
        t_prev, port_prev = self.vision_prev
        if math.isfinite(tv) and tv != t_prev:
            port = self.pose[:3] + m.port_offset_m
            if math.isfinite(t_prev) and tv > t_prev:
                d = port - port_prev
                self.port_speed = math.sqrt(float(d @ d)) / (tv - t_prev)
            self.vision_prev = (tv, port)

    def _phases(self, m: Measurement, fault: str) -> Phase:
        t = float(m.t_s) if math.isfinite(float(m.t_s)) else 0.0
        vision_ok = math.isfinite(float(m.vision_t_s)) and t - float(m.vision_t_s) <= self.limits.vision_timeout_s
        at_home = bool(np.all(np.abs(self.ref - self.stewart.home) < 1e-3) and np.all(np.abs(self.vel) < 1e-3))
        fx = float(m.force_n[0]) if not fault else 0.0
        phase = self.machine.step(t, fault=fault, request=m.request, vision_ok=vision_ok,
                                  contact_force_n=fx, latched=bool(m.latched), at_home=at_home)
        if phase != self.phase_prev:
            self._enter(phase, m)
            self.phase_prev = phase
        return phase

    def _enter(self, phase: Phase, m: Measurement) -> None:
        if phase == Phase.DOCKING:
            # the force loop engages: the estimator's origin is here, the port at the contact
            self.origin = float(self.pose[0])
            self.estimator.reset(self.k_e_initial, 0.0)
            self.xc[:] = self.ref
            self.vc[:] = self.vel
            self.force_t_prev = -math.inf
        elif phase == Phase.FOLLOWING:
            self.latch_x = float(self.xc[0])
        elif phase in (Phase.SAFE_STOP, Phase.RETURNING, Phase.PREPARATION, Phase.APPROACH):
            self.quintic = None

    def _track(self, target) -> None:
        """Rate-limited second-order tracking of ``target`` (speed and acceleration limited: no steps)."""
        dt = self.dt
        err = target - self.ref
        # the speed that still allows stopping at the target within the acceleration limit
        v_stop = np.sqrt(2.0 * self.a_lim * np.abs(err)) * np.sign(err)
        v_des = np.clip(v_stop, -self.v_lim, self.v_lim)
        dv = np.clip(v_des - self.vel, -self.a_lim * dt, self.a_lim * dt)
        self.vel += dv
        self.ref += self.vel * dt

    def _reference(self, m: Measurement, phase: Phase) -> None:
        cmd = self.cmd
        t = float(m.t_s)
        if phase in (Phase.PREPARATION, Phase.RETURNING):
            self._track(self.stewart.home)
        elif phase == Phase.SAFE_STOP:
            self._track(self.ref)   # decelerate to rest where the reference is
        elif phase == Phase.APPROACH:
            port = self.pose[:3] + m.port_offset_m
            target = self.ref.copy()
            target[1:3] = port[1:3]
            target[3:] = self.stewart.home[3:]
            lateral = math.hypot(float(m.port_offset_m[1]), float(m.port_offset_m[2]))
            distance = float(m.port_offset_m[0])
            new_vision = float(m.vision_t_s) != self.quintic_vision_t
            if self.machine.forward_allowed(lateral, distance):
                x_goal = float(port[0]) + 0.002   # 2 mm into the port: contact is reached
                # re-planned on a new vision sample when the goal has moved by more than 2 mm
                if self.quintic is None or (new_vision and abs(x_goal - self.quintic_target) > 2e-3):
                    self.quintic_vision_t = float(m.vision_t_s)
                    if self.quintic is None:
                        self.quintic = Quintic.between(t, 1.0, float(self.ref[0]), float(self.ref[0]), float(self.vel[0]))
                    self.quintic = self.quintic.replan(t, x_goal, v_max_m_s=self.limits.approach_speed_max_m_s,
                                                       a_max_m_s2=self.limits.approach_accel_max_m_s2)
                    self.quintic_target = x_goal
                    self.quintic_holding = False
            elif self.quintic is not None and not self.quintic_holding:
                # errors too large: stop the forward motion smoothly, once, at the stopping point
                # the acceleration limit allows (no reversal)
                v0 = float(self.vel[0])
                stop = float(self.ref[0]) + math.copysign(v0 * v0 / (2.0 * self.limits.approach_accel_max_m_s2), v0)
                self.quintic = self.quintic.replan(t, stop, v_max_m_s=self.limits.approach_speed_max_m_s,
                                                   a_max_m_s2=self.limits.approach_accel_max_m_s2)
                self.quintic_target = stop
                self.quintic_holding = True
            x_ref = self.ref[0]
            vx = self.vel[0]
            self._track(target)
            if self.quintic is not None:
                x_ref, vx, _ = self.quintic.state(t + self.dt)
            self.ref[0], self.vel[0] = x_ref, vx
        else:   # DOCKING, FOLLOWING: position-based impedance at the force rate
            if float(m.force_t_s) != self.force_t_prev:
                self.force_t_prev = float(m.force_t_s)
                f = m.force_n
                x_d = self._impedance_set_points(m, phase)
                w = self.k_d * x_d + self._f_r(phase) - f
                x_new = self.f_phi[:, 0, 0] * self.xc + self.f_phi[:, 0, 1] * self.vc + self.f_gam[:, 0] * w
                v_new = self.f_phi[:, 1, 0] * self.xc + self.f_phi[:, 1, 1] * self.vc + self.f_gam[:, 1] * w
                self.xc[:], self.vc[:] = x_new, v_new
                cmd.force_error_n = float(self.f_r[0] - f[0])
            # the servo reference moves linearly between force samples (no steps at 500 Hz)
            self.vel[:] = self.vc
            self.ref += (self.xc - self.ref) * min(1.0, self.dt / self.dt_force)
        cmd.pose_reference[:] = self.ref
        cmd.k_e_estimate_n_per_m = self.estimator.stiffness_estimate
        cmd.x_e_estimate_m = self.origin + self.estimator.position_estimate

    def _f_r(self, phase: Phase):
        """Desired force: f_r while docking; zero once latched (follow with no force)."""
        return self.f_r if phase == Phase.DOCKING else self.no_force

    def _impedance_set_points(self, m: Measurement, phase: Phase):
        x_d = np.empty(6)
        port = self.pose[:3] + m.port_offset_m
        x_d[1:3] = port[1:3]                    # follow the port laterally, compliantly
        x_d[3:] = self.stewart.home[3:]
        if phase == Phase.DOCKING:
            x_rel = float(self.pose[0]) - self.origin
            x_d[0] = self.origin + self.estimator.update(x_rel, float(m.force_n[0]), self.dt_force)
        else:
            x_d[0] = self.latch_x
        return x_d

    def _servo(self, m: Measurement) -> None:
        cmd = self.cmd
        l = np.asarray(m.leg_lengths_m, dtype=float)
        # observer: predict with the last (linear-equivalent) command, correct with the LVDT
        # (a leg whose reading is not finite or not physically possible -- 50 mm beyond either
        # stroke end -- runs on the prediction alone)
        pred = self.o_phi @ self.x_hat + np.outer(self.o_gam, self.u_prev)
        if l.shape == (6,):
            with np.errstate(invalid="ignore"):
                ok = (l > self.stewart.length_min_m - 0.05) & (l < self.stewart.length_max_m + 0.05)
            innov = np.where(ok, l - np.where(ok, pred[0], 0.0), 0.0)
        else:
            innov = np.zeros(6)
        self.x_hat = pred + np.outer(self.o_l, innov)
        self.stewart.inverse(self.ref, self.l_ref)
        cmd.leg_reference_m[:] = self.l_ref
        kdf, kvf, kaf = self.k
        p = np.asarray(m.load_pressures_pa)
        xh = self.x_hat
        # the three-state law on all six legs at once (the same function, on arrays)
        u = three_state_command(kdf, kvf, kaf, self.l_ref, xh[0], xh[1], xh[2])
        np.clip(u, -self.u_max, self.u_max, out=self.u_prev)   # what the linearised valve delivers
        cmd.valve_v[:] = self.u_prev
        if self.comp is not None and p.shape == (6,):
            for i in range(6):
                pl = float(p[i])
                if math.isfinite(pl):
                    cmd.valve_v[i] = self.comp.apply(float(self.u_prev[i]), pl)
