"""The runtime controller (paper §4.6, Fig. 17): a 500 Hz position loop per actuator, a
100 Hz force loop and 25 Hz vision, run from one gain file.

``Controller.from_gain_file(path, plant=PLANT)`` reads the file, re-verifies it once (every
check-gains criterion, and the rig's plant file against the file's copy; a file with a failing
check is refused, naming the checks) and builds the parts; ``trusted_keys=[...]`` instead of
``plant=`` verifies the gate's signed attestation ``path.att`` (``runtime.trust``: the plant is
truth, or the file is signed; neither given, the file is refused);
``Controller.from_runtime_config_json(path)`` builds them from the JSON that ``export --format
json`` wrote of a verified file, alone (not re-verified: the export ran the same checks);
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
in (``ndarray.tolist``) and the command goes out (packed into its float64 arrays).

Where the code is: the gain file is read once, into the frozen :class:`~.config.RuntimeConfig`
(``Controller.config``); the parts are built from it in ``runtime.activation``
(:func:`~.activation.build_parts`); everything the tick changes is one
:class:`~.state.ControllerState` (``Controller.state``: the controller's own fields, its
sub-phases a :class:`~.state.SubPhase`, and each part's working state as a member -- the parts
keep only their coefficients; :meth:`Controller.snapshot` and :meth:`Controller.restore` copy
it whole); the controller's steps are in its mixins -- ``runtime.transitions`` (the phase
step and each phase's entry), ``runtime.pin`` (the pin and the port's motion: the compliant
stop, the withdrawal), ``runtime.standby`` (the start, the idle before it, the fail-safe),
``runtime.undock`` (the undock: relax, then the latch open). This module holds the tick, which
reads the config and the state only.
"""

from __future__ import annotations

import math
import struct

from ..laws.platform.decoupling import REFRESH_TICKS
from ..core.errors import GainFileError
from ..gainfile.file import GainFile
from ..laws.impedance.plate_inertia import ContactGateFilter
from .config import FORCE_SENSORS, RuntimeConfig
from .io import Command, Measurement
from .phases import Phase
from .loading import Loading
from .pin import PinAndPortMotion
from .realtime import Realtime
from .snapshot import Snapshots
from .standby import Standby
from .state import ControllerState, SubPhase
from .transitions import PhaseEntry
from .undock import Undocking, undock_from
from .activation import build_parts  # noqa: I001 - (once, at activation)
from .trust import refuse_untrusted

__all__ = ["Controller"]

# six floats into a float64 array's buffer: a slice assignment's work without numpy's sequence parse
_pack6 = struct.Struct("6d").pack_into
_DOCKING, _FOLLOWING, _SAFE_STOP, _RETURNING = Phase.DOCKING, Phase.FOLLOWING, Phase.SAFE_STOP, Phase.RETURNING
# (SubPhase.compliant / .withdrawing inlined: the tick's dispatch, a property call saved per tick)
_COMPLIANT_HOLD, _COMPLIANT_WITHDRAW = SubPhase.COMPLIANT_HOLD, SubPhase.COMPLIANT_WITHDRAW
_WITHDRAW_PENDING, _WITHDRAWING = SubPhase.WITHDRAW_PENDING, SubPhase.WITHDRAWING


class Controller(Loading, Realtime, PhaseEntry, PinAndPortMotion, Standby, Undocking, Snapshots):
    """Runs one gain file.

    Parameters
    ----------
    gains
        A parsed, complete gain file.
    plant
        The rig's plant: a plant file's path (check-gains ``--plant``'s checks: SHA-256,
        contents, defaults), a :class:`~umbilical_design.plant.file.LoadedPlant` (SHA-256 and
        contents) or a :class:`~umbilical_design.plant.file.Plant` (contents), as the docking
        simulation passes the plant it simulates. Required unless ``attested``
        (``runtime.trust``).
    attested
        The verified attestation of the bytes ``gains`` was parsed from
        (``verify.attestation.verify_attestation``; :meth:`from_gain_file` with ``trusted_keys``
        makes it): the gate's run against the rig's plant file stands for ``plant``.
    use_forward_kinematics
        False: the pose estimate is the reference (no FK).
    unverified_for_tests
        Skip the re-verification and the rule of trust at activation. For tests of the
        runtime's own behaviour on deliberately broken files only; never on a machine.
    allow_unproven
        Accept a file without its docking proof (``[docking]``; every other check still made,
        as ``check-gains --allow-unproven``): for the docking simulation, which runs the
        runtime on a file to prove it, and for bench work; a rig runs a proven file.
    force_sensor
        'plate' (the rig, Fig. 19c): the force input is the force plate's tared reading, which
        carries the inertial force and weight of the part in front of it (``[plant.body]
        front_*``); the runtime takes them out (``runtime.plate``) before the contact gate, the
        force limit and the force loop see it. 'contact': the input is the contact wrench
        itself (the idealised test plants of ``sim.reference_plant``, the diagnostic sensor).
    feedforward, compliance
        False: without eq. 45's b_d X_d' (the port's tracked speed), and without the engaged
        admittance and the insertion's search (``[compliance]``): the earlier runtime,
        for ``examples/previous_design.py``'s comparison.

    Raises
    ------
    GainFileError
        The file is incomplete, fails a check-gains criterion, or neither ``plant`` nor
        ``attested`` is given.

    Examples
    --------
    >>> from umbilical_design.runtime import Controller, Measurement     # doctest: +SKIP
    >>> c = Controller.from_gain_file("gains.toml", plant="plant.toml")    # doctest: +SKIP
    >>> cmd = c.tick(m)          # every 2 ms                               # doctest: +SKIP
    """

    def __init__(self, gains: GainFile, *, plant=None, attested=None, use_forward_kinematics: bool = True,
                 unverified_for_tests: bool = False, force_sensor: str = "plate", feedforward: bool = True,
                 compliance: bool = True, allow_unproven: bool = False) -> None:
        if force_sensor not in FORCE_SENSORS:
            raise ValueError(f"force_sensor {force_sensor!r}: 'plate' or 'contact'")
        missing = gains.missing_sections
        if missing:
            raise GainFileError("(file)", ", ".join(missing), "the runtime needs a complete gain file; "
                                "missing section(s)", path=None)
        if not unverified_for_tests:
            refuse_untrusted(gains, plant=plant, attested=attested, allow_unproven=allow_unproven)
        # the file, kept for callers; the tick reads only the config and the state
        self.gains = gains
        self.limits, self.rates, self.settings = gains.limits, gains.rates, gains.runtime
        cfg = self.config = RuntimeConfig.from_gain_file(gains, use_forward_kinematics=use_forward_kinematics,
                                                         force_sensor=force_sensor, feedforward=feedforward,
                                                         compliance=compliance)
        self.provenance: dict | None = None          # (the JSON route: the document's header)
        self._activate(cfg)

    def _activate(self, cfg: RuntimeConfig) -> None:
        """Build the parts from ``cfg`` and power up (both routes: the gain file, the JSON)."""
        self.config = cfg
        parts = build_parts(cfg)
        st = self.stewart = parts.stewart
        self.home = tuple(st.home.tolist())
        self.dt = cfg.servo_period_s
        self.dt_force = cfg.force_period_s
        self.screen, self.loop, self.comp, self.legs = parts.screen, parts.loop, parts.comp, parts.legs
        self.pose_estimator, self.plate = parts.pose_estimator, parts.plate
        self.estimator, self.impedance = parts.estimator, parts.impedance
        self.port_tracker, self.machine, self.reference = parts.port_tracker, parts.machine, parts.reference
        self.gate_filter = ContactGateFilter(cfg.contact_filter_s, cfg.force_period_s)   # the Fx the gate sees
        self.undock = undock_from(cfg)      # the undock: relax, then open the latch (runtime.undock)
        # every value the tick changes, in one struct: the parts' working states as its members
        self._bind(ControllerState(
            screen=self.screen.state, legs=self.legs.state, pose=self.pose_estimator.state,
            reference=self.reference.state, impedance=self.impedance.state, estimator=self.estimator.state,
            tracker=self.port_tracker.state, machine=self.machine.state, undock=self.undock.state,
            plate=None if self.plate is None else self.plate.state, gate=self.gate_filter.state))
        # the tick's calls, bound once (a method lookup per call costs on the 2 ms budget)
        self._screen, self._predict = self.screen.screen, self.legs.predict
        self._pose_update, self._command = self.pose_estimator.update, self.legs.command
        self._leg_lengths = self.stewart.leg_lengths
        self.reset_state()

    def _refresh_decoupling(self, pose) -> None:
        """Every ``REFRESH_TICKS`` ticks (the tick counts them): D at the pose estimate if it has
        moved (kept if it cannot be computed there)."""
        self.state.decoupling_tick = 0
        dec = self.legs.decoupling
        if dec.moved(pose):
            dec.refresh(pose)

    def reset_state(self) -> None:
        """Power-up: nothing started, the port unknown, the phase machine's phase kept."""
        self.state.reset(self.machine.phase)
        self.screen.reset()
        self.pose_estimator.reset()
        self.reference.start(list(self.home))
        self.reference.safe_target = None
        l_home = self.stewart.leg_lengths(list(self.home))
        self.legs.start(l_home)
        self.state.leg_reference_m[:] = l_home
        self.port_tracker.reset()
        self.undock.reset()

    # views kept for callers of the single-class controller
    @property
    def started(self) -> bool:
        return self.state.started

    @property
    def l_ref(self) -> list:
        return self.state.leg_reference_m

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
            st = self.state
            machine = st.machine
            screen = st.screen
            fault = self._screen(m, machine.phase, st.started)
            if not st.started and (fault or self._start()):
                # nothing is commanded until a valid measurement has said where the rig is
                return self._idle(screen.t, fault or st.start_fault)
            legs = screen.legs if not fault else None
            fault = self._predict(legs) or fault or st.pending_fault
            pe = st.pose
            if not fault:
                fault = self._pose_update(legs, st.reference.ref, screen.offset, screen.vision_t, machine.phase,
                                          screen.raw, screen.t)
            cmd.fk_iterations = pe.iterations
            if not fault and pe.vision_t != st.tracked_vision_t_s and pe.vision_t == pe.vision_t:
                st.tracked_vision_t_s = pe.vision_t
                self.port_tracker.sample(pe.vision_t, pe.port, self._port_free(machine.phase))
            if not fault and self.legs.decoupling is not None:
                st.decoupling_tick += 1                   # (the refresh's countdown inline: a call saved per tick)
                if st.decoupling_tick >= REFRESH_TICKS:
                    self._refresh_decoupling(pe.pose)
            phase = self._phases(m, fault)
            cmd.advance_held = False
            if phase == _DOCKING or phase == _FOLLOWING:
                self._impedance(m, phase == _DOCKING or self.undock.mode)   # (RELAX: the undock)
            elif phase == _SAFE_STOP and ((sub := st.sub_phase) is _COMPLIANT_HOLD or sub is _COMPLIANT_WITHDRAW):
                self._compliant_stop(m)
            elif phase == _RETURNING and ((sub := st.sub_phase) is _WITHDRAWING or sub is _WITHDRAW_PENDING
                                          or sub is _COMPLIANT_WITHDRAW):
                self._withdraw(m)
            else:
                self._reference(m, phase)
            ref = st.reference.ref
            if self.plate is not None:
                self.plate.advance(ref)
            l_ref = st.leg_reference_m
            self._leg_lengths(ref, l_ref)
            st.pending_fault = self._command(l_ref, legs, screen.pressures)
            _pack6(cmd.valve_v, 0, *st.legs.valve)      # (the Command's float64 arrays, filled in place)
            _pack6(cmd.leg_reference_m, 0, *l_ref)
            cmd.phase = phase
            cmd.fault = machine.fault if phase == _SAFE_STOP else ""
            _pack6(cmd.pose_reference, 0, *ref)
            _pack6(cmd.pose_estimate, 0, *pe.pose)
        except Exception as exc:  # noqa: BLE001 - the tick must never raise
            self._fail_safe(m, f"internal error: {type(exc).__name__}: {exc}")
        return cmd

    def _reference(self, m: Measurement, phase: Phase) -> None:
        ref = self.reference
        st = self.state
        if phase == Phase.PREPARATION or phase == Phase.RETURNING:
            ref.track(self.home)
        elif phase == Phase.SAFE_STOP:
            ref.safe_stop(st.latched)
        else:
            advancing = ref.approach(st.screen.t, st.pose.pose, self._port_now(), st.screen.vision_t,
                                     self.machine.forward_allowed, self._port_speed())
            self.cmd.advance_held = not advancing and not self.machine.track_only

    def _impedance(self, m: Measurement, mode) -> None:
        """Docking (``mode`` True), following (False / FOLLOW), withdrawing (WITHDRAW): the
        Cartesian impedance at each new force sample, the reference toward it between samples."""
        tf = float(m.force_t_s)
        imp = self.impedance
        st = self.state
        ist = st.impedance
        if tf != st.force_t_prev_s:
            st.force_t_prev_s = tf
            f, pose = st.screen.force, st.pose.pose
            port = self._port_now()
            py, pz = (port[1], port[2]) if math.isfinite(port[1] + port[2]) else (ist.xc[1], ist.xc[2])
            docking = mode is True
            home = self.home
            imp.step(f, pose[0], py, pz, (home[3], home[4], home[5]), mode, port[0],
                     self._port_speed() if self.config.feedforward else (0.0, 0.0, 0.0))
            cmd = self.cmd
            cmd.force_error_n = imp.f_r[0] - f[0]
            cmd.k_e_estimate_n_per_m = self.estimator.stiffness_estimate
            cmd.x_e_estimate_m = imp.x_e_estimate_m
        self.reference.follow(ist.xc, ist.vc, self.config.follow_fraction)
