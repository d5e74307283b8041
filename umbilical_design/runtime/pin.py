"""The runtime's docking moves around the guide pin and the port's motion, a part of
:class:`~umbilical_design.runtime.controller.Controller` (its mixin: the same state, kept
apart so each file stays a screenful of purpose):

- the port tracker's estimate now (eq. 45's X_d and X_d', ``impedance.port_motion``);
- whether the pin is engaged, and where it is out (``[docking] pin_length_m`` + ``[following] pin_clear_margin_m``);
- the compliant safe stop: with the pin engaged or the connector latched, the impedance keeps
  running at zero force target -- latched or the pins in the bores, following the port; the
  pins short of the bores and not latched (or ``retract``, not latched), withdrawing along -x
  until the pin is out, then holding (``hold``) or retracting (``retract``) -- and says so in
  the phase log; without a fresh force sample it holds, and says that;
- the return's withdrawal: along -x (no motion relative to the port sideways) until the pin is
  out, then home.
"""

from __future__ import annotations

import math

from .cartesian import FOLLOW, WITHDRAW
from .io import Measurement
from .phases import Phase, Transition
from .state import SubPhase
from .undock import IDLE

__all__ = ["PinAndPortMotion"]

_DOCKING, _FOLLOWING, _SAFE_STOP, _RETURNING = Phase.DOCKING, Phase.FOLLOWING, Phase.SAFE_STOP, Phase.RETURNING
_APPROACH, _PREPARATION = Phase.APPROACH, Phase.PREPARATION


class PinAndPortMotion:
    """The Controller's pin- and port-motion methods (see the module docstring); they use its
    ``port_tracker``, ``impedance``, ``reference``, ``machine``, ``screen``, ``config`` and
    ``state`` (its ``sub_phase``, ``stop_engaged``, ``port_x_contact_m``, ``latched``)."""

    def _note(self, text: str) -> None:
        """A line in the phase log that is no transition (source == target)."""
        ph = self.state.machine.phase
        self.machine.log.append(Transition(self.state.screen.t if math.isfinite(self.state.screen.t) else 0.0, ph, ph, text))

    def _port_now(self) -> list:
        """The tracked port (x, y, z) extrapolated to this tick (at most ``vision_timeout_s`` ahead
        of its last sample); NaN before a sample."""
        ts = self.state.tracker
        if ts.n == 0:
            return [math.nan] * 3
        return self.port_tracker.position(min(self.state.screen.t, ts.t + self.config.vision_timeout_s))

    def _port_speed(self) -> tuple:
        """The tracked port's speed (x, y, z) [m/s] for eq. 45's X_d' (zero before two samples,
        or once vision is older than ``vision_timeout_s``)."""
        ts = self.state.tracker
        if ts.n < 2 or self.state.screen.t - ts.t > self.config.vision_timeout_s:     # (not PortTracker.ready)
            return (0.0, 0.0, 0.0)
        v = ts.speed
        return (v[0], v[1], v[2])

    def _port_free(self, phase: Phase) -> bool:
        """The port moves free of the pins (the tracker's free discount, ``impedance.port_motion``):
        the approach, or docking or withdrawing (the return's, the retract's) with the pins' tips
        short of the bores -- in the chamfers or out of the holes (vision: the port's x less the
        connector's above ``bore_gap_m``); held by the pins in their bores or by the latch: not."""
        if phase == _APPROACH or phase == _PREPARATION:
            return True
        st = self.state
        if not self.config.pin_aware or st.latched or not (phase == _DOCKING or st.sub_phase.withdrawing):
            return False
        gap = self.state.pose.port[0] - self.state.pose.pose[0]
        return gap > self.impedance.bore_gap          # (NaN: False)

    def _pin_out_x(self) -> float:
        """The connector x [m] at which the guide pin is out of the hole, plus the margin: the
        tracked port's x (else where the force loop engaged, else the reference) less the pin."""
        px = self._port_now()[0]
        if px != px:
            x0 = self.state.port_x_contact_m
            px = x0 if x0 == x0 else self.state.reference.ref[0]
        return px - self.config.pin_out_m

    def _pins_at_port(self) -> bool:
        """The guide pins' tips at the port's face or past it (vision: the port's x less the
        connector's within ``pin_reach_m``); False without a port estimate."""
        cfg = self.config
        if not cfg.pin_aware:
            return False
        gap = self.state.pose.port[0] - self.state.pose.pose[0]
        return gap == gap and gap <= cfg.pin_reach_m

    def _pin_engaged(self) -> bool:
        """The pin in the hole: in the force loop (docking, following), latched, in the compliant
        stop or the withdrawal -- or, after a safe stop (the reset's return), further along x than
        the pin's out position. (In the approach there is no contact force yet: the gate makes
        the first one the docking.)"""
        st = self.state
        if st.phase_prev in (_DOCKING, _FOLLOWING) or st.latched:
            return True
        if st.sub_phase.compliant or st.sub_phase.withdraw_started:
            return True
        if st.phase_prev != _SAFE_STOP or not st.stop_engaged:
            return False
        px = self._port_now()[0]
        if px != px:
            px = st.port_x_contact_m
        return px == px and self.state.reference.ref[0] > px - self.config.pin_out_m

    def _pins_in_bores(self) -> bool:
        """The guide pins' tips past the chamfers, in the bores (vision: the port's x less the
        connector's at most ``bore_gap_m``, as :meth:`_port_free` judges it); False without a
        port estimate."""
        gap = self.state.pose.port[0] - self.state.pose.pose[0]
        return gap == gap and gap <= self.impedance.bore_gap

    def _enter_compliant_stop(self, running: bool) -> None:
        """The safe stop with the pin engaged: the impedance keeps running at zero force target.
        The pins' tips short of the bores (at the face, in the chamfers), not latched: it
        withdraws along -x until the pin is out, then holds (``hold``) or retracts
        (``retract``) -- a reference held there is struck by the chamfers as the port sways on,
        and one following the port sideways keeps moving with it for as long as the stop lasts
        (with vision lost it cannot follow at all). Latched, or the pins in the bores, the port
        carries the connector: the impedance follows it (``retract``, unlatched: withdrawing),
        which a leg that no longer follows its reference (a jammed valve) cannot turn into a
        withdrawal that pulls the others against the pins."""
        imp, ref, st, cfg = self.impedance, self.reference, self.state, self.config
        if not running:
            imp.start_at(ref.ref, ref.vel)
        st.force_t_prev_s = -math.inf
        if not st.latched and (cfg.safe_stop_retract or not self._pins_in_bores()):
            imp.withdraw(cfg.withdraw_speed_m_s, cfg.approach_accel_max_m_s2)
            st.sub_phase = SubPhase.COMPLIANT_WITHDRAW
            self._note("safe stop with the pin engaged: compliant (zero force target), withdrawing along -x until "
                       "the pin is out, then " + ("retracting" if cfg.safe_stop_retract else "holding"))
        else:
            st.sub_phase = SubPhase.COMPLIANT_HOLD
            imp.latch(self._port_now()[0])
            self._note("safe stop with the pin engaged: compliant, following the port at zero force target "
                       "(not holding rigidly; " + ("latched)" if st.latched else "the pins in the bores)"))

    def _start_withdraw(self) -> None:
        """The return's withdrawal begins (``WITHDRAW_PENDING`` -> ``WITHDRAWING``)."""
        imp, ref, st, cfg = self.impedance, self.reference, self.state, self.config
        if st.sub_phase != SubPhase.WITHDRAWING:
            imp.start_at(ref.ref, ref.vel)
            st.force_t_prev_s = -math.inf
        # (from the undock's relaxation: its feed-forward handed over smoothly, runtime.undock)
        imp.withdraw(cfg.withdraw_speed_m_s, cfg.approach_accel_max_m_s2, relaxed=self.undock.state.stage != IDLE)
        st.sub_phase = SubPhase.WITHDRAWING

    def _force_fresh(self, m: Measurement) -> bool:
        f = self.state.screen.force
        try:
            age = self.state.screen.t - float(m.force_t_s)
        except (TypeError, ValueError):
            return False
        return age <= self.config.force_timeout_s and math.isfinite(f[0] + f[1] + f[2] + f[3] + f[4] + f[5])

    def _compliant_stop(self, m: Measurement) -> None:
        """The compliant safe stop's tick (held rigidly instead, and logged, while the force is not fresh)."""
        ref, st = self.reference, self.state
        if not self._force_fresh(m):
            st.sub_phase = SubPhase.NONE
            self._note("compliant safe stop: no fresh force sample, holding")
            ref.safe_stop(True)
            return
        withdrawing = st.sub_phase == SubPhase.COMPLIANT_WITHDRAW
        if withdrawing and ref.ref[0] <= self._pin_out_x():
            st.sub_phase = SubPhase.NONE
            self._note(f"safe stop: the pin is out (x = {ref.ref[0]:.4f} m); "
                       + ("retracting" if self.config.safe_stop_retract else "holding"))
            ref.safe_target = self._retract_target()
            ref.safe_stop(False)
            return
        self._impedance(m, WITHDRAW if withdrawing else FOLLOW)

    def _withdraw(self, m: Measurement) -> None:
        """The return's first part, the pin engaged: -x only (relative to the port) until it is out."""
        st = self.state
        if st.sub_phase == SubPhase.WITHDRAW_PENDING:
            self._start_withdraw()
        ref = self.reference
        if ref.ref[0] <= self._pin_out_x():
            st.sub_phase = SubPhase.NONE
            self._note(f"return: the pin is out (x = {ref.ref[0]:.4f} m); returning home")
            ref.track(self.home)
            return
        self._impedance(m, WITHDRAW)
