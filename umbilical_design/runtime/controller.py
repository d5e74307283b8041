"""The runtime controller (paper §4.6, Fig. 17): a 500 Hz position loop per actuator, a
100 Hz force loop and 25 Hz vision, run from one gain file.

``Controller.from_gain_file(path)`` reads the file, re-verifies it once (every check-gains
criterion; a file with a failing check is refused, naming the checks) and builds the parts;
``tick(measurement)`` then returns the same :class:`~umbilical_design.runtime.io.Command`
object every call, filled in place. ``tick`` never raises: bad, stale or jumping data, or
anything unforeseen, takes it to the safe stop, whose reference decelerates along a
rate-limited path (never a step) and then holds, or -- with ``[runtime] safe_stop =
"retract"`` and the connector not latched -- backs off along -x.

Start: nothing is commanded (valves closed) until a measurement passes the screen; the pose of
its legs (full Newton from home) becomes the reference, at rest, and the observer starts on the
measured lengths -- so power-up away from home is no step. A reset from the safe stop starts
again the same way.

The parts, each testable alone on plain floats, built at activation:

=====================  ===============================================================
``screen``             :class:`~.screen.MeasurementScreen`: time, legs, force, vision stamps,
                       pressures, request
``legs``               :class:`~.legs.LegServos`: observer predict + LVDT gate; correct,
                       three-state command, h(p_L); watchdog
``pose``               :class:`~.pose.PoseEstimator`: forward kinematics, the port, vision's
                       speed and off-axis screen
``machine``            :class:`~.phases.PhaseMachine` (§5.3)
``reference``          :class:`~.reference.ReferenceGenerator`: track, approach, follow, safe stop
``impedance``          :class:`~.cartesian.CartesianImpedance`: eq. 45 per axis + the estimator
=====================  ===============================================================

Per tick: screen -> predict (gate) -> pose -> phases -> reference -> inverse kinematics ->
leg servos. Speed: plain Python floats and lists; numpy appears only where the measurement comes
in (``ndarray.tolist``) and the command goes out (slice assignment).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..dynamics.decoupling import REFRESH_TICKS, LegSpaceDecoupling
from ..errors import GainFileError
from ..gainfile import GainFile, load_gainfile
from ..hydraulic.command import ThreeStateGains
from ..hydraulic.observer import observer_coefficients, sampled_loop
from ..hydraulic.valve import FlowCompensation
from ..impedance.adaptive import AdaptiveEstimator
from ..impedance.port_motion import PortTracker
from ..impedance.target import impedance_filter
from ..kinematics.stewart import Stewart
from ..vision.chain import VisionChain
from .cartesian import CartesianImpedance
from .io import Command, Measurement
from .legs import LegServos, LegServoSettings
from .phases import Phase, PhaseMachine
from .pin import PinAndPortMotion
from .plate import PlateCompensation
from .pose import PoseEstimator
from .reference import LATERAL_BANDWIDTH_FRACTION, ReferenceGenerator, ReferenceLimits, ramp_lag_s
from .screen import MeasurementScreen, ScreenLimits
from .activation import refuse_unverified  # noqa: I001 - (once, at activation; kept apart from the parts)

__all__ = ["Controller"]

LVDT_PLAUSIBLE_M = 0.05   # a leg reading further than this beyond a stroke end is no length: predict only
AT_HOME = 1e-3            # |reference - home| [m, rad] and |speed| [m/s, rad/s] that count as home
_DOCKING, _FOLLOWING, _SAFE_STOP, _RETURNING = Phase.DOCKING, Phase.FOLLOWING, Phase.SAFE_STOP, Phase.RETURNING


class Controller(PinAndPortMotion):
    """Runs one gain file.

    Parameters
    ----------
    gains
        A parsed, complete gain file.
    use_forward_kinematics
        False: the pose estimate is the reference (no FK).
    unverified_for_tests
        Skip the re-verification at activation. For tests of the runtime's own behaviour on
        deliberately broken files only; never on a machine.
    force_sensor
        'plate' (the rig, Fig. 19c): the force input is the force plate's tared reading, which
        carries the inertial force and weight of the part in front of it (``[plant.body]
        front_*``); the runtime takes them out (``runtime.plate``) before the contact gate, the
        force limit and the force loop see it. 'contact': the input is the contact wrench
        itself (the idealised test plants of ``sim.docking``, the diagnostic sensor).

    Raises
    ------
    GainFileError
        The file is incomplete or fails a check-gains criterion.

    Examples
    --------
    >>> from umbilical_design.runtime import Controller, Measurement     # doctest: +SKIP
    >>> c = Controller.from_gain_file("gains.toml")                         # doctest: +SKIP
    >>> cmd = c.tick(m)          # every 2 ms                               # doctest: +SKIP
    """

    def __init__(self, gains: GainFile, *, use_forward_kinematics: bool = True,
                 unverified_for_tests: bool = False, force_sensor: str = "plate") -> None:
        if force_sensor not in ("plate", "contact"):
            raise ValueError(f"force_sensor {force_sensor!r}: 'plate' or 'contact'")
        missing = gains.missing_sections
        if missing:
            raise GainFileError("(file)", ", ".join(missing), "the runtime needs a complete gain file; "
                                "missing section(s)", path=None)
        if not unverified_for_tests:
            refuse_unverified(gains)
        plant, h, imp, ad, lim, rates, rt = (gains.plant, gains.hydraulic, gains.impedance, gains.adaptive,
                                             gains.limits, gains.rates, gains.runtime)
        self.gains = gains
        self.limits, self.rates, self.settings = lim, rates, rt
        st = self.stewart = Stewart.from_plant(plant)
        self.home = tuple(st.home.tolist())
        self.dt = dt = 1.0 / rates.servo_hz
        self.dt_force = 1.0 / rates.force_hz
        self._interp = min(1.0, dt / self.dt_force)   # servo ticks per force sample, inverted
        self._stroke = (st.length_min_m + lim.stroke_margin_m, st.length_max_m - lim.stroke_margin_m)
        self.screen = MeasurementScreen(ScreenLimits(
            servo_period_s=dt, clock_tolerance_s=rt.clock_tolerance_s, stroke_low_m=self._stroke[0],
            stroke_high_m=self._stroke[1], force_limit_n=lim.contact_force_limit_n,
            force_timeout_s=rt.force_timeout_s, vision_timeout_s=lim.vision_timeout_s,
            pressure_max_pa=plant.supply.supply_pressure_pa + rt.pressure_tolerance_pa))
        self.plate = None                  # the plate's inertial wrench out of the reading (runtime.plate)
        # the leg servos: the sampled loop check-gains verified (radius, noise gain)
        self.loop = sampled_loop(h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af, dt, rt.observer_pole)
        self.comp = (FlowCompensation.from_section(plant.supply.supply_pressure_pa,
                                                   guard_fraction=h.compensation_guard_fraction,
                                                   deadband_v=h.compensation_deadband_v, input_max_v=h.input_max_v)
                     if h.compensated else None)
        self.legs = LegServos(observer_coefficients(self.loop), ThreeStateGains(h.k_df, h.k_vf, h.k_af, h.input_max_v),
                              self.comp, LegServoSettings(
                                  plausible_low_m=st.length_min_m - LVDT_PLAUSIBLE_M,
                                  plausible_high_m=st.length_max_m + LVDT_PLAUSIBLE_M,
                                  glitch_m=rt.lvdt_innovation_max_m, fault_ticks=rt.sensor_fault_ticks,
                                  watchdog_gain=min(1.0, dt / rt.watchdog_s), watchdog_duty_max=rt.watchdog_duty_max,
                                  leg_error_max_m=rt.leg_error_max_m), self._decoupling(gains))
        self._dec_phase = 0
        self.pose_estimator = PoseEstimator(st, use_forward_kinematics=use_forward_kinematics,
                                            fault_ticks=rt.sensor_fault_ticks,
                                            port_speed_max_m_s=lim.relative_speed_max_m_s,
                                            off_axis_max_m=lim.tracking_error_far_m,
                                            vision=VisionChain(plant.vision),
                                            approach_speed_max_m_s=rt.port_speed_max_m_s,
                                            speed_window_s=rt.port_speed_window_s)
        if force_sensor == "plate" and plant.body.front_mass_kg > 0:
            self.plate = PlateCompensation(plant.body, h.poles_re, h.poles_im, dt, self.pose_estimator.pose)
            self.screen.compensation = self.plate
        # [adaptive] is the law's AdaptiveParams (plus the initial estimates and the evidence)
        self.estimator = AdaptiveEstimator(ad, k_e_initial=ad.k_e_initial, x_e_initial=ad.x_e_initial,
                                           f_r=ad.desired_force_n)
        self.impedance = CartesianImpedance(
            [impedance_filter(imp.mass[i], imp.damping[i], imp.stiffness[i], self.dt_force) for i in range(6)],
            imp.stiffness, imp.desired_force, self.estimator, ad.k_e_initial, ad.x_e_initial, self.dt_force,
            damping=imp.damping)
        # eq. 45's X_d': the port's motion from vision (impedance.port_motion); the pin ([following])
        fol = plant.following
        self.port_tracker = PortTracker(fol.tracker_discount, max(rt.port_speed_max_m_s, lim.relative_speed_max_m_s))
        self.pin_out_m = plant.docking.pin_length_m + fol.pin_clear_margin_m
        self.withdraw_speed_m_s = lim.approach_speed_max_m_s
        self.machine = PhaseMachine(tracking_error_far_m=lim.tracking_error_far_m,
                                    tracking_error_near_m=lim.tracking_error_near_m,
                                    near_distance_m=lim.near_distance_m, contact_gate_n=ad.contact_gate_n)
        v_step = rt.reference_speed_max_m_s * dt, rt.rotation_speed_max_rad_s * dt
        self.reference = ReferenceGenerator(ReferenceLimits(
            servo_period_s=dt,
            track_speed=(lim.approach_speed_max_m_s,) * 3 + (rt.rotation_speed_max_rad_s,) * 3,
            track_accel=(lim.approach_accel_max_m_s2,) * 3 + (rt.rotation_accel_max_rad_s2,) * 3,
            step_max=(v_step[0],) * 3 + (v_step[1],) * 3, approach_speed_m_s=lim.approach_speed_max_m_s,
            approach_accel_m_s2=lim.approach_accel_max_m_s2, contact_depth_m=rt.contact_depth_m,
            replan_threshold_m=rt.replan_threshold_m, lateral_speed_m_s=rt.reference_speed_max_m_s,
            lateral_accel_m_s2=lim.tracking_accel_max_m_s2, lead_s=ramp_lag_s(h.poles_re, h.poles_im) - dt,
            lateral_bandwidth_rad_s=h.bandwidth_rad_s * LATERAL_BANDWIDTH_FRACTION), self.home)
        self.cmd = Command()
        self.l_ref = [0.0] * 6
        # the tick's calls, bound once (a method lookup per call costs on the 2 ms budget)
        self._screen, self._predict = self.screen.screen, self.legs.predict
        self._pose_update, self._command = self.pose_estimator.update, self.legs.command
        self._leg_lengths = self.stewart.leg_lengths
        self.reset_state()

    @staticmethod
    def _decoupling(gains: GainFile) -> LegSpaceDecoupling | None:
        """The leg law's D(q) when ``[hydraulic] decoupling = "leg-space-mass"`` (at home until
        the first pose; ``dynamics.decoupling``)."""
        h = gains.hydraulic
        if h.decoupling != "leg-space-mass":
            return None
        dec = LegSpaceDecoupling(gains.plant, omega_nom_rad_s=h.omega_h_rad_s, k_sh=h.k_sh)
        dec.refresh(dec.stewart.home)
        return dec

    def _refresh_decoupling(self, pose) -> None:
        """Every ``REFRESH_TICKS`` ticks: D at the pose estimate if it has moved (kept if it
        cannot be computed there)."""
        self._dec_phase += 1
        if self._dec_phase >= REFRESH_TICKS:
            self._dec_phase = 0
            dec = self.legs.decoupling
            if dec.moved(pose):
                dec.refresh(pose)

    @classmethod
    def from_gain_file(cls, path: str | Path, *, use_forward_kinematics: bool = True,
                       unverified_for_tests: bool = False, force_sensor: str = "plate") -> "Controller":
        """Load, validate strictly, re-verify once (every check-gains criterion) and build.

        Parameters
        ----------
        path
            The gain file.
        use_forward_kinematics
            See :class:`Controller`.
        unverified_for_tests
            Skip the re-verification (tests of deliberately broken files only).
        force_sensor
            See :class:`Controller`.

        Returns
        -------
        Controller

        Raises
        ------
        GainFileError
            Unreadable, malformed, incomplete, or failing a check (the checks are named).

        Examples
        --------
        >>> c = Controller.from_gain_file("examples/gains.toml")     # doctest: +SKIP
        """
        gains = load_gainfile(path)
        try:
            return cls(gains, use_forward_kinematics=use_forward_kinematics, unverified_for_tests=unverified_for_tests,
                       force_sensor=force_sensor)
        except GainFileError as exc:
            if exc.path is None:
                raise GainFileError(exc.field, exc.value, exc.accepted, path=str(path)) from None
            raise

    def reset_state(self) -> None:
        """Power-up: nothing started, the port unknown, the phase machine's phase kept."""
        self.started = False             # set by the first valid measurement (_start)
        self.start_fault = ""
        self.pending_fault = ""          # the watchdog's, reported on the next tick
        self.screen.reset()
        self.pose_estimator.reset()
        self.reference.start(list(self.home))
        self.reference.safe_target = None
        l_home = self.stewart.leg_lengths(list(self.home))
        self.legs.start(l_home)
        self.l_ref[:] = l_home
        self.phase_prev = self.machine.phase
        self.port_tracker.reset()
        self._tracked_t = math.nan
        self.compliant = False           # a safe stop with the pin engaged: the impedance keeps running
        self.withdrawing = False         # the return (or the retract) with the pin engaged: along -x first
        self._withdraw_started = False
        self._port_x_contact = math.nan  # the connector's x when the force loop engaged
        self._stop_engaged = False       # the safe stop began with the pin engaged

    # views kept for callers of the single-class controller
    @property
    def pose(self) -> list:
        return self.pose_estimator.pose

    @property
    def port(self) -> list:
        return self.pose_estimator.port

    @property
    def ref(self) -> list:
        return self.reference.ref

    @property
    def vel(self) -> list:
        return self.reference.vel

    @property
    def origin(self) -> float:
        return self.impedance.origin

    # -- the tick -------------------------------------------------------------------------
    def tick(self, m: Measurement) -> Command:
        """One servo step. Never raises; returns the (reused) Command."""
        cmd = self.cmd
        try:
            machine = self.machine
            screen = self.screen
            fault = self._screen(m, machine.phase, self.started)
            if not self.started and (fault or self._start()):
                # nothing is commanded until a valid measurement has said where the rig is
                return self._idle(screen.t, fault or self.start_fault)
            legs = screen.legs if not fault else None
            fault = self._predict(legs) or fault or self.pending_fault
            pe = self.pose_estimator
            if not fault:
                fault = self._pose_update(legs, self.reference.ref, screen.offset, screen.vision_t, machine.phase,
                                          screen.raw, screen.t)
            cmd.fk_iterations = pe.iterations
            if not fault and pe.vision_t != self._tracked_t and pe.vision_t == pe.vision_t:
                self._tracked_t = pe.vision_t
                self.port_tracker.sample(pe.vision_t, pe.port)
            if self.legs.decoupling is not None and not fault:
                self._refresh_decoupling(pe.pose)
            phase = self._phases(m, fault)
            if phase == _DOCKING or phase == _FOLLOWING:
                self._impedance(m, phase == _DOCKING)
            elif phase == _SAFE_STOP and self.compliant:
                self._compliant_stop(m)
            elif phase == _RETURNING and self.withdrawing:
                self._withdraw(m)
            else:
                self._reference(m, phase)
            ref = self.reference.ref
            if self.plate is not None:
                self.plate.advance(ref)
            self._leg_lengths(ref, self.l_ref)
            self.pending_fault = self._command(self.l_ref, legs, screen.pressures)
            cmd.valve_v[:] = self.legs.valve
            cmd.leg_reference_m[:] = self.l_ref
            cmd.phase = phase
            cmd.fault = machine.fault if phase == _SAFE_STOP else ""
            cmd.pose_reference[:] = ref
            cmd.pose_estimate[:] = pe.pose
        except Exception as exc:  # noqa: BLE001 - the tick must never raise
            self._fail_safe(m, f"internal error: {type(exc).__name__}: {exc}")
        return cmd

    def _start(self) -> bool:
        """Initialise from the first valid measurement (and again after a reset): the pose by
        full Newton from home, the reference there at rest, the observer on the measured legs.
        Returns True (and sets ``start_fault``) if the legs have no pose."""
        legs = self.screen.legs
        r = self.stewart.forward(np.array(legs), self.stewart.home, tol_m=1e-9, max_iter=50)
        if not r.converged:
            self.start_fault = f"no platform pose has these leg lengths (residual {r.residual_m:.3g} m)"
            return True
        q = r.pose.tolist()
        self.pose_estimator.start(q)
        self.reference.start(q)
        self.legs.start(legs)
        if self.plate is not None:
            self.plate.start(q)
        if self.legs.decoupling is not None:
            self.legs.decoupling.refresh(q)
        self.pending_fault = ""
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

    def _at_home(self) -> bool:
        home, ref, vel = self.home, self.reference.ref, self.reference.vel
        return all(abs(ref[i] - home[i]) < AT_HOME and abs(vel[i]) < AT_HOME for i in range(6))

    def _phases(self, m: Measurement, fault: str) -> Phase:
        machine = self.machine
        t = self.screen.t
        tv = self.screen.vision_t
        vision_ok = t - tv <= self.limits.vision_timeout_s
        fx = self.screen.force[0] if not fault else 0.0
        if machine.phase == Phase.APPROACH and not self._contact_possible():
            fx = 0.0                      # the pins cannot touch yet: what the plate reads is no contact
        at_home = machine.phase == Phase.RETURNING and self._at_home()
        self._latched = bool(m.latched)
        phase = machine.step(t, fault=fault, request=m.request if not fault else "", vision_ok=vision_ok,
                             contact_force_n=fx, latched=self._latched, at_home=at_home)
        if phase != self.phase_prev:
            self._enter(phase)
            self.phase_prev = phase
        return phase

    def _enter(self, phase: Phase) -> None:
        ref = self.reference
        prev = self.phase_prev
        running = prev in (_DOCKING, _FOLLOWING) or (prev == _SAFE_STOP and self.compliant) or \
            (prev == _RETURNING and self.withdrawing and self._withdraw_started)
        engaged = self._pin_engaged()
        self.compliant = self.withdrawing = self._withdraw_started = False
        if phase == Phase.DOCKING:
            # the force loop engages: the estimator's origin here, the port at the contact
            self.impedance.engage(self.pose_estimator.pose[0], ref.ref, ref.vel)
            self._port_x_contact = self.pose_estimator.pose[0]
            self._force_t_prev = -math.inf
        elif phase == Phase.FOLLOWING:
            self.impedance.latch(self._port_now()[0])
        if phase in (Phase.SAFE_STOP, Phase.RETURNING, Phase.PREPARATION, Phase.APPROACH):
            ref.drop_plan()
        if phase == Phase.SAFE_STOP:
            ref.safe_target = self._retract_target()
            self._stop_engaged = engaged
            if engaged:
                self._enter_compliant_stop(running)
        elif phase == Phase.RETURNING:
            if prev == Phase.SAFE_STOP:
                self.started = False       # reset: start again from where the rig is now
                running = False
            if engaged:
                # the pin is in the hole: withdraw along -x, following the port sideways, until it is out
                self.withdrawing = True
                if running:
                    self._start_withdraw()
                self._note("return: the pin is engaged; withdrawing along -x until it is out, no lateral motion "
                           "relative to the port")

    def _contact_possible(self) -> bool:
        """The contact gate is armed once vision puts the port within ``[runtime]
        contact_window_m`` of where contact is made (or vision has no estimate): further out
        the plate's reading is the rest of its inertial wrench, never contact."""
        port, pose = self.pose_estimator.port, self.pose_estimator.pose
        gap = port[0] - pose[0]
        return not gap == gap or gap < self.settings.contact_window_m

    def _retract_target(self) -> list | None:
        """Where a retracting safe stop goes: the reference backed off along -x by
        ``retract_distance_m`` (at least to the pin's out position), if every leg stays inside
        the stroke there; else None (hold)."""
        rt = self.settings
        if rt.safe_stop != "retract" or not rt.retract_distance_m > 0:
            return None
        back = list(self.reference.ref)
        back[0] = min(back[0] - rt.retract_distance_m, self._pin_out_x())
        return back if self.stewart.within_stroke(self.stewart.leg_lengths(back), self.limits.stroke_margin_m) else None

    def _reference(self, m: Measurement, phase: Phase) -> None:
        ref = self.reference
        if phase == Phase.PREPARATION or phase == Phase.RETURNING:
            ref.track(self.home)
        elif phase == Phase.SAFE_STOP:
            ref.safe_stop(self._latched)
        else:
            ref.approach(self.screen.t, self.pose_estimator.pose, self._port_now(), self.screen.vision_t,
                         self.machine.forward_allowed, self._port_speed())

    _force_t_prev = -math.inf
    _latched = False

    def _impedance(self, m: Measurement, mode) -> None:
        """Docking (``mode`` True), following (False / FOLLOW), withdrawing (WITHDRAW): the
        Cartesian impedance at each new force sample, the reference toward it between samples."""
        tf = float(m.force_t_s)
        imp = self.impedance
        if tf != self._force_t_prev:
            self._force_t_prev = tf
            f, pose = self.screen.force, self.pose_estimator.pose
            port = self._port_now()
            py, pz = (port[1], port[2]) if math.isfinite(port[1] + port[2]) else (imp.xc[1], imp.xc[2])
            docking = mode is True
            home = self.home
            imp.step(f, pose[0], py, pz, (home[3], home[4], home[5]), mode, port[0], self._port_speed())
            cmd = self.cmd
            cmd.force_error_n = imp.f_r[0] - f[0]
            cmd.k_e_estimate_n_per_m = self.estimator.stiffness_estimate
            cmd.x_e_estimate_m = imp.x_e_estimate_m
        self.reference.follow(imp.xc, imp.vc, self._interp)
