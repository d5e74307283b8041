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
    64-point subdivisions refine it to 1e-13 relative."""
    g0 = abs(response(np.array([0.0]))[0])
    target = g0 / math.sqrt(2.0)
    grid = np.logspace(-3, math.log10(w_max), 2000)
    mag = np.abs(response(grid))
    below = np.nonzero(mag < target)[0]
    if len(below) == 0:
        return math.inf
    i = below[0]
    lo, hi = (grid[i - 1] if i > 0 else 0.0), grid[i]
    # refine the bracket 64-fold per call until 1e-13 relative
    while hi - lo > 1e-13 * hi:
        w = np.linspace(lo, hi, 65)
        m = np.abs(response(w))
        j = int(np.nonzero(m < target)[0][0])
        lo, hi = w[j - 1], w[j]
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
    Erratum (docs/errata.md): the paper's eq. 40 states only a2 a1 > a0, which is not sufficient.
    """
    return bool(a2 > 0.0 and a0 > 0.0 and a2 * a1 > a0)


class ModalStep:
    """A step response in closed form, y(t) = y_inf + sum_i k_i exp(p_i t) (distinct poles,
    none at 0), so that its extrema and level crossings can be found exactly instead of read
    off a sampled grid: the figures do not depend on a resolution.

    Build it with :meth:`from_ss` or :meth:`from_tf`; ``None`` is returned where the closed form
    does not apply (repeated or defective poles, a pole at the origin).
    """

    def __init__(self, poles: npt.NDArray[np.complex128], coeffs: npt.NDArray[np.complex128],
                 y_inf: float) -> None:
        self.poles, self.coeffs, self.y_inf = poles, coeffs, float(y_inf)
        self._sampled: tuple[Array, Array, Array] | None = None
        self._extrema: tuple[Array, Array] | None = None

    def samples(self) -> tuple[Array, Array, Array]:
        """(t, y, y') on :meth:`grid`, computed once."""
        if self._sampled is None:
            t = self.grid()
            e = np.exp(np.multiply.outer(t, self.poles))
            self._sampled = (t, self.y_inf + (e @ self.coeffs).real, (e @ (self.coeffs * self.poles)).real)
        return self._sampled

    @classmethod
    def from_ss(cls, a: Array, b: Array, c: Array, d: Array) -> "ModalStep | None":
        lam, v = np.linalg.eig(a)
        if np.any(np.abs(lam) < 1e-12) or np.linalg.cond(v) > 1e8:
            return None
        w = (c[0, :] @ v) * (np.linalg.inv(v) @ b[:, 0]) / lam
        return cls(lam, w, float((d[0, 0] - w.sum()).real))

    @classmethod
    def from_tf(cls, num: Array, den: Array, poles: npt.NDArray[np.complex128] | None = None) -> "ModalStep | None":
        num = np.atleast_1d(np.asarray(num, dtype=float))
        den = np.atleast_1d(np.asarray(den, dtype=float))
        if len(num) >= len(den):
            return None
        poles = np.roots(den) if poles is None else poles
        gaps = np.abs(poles[:, None] - poles[None, :])
        np.fill_diagonal(gaps, np.inf)
        scale = max(1.0, float(np.max(np.abs(poles))))
        if np.min(np.abs(poles)) < 1e-12 or (len(poles) > 1 and np.min(gaps) < 1e-6 * scale):
            return None
        res = np.polyval(num, poles) / np.polyval(np.polyder(den), poles)
        return cls(poles, res / poles, float(np.polyval(num, 0.0) / np.polyval(den, 0.0)))

    def __call__(self, t) -> Array:
        t = np.asarray(t, dtype=float)
        return self.y_inf + (np.exp(np.multiply.outer(t, self.poles)) @ self.coeffs).real

    def derivative(self, t) -> Array:
        t = np.asarray(t, dtype=float)
        return (np.exp(np.multiply.outer(t, self.poles)) @ (self.coeffs * self.poles)).real

    def horizon(self) -> float:
        """12 time constants of the slowest pole [s]."""
        return 12.0 / float(np.min(np.abs(self.poles.real)))

    def grid(self, t_end: float | None = None) -> Array:
        """Times that resolve every mode while it is alive: for each pole, points over 15 of its
        time constants, at least 8 per period of its oscillation and 60 in all (capped at the
        horizon). Sign changes of y' between them bracket every extremum."""
        t_end = self.horizon() if t_end is None else t_end
        parts = [np.linspace(0.0, t_end, 200)]
        for p in self.poles:
            span = min(15.0 / abs(p.real), t_end)
            periods = span * abs(p.imag) / (2.0 * math.pi)
            parts.append(np.linspace(0.0, span, int(min(60 + 8 * periods, 20000))))
        t = np.sort(np.concatenate(parts))
        # = np.unique(t), without the numpy.ma import it costs (check-gains' start-up)
        return t[np.concatenate(([True], t[1:] != t[:-1]))]

    def second_derivative(self, t) -> Array:
        t = np.asarray(t, dtype=float)
        return (np.exp(np.multiply.outer(t, self.poles)) @ (self.coeffs * self.poles**2)).real

    @staticmethod
    def _root(fn, dfn, lo, hi, iters: int = 60):
        """A sign change of ``fn`` in [lo, hi], by safeguarded Newton (a Newton step that leaves
        the bracket is replaced by bisection); vectorised over arrays of brackets."""
        lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
        flo = fn(lo)
        x = 0.5 * (lo + hi)
        for _ in range(iters):
            fx, dfx = fn(x), dfn(x)
            same = np.sign(fx) == np.sign(flo)
            lo = np.where(same, x, lo)
            flo = np.where(same, fx, flo)
            hi = np.where(same, hi, x)
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = x - fx / dfx
            ok = np.isfinite(newton) & (newton >= lo) & (newton <= hi)
            x_new = np.where(ok, newton, 0.5 * (lo + hi))
            tol = 4e-16 * np.abs(x_new) + 1e-300
            if np.all((np.abs(x_new - x) <= tol) | (hi - lo <= tol) | (fx == 0.0)):
                x = x_new
                break
            x = x_new
        return float(x) if x.ndim == 0 else x

    def extrema(self) -> tuple[Array, Array]:
        """Times and values of every local extremum over the horizon, found exactly
        (bisection on y' between grid points where it changes sign)."""
        if self._extrema is None:
            t, _, dy = self.samples()
            # sign changes of y' well above its round-off (the settled tail has none of meaning)
            noise = 1e-11 * float(np.max(np.abs(dy)))
            flips = np.sign(dy[:-1]) * np.sign(dy[1:]) < 0
            big = np.minimum(np.abs(dy[:-1]), np.abs(dy[1:])) > noise  # y'(0) = 0 is no extremum
            idx = np.nonzero(flips & big)[0]
            if len(idx) == 0:
                self._extrema = (np.zeros(0), np.zeros(0))
            else:
                times = np.atleast_1d(self._root(self.derivative, self.second_derivative, t[idx], t[idx + 1]))
                self._extrema = (times, self(times))
        return self._extrema

    def crossing(self, level: float) -> float:
        """First time y reaches ``level`` (nan if never)."""
        t, y, _ = self.samples()
        hit = np.nonzero(y >= level)[0]
        if len(hit) == 0:
            return math.nan
        i = int(hit[0])
        if i == 0:
            return 0.0
        return self._root(lambda s: self(s) - level, self.derivative, t[i - 1], t[i])

    def minimum(self, t_from: float = 0.0, t_to: float = math.inf) -> float:
        """Least y(t) for t_from <= t <= t_to (extrema found exactly, and the interval's ends)."""
        times, values = self.extrema()
        cand = [float(self(t_from)), self.y_inf if math.isinf(t_to) else float(self(t_to))]
        cand += [float(v) for tt, v in zip(times, values) if t_from <= tt <= t_to]
        return min(cand)

    def maximum(self) -> float:
        """Largest y(t) for t >= 0."""
        times, values = self.extrema()
        return max([float(self(0.0)), self.y_inf] + [float(v) for v in values])

    def metrics(self, settle_band: float = 0.02) -> StepMetrics:
        """Overshoot, 10-90 % rise and settling, each refined to machine precision by Newton."""
        yf = self.y_inf
        times, values = self.extrema()
        peak = max([float(self(0.0))] + [float(v) for v in values])
        overshoot = max(0.0, (peak - yf) / abs(yf) * 100.0)
        rise = self.crossing(0.9 * yf) - self.crossing(0.1 * yf)
        band = settle_band * abs(yf)
        outside = [tt for tt, v in zip(times, values) if abs(v - yf) > band]
        start = outside[-1] if outside else 0.0
        if abs(float(self(start)) - yf) <= band:
            settle = 0.0
        else:
            nxt = [tt for tt in times if tt > start]
            end = nxt[0] if nxt else self.horizon()
            sign = 1.0 if float(self(start)) > yf else -1.0  # y leaves the band on this side
            settle = self._root(lambda s: sign * (self(s) - yf) - band, lambda s: sign * self.derivative(s), start, end)
        return StepMetrics(overshoot_pct=overshoot, rise_time_s=rise, settling_time_s=settle, final_value=yf)
