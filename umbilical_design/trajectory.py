"""Quintic approach trajectory (paper eqs. 84-87) and its minimum duration.

Eq. 87 moves z from z0 to 0 in a time dt with zero velocity and acceleration at both ends:

    z(t) = z0 + (0 - z0) (10 s^3 - 15 s^4 + 6 s^5),   s = (t - t0)/dt.

Erratum (DESIGN.md): dt is the motion's duration, not the control period. Peak |z'| =
1.875 |z0|/dt at the midpoint, peak |z''| = (10/sqrt(3)) |z0|/dt^2 at s = 1/2 -+ sqrt(3)/6, so
the shortest motion within v_max and a_max is, in closed form,

    dt_min = max(1.875 |z0| / v_max, sqrt(5.7735 |z0| / a_max)).

Jerk steps at both ends (+-60 z0/dt^3). When the target moves, :meth:`Quintic.replan` starts
a new quintic from the current position, velocity and acceleration, so the reference stays
twice continuously differentiable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

PEAK_SPEED = 1.875                   # max |s'| of 10 s^3 - 15 s^4 + 6 s^5 on [0, 1]
PEAK_ACCEL = 10.0 / math.sqrt(3.0)   # max |s''|


def min_duration_s(distance_m: float, v_max_m_s: float, a_max_m_s2: float) -> float:
    """Shortest rest-to-rest quintic over ``distance_m`` within v_max and a_max [s]."""
    d = abs(distance_m)
    return max(PEAK_SPEED * d / v_max_m_s, math.sqrt(PEAK_ACCEL * d / a_max_m_s2))


@dataclass(frozen=True)
class Quintic:
    """z(t) = sum c_k (t - t0)^k for t0 <= t <= t0 + duration; held at the end value after."""

    t0_s: float
    duration_s: float
    coeffs: tuple[float, float, float, float, float, float]

    @classmethod
    def between(cls, t0_s: float, duration_s: float, z0: float, z1: float, v0: float = 0.0,
                a0: float = 0.0, v1: float = 0.0, a1: float = 0.0) -> "Quintic":
        """The quintic meeting position, velocity and acceleration at both ends (eqs. 84-86
        with general boundary values; eq. 87 is the case v0 = a0 = v1 = a1 = 0, z1 = 0)."""
        if not duration_s > 0:
            raise ValueError(f"duration_s = {duration_s!r}: must be > 0")
        T = duration_s
        c0, c1, c2 = z0, v0, a0 / 2.0
        h = z1 - (c0 + c1 * T + c2 * T * T)
        hv = v1 - (c1 + 2 * c2 * T)
        ha = a1 - 2 * c2
        c3 = (10 * h - 4 * hv * T + 0.5 * ha * T * T) / T**3
        c4 = (-15 * h + 7 * hv * T - ha * T * T) / T**4
        c5 = (6 * h - 3 * hv * T + 0.5 * ha * T * T) / T**5
        return cls(t0_s, T, (c0, c1, c2, c3, c4, c5))

    @classmethod
    def approach(cls, t0_s: float, z0: float, *, v_max_m_s: float, a_max_m_s2: float) -> "Quintic":
        """Eq. 87 from z0 to 0 in the shortest time the limits allow."""
        return cls.between(t0_s, max(min_duration_s(z0, v_max_m_s, a_max_m_s2), 1e-9), z0, 0.0)

    def state(self, t_s: float) -> tuple[float, float, float]:
        """(z, z', z'') at t."""
        tau = min(max(t_s - self.t0_s, 0.0), self.duration_s)
        c0, c1, c2, c3, c4, c5 = self.coeffs
        z = c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * (c4 + tau * c5))))
        if t_s - self.t0_s >= self.duration_s:
            v1 = c1 + tau * (2 * c2 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5)))
            return z, 0.0 if abs(v1) < 1e-12 else v1, 0.0
        v = c1 + tau * (2 * c2 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5)))
        a = 2 * c2 + tau * (6 * c3 + tau * (12 * c4 + tau * 20 * c5))
        return z, v, a

    @property
    def end_s(self) -> float:
        return self.t0_s + self.duration_s

    def peaks(self) -> tuple[float, float]:
        """Exact (max |z'|, max |z''|) over the motion: the extrema of the velocity quartic and
        the acceleration cubic are at the real roots of their derivatives, or at the ends."""
        import numpy as np

        c0, c1, c2, c3, c4, c5 = self.coeffs
        v = np.array([5 * c5, 4 * c4, 3 * c3, 2 * c2, c1])      # z', descending powers
        a = np.polyder(v)
        out = []
        for poly in (v, a):
            cand = [0.0, self.duration_s]
            for r in np.roots(np.polyder(poly)) if len(poly) > 1 else []:
                if abs(r.imag) < 1e-9 * max(1.0, abs(r.real)) and 0.0 <= r.real <= self.duration_s:
                    cand.append(float(r.real))
            out.append(max(abs(float(np.polyval(poly, t))) for t in cand))
        return out[0], out[1]

    def replan(self, t_s: float, z1: float, *, v_max_m_s: float, a_max_m_s2: float) -> "Quintic":
        """A new quintic from the current state at ``t_s`` to the moved target ``z1``, ending at
        rest, with the shortest duration (doubling, then bisection on the exact peaks) that
        keeps |z'| <= v_max and |z''| <= a_max. If the current speed or acceleration already
        exceed the limits, the limits are held from the first instant after it."""
        z, v, a = self.state(t_s)
        v_lim = max(v_max_m_s, abs(v))
        a_lim = max(a_max_m_s2, abs(a))

        def within(T: float) -> bool:
            pv, pa = Quintic.between(t_s, T, z, z1, v, a).peaks()
            return pv <= v_lim * (1 + 1e-12) and pa <= a_lim * (1 + 1e-12)

        hi = max(min_duration_s(z1 - z, v_max_m_s, a_max_m_s2), 1e-3)
        while not within(hi):
            hi *= 2.0
            if hi > 1e4:
                break
        lo = hi / 2.0
        while hi - lo > 1e-6 * hi:      # the shortest duration to 1 ppm
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if within(mid) else (mid, hi)
        return Quintic.between(t_s, hi, z, z1, v, a)
