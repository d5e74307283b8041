"""The working state of :class:`~umbilical_design.laws.platform.forward_tracker.ForwardTracker`, the
runtime's tick-by-tick forward kinematics (a struct its owner may hold: the runtime controller's
state)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...core.statefields import state_field as _f

__all__ = ["ForwardTrackerState"]


@dataclass(slots=True, kw_only=True)
class ForwardTrackerState:
    """:class:`~umbilical_design.laws.platform.forward_tracker.ForwardTracker`'s working values; the fields' metadata give
    their units and meaning."""

    pose: list = _f("m | rad", "the pose solved on the last tick (x, y, z, roll, pitch, yaw)", factory=lambda: [0.0] * 6)
    prev: list = _f("m | rad", "the pose of the tick before (the extrapolation's second point)",
                    factory=lambda: [0.0] * 6)
    jinv: list | None = _f("m/m | rad/m", "J0^-1, the inverse Jacobian kept from an earlier pose, row by row (None: "
                           "to compute)", None)
    iterations: int = _f("-", "the chord iterations of the last tick", 0)
    refreshes: int = _f("-", "J0^-1 recomputations so far", 0)
    residual_m: float = _f("m", "the last iterate's largest leg-length error", math.inf)
