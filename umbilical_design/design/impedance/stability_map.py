"""Stability maps: the least zeta_d each contact verdict accepts, against kappa = k_e/k_d, for
one axis (the data of the stability-map figure).

Every boundary is computed at every kappa point of one dense log grid, all points at once: the
closed-form verdicts by a 60-step vectorised bisection, the hydraulic-servo contact verdict --
exact per point (:mod:`.servo_contact`) -- by a vectorised bracket-and-bisect (a coarse
pass, then every point from its interpolation) to better than 0.1 %. The margins at the top of the axis's range (kappa_max = k_e_max/k_d) are computed at
that kappa exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import numpy.typing as npt

from . import servo_contact as sc
from . import stability as st

Array = npt.NDArray[np.float64]

MAP_POINTS = 300
HYDRAULIC_POINTS = 150        # the hydraulic boundary: 150 exact points (log-spaced) over the same kappa span
COARSE_POINTS = 16            # first pass of the hydraulic boundary, then every map point
Z_MIN, Z_MAX = 1e-6, 2.0**14  # the hydraulic boundary is searched within these zeta_d


@dataclass(frozen=True)
class StabilityMap:
    """zeta_d boundaries against kappa = k_e/k_d for one axis (for the stability-map plot).

    Each boundary is the least zeta_d passing that verdict at that kappa (NaN: none found).
    ``at_kappa_max`` holds the same four boundaries at kappa_max = k_e_max/k_d, in the order
    eq54, frequency, contact_ideal, contact_hydraulic."""

    spec: Any
    kappa: Array
    eq54: Array
    frequency: Array
    contact_ideal: Array
    kappa_servo: Array
    contact_hydraulic: Array
    kappa_max: float = math.nan
    at_kappa_max: tuple[float, float, float, float] = (math.nan,) * 4

    @property
    def zeta_d(self) -> float:
        """The design's zeta_d = b_d / (2 sqrt(m_d k_d)) [1]."""
        s = self.spec
        return s.b_d / (2.0 * math.sqrt(s.m_d * s.k_d))


def _vector_min_zeta(ok: Callable[[Array], npt.NDArray[np.bool_]], kappa: Array, zeta_hi: float = 200.0,
                     iters: int = 60) -> Array:
    lo = np.zeros_like(kappa)
    hi = np.full_like(kappa, zeta_hi)
    feasible = ok(hi)
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        good = ok(mid)
        hi = np.where(good, mid, hi)
        lo = np.where(good, lo, mid)
    first = ok(np.zeros_like(kappa))
    return np.where(feasible, np.where(first, 0.0, hi), np.nan)


def _log_bracket_bisect(ok: Callable[[Array, npt.NDArray[np.intp]], npt.NDArray[np.bool_]], guess: Array,
                        factor: float, expansions: int, bisections: int) -> Array:
    """Least z with ok(z) per point (ok monotone in z): a bracket [guess/factor, guess*factor]
    widened by factor^2 per round where it does not hold, then ``bisections`` geometric
    bisections, every point at once. NaN where even Z_MAX fails; 0 where z = Z_MIN and z = 0 pass."""
    n = len(guess)
    everyone = np.arange(n)
    lo, hi = np.maximum(guess / factor, Z_MIN), np.minimum(guess * factor, Z_MAX)
    hi_ok, lo_ok = ok(hi, everyone), ok(lo, everyone)
    for _ in range(expansions):
        up, down = np.nonzero(~hi_ok & (hi < Z_MAX))[0], np.nonzero(lo_ok & (lo > Z_MIN))[0]
        if len(up) == 0 and len(down) == 0:
            break
        lo[up], hi[down] = hi[up], lo[down]     # the failing top is a lower end, the passing bottom an upper
        hi[up] = np.minimum(hi[up] * factor**2, Z_MAX)
        lo[down] = np.maximum(lo[down] / factor**2, Z_MIN)
        if len(up):
            hi_ok[up] = ok(hi[up], up)
        if len(down):
            lo_ok[down] = ok(lo[down], down)
        hi_ok[down], lo_ok[up] = True, False
    for _ in range(bisections):
        mid = np.sqrt(lo * hi)
        good = ok(mid, everyone)
        hi, lo = np.where(good, mid, hi), np.where(good, lo, mid)
    out = np.where(hi_ok, hi, np.nan)
    floor = np.nonzero(lo_ok)[0]                 # passes even at Z_MIN
    if len(floor):
        out[floor] = np.where(ok(np.zeros(len(floor)), floor), 0.0, Z_MIN)
    return out


def hydraulic_min_zeta(spec: Any, servo: Any, kappa: Array, coarse: int = COARSE_POINTS) -> Array:
    """Least zeta_d keeping contact through ``servo`` at each kappa (NaN: none up to Z_MAX).

    First on ``coarse`` log-spaced kappa points from zeta_d = 1 (the bracket doubles and halves
    until it holds); then at every kappa from the coarse curve's log-log interpolation, within
    a bracket of +-20 % widened where needed. Each point ends with geometric bisection to
    0.15 % relative or better; the verdict itself is exact per point (:mod:`.servo_contact`)."""
    scale = 2.0 * math.sqrt(spec.m_d * spec.k_d)

    def verdict(kap: Array) -> Callable[[Array, npt.NDArray[np.intp]], npt.NDArray[np.bool_]]:
        ke = kap * spec.k_d
        return lambda z, i: sc.contact_ok(servo, spec.m_d, z * scale, spec.k_d, ke[i], spec.b_e, spec.m_e)

    k_coarse = np.geomspace(kappa.min(), kappa.max(), min(coarse, len(kappa)))
    z_coarse = _log_bracket_bisect(verdict(k_coarse), np.ones(len(k_coarse)), 2.0, 12, 12)
    good = np.isfinite(z_coarse) & (z_coarse > 0)
    if np.count_nonzero(good) < 2:
        return _log_bracket_bisect(verdict(kappa), np.ones(len(kappa)), 2.0, 12, 12)
    guess = np.exp(np.interp(np.log(kappa), np.log(k_coarse[good]), np.log(z_coarse[good])))
    return _log_bracket_bisect(verdict(kappa), guess, 1.2, 12, 8)


def stability_map(spec: Any, servo: Any | None, *, n: int = MAP_POINTS,
                  n_servo: int = HYDRAULIC_POINTS) -> StabilityMap:
    """Boundaries of every verdict over kappa from 1e-2 to 10 x the range's top, ``n`` points
    (``n_servo`` for the hydraulic one), and the four boundaries at kappa_max."""
    with np.errstate(all="ignore"):       # extreme parameters: NaN boundaries, no warnings
        return _stability_map(spec, servo, n=n, n_servo=n_servo)


def _stability_map(spec: Any, servo: Any | None, *, n: int, n_servo: int) -> StabilityMap:
    k_top = spec.k_e_max / spec.k_d
    kmax = max(10.0 * k_top, 10.0)
    kappa = np.geomspace(1e-2, kmax, n)
    both = np.append(kappa, k_top)          # the last point: kappa_max itself
    ke = both * spec.k_d
    scale = 2.0 * math.sqrt(spec.m_d * spec.k_d)

    def freq_ok(z):
        return st.frequency_margin(spec.m_d, z * scale, spec.k_d, ke, spec.b_e, spec.m_e) >= 0

    def ideal_ok(z):
        return st.contact_min_ideal(spec.m_d, z * scale, spec.k_d, ke, spec.b_e, spec.m_e) >= -st.CONTACT_TOLERANCE

    eq54 = st.eq54_min_zeta(ke, spec.k_d)
    freq = _vector_min_zeta(freq_ok, both)
    ideal = _vector_min_zeta(ideal_ok, both)
    kappa_s = np.append(np.geomspace(1e-2, kmax, n_servo), k_top)
    hyd = hydraulic_min_zeta(spec, servo, kappa_s) if servo is not None else np.full(len(kappa_s), np.nan)
    return StabilityMap(spec=spec, kappa=kappa, eq54=eq54[:-1], frequency=freq[:-1], contact_ideal=ideal[:-1],
                        kappa_servo=kappa_s[:-1], contact_hydraulic=hyd[:-1], kappa_max=float(k_top),
                        at_kappa_max=(float(eq54[-1]), float(freq[-1]), float(ideal[-1]), float(hyd[-1])))
