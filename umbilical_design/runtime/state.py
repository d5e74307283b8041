"""The runtime controller's state: everything its tick changes, in one struct
(``Controller.state``) -- the controller's own fields, with the sub-phases of the safe stop and
the return as an explicit enum beside the phase machine's phase, and each part's working state
(``runtime.state_parts``) as a named member (``state.legs``, ``state.pose``, ...). The parts keep
their coefficients and read and write their working values through these members; the tick
reads the :class:`~.config.RuntimeConfig` and this struct only. A deep copy of it is a snapshot:
:meth:`~.controller.Controller.restore` puts one into a controller built from the same file.

Each field's metadata gives its unit and meaning (:func:`field_table`, :func:`part_tables`).
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, fields, is_dataclass
from enum import IntEnum

from ..core.statefields import state_field as _f, state_rows
from .io import Command
from .phases import Phase
from .state_parts import (DecouplingState, EstimatorState, GateState, ImpedanceState, LegServoState, PhaseMachineState, PlateState,
                          PoseEstimatorState, ReferenceState, ScreenState, TrackerState, UndockState)

__all__ = ["ControllerState", "SubPhase", "field_table", "part_tables"]


class SubPhase(IntEnum):
    """What the controller does inside the safe stop and the return when the pin is engaged.

    Attributes
    ----------
    NONE
        The phase's own law (rigid hold or retract in the safe stop; home in the return).
    COMPLIANT_HOLD
        Safe stop, the pin engaged (or latched): the impedance keeps running at zero force
        target, following the port.
    COMPLIANT_WITHDRAW
        Safe stop, the pin engaged, ``[runtime] safe_stop = "retract"`` and not latched: the
        impedance withdraws along -x until the pin is out (then the retract, ``NONE``).
    WITHDRAW_PENDING
        Return with the pin engaged: the withdrawal along -x is to start on the next tick
        (entered from a phase whose impedance was not running).
    WITHDRAWING
        Return's withdrawal along -x (no lateral motion relative to the port) until the pin is
        out (then home, ``NONE``).

    Examples
    --------
    >>> SubPhase.COMPLIANT_WITHDRAW.compliant, SubPhase.COMPLIANT_WITHDRAW.withdrawing
    (True, True)
    >>> SubPhase.WITHDRAW_PENDING.withdraw_started
    False
    """

    NONE = 0
    COMPLIANT_HOLD = 1
    COMPLIANT_WITHDRAW = 2
    WITHDRAW_PENDING = 3
    WITHDRAWING = 4

    @property
    def compliant(self) -> bool:
        """The safe stop's impedance is running."""
        return self is SubPhase.COMPLIANT_HOLD or self is SubPhase.COMPLIANT_WITHDRAW

    @property
    def withdrawing(self) -> bool:
        """A withdrawal along -x is under way or pending."""
        return self is SubPhase.COMPLIANT_WITHDRAW or self is SubPhase.WITHDRAW_PENDING or self is SubPhase.WITHDRAWING

    @property
    def withdraw_started(self) -> bool:
        """The withdrawal's impedance is running."""
        return self is SubPhase.COMPLIANT_WITHDRAW or self is SubPhase.WITHDRAWING


@dataclass(slots=True, kw_only=True)
class ControllerState:
    """Everything the tick changes: the controller's own fields, then each part's working state.

    Attributes
    ----------
    (every field)
        Its unit and meaning are the field's metadata (:func:`field_table`; a part's members
        field by field: :func:`part_tables`; the tables in ``docs/runtime.md``).

    Examples
    --------
    >>> s = ControllerState()
    >>> s.started, s.sub_phase.name, s.leg_reference_m
    (False, 'NONE', [0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    """

    started: bool = _f("-", "a valid measurement has said where the rig is (the start done)", False)
    start_fault: str = _f("-", "why the start failed (no pose has the measured legs), or ''", "")
    pending_fault: str = _f("-", "the watchdog's fault, reported on the next tick, or ''", "")
    phase_prev: Phase = _f("-", "the phase of the last tick (a change runs the phase's entry)", Phase.PREPARATION)
    sub_phase: SubPhase = _f("-", "the safe stop's and the return's sub-phase (SubPhase)", SubPhase.NONE)
    stop_engaged: bool = _f("-", "the safe stop began with the pin engaged", False)
    port_x_contact_m: float = _f("m", "the connector's x when the force loop engaged (NaN: not yet)", math.nan)
    force_t_prev_s: float = _f("s", "the stamp of the force sample the impedance last stepped on (-inf: none)",
                               -math.inf)
    latched: bool = _f("-", "the measurement's latch, this tick", False)
    tracked_vision_t_s: float = _f("s", "the vision stamp last given to the port tracker (NaN: none)", math.nan)
    decoupling_tick: int = _f("ticks", "ticks since D(q)'s pose was last checked (0 .. REFRESH_TICKS - 1)", 0)
    leg_reference_m: list = _f("m", "the six leg-length references of this tick", factory=lambda: [0.0] * 6)
    # the parts' working states (runtime.state_parts), one member each
    screen: ScreenState = _f("-", "the measurement screen's (ScreenState)", factory=ScreenState)
    legs: LegServoState = _f("-", "the leg servos' (LegServoState)", factory=LegServoState)
    pose: PoseEstimatorState = _f("-", "the pose estimator's (PoseEstimatorState)", factory=PoseEstimatorState)
    reference: ReferenceState = _f("-", "the reference generator's (ReferenceState)", factory=ReferenceState)
    impedance: ImpedanceState = _f("-", "the Cartesian impedance's (ImpedanceState)", factory=ImpedanceState)
    estimator: EstimatorState = _f("-", "the adaptive estimator's (EstimatorState)", factory=EstimatorState)
    tracker: TrackerState = _f("-", "the port tracker's (TrackerState)", factory=TrackerState)
    machine: PhaseMachineState = _f("-", "the phase machine's (PhaseMachineState)", factory=PhaseMachineState)
    undock: UndockState = _f("-", "the undock sequence's (UndockState)", factory=UndockState)
    plate: PlateState | None = _f("-", "the plate compensation's (PlateState; None: the contact sensor)", None)
    gate: GateState = _f("-", "the contact gate filter's (GateState)", factory=GateState)
    command: Command = _f("-", "the command the tick fills and returns (its force-loop figures held between force "
                          "samples)", factory=Command)

    def reset(self, phase: Phase) -> None:
        """Power-up: nothing started, the port unknown; ``phase``: the phase machine's (kept)."""
        self.started = False
        self.start_fault = ""
        self.pending_fault = ""
        self.phase_prev = phase
        self.sub_phase = SubPhase.NONE
        self.stop_engaged = False
        self.port_x_contact_m = math.nan
        self.tracked_vision_t_s = math.nan


def field_table() -> list[tuple[str, str, str]]:
    """(name, unit, meaning) of every :class:`ControllerState` field, in order."""
    return state_rows(ControllerState)


PART_TYPES = {"screen": ScreenState, "legs": LegServoState, "pose": PoseEstimatorState, "reference": ReferenceState,
              "impedance": ImpedanceState, "estimator": EstimatorState, "tracker": TrackerState,
              "machine": PhaseMachineState, "undock": UndockState, "plate": PlateState, "gate": GateState}
"""The member of :class:`ControllerState` each part's state is, and its type."""


def part_tables() -> list[tuple[str, str, list[tuple[str, str, str]]]]:
    """(path in the state, type name, its rows (name, unit, meaning)) of every part's state and
    of the structs nested in them (``pose.tracker``, ``plate.model``, ...), in order."""
    out = []

    def walk(path: str, cls) -> None:
        out.append((path, cls.__name__, state_rows(cls)))
        for f in fields(cls):
            sub = _nested(cls, f)
            if sub is not None:
                walk(f"{path}.{f.name}", sub)

    for name, cls in PART_TYPES.items():
        walk(name, cls)
    return out


def _nested(cls, f):
    """The state dataclass the field ``f`` of ``cls`` holds (its default's type, or the optional
    member's), or None."""
    if f.default_factory is not MISSING and isinstance(f.default_factory, type) and is_dataclass(f.default_factory):
        return f.default_factory
    return _OPTIONAL.get((cls, f.name))


_OPTIONAL = {(LegServoState, "decoupling"): DecouplingState}
