"""Classical stability margins of a SISO loop from its frequency response (numpy only).

The loop L(jw) is sampled on a log grid; every crossing of |L| = 1 (gain crossover) and of
the unwrapped phase through -180 deg + k 360 deg (phase crossover) is bracketed there and
refined by bisection to 1e-12 relative. The margins are the least over the crossings, as
python-control's ``stability_margins`` reports them (the tests compare the two).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import numpy.typing as npt

Response = Callable[[npt.NDArray[np.float64]], npt.NDArray[np.complex128]]


@dataclass(frozen=True)
class Margins:
    """Gain margin [dB] at the phase crossover [rad/s], phase margin [deg] at the gain
    crossover [rad/s]; inf (and nan frequency) where the curve never crosses."""

    gain_margin_db: float
    phase_crossover_rad_s: float
    phase_margin_deg: float
    gain_crossover_rad_s: float


def _refine(fn: Callable[[npt.NDArray[np.float64]], npt.NDArray[np.float64]], lo: float, hi: float) -> float:
    """A sign change of fn in [lo, hi] by bisection (in log w) to 1e-12 relative."""
    f_lo = fn(np.array([lo]))[0]
    while hi - lo > 1e-12 * hi:
        mid = math.sqrt(lo * hi)
        f_mid = fn(np.array([mid]))[0]
        if np.sign(f_mid) == np.sign(f_lo):
            lo, f_lo = mid, f_mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


def stability_margins(loop: Response, w_min: float, w_max: float, n: int = 4000) -> Margins:
    """Margins of ``loop`` (L(jw) for an array of w [rad/s]) over [w_min, w_max]."""
    w = np.geomspace(w_min, w_max, n)
    g = loop(w)
    phase0 = np.unwrap(np.angle(g))

    def mag_db(x):
        return 20.0 * np.log10(np.abs(loop(x)))

    def phase_deg(x):
        # unwrapped consistently with the grid: continue from the nearest grid sample
        i = np.clip(np.searchsorted(w, x), 0, n - 1)
        p = np.angle(loop(x))
        return np.degrees(p + 2 * np.pi * np.round((phase0[i] - p) / (2 * np.pi)))

    pm, wg = math.inf, math.nan
    db = 20.0 * np.log10(np.abs(g))
    for i in np.nonzero(np.sign(db[:-1]) * np.sign(db[1:]) < 0)[0]:
        wc = _refine(mag_db, w[i], w[i + 1])
        m = float(phase_deg(np.array([wc]))[0]) + 180.0
        m = (m + 180.0) % 360.0 - 180.0
        if abs(m) < abs(pm):
            pm, wg = m, wc
    gm, wp = math.inf, math.nan
    shifted = np.degrees(phase0) + 180.0
    k = np.floor(shifted / 360.0)
    for i in np.nonzero(k[:-1] != k[1:])[0]:
        level = 360.0 * max(k[i], k[i + 1])
        wc = _refine(lambda x: phase_deg(x) + 180.0 - level, w[i], w[i + 1])
        m = -float(mag_db(np.array([wc]))[0])
        if abs(m) < abs(gm):
            gm, wp = m, wc
    return Margins(gain_margin_db=gm, phase_crossover_rad_s=wp, phase_margin_deg=pm, gain_crossover_rad_s=wg)
