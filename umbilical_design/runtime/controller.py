"""The runtime controller (paper §4.6, Fig. 17): a 500 Hz position loop per actuator, a
100 Hz force loop and 25 Hz vision, run from one gain file.

``Controller.from_gain_file(path)`` validates the file once (through ``gainfile``: it must be
complete) and precomputes everything; ``tick(measurement)`` then returns the same
:class:`Command` object every call, filled in place. ``tick`` never raises: bad or stale data,
or anything unforeseen, takes it to the safe stop, which decelerates the reference along a
rate-limited path (it never commands a step) and then holds, or -- with
``[runtime] safe_stop = "retract"`` and the connector not latched -- backs off along -x.

Start: nothing is commanded (valves closed) until a measurement passes the screen; the pose
of its legs (full Newton from home) becomes the reference, at rest, and the observer starts
on the measured lengths -- so power-up away from home is no step. A reset from the safe stop
starts again the same way.

Per tick:
1. screen the measurement (finite, fresh, legs inside the stroke margin, force under the limit,
   port not moving too fast, and while docking not off the connector's axis by more than the
   approach's 10 mm); gate each leg reading against the
   observer's one-tick prediction (a glitch is replaced by the prediction; a persistent one
   is a fault);
2. forward kinematics from the leg lengths, tick by tick from the last pose
   (``kinematics.stewart.ForwardTracker``; optional);
3. the phase machine (§5.3);
4. the Cartesian reference: rate-limited tracking (preparation, returning, safe stop); in the
   approach, y and z track the port and x follows a quintic (eq. 87) re-planned when the port
   moves, only while the y, z errors are within the §5.3 thresholds; in docking and following,
   position-based impedance per axis (eq. 45, exact ZOH at the force rate) with the adaptive
   estimator (eqs. 78-82) along the insertion axis x;
5. inverse kinematics to six leg references;
6. per leg, the three-state law u = k_df (l_ref - l) - k_vf l' - k_af l'' (eq. 36) with l, l',
   l'' from the leg-state observer of ``hydraulic.observer`` (pole from ``[runtime]``; the
   sampled loop's spectral radius, 0.73 on the shipped rig, is what check-gains verifies);
   then the flow compensation h(p_L) (eqs. 22-23, guarded) where chamber pressures are
   fitted; the command saturated to the valve's range.

The laws are the package's own, called unchanged: ``hydraulic.three_state.three_state_command``,
``hydraulic.valve.FlowCompensation``, ``impedance.adaptive.AdaptiveEstimator``,
``kinematics.stewart``, ``trajectory.Quintic``.

Speed: the tick works on plain Python floats and lists. For six legs numpy's per-call overhead
(0.4-3 us a call on the 2-core CI machine) would dominate; arrays appear only where the
measurement comes in (``ndarray.tolist``) and the command goes out (slice assignment).
Tuning constants live in the gain file (``[limits]``, ``[runtime]``); the two below are
sanity definitions, not tuning.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import GainFileError
from ..gainfile import GainFile, load_gainfile
from ..hydraulic.observer import sampled_loop
from ..hydraulic.three_state import three_state_command
from ..hydraulic.valve import FlowCompensation
from ..impedance.adaptive import AdaptiveEstimator, AdaptiveParams, target_impedance_zoh
from ..kinematics.stewart import ForwardTracker, Stewart
from ..trajectory import Quintic
from .phases import Phase, PhaseMachine

REQUESTS = frozenset(("", "dock", "undock", "stop", "reset"))
LVDT_PLAUSIBLE_M = 0.05   # a leg reading further than this beyond a stroke end is no length: predict only
AT_HOME = 1e-3            # |reference - home| [m, rad] and |speed| [m/s, rad/s] that count as home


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


class Controller:
    """Runs one gain file. Build with :meth:`from_gain_file`."""

    def __init__(self, gains: GainFile, *, use_forward_kinematics: bool = True) -> None:
        missing = gains.missing_sections
        if missing:
            raise GainFileError("(file)", ", ".join(missing), "the runtime needs a complete gain file; "
                                "missing section(s)", path=None)
        plant, h, imp, ad, lim, rates, rt = (gains.plant, gains.hydraulic, gains.impedance, gains.adaptive,
                                             gains.limits, gains.rates, gains.runtime)
        self.gains = gains
        self.use_fk = use_forward_kinematics
        self.stewart = Stewart.from_plant(plant)
        self.limits, self.rates, self.settings = lim, rates, rt
        self.k = (h.k_df, h.k_vf, h.k_af)
        self.u_max = h.input_max_v
        self.comp = FlowCompensation.from_plant(plant) if h.compensated else None
        self.dt = 1.0 / rates.servo_hz
        self.dt_force = 1.0 / rates.force_hz
        self._interp = min(1.0, self.dt / self.dt_force)   # servo ticks per force sample, inverted
        # leg-state observer on the gain file's servo model (eqs. 29-32), exact ZOH of u
        loop = sampled_loop(h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af, self.dt, rt.observer_pole)
        self.loop = loop                 # the sampled loop check-gains verified (radius, noise gain)
        self._obs = (*loop.phi.ravel().tolist(), *loop.gamma.tolist(), *loop.gain.tolist())
        # impedance filters per axis at the force rate (exact ZOH of eq. 45)
        filters = []
        for i in range(6):
            phi, gam = target_impedance_zoh(imp.mass[i], imp.damping[i], imp.stiffness[i], self.dt_force)
            filters.append((*phi.ravel().tolist(), *gam.tolist()))
        self._filters = tuple(filters)
        self.k_d = tuple(float(v) for v in imp.stiffness)
        self.f_r = tuple(float(v) for v in imp.desired_force)
        self.estimator = AdaptiveEstimator(
            AdaptiveParams(gamma1=ad.gamma1, gamma2=ad.gamma2, stiffness_min=ad.stiffness_min,
                           stiffness_max=ad.stiffness_max, contact_gate_n=ad.contact_gate_n,
                           freeze_out_of_contact=ad.freeze_out_of_contact),
            k_e_initial=ad.k_e_initial, x_e_initial=0.0, f_r=ad.desired_force_n)
        self.k_e_initial = ad.k_e_initial
        self.machine = PhaseMachine(tracking_error_far_m=lim.tracking_error_far_m,
                                    tracking_error_near_m=lim.tracking_error_near_m,
                                    near_distance_m=lim.near_distance_m, contact_gate_n=ad.contact_gate_n)
        self.v_lim = (lim.approach_speed_max_m_s,) * 3 + (rt.rotation_speed_max_rad_s,) * 3
        self.a_lim = (lim.approach_accel_max_m_s2,) * 3 + (rt.rotation_accel_max_rad_s2,) * 3
        st = self.stewart
        self._stroke = (st.length_min_m + lim.stroke_margin_m, st.length_max_m - lim.stroke_margin_m)
        self._plausible = (st.length_min_m - LVDT_PLAUSIBLE_M, st.length_max_m + LVDT_PLAUSIBLE_M)
        self.home = tuple(st.home.tolist())
        self._force_limit, self._force_timeout = lim.contact_force_limit_n, rt.force_timeout_s
        self._vision_timeout, self._port_speed_max = lim.vision_timeout_s, lim.relative_speed_max_m_s
        self._gate, self._fault_ticks = rt.lvdt_innovation_max_m, rt.sensor_fault_ticks
        self._off_axis_max = lim.tracking_error_far_m
        self.cmd = Command()
        self.reset_state()

    @classmethod
    def from_gain_file(cls, path: str | Path, **kwargs) -> "Controller":
        """Load, validate (strictly, complete) and precompute. Raises GainFileError on a bad file."""
        return cls(load_gainfile(path), **kwargs)

    def reset_state(self) -> None:
        home = list(self.home)
        self.fk = ForwardTracker(self.stewart, home, tol_m=1e-9, max_iter=6)
        self.fk_failures = 0
        self.started = False             # set by the first valid measurement (_start)
        self.start_fault = ""
        self.glitches = [0] * 6          # consecutive LVDT glitches per leg
        self.pred = [0.0] * 6            # this tick's predicted leg lengths (first row of x-)
        self.pose = self.fk.pose if self.use_fk else list(home)    # estimate (the tracker's list)
        self.ref = list(home)            # Cartesian reference
        self.vel = [0.0] * 6
        self.target = list(home)
        self.xc = list(home)             # impedance filter states (absolute)
        self.vc = [0.0] * 6
        l_home = self.stewart.leg_lengths(home)
        self.x_hat = [list(l_home), [0.0] * 6, [0.0] * 6]    # observer states per leg: l, l', l''
        self.u_prev = [0.0] * 6
        self.l_ref = list(l_home)
        self.valve = [0.0] * 6
        self._l: list | None = None      # this tick's screened inputs
        self._f = [0.0] * 6
        self._po = [0.0, 0.0, 0.0]
        self._p: list | None = None
        self._no_legs = [math.nan] * 6
        self.force_t_prev = -math.inf
        self.vision_t_prev = math.nan
        self.port = [math.nan] * 3       # the port in {B}, as of the last vision sample
        self.port_speed = 0.0
        self.origin = 0.0
        self.quintic: Quintic | None = None
        self.quintic_target = math.nan
        self.quintic_vision_t = math.nan
        self.quintic_holding = False
        self.latch_x = 0.0
        self.safe_target: list | None = None
        self.phase_prev = Phase.PREPARATION

    # -- the tick -------------------------------------------------------------------------
    def tick(self, m: Measurement) -> Command:
        """One servo step. Never raises; returns the (reused) Command."""
        cmd = self.cmd
        try:
            t = float(m.t_s)
            fault = self._screen(m, t)
            if not self.started and (fault or self._start()):
                # nothing is commanded until a valid measurement has said where the rig is
                return self._idle(t, fault or self.start_fault)
            fault = self._predict(not fault) or fault
            if not fault:
                fault = self._estimate_pose(m)
            phase = self._phases(m, t, fault)
            self._reference(m, t, phase)
            self._servo()
            cmd.phase = phase
            cmd.fault = self.machine.fault if phase == Phase.SAFE_STOP else ""
            cmd.pose_reference[:] = self.ref
            cmd.pose_estimate[:] = self.pose
        except Exception as exc:  # noqa: BLE001 - the tick must never raise
            self._fail_safe(m, f"internal error: {type(exc).__name__}: {exc}")
        return cmd

    def _start(self) -> bool:
        """Initialise from the first valid measurement (and again after a reset): the pose by
        full Newton from home, the reference there at rest, the observer on the measured legs.
        Returns True (and sets ``start_fault``) if the legs have no pose."""
        l = self._l
        r = self.stewart.forward(np.array(l), self.stewart.home, tol_m=1e-9, max_iter=50)
        if not r.converged:
            self.start_fault = f"no platform pose has these leg lengths (residual {r.residual_m:.3g} m)"
            return True
        q = r.pose.tolist()
        self.fk.reset(q)
        if not self.use_fk:
            self.pose[:] = q
        self.ref[:] = q
        self.xc[:] = q
        self.vel[:] = self.vc[:] = [0.0] * 6
        self.x_hat[0][:] = l
        self.x_hat[1][:] = self.x_hat[2][:] = [0.0] * 6
        self.u_prev[:] = [0.0] * 6
        self.glitches[:] = [0] * 6
        self.fk_failures = 0
        self.started = True
        self.start_fault = ""
        return False

    def _idle(self, t: float, reason: str) -> Command:
        """Before the start: the valves closed and the reason reported. At power-up the phase
        machine is not touched (nothing has moved, there is nothing to stop); after a reset a
        fault stops it again."""
        cmd = self.cmd
        cmd.valve_v[:] = 0.0
        if reason and self.machine.phase not in (Phase.PREPARATION, Phase.SAFE_STOP):
            self.machine.fault = reason
            self.machine.go(t if math.isfinite(t) else 0.0, Phase.SAFE_STOP, reason)
        cmd.phase = self.machine.phase
        cmd.fault = reason
        return cmd

    def _fail_safe(self, m: Measurement, reason: str) -> None:
        cmd = self.cmd
        try:
            t = float(m.t_s)
            t = t if math.isfinite(t) else 0.0
        except Exception:  # noqa: BLE001
            t = 0.0
        self.machine.fault = reason
        self.machine.go(t, Phase.SAFE_STOP, reason)
        # hold the legs: the reference stays where it was, the valves close
        cmd.valve_v[:] = 0.0
        cmd.phase = Phase.SAFE_STOP
        cmd.fault = reason

    @staticmethod
    def _floats(a, n: int) -> list | None:
        """``a`` (an array) as a list of ``n`` numbers, or None if it is not one."""
        try:
            v = a.tolist()
        except AttributeError:
            return None
        return v if type(v) is list and len(v) == n else None

    def _screen(self, m: Measurement, t: float) -> str:
        """The fault this measurement shows, or ''. Leaves the inputs as lists in self._l,
        self._f, self._po, self._p (self._l None when the leg lengths are unusable)."""
        floats = self._floats
        self._p = None                          # no compensation on a faulted tick
        try:                                    # (inline for the hot path: floats() otherwise)
            l = m.leg_lengths_m.tolist()
            if type(l) is not list or len(l) != 6:
                l = None
        except AttributeError:
            l = None
        self._l = l
        if not math.isfinite(t):
            return "non-finite time stamp"
        try:
            finite = l is not None and math.isfinite(l[0] + l[1] + l[2] + l[3] + l[4] + l[5])
        except TypeError:
            finite = False
        if not finite:
            return "non-finite or malformed leg lengths"
        lo, hi = self._stroke
        if min(l) < lo or max(l) > hi:
            i = max(range(6), key=lambda k: max(lo - l[k], l[k] - hi))
            return f"leg {i + 1} at its stroke limit: {l[i]:.4f} m"
        f = floats(m.force_n, 6)
        tf = float(m.force_t_s)
        try:
            finite = f is not None and math.isfinite(f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + tf)
        except TypeError:
            finite = False
        if not finite:
            return "non-finite or malformed force"
        self._f = f
        if t - tf > self._force_timeout:
            return f"stale force: {t - tf:.3g} s old"
        fn = math.hypot(f[0], f[1], f[2])
        if fn > self._force_limit:
            return f"contact force {fn:.4g} N over the limit {self._force_limit:g} N"
        po = floats(m.port_offset_m, 3)
        tv = float(m.vision_t_s)
        try:
            finite = po is not None and math.isfinite(po[0] + po[1] + po[2]) and (math.isfinite(tv) or tv == -math.inf)
        except TypeError:
            finite = False
        if not finite:
            return "non-finite vision data"
        self._po = po
        phase = self.machine.phase
        if phase == Phase.APPROACH or phase == Phase.DOCKING:
            if t - tv > self._vision_timeout:
                return f"vision lost for {t - tv:.3g} s (limit {self._vision_timeout:g} s)"
            if self.port_speed > self._port_speed_max:
                return f"port moving at {self.port_speed:.3g} m/s (limit {self._port_speed_max:g} m/s)"
        self._p = p = floats(m.load_pressures_pa, 6)
        if p is None:
            return "malformed load pressures"
        if m.request not in REQUESTS:
            return f"unknown request {m.request!r}"
        return ""

    def _estimate_pose(self, m: Measurement) -> str:
        """The pose from the legs, and the port's speed; a fault after ``sensor_fault_ticks``
        consecutive forward-kinematics failures (on one the last pose is kept)."""
        cmd = self.cmd
        pose = self.pose
        if self.use_fk:
            fk = self.fk
            if fk.update(self._l):
                self.fk_failures = 0
            else:
                self.fk_failures += 1
                if self.fk_failures >= self._fault_ticks:
                    return (f"forward kinematics failed {self.fk_failures} ticks running "
                            f"(leg-length residual {fk.residual_m:.3g} m)")
            cmd.fk_iterations = fk.iterations
        else:
            pose[:] = self.ref
            cmd.fk_iterations = 0
        # the port in {B} (connector pose + offset) at each new vision sample -- between samples
        # that is the estimate (pose + a stale offset would move with the connector) -- and its
        # speed from successive samples
        tv = float(m.vision_t_s)
        t_prev = self.vision_t_prev
        if math.isfinite(tv) and tv != t_prev:
            po, prev = self._po, self.port
            px, py, pz = pose[0] + po[0], pose[1] + po[1], pose[2] + po[2]
            if math.isfinite(t_prev) and tv > t_prev:
                self.port_speed = math.sqrt((px - prev[0]) ** 2 + (py - prev[1]) ** 2 + (pz - prev[2]) ** 2) / (tv - t_prev)
            prev[0], prev[1], prev[2] = px, py, pz
            self.vision_t_prev = tv
        if self.machine.phase == Phase.DOCKING:
            # §4.6: a relative position too large to dock -- the port off the connector's axis
            # by more than the approach would have allowed to move forward
            port = self.port
            off = math.hypot(port[1] - pose[1], port[2] - pose[2])
            if off > self._off_axis_max:
                return (f"port {off * 1e3:.3g} mm off the connector's axis while docking "
                        f"(limit {self._off_axis_max * 1e3:g} mm)")
        return ""

    def _at_home(self) -> bool:
        home, ref, vel = self.home, self.ref, self.vel
        return all(abs(ref[i] - home[i]) < AT_HOME and abs(vel[i]) < AT_HOME for i in range(6))

    def _phases(self, m: Measurement, t: float, fault: str) -> Phase:
        t = t if math.isfinite(t) else 0.0
        machine = self.machine
        tv = float(m.vision_t_s)
        vision_ok = math.isfinite(tv) and t - tv <= self._vision_timeout
        fx = self._f[0] if not fault else 0.0
        at_home = machine.phase == Phase.RETURNING and self._at_home()
        phase = machine.step(t, fault=fault, request=m.request if not fault else "", vision_ok=vision_ok,
                             contact_force_n=fx, latched=bool(m.latched), at_home=at_home)
        if phase != self.phase_prev:
            self._enter(phase)
            self.phase_prev = phase
        return phase

    def _enter(self, phase: Phase) -> None:
        if phase == Phase.DOCKING:
            # the force loop engages: the estimator's origin is here, the port at the contact
            self.origin = self.pose[0]
            self.estimator.reset(self.k_e_initial, 0.0)
            self.xc[:] = self.ref
            self.vc[:] = self.vel
            self.force_t_prev = -math.inf
        elif phase == Phase.FOLLOWING:
            self.latch_x = self.xc[0]
        if phase in (Phase.SAFE_STOP, Phase.RETURNING, Phase.PREPARATION, Phase.APPROACH):
            self.quintic = None
        if phase == Phase.SAFE_STOP:
            self.safe_target = self._retract_target()
        elif phase == Phase.RETURNING and self.phase_prev == Phase.SAFE_STOP:
            self.started = False       # reset: start again from where the rig is now

    def _retract_target(self) -> list | None:
        """Where a retracting safe stop goes: the reference backed off along -x by
        ``retract_distance_m``, if every leg stays inside the stroke there; else None (hold)."""
        rt = self.settings
        if rt.safe_stop != "retract" or not rt.retract_distance_m > 0:
            return None
        back = list(self.ref)
        back[0] -= rt.retract_distance_m
        legs = self.stewart.leg_lengths(back)
        lo, hi = self._stroke
        return back if min(legs) >= lo and max(legs) <= hi else None

    def _track(self, target) -> None:
        """Rate-limited second-order tracking of ``target`` (speed and acceleration limited: no steps)."""
        dt, ref, vel, v_lim, a_lim = self.dt, self.ref, self.vel, self.v_lim, self.a_lim
        for i in range(6):
            err = target[i] - ref[i]
            a = a_lim[i]
            vl = v_lim[i]
            # the speed that still allows stopping at the target within the acceleration limit
            v_des = math.copysign(min(math.sqrt(2.0 * a * abs(err)), vl), err)
            dv = v_des - vel[i]
            adt = a * dt
            v = vel[i] + (adt if dv > adt else (-adt if dv < -adt else dv))
            vel[i] = v
            ref[i] += v * dt

    def _reference(self, m: Measurement, t: float, phase: Phase) -> None:
        if phase == Phase.PREPARATION or phase == Phase.RETURNING:
            self._track(self.home)
        elif phase == Phase.SAFE_STOP:
            # decelerate to rest where the reference is (hold), or back off (retract, unlatched)
            target = self.safe_target
            self._track(target if target is not None and not m.latched else self.ref)
        elif phase == Phase.APPROACH:
            self._approach(m, t)
        else:
            self._impedance(m, phase)

    def _approach(self, m: Measurement, t: float) -> None:
        lim, ref, vel, pose, port = self.limits, self.ref, self.vel, self.pose, self.port
        target = self.target
        target[0], target[1], target[2] = ref[0], port[1], port[2]
        target[3], target[4], target[5] = self.home[3], self.home[4], self.home[5]
        if not math.isfinite(port[0] + port[1] + port[2]):
            target[1], target[2] = ref[1], ref[2]            # no vision sample yet: hold
        lateral = math.hypot(port[1] - pose[1], port[2] - pose[2])
        tv = float(m.vision_t_s)
        if self.machine.forward_allowed(lateral, port[0] - pose[0]):     # False while NaN
            x_goal = port[0] + self.settings.contact_depth_m   # past the port: contact is reached
            # re-planned on a new vision sample when the goal has moved by more than the threshold
            if self.quintic is None or (tv != self.quintic_vision_t
                                        and abs(x_goal - self.quintic_target) > self.settings.replan_threshold_m):
                self.quintic_vision_t = tv
                if self.quintic is None:
                    self.quintic = Quintic.between(t, 1.0, ref[0], ref[0], vel[0])
                self.quintic = self.quintic.replan(t, x_goal, v_max_m_s=lim.approach_speed_max_m_s,
                                                   a_max_m_s2=lim.approach_accel_max_m_s2)
                self.quintic_target = x_goal
                self.quintic_holding = False
        elif self.quintic is not None and not self.quintic_holding:
            # errors too large: stop the forward motion smoothly, once, at the stopping point
            # the acceleration limit allows (no reversal)
            v0 = vel[0]
            stop = ref[0] + math.copysign(v0 * v0 / (2.0 * lim.approach_accel_max_m_s2), v0)
            self.quintic = self.quintic.replan(t, stop, v_max_m_s=lim.approach_speed_max_m_s,
                                               a_max_m_s2=lim.approach_accel_max_m_s2)
            self.quintic_target = stop
            self.quintic_holding = True
        x_ref, vx = ref[0], vel[0]
        self._track(target)
        if self.quintic is not None:
            x_ref, vx, _ = self.quintic.state(t + self.dt)
        ref[0], vel[0] = x_ref, vx

    def _impedance(self, m: Measurement, phase: Phase) -> None:
        """Docking and following: position-based impedance at the force rate (eq. 45, exact ZOH)."""
        cmd, ref, xc, vc = self.cmd, self.ref, self.xc, self.vc
        tf = float(m.force_t_s)
        if tf != self.force_t_prev:
            self.force_t_prev = tf
            f, pose, port = self._f, self.pose, self.port
            docking = phase == Phase.DOCKING
            # set points: follow the port laterally, compliantly; x from the estimator (eq. 80)
            # while docking, the latched position once following
            if docking:
                x_d0 = self.origin + self.estimator.update(pose[0] - self.origin, f[0], self.dt_force)
            else:
                x_d0 = self.latch_x
            py, pz = (port[1], port[2]) if math.isfinite(port[1] + port[2]) else (pose[1], pose[2])
            x_d = (x_d0, py, pz, self.home[3], self.home[4], self.home[5])
            f_r, k_d = self.f_r, self.k_d
            for i in range(6):
                a00, a01, a10, a11, g0, g1 = self._filters[i]
                # desired force f_r while docking; zero once latched (follow with no force)
                w = k_d[i] * x_d[i] + (f_r[i] if docking else 0.0) - f[i]
                x, v = xc[i], vc[i]
                xc[i] = a00 * x + a01 * v + g0 * w
                vc[i] = a10 * x + a11 * v + g1 * w
            cmd.force_error_n = f_r[0] - f[0]
            cmd.k_e_estimate_n_per_m = self.estimator.stiffness_estimate
            cmd.x_e_estimate_m = self.origin + self.estimator.position_estimate
        # the servo reference moves linearly between force samples (no steps at the servo rate)
        self.vel[:] = vc
        frac = self._interp
        for i in range(6):
            ref[i] += (xc[i] - ref[i]) * frac

    def _predict(self, gate: bool) -> str:
        """The observer's predicted leg length (first row of x- = Phi x^ + Gamma u_prev) per
        leg, into ``self.pred``; with ``gate`` (screened legs), the LVDT glitch gate: a reading
        further than ``lvdt_innovation_max_m`` from its prediction is a glitch and the
        prediction stands in for it (for the pose and the observer); the same leg glitching
        ``sensor_fault_ticks`` ticks running is a fault, returned."""
        p00, p01, p02 = self._obs[:3]
        g0 = self._obs[9]
        x0, x1, x2 = self.x_hat
        q0 = self.pred
        u_prev, l, limit, count = self.u_prev, self._l, self._gate, self.glitches
        fault = ""
        for i in range(6):
            q0[i] = pl = p00 * x0[i] + p01 * x1[i] + p02 * x2[i] + g0 * u_prev[i]
            if gate:
                if abs(l[i] - pl) > limit:
                    count[i] += 1
                    if count[i] >= self._fault_ticks and not fault:
                        fault = (f"leg {i + 1} LVDT {abs(l[i] - pl) * 1e3:.3g} mm off its prediction for "
                                 f"{count[i]} ticks (limit {limit * 1e3:g} mm)")
                    l[i] = pl
                elif count[i]:
                    count[i] = 0
        return fault

    def _servo(self) -> None:
        """Observer correction, inverse kinematics, three-state law, flow compensation, saturation."""
        cmd = self.cmd
        _, _, _, p10, p11, p12, p20, p21, p22, _, g1, g2, k0, k1, k2 = self._obs
        x0, x1, x2 = self.x_hat
        q0 = self.pred
        u_prev, l_ref, valve = self.u_prev, self.l_ref, self.valve
        l, p = self._l, self._p
        lo, hi = self._plausible
        kdf, kvf, kaf = self.k
        u_max = self.u_max
        comp = self.comp
        self.stewart.leg_lengths(self.ref, l_ref)
        if l is None:
            l = self._no_legs
        law = three_state_command
        compensate = comp is not None and p is not None
        for i in range(6):
            # correct the prediction with the LVDT (a leg whose reading is not a plausible
            # length -- NaN included -- runs on the prediction)
            a, b, c, u = x0[i], x1[i], x2[i], u_prev[i]
            li, p0 = l[i], q0[i]
            e = li - p0 if lo < li < hi else 0.0
            x0[i] = a2 = p0 + k0 * e
            x1[i] = b2 = p10 * a + p11 * b + p12 * c + g1 * u + k1 * e
            x2[i] = c2 = p20 * a + p21 * b + p22 * c + g2 * u + k2 * e
            # the three-state law, the same function as the design's (eq. 36)
            u = law(kdf, kvf, kaf, l_ref[i], a2, b2, c2)
            u = u_max if u > u_max else (-u_max if u < -u_max else u)   # what the linearised valve delivers
            u_prev[i] = u
            if compensate:
                pl = p[i]
                if math.isfinite(pl):              # a fitted sensor (NaN: none)
                    u = comp.apply(u, pl)
            valve[i] = u
        cmd.valve_v[:] = valve
        cmd.leg_reference_m[:] = l_ref
