"""The runtime when its laws are not running, a part of
:class:`~umbilical_design.runtime.controller.Controller` (its mixin, like ``runtime.pin``):

- the start, from the first valid measurement (and again after a reset): the pose by full
  Newton from home, the reference there at rest, the observer on the measured legs -- so
  power-up away from home is no step;
- before the start: the valves closed and the reason reported;
- the fail-safe of the tick's exception handler: the safe stop, the valves closed.
"""

from __future__ import annotations

import math

import numpy as np

from .io import Command, Measurement
from .phases import Phase

__all__ = ["Standby"]


class Standby:
    """The Controller's start, idle and fail-safe methods (see the module docstring); they use
    its ``screen``, ``stewart``, ``pose_estimator``, ``reference``, ``legs``, ``plate``,
    ``machine``, ``cmd`` and its ``state`` (``started``, ``start_fault``, ``pending_fault``)."""

    def _start(self) -> bool:
        """Initialise from the first valid measurement (and again after a reset): the pose by
        full Newton from home, the reference there at rest, the observer on the measured legs.
        Returns True (and sets ``start_fault``) if the legs have no pose."""
        legs = self.state.screen.legs
        r = self.stewart.forward(np.array(legs), self.stewart.home, tol_m=1e-9, max_iter=50)
        if not r.converged:
            self.state.start_fault = f"no platform pose has these leg lengths (residual {r.residual_m:.3g} m)"
            return True
        q = r.pose.tolist()
        self.pose_estimator.start(q)
        self.reference.start(q)
        self.legs.start(legs)
        if self.plate is not None:
            self.plate.start(q)
        self.gate_filter.reset()
        if self.legs.decoupling is not None:
            self.legs.decoupling.refresh(q)
        st = self.state
        st.pending_fault = ""
        st.started = True
        st.start_fault = ""
        return False

    def _idle(self, t: float, reason: str) -> Command:
        """Before the start: the valves closed and the reason reported. At power-up the phase
        machine is not touched (nothing has moved, there is nothing to stop); after a reset a
        fault stops it again."""
        cmd = self.cmd
        cmd.valve_v[:] = 0.0
        cmd.advance_held = False
        if reason and self.state.machine.phase not in (Phase.PREPARATION, Phase.SAFE_STOP):
            self.machine.fault = reason
            self.machine.go(t if math.isfinite(t) else 0.0, Phase.SAFE_STOP, reason)
        cmd.phase = self.state.machine.phase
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
        cmd.release_latch = False        # (the latch stays as it is)
        cmd.advance_held = False
