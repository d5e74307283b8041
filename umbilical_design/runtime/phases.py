"""The docking state machine of paper §5.3: preparation -> approach -> docking -> following ->
returning, and a safe stop entered from any phase on a fault. Pure logic: no numerics."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from enum import IntEnum

from ..core.statefields import delegate
from .state_parts import PhaseMachineState


class Phase(IntEnum):
    """The docking's phases (paper §5.3) and the safe stop (§4.6).

    Attributes
    ----------
    PREPARATION, APPROACH, DOCKING, FOLLOWING, RETURNING, SAFE_STOP
        In order: at home, tracking; approaching the port (vision); in contact, the force loop
        engaged; latched, following the port; returning home; stopped on a fault.

    Examples
    --------
    >>> Phase(2).name, int(Phase.SAFE_STOP)
    ('DOCKING', 5)
    """

    PREPARATION = 0
    APPROACH = 1
    DOCKING = 2
    FOLLOWING = 3
    RETURNING = 4
    SAFE_STOP = 5


_PREPARATION, _APPROACH, _DOCKING, _FOLLOWING, _RETURNING, _SAFE_STOP = tuple(Phase)   # (module constants: the tick's
# comparisons without an attribute lookup on the enum each)


@dataclass(frozen=True)
class Transition:
    """One logged transition.

    Attributes
    ----------
    t_s
        When [s] (the tick's time).
    source, target
        The phase left and the phase entered.
    reason
        Why (the request, the fault, the condition met).

    Examples
    --------
    >>> Transition(1.5, Phase.APPROACH, Phase.SAFE_STOP, "stale force").target.name
    'SAFE_STOP'
    """

    t_s: float
    source: Phase
    target: Phase
    reason: str


@delegate("phase", "fault", "track_only", "log")
class PhaseMachine:
    """Phase logic. ``step`` takes the tick's facts and returns the phase; every transition is
    logged with its reason (the last ``log_size`` of them).

    Parameters
    ----------
    tracking_error_far_m
        y, z error below which the approach moves forward [m] (§5.3: 10 mm).
    tracking_error_near_m
        The same within ``near_distance_m`` of the port [m] (7 mm).
    near_distance_m
        Distance to the port below which the near threshold applies [m] (150 mm).
    contact_gate_n
        Contact force above which the approach becomes the docking [N].
    log_size
        Transitions kept in ``log``.
    state
        The :class:`~.state_parts.PhaseMachineState` it works in (default: its own; ``phase``,
        ``fault``, ``track_only``, ``log`` read and write it).

    Examples
    --------
    >>> pm = PhaseMachine(tracking_error_far_m=0.01, tracking_error_near_m=0.007, near_distance_m=0.15,
    ...                   contact_gate_n=0.5)
    >>> pm.forward_allowed(0.008, 0.5), pm.forward_allowed(0.008, 0.1)
    (True, False)
    >>> pm.step(0.0, fault="stale force", request="", vision_ok=True, contact_force_n=0.0, latched=False,
    ...         at_home=True).name
    'SAFE_STOP'
    """

    __slots__ = ("far", "near", "near_distance", "gate", "state")

    def __init__(self, *, tracking_error_far_m: float, tracking_error_near_m: float,
                 near_distance_m: float, contact_gate_n: float, log_size: int = 256,
                 state: PhaseMachineState | None = None) -> None:
        self.far, self.near, self.near_distance = tracking_error_far_m, tracking_error_near_m, near_distance_m
        self.gate = contact_gate_n
        self.state = ws = PhaseMachineState() if state is None else state
        ws.phase = Phase.PREPARATION
        ws.log = deque(maxlen=log_size)
        ws.fault = ""
        ws.track_only = False             # 'track' requested: the approach never moves forward (§5.2)

    def go(self, t_s: float, target: Phase, reason: str) -> None:
        ws = self.state
        if target != ws.phase:
            ws.log.append(Transition(t_s, ws.phase, target, reason))
            ws.phase = target
            if target != Phase.APPROACH:
                ws.track_only = False

    def forward_allowed(self, lateral_error_m: float, distance_m: float) -> bool:
        """§5.3: move forward when the y, z errors are below 10 mm, 7 mm within 150 mm."""
        limit = self.near if distance_m < self.near_distance else self.far
        return lateral_error_m < limit and not self.state.track_only

    def step(self, t_s: float, *, fault: str, request: str, vision_ok: bool, contact_force_n: float,
             latched: bool, at_home: bool, pins_at_port: bool = False) -> Phase:
        ws = self.state
        p = ws.phase
        if fault:
            if p != _SAFE_STOP:
                ws.fault = fault
                self.go(t_s, _SAFE_STOP, fault)
            return ws.phase
        if p == _SAFE_STOP:
            if request == "reset":
                ws.fault = ""
                self.go(t_s, _RETURNING, "reset by the operator")
            return ws.phase
        if request == "stop":
            ws.fault = "stop requested"
            self.go(t_s, _SAFE_STOP, "stop requested by the operator")
        elif p == _PREPARATION and request == "dock":
            if vision_ok:
                self.go(t_s, _APPROACH, "dock requested, target in view")
        elif p == _PREPARATION and request == "track":
            if vision_ok:
                self.go(t_s, _APPROACH, "track requested, target in view (no forward motion)")
                ws.track_only = True
        elif p == _APPROACH:
            if request == "undock":
                self.go(t_s, _RETURNING, "undock requested during the approach")
            elif contact_force_n > self.gate:
                self.go(t_s, _DOCKING, f"contact: {contact_force_n:.3g} N > gate {self.gate:g} N")
            elif pins_at_port and not ws.track_only:
                # the guide pins reach the port's face (vision): from here they may touch
                # the chamfers or the bores at any moment, which position control must not meet
                self.go(t_s, _DOCKING, "the guide pins at the port's face (vision): the force loop engages")
        elif p == _DOCKING:
            if latched:
                self.go(t_s, _FOLLOWING, "connector latched")
            elif request == "undock":
                self.go(t_s, _RETURNING, "undock requested during docking")
        elif p == _FOLLOWING:
            if request == "undock" and not latched:
                self.go(t_s, _RETURNING, "unlatched and undock requested")
        elif p == _RETURNING and at_home:
            self.go(t_s, _PREPARATION, "home reached")
        return ws.phase
