"""The approach's port following at §5.2's speeds, designed: the port tracker's free discount
chosen by a bounded scalar optimiser (``scipy.optimize.minimize_scalar``) on the cheap chain
model (``sim.tracking_chain``), against the floor of any causal tracker
(``design.tracking_floor``).

The criterion: the largest |port - platform| in y and z after convergence (§5.3's 10 mm far
threshold, ``[limits] tracking_error_far_m``), over ``seeds`` runs of the chain with the rig's
vision noise and dropouts (``[sensors]``) -- the same seeds at every trial, so the objective is a
deterministic function of the discount. The requirement the result is judged by: within 1 mm of
the floor, or at most the far threshold, whichever is larger.

What the chain leaves out (the legs' nonlinearity, the capture-time pose) the closed-loop run
checks (``simulate-docking --scenario tracking``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar

from ..design.tracking_floor import PortReversal, TrackingFloor, tracking_floor
from ..runtime.config import RuntimeConfig
from .tracking_chain import port_wave, simulate_chain

__all__ = ["TrackingDesign", "design_tracking", "chain_max_error", "FLOOR_ALLOWANCE_M", "DISCOUNT_BOUNDS",
           "SECTION_5_2_SPEEDS_M_S"]

SECTION_5_2_SPEEDS_M_S = (0.1, 0.08)
"""§5.2's sway speeds in y and z [m/s] (amplitude 100 mm)."""

FLOOR_ALLOWANCE_M = 1e-3
"""The requirement's allowance over the floor [m]: within 1 mm of it, or the far threshold."""

DISCOUNT_BOUNDS = (1e-3, 0.9)
"""The free discount's search interval: theta in (0, 1) is the critically damped alpha-beta
filter (0: the newest frame and the last chord, 1: never updates)."""


@dataclass(frozen=True)
class TrackingDesign:
    """The chosen free discount and its figures (SI; per lateral axis y, z): the floors with every
    frame in and with one lost (its sample one period older), the target (1 mm over the lost-frame
    floor or the far threshold, the larger), the chain's max error at the choice and before it."""

    free_discount: float
    criterion: str
    floors: tuple[TrackingFloor, ...]
    lost_frame_floors: tuple[TrackingFloor, ...]
    target_m: float
    chain_max_m: tuple[float, ...]
    chain_max_before_m: tuple[float, ...]
    before_discount: float
    evaluations: int

    @property
    def ok(self) -> bool:
        return max(self.chain_max_m) <= self.target_m

    def to_json(self) -> dict[str, Any]:
        return {"free_tracker_discount": self.free_discount, "criterion": self.criterion,
                "target_m": self.target_m, "floors": [f.to_json() for f in self.floors],
                "lost_frame_floors": [f.to_json() for f in self.lost_frame_floors],
                "chain_max_error_m": list(self.chain_max_m), "chain_max_error_before_m": list(self.chain_max_before_m),
                "free_tracker_discount_before": self.before_discount, "evaluations": self.evaluations, "ok": self.ok}


def _reversals(plant: Any, speeds, accel_m_s2: float, amplitude_m: float) -> tuple[PortReversal, ...]:
    return tuple(PortReversal.from_plant(plant, axis, v, accel_m_s2, amplitude_m) for axis, v in zip((1, 2), speeds))


def vision_noise_m(plant: Any, range_m: float) -> float:
    """The lateral noise [m] of a vision fix at ``range_m`` [m]: the target centre's noise
    (``[sensors] vision_noise_px``) over the focal length, times the range (eqs. 4-6, small angles)."""
    return plant.sensors.vision_noise_px / plant.vision.focal_length_px * range_m


def _corner_s(rev: PortReversal) -> float:
    """The start [s] of the wave's second corner (the first after the chain's settling): the
    rounded wave's speed turns from 3 A / v on, over tau = 2 v / a."""
    return 3.0 * rev.amplitude_m / rev.speed_m_s


def chain_max_error(cfg: RuntimeConfig, revs, *, period_s: float, latency_s: float, noise_m: float, seeds,
                    free_discount: float, paths=None, tracker: str = "alpha-beta") -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(the largest chain error [m] per axis with one frame lost at the worst moment of a
    reversal, vision noise-free; the largest over ``seeds`` with the vision noise, no frame
    lost) at ``free_discount`` (``tracker``: ``simulate_chain``'s). One reversal is run (to 0.6 s past the second corner's end); the
    frame lost is each of those captured from 0.1 s before that corner to 0.2 s past its end."""
    worst, noisy = [], []
    for k, rev in enumerate(revs):
        tau = 2.0 * rev.speed_m_s / rev.accel_m_s2
        c0 = _corner_s(rev)
        dur = c0 + tau + 0.6
        path = None if paths is None else paths[k][: int(round(dur / cfg.servo_period_s))]
        kw = dict(vision_period_s=period_s, latency_s=latency_s, free_discount=free_discount, port=path, duration_s=dur,
                  tracker=tracker)
        starts = np.arange(c0 - 0.1, c0 + tau + 0.2, period_s)
        worst.append(max(simulate_chain(cfg, rev, lost_s=((a, a + period_s - 1e-9),), **kw).max_m for a in starts))
        noisy.append(max(simulate_chain(cfg, rev, noise_m=noise_m, seed=s, **kw).max_m for s in seeds))
    return tuple(worst), tuple(noisy)


def design_tracking(gains: Any, *, speeds=SECTION_5_2_SPEEDS_M_S, reversal_accel_m_s2: float = 1.0,
                    amplitude_m: float = 0.1, range_m: float = 0.6, seeds=(0, 1, 2, 3),
                    tracker: str = "alpha-beta") -> TrackingDesign:
    """Choose ``[following] free_tracker_discount`` for the §5.2 sway (``speeds`` in y, z [m/s],
    reversing at ``reversal_accel_m_s2``, +-``amplitude_m``) on a verified gain file's runtime
    configuration and rig (module docstring). ``range_m``: the camera-to-port distance [m] the
    vision noise is taken at (the tracking scenario's port 0.2 m ahead of {P}, the camera 0.4 m
    behind it). ``tracker``: the chain's (``simulate_chain``; 'alpha-beta-gamma' is not the
    runtime's: its figures say what an acceleration estimate would give).

    The criterion is the larger of two: one frame lost at the worst moment of a reversal (the rig
    loses ``[sensors] vision_dropout`` of its frames: over a run of tens of reversals one falls in
    a corner), and the vision noise with every frame in."""
    plant = gains.plant
    cfg = RuntimeConfig.from_gain_file(gains)
    period = 1.0 / gains.rates.vision_hz
    latency = plant.sensors.vision_latency_s
    noise = vision_noise_m(plant, range_m)
    revs = _reversals(plant, speeds, reversal_accel_m_s2, amplitude_m)
    longest = max(_corner_s(r) + 2.0 * r.speed_m_s / r.accel_m_s2 + 0.6 for r in revs)
    t = np.arange(int(round(longest / cfg.servo_period_s)) + 1) * cfg.servo_period_s
    paths = [port_wave(r, t) for r in revs]
    floors = tuple(tracking_floor(r, period, latency) for r in revs)
    lost = tuple(tracking_floor(r, period, latency + period) for r in revs)
    target = max(max(f.max_m for f in lost) + FLOOR_ALLOWANCE_M, gains.limits.tracking_error_far_m)
    kw = dict(period_s=period, latency_s=latency, noise_m=noise, seeds=seeds, paths=paths, tracker=tracker)
    calls = [0]

    def worst(theta: float) -> tuple[float, ...]:
        calls[0] += 1
        a, b = chain_max_error(cfg, revs, free_discount=theta, **kw)
        return tuple(max(x, y) for x, y in zip(a, b))

    res = minimize_scalar(lambda th: max(worst(th)), bounds=DISCOUNT_BOUNDS, method="bounded",
                          options={"xatol": 2e-3})
    theta, best = float(res.x), float(res.fun)
    lo = DISCOUNT_BOUNDS[0]         # the bounded search never tries its ends: the lower, where the lag is least
    if max(worst(lo)) <= best:
        theta = lo
    crit = (f"least max lateral error after convergence in the chain model ({tracker}; y, z at {speeds[0] * 1e3:g}, "
            f"{speeds[1] * 1e3:g} mm/s: the larger of one frame lost at a reversal's worst moment and "
            f"{len(seeds)} seeds of the rig's vision noise)")
    if math.isclose(theta, lo):
        crit += "; at the search's lower end (the newest frame and the last chord: vision's lag, not its noise, sets it)"
    return TrackingDesign(free_discount=theta, criterion=crit, floors=floors, lost_frame_floors=lost, target_m=target,
                          chain_max_m=worst(theta), chain_max_before_m=worst(cfg.free_tracker_discount),
                          before_discount=cfg.free_tracker_discount, evaluations=calls[0])
