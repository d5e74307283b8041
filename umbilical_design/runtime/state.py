"""The runtime controller's own state: what its tick changes beyond its parts' internal states,
in one struct (``Controller.state``), with the sub-phases of the safe stop and the return as an
explicit enum beside the phase machine's phase.

The parts (screen, leg servos, pose estimator, reference, impedance, port tracker, undock
sequence, phase machine) each keep their own few lists and numbers; ``docs/runtime.md`` lists
them. Each field's metadata gives its unit and meaning (:func:`field_table`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from enum import IntEnum

from .phases import Phase

__all__ = ["ControllerState", "SubPhase", "field_table"]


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


def _f(unit: str, doc: str, default=None, factory=None):
    meta = {"unit": unit, "doc": doc}
    if factory is not None:
        return field(default_factory=factory, metadata=meta)
    return field(default=default, metadata=meta)


@dataclass(slots=True, kw_only=True)
class ControllerState:
    """Everything the controller's own steps change tick to tick (its parts keep theirs).

    Attributes
    ----------
    (every field)
        Its unit and meaning are the field's metadata (:func:`field_table`; the table in
        ``docs/runtime.md``).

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
    return [(f.name, f.metadata["unit"], f.metadata["doc"]) for f in fields(ControllerState)]
