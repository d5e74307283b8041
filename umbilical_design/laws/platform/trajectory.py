"""Quintic approach trajectory (paper eqs. 84-87) and its minimum duration.

Eq. 87 moves z from z0 to 0 in a time dt with zero velocity and acceleration at both ends:

    z(t) = z0 + (0 - z0) (10 s^3 - 15 s^4 + 6 s^5),   s = (t - t0)/dt.

Erratum (docs/errata.md): dt is the motion's duration, not the control period. Peak |z'| =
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
        the acceleration cubic are at the real roots of their derivatives, or at the ends.
        Plain floats (no numpy): the runtime calls this while re-planning inside its tick."""
        c0, c1, c2, c3, c4, c5 = self.coeffs
        vel = (c1, 2 * c2, 3 * c3, 4 * c4, 5 * c5)          # z', ascending powers of tau
        acc = _derivative(vel)
        T = self.duration_s
        out = []
        for poly in (vel, acc):
            cand = [0.0, T, *real_roots_in(_derivative(poly), 0.0, T)]
            out.append(max(abs(_horner(poly, t)) for t in cand))
        return out[0], out[1]

    def replan(self, t_s: float, z1: float, *, v_max_m_s: float, a_max_m_s2: float) -> "Quintic":
        """A new quintic from the current state at ``t_s`` to the moved target ``z1``, ending at
        rest, with the shortest duration (doubling, then bisection to 100 ppm on the exact
        peaks) that keeps |z'| <= v_max and |z''| <= a_max. If the current speed or
        acceleration already exceed a limit, that limit is relaxed to the current value. If
        no duration up to 16x the rest-to-rest minimum keeps within the limits (the state is
        at a limit and accelerating outwards: a C^2 path must overshoot it a little), the
        duration on a geometric grid with the smallest excess is used."""
        z, v, a = self.state(t_s)
        v_lim = max(v_max_m_s, abs(v))
        a_lim = max(a_max_m_s2, abs(a))

        def excess(T: float) -> float:
            pv, pa = Quintic.between(t_s, T, z, z1, v, a).peaks()
            return max(pv / v_lim, pa / a_lim)

        t_min = max(min_duration_s(z1 - z, v_max_m_s, a_max_m_s2), 1e-3)
        hi = t_min
        while excess(hi) > 1 + 1e-12:
            hi *= 2.0
            if hi > 16.0 * t_min:
                grid = [t_min * 2.0 ** (k / 4.0) for k in range(-8, 17)]
                best = min(grid, key=excess)
                return Quintic.between(t_s, best, z, z1, v, a)
        lo = hi / 2.0
        while hi - lo > 1e-4 * hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if excess(mid) <= 1 + 1e-12 else (mid, hi)
        return Quintic.between(t_s, hi, z, z1, v, a)

def _horner(c, t: float) -> float:
    """sum c[k] t^k (c ascending)."""
    r = 0.0
    for a in reversed(c):
        r = r * t + a
    return r


def _derivative(c) -> tuple[float, ...]:
    return tuple(k * c[k] for k in range(1, len(c)))


def real_roots_in(c, lo: float, hi: float) -> list[float]:
    """The real roots in [lo, hi] of the polynomial sum c[k] t^k (c ascending), to machine
    precision: the roots of its derivative (recursively) split [lo, hi] into monotone pieces,
    each holding at most one root, found by Newton's method safeguarded by bisection."""
    n = len(c) - 1
    while n > 0 and c[n] == 0.0:
        n -= 1
    c = c[:n + 1]
    if n <= 0:
        return []
    if n == 1:
        r = -c[0] / c[1]
        return [r] if lo <= r <= hi else []
    if n == 2:
        return [r for r in _quadratic_roots(c[0], c[1], c[2]) if lo <= r <= hi]
    dc = _derivative(c)
    pts = [lo, *real_roots_in(dc, lo, hi), hi]
    # values at the piece ends; one within rounding of zero (|f| <= 1e-13 sum |c_k t^k|) is a root
    vals = []
    for t in pts:
        f = _horner(c, t)
        scale = _horner([abs(a) for a in c], abs(t))
        vals.append(0.0 if abs(f) <= 1e-13 * scale else f)
    roots = []
    for i in range(len(pts) - 1):
        a, b, fa, fb = pts[i], pts[i + 1], vals[i], vals[i + 1]
        if fa == 0.0:
            if not roots or roots[-1] != a:
                roots.append(a)
        elif fa * fb < 0.0:
            roots.append(_monotone_root(c, dc, a, b, fa))
    if vals[-1] == 0.0 and (not roots or roots[-1] != hi):
        roots.append(hi)
    return roots


def _quadratic_roots(c0: float, c1: float, c2: float) -> list[float]:
    """Real roots of c0 + c1 t + c2 t^2 (c2 != 0), ascending, without cancellation."""
    disc = c1 * c1 - 4.0 * c2 * c0
    if disc < 0.0:
        return []
    q = -0.5 * (c1 + math.copysign(math.sqrt(disc), c1))
    if q == 0.0:
        return [0.0]
    r1, r2 = q / c2, c0 / q
    return sorted((r1, r2))


def _monotone_root(c, dc, a: float, b: float, fa: float) -> float:
    """The root in (a, b) of a polynomial monotone there with f(a) = fa and f(b) of the other sign."""
    x = 0.5 * (a + b)
    for _ in range(100):
        f = _horner(c, x)
        if f == 0.0:
            return x
        if (f < 0.0) == (fa < 0.0):
            a = x
        else:
            b = x
        d = _horner(dc, x)
        nx = x - f / d if d != 0.0 else 0.5 * (a + b)
        if not a < nx < b:
            nx = 0.5 * (a + b)
        if abs(nx - x) <= 1e-11 * max(abs(x), abs(b - a)) or b - a <= 1e-15 * max(abs(a), abs(b)):
            return nx
        x = nx
    return x
