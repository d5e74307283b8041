"""Small numpy-only LTI tools: step and frequency responses, bandwidth, step metrics.

These keep python-control and scipy off the fast command paths; the tests check every one of
them against python-control.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]


def companion(num: Array, den: Array) -> tuple[Array, Array, Array, Array]:
    """Controllable canonical state space of a proper SISO num/den (descending powers)."""
    num = np.atleast_1d(np.asarray(num, dtype=float))
    den = np.atleast_1d(np.asarray(den, dtype=float))
    den = np.trim_zeros(den, "f")
    n = len(den) - 1
    if len(num) > n + 1:
        raise ValueError("improper transfer function")
    num = np.concatenate([np.zeros(n + 1 - len(num)), num]) / den[0]
    den = den / den[0]
    d = num[0]
    bnum = num[1:] - d * den[1:]
    a = np.zeros((n, n))
    a[0, :] = -den[1:]
    a[1:, :-1] = np.eye(n - 1)
    b = np.zeros((n, 1))
    b[0, 0] = 1.0
    c = bnum.reshape(1, n)
    return a, b, c, np.array([[d]])


def step_response(a: Array, b: Array, c: Array, d: Array, t: Array) -> Array:
    """Unit-step response y(t) of x' = Ax + Bu, y = Cx + Du from x(0) = 0 (SISO), exact.

    Uses the modal decomposition when A is diagonalisable, well conditioned and
    non-singular; otherwise the exact zero-order-hold recursion on a uniform grid.
    """
    t = np.asarray(t, dtype=float)
    lam, v = np.linalg.eig(a)
    if np.all(np.abs(lam) > 1e-12) and np.linalg.cond(v) < 1e8:
        vinv = np.linalg.inv(v)
        bm = vinv @ b[:, 0]
        cm = c[0, :] @ v
        # modal state: (exp(lam t) - 1)/lam * bm
        e = (np.exp(np.outer(t, lam)) - 1.0) / lam
        return (e * (cm * bm)).sum(axis=1).real + d[0, 0]
    return _step_zoh(a, b, c, d, t)


def _step_zoh(a: Array, b: Array, c: Array, d: Array, t: Array) -> Array:
    """Exact step response on a uniform grid by the zero-order-hold recursion."""
    from scipy.linalg import expm

    dt = float(t[1] - t[0])
    if not np.allclose(np.diff(t), dt, rtol=1e-9, atol=0.0):
        raise ValueError("the ZOH step response needs a uniform time grid")
    n = a.shape[0]
    m = np.zeros((n + 1, n + 1))
    m[:n, :n] = a
    m[:n, n] = b[:, 0]
    em = expm(m * dt)
    phi, gam = em[:n, :n], em[:n, n]
    x = np.zeros(n)
    y = np.empty(len(t))
    if t[0] != 0.0:
        x = expm(m * t[0])[:n, n]
    for i in range(len(t)):
        y[i] = c[0, :] @ x + d[0, 0]
        x = phi @ x + gam
    return y


def tf_freq_response(num: Array, den: Array, w: Array) -> npt.NDArray[np.complex128]:
    """G(jw) = num(jw)/den(jw) for each w [rad/s]."""
    s = 1j * np.atleast_1d(np.asarray(w, dtype=float))
    return np.polyval(num, s) / np.polyval(den, s)


def tf_step_response(num: Array, den: Array, t: Array) -> Array:
    """Unit-step response of a strictly proper num/den with distinct, non-zero poles, exact:
    y(t) = G(0) + sum_i r_i exp(p_i t) / p_i with r_i = num(p_i)/den'(p_i) (partial fractions).
    Falls back to the state-space route for repeated poles."""
    t = np.asarray(t, dtype=float)
    num = np.atleast_1d(np.asarray(num, dtype=float))
    den = np.atleast_1d(np.asarray(den, dtype=float))
    poles = np.roots(den)
    gaps = np.abs(poles[:, None] - poles[None, :])
    np.fill_diagonal(gaps, np.inf)
    scale = max(1.0, float(np.max(np.abs(poles))))
    if len(num) >= len(den) or np.min(np.abs(poles)) < 1e-12 or np.min(gaps) < 1e-6 * scale:
        return step_response(*companion(num, den), t)
    res = np.polyval(num, poles) / np.polyval(np.polyder(den), poles)
    g0 = np.polyval(num, 0.0) / np.polyval(den, 0.0)
    return (g0 + (np.exp(np.outer(t, poles)) * (res / poles)).sum(axis=1)).real


def freq_response(a: Array, b: Array, c: Array, d: Array, w: Array) -> npt.NDArray[np.complex128]:
    """G(jw) = C (jwI - A)^-1 B + D for each w [rad/s] (SISO)."""
    w = np.atleast_1d(np.asarray(w, dtype=float))
    n = a.shape[0]
    m = 1j * w[:, None, None] * np.eye(n)[None] - a[None]
    x = np.linalg.solve(m, np.broadcast_to(b, (len(w), n, 1)))
    return (c[None] @ x)[:, 0, 0] + d[0, 0]


def bandwidth_of(response, *, w_max: float = 1e6) -> float:
    """First frequency [rad/s] at which |G(jw)| falls to |G(0)|/sqrt(2) (the half-power,
    -3.0103 dB bandwidth; a third-order Butterworth loop has it exactly at omega_nc),
    for ``response(w) -> G(jw)`` on an array. A log grid brackets the first crossing and
    bisection refines it to 1e-13 relative."""
    g0 = abs(response(np.array([0.0]))[0])
    target = g0 / math.sqrt(2.0)
    grid = np.logspace(-3, math.log10(w_max), 2000)
    mag = np.abs(response(grid))
    below = np.nonzero(mag < target)[0]
    if len(below) == 0:
        return math.inf
    i = below[0]
    lo, hi = (grid[i - 1] if i > 0 else 0.0), grid[i]
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if abs(response(np.array([mid]))[0]) < target:
            hi = mid
        else:
            lo = mid
        if hi - lo <= 1e-13 * hi:
            break
    return 0.5 * (lo + hi)


def bandwidth(a: Array, b: Array, c: Array, d: Array, *, w_max: float = 1e6) -> float:
    """-3 dB bandwidth [rad/s] of a state-space SISO system (see :func:`bandwidth_of`)."""
    return bandwidth_of(lambda w: freq_response(a, b, c, d, w), w_max=w_max)


@dataclass(frozen=True)
class StepMetrics:
    """Step-response figures: overshoot [%], 10-90 % rise time [s], 2 % settling time [s]."""

    overshoot_pct: float
    rise_time_s: float
    settling_time_s: float
    final_value: float


def _crossing(t: Array, y: Array, level: float) -> float:
    idx = np.nonzero(y >= level)[0]
    if len(idx) == 0:
        return math.nan
    i = idx[0]
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (level - y[i - 1]) * (t[i] - t[i - 1]) / (y[i] - y[i - 1]))


def step_metrics(t: Array, y: Array, final_value: float, *, settle_band: float = 0.02) -> StepMetrics:
    """Overshoot, 10-90 % rise and settling (band ``settle_band`` of the final value).

    ``final_value`` is the known steady state (the DC gain), not the last sample.
    """
    yf = final_value
    overshoot = max(0.0, (float(np.max(y)) - yf) / abs(yf) * 100.0)
    rise = _crossing(t, y, 0.9 * yf) - _crossing(t, y, 0.1 * yf)
    outside = np.nonzero(np.abs(y - yf) > settle_band * abs(yf))[0]
    if len(outside) == 0:
        settle = float(t[0])
    elif outside[-1] == len(t) - 1:
        settle = math.inf
    else:
        i = outside[-1]
        # interpolate the last exit from the band
        y0, y1 = y[i] - yf, y[i + 1] - yf
        lvl = math.copysign(settle_band * abs(yf), y0)
        settle = float(t[i] + (lvl - y0) * (t[i + 1] - t[i]) / (y1 - y0)) if y1 != y0 else float(t[i + 1])
    return StepMetrics(overshoot_pct=overshoot, rise_time_s=rise, settling_time_s=settle,
                       final_value=yf)


def routh_third_order(a2: float, a1: float, a0: float) -> bool:
    """Routh-Hurwitz for s^3 + a2 s^2 + a1 s + a0: a2 > 0, a0 > 0 and a2 a1 > a0.

    Notes
    -----
    DESIGN.md erratum: the paper's eq. 40 states only a2 a1 > a0, which is not sufficient.
    """
    return bool(a2 > 0.0 and a0 > 0.0 and a2 * a1 > a0)


def zoh(a: Array, b: Array, dt: float) -> tuple[Array, Array]:
    """Exact zero-order-hold discretisation: (Phi, Gamma) with x[k+1] = Phi x[k] + Gamma u[k]
    for x' = A x + B u and u held over dt (matrix exponential of the augmented system)."""
    from scipy.linalg import expm

    a = np.atleast_2d(np.asarray(a, dtype=float))
    b = np.asarray(b, dtype=float).reshape(a.shape[0], -1)
    n, m = b.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = a
    aug[:n, n:] = b
    e = expm(aug * dt)
    return e[:n, :n], e[:n, n:]
