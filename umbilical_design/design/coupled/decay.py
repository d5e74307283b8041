"""The coupled loop's decay-rate bound: every closed-loop pole decays at least as fast as
sigma_min, -Re(s) >= sigma_min [rad/s]; for the sampled loop the continuous equivalent of its
z-plane poles, -ln|z| / T.

The least damping ratio alone does not bound a real pole: a real pole has damping 1 however
slow it is, and a mode with a time constant of a second sits one small change of the plant
from instability while the damping criterion reads it as ideal.

The requirement: a disturbance on a leg must die out at least as fast as the runtime's
watchdog forgets it. The watchdog averages, over ``[runtime] watchdog_s`` (first order), the
fraction of ticks a leg is further than ``leg_error_max_m`` from its reference and faults on a
sustained fraction; a mode with a time constant longer than that averaging time keeps a
disturbed leg off its reference for longer than the watchdog looks back, where a leg that is
recovering and one that is diverging look alike. So sigma_min = 1 / watchdog_s (4 rad/s on the
shipped rig's 0.25 s).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

DECAY_REQUIREMENT = "1 / [runtime] watchdog_s: a leg's disturbance dies out within the watchdog's averaging time"
"""What sigma_min is derived from, in words (check messages and reports)."""


def required_decay_rate_rad_s(plant) -> float:
    """sigma_min [rad/s] of ``plant`` (module docstring): 1 / ``[runtime] watchdog_s``."""
    return 1.0 / float(plant.runtime.watchdog_s)


def decay_rate(poles: npt.NDArray[np.complex128]) -> float:
    """The least decay rate -Re(s) [rad/s] of continuous poles (negative: a pole grows; inf for none)."""
    p = np.asarray(poles)
    return float(np.min(-p.real)) if p.size else math.inf


def sampled_decay_rate(z_poles: npt.NDArray[np.complex128], dt_s: float) -> float:
    """The least continuous-equivalent decay rate -ln|z| / T [rad/s] of z-plane poles of a loop
    sampled every ``dt_s`` (a pole at z = 0 decays in one step: inf)."""
    z = np.asarray(z_poles)
    if not z.size:
        return math.inf
    r = float(np.max(np.abs(z)))
    return math.inf if r == 0.0 else -math.log(r) / dt_s
