"""The runtime's phase step and what each phase entry does to the parts (paper §5.3), a part of
:class:`~umbilical_design.runtime.controller.Controller` (its mixin, like ``runtime.pin``: the
same state, kept apart so each file holds one purpose):

- the phase machine's inputs on this tick: the contact gate (armed only within ``[runtime]
  contact_window_m`` of contact), vision's age, the latch, home reached on the return;
- on entering docking: the force loop engages (the estimator's origin there); following: the
  impedance latches to the port; the safe stop: its retract target (``[runtime] safe_stop``),
  compliant if the pin is engaged; the return: a reset after a safe stop, withdrawing along -x
  first if the pin is engaged.
"""

from __future__ import annotations

import math

from .io import Measurement
from .phases import Phase
from .state import SubPhase

__all__ = ["AT_HOME", "PhaseEntry"]

AT_HOME = 1e-3            # |reference - home| [m, rad] and |speed| [m/s, rad/s] that count as home
_DOCKING, _FOLLOWING, _SAFE_STOP, _RETURNING = Phase.DOCKING, Phase.FOLLOWING, Phase.SAFE_STOP, Phase.RETURNING
_APPROACH = Phase.APPROACH


class PhaseEntry:
    """The Controller's phase step and phase-entry methods (see the module docstring); they use
    its ``machine``, ``screen``, ``pose_estimator``, ``reference``, ``impedance``, ``stewart``,
    ``home``, ``config``, the pin methods of ``runtime.pin`` and its ``state`` (``phase_prev``,
    ``started``, ``sub_phase``, ``stop_engaged``, ``port_x_contact_m``, ``force_t_prev_s``,
    ``latched``)."""

    def _at_home(self) -> bool:
        home, ref, vel = self.home, self.state.reference.ref, self.state.reference.vel
        return all(abs(ref[i] - home[i]) < AT_HOME and abs(vel[i]) < AT_HOME for i in range(6))

    def _phases(self, m: Measurement, fault: str) -> Phase:
        machine = self.machine
        st = self.state
        sc = st.screen
        now = st.machine.phase
        t = sc.t
        tv = sc.vision_t
        vision_ok = t - tv <= self.config.vision_timeout_s
        fx = self.gate_filter(sc.force_t_prev, sc.force[0]) if not fault else 0.0
        if now == _APPROACH and not self._contact_possible():
            fx = 0.0                      # the pins cannot touch yet: what the plate reads is no contact
        at_home = now == _RETURNING and self._at_home()
        latched = st.latched = bool(m.latched)
        pins = now == _APPROACH and self._pins_at_port()
        request, undock_fault = self._undock_step(m.request if not fault else "", latched, fault)
        fault = fault or undock_fault                 # (the undock: relax, then the latch open; runtime.undock)
        phase = machine.step(t, fault=fault, request=request, vision_ok=vision_ok,
                             contact_force_n=fx, latched=latched, at_home=at_home, pins_at_port=pins)
        if phase != _FOLLOWING:
            self.cmd.release_latch = False            # the latch is opened from the following only
        if phase != st.phase_prev:
            self._enter(phase)
            st.phase_prev = phase
        return phase

    def _enter(self, phase: Phase) -> None:
        ref = self.reference
        st = self.state
        prev = st.phase_prev
        sub = st.sub_phase
        running = prev in (_DOCKING, _FOLLOWING) or (prev == _SAFE_STOP and sub.compliant) or \
            (prev == _RETURNING and sub.withdraw_started)
        engaged = self._pin_engaged()
        st.sub_phase = SubPhase.NONE
        if phase == Phase.DOCKING:
            # the force loop engages: the estimator's origin here, the port at the contact
            self.impedance.engage(self.state.pose.pose[0], ref.ref, ref.vel)
            st.port_x_contact_m = self.state.pose.pose[0]
            st.force_t_prev_s = -math.inf
        elif phase == Phase.FOLLOWING:
            self.impedance.latch(self._port_now()[0])
        if phase in (Phase.SAFE_STOP, Phase.RETURNING, Phase.PREPARATION, Phase.APPROACH):
            ref.drop_plan()
        if phase == Phase.SAFE_STOP:
            ref.safe_target = self._retract_target()
            st.stop_engaged = engaged
            if engaged:
                self._enter_compliant_stop(running)
        elif phase == Phase.RETURNING:
            if prev == Phase.SAFE_STOP:
                st.started = False         # reset: start again from where the rig is now
                running = False
            if engaged:
                # the pin is in the hole: withdraw along -x, following the port sideways, until it is out
                st.sub_phase = SubPhase.WITHDRAW_PENDING
                if running:
                    self._start_withdraw()
                self._note("return: the pin is engaged; withdrawing along -x until it is out, no lateral motion "
                           "relative to the port")

    def _contact_possible(self) -> bool:
        """The contact gate is armed once vision puts the port within ``[runtime]
        contact_window_m`` of where contact is made -- the guide pins' tips at the port's face,
        ``[docking] pin_length_m`` ahead of the connector's -- or vision has no estimate: further
        out the plate's reading is the rest of its inertial wrench, never contact."""
        port, pose = self.state.pose.port, self.state.pose.pose
        cfg = self.config
        gap = port[0] - pose[0] - cfg.pin_reach_m
        return not gap == gap or gap < cfg.contact_window_m

    def _retract_target(self) -> list | None:
        """Where a retracting safe stop goes: the reference backed off along -x by
        ``retract_distance_m`` (at least to the pin's out position), if every leg stays inside
        the stroke there; else None (hold)."""
        cfg = self.config
        if not cfg.safe_stop_retract or not cfg.retract_distance_m > 0:
            return None
        back = list(self.state.reference.ref)
        back[0] = min(back[0] - cfg.retract_distance_m, self._pin_out_x())
        return back if self.stewart.within_stroke(self.stewart.leg_lengths(back), cfg.stroke_margin_m) else None
