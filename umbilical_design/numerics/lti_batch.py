"""Closed-form step responses of many small SISO systems at once: poles, residues, and every
extremum found exactly, vectorised over the systems (numpy only).

The single-system counterpart is :class:`umbilical_design.numerics.lti.ModalStep`; this module does the
same per system -- the same partial fractions, the same sampling grid to bracket the zeros of
y', the same safeguarded Newton refinement -- but for a whole batch in a handful of numpy
calls, with the samples of all systems laid end to end in one flat array (``sid`` says which
system a sample belongs to). It is what makes the hydraulic contact verdict, evaluated at every
k_e point of a sweep and at every step of a bisection, cost milliseconds instead of seconds.

For each system, y(t) = y_inf + sum_i k_i exp(p_i t) (distinct poles, none at the origin).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
CArray = npt.NDArray[np.complex128]

GRID_BASE_POINTS = 200
"""Uniform samples over each system's horizon (as :meth:`lti.ModalStep.grid`)."""
GRID_MAX_PER_POLE = 20000
NEWTON_ITERATIONS = 60


def polyval_rows(coeffs: npt.NDArray, x: npt.NDArray) -> npt.NDArray:
    """Horner evaluation of row-wise polynomials: ``coeffs`` (m, k+1) descending powers,
    ``x`` (m, ...) -> (m, ...)."""
    extra = (1,) * (np.ndim(x) - 1)
    y = np.zeros_like(x, dtype=np.result_type(coeffs, x))
    for j in range(coeffs.shape[1]):
        y = y * x + coeffs[:, j].reshape((-1,) + extra)
    return y


def roots_rows(den: Array) -> CArray:
    """Roots of each row of ``den`` (m, n+1), leading coefficient non-zero: the eigenvalues of
    the companion matrices, built as :func:`numpy.roots` builds them, in one batched call."""
    m, n1 = den.shape
    n = n1 - 1
    a = np.zeros((m, n, n))
    a[:, 0, :] = -den[:, 1:] / den[:, :1]
    a[:, np.arange(1, n), np.arange(n - 1)] = 1.0
    return np.linalg.eigvals(a).astype(complex)


def polyder_rows(den: Array) -> Array:
    """Row-wise derivative of descending-power polynomials (as :func:`numpy.polyder`)."""
    n = den.shape[1] - 1
    return den[:, :-1] * np.arange(n, 0, -1)


@dataclass(frozen=True)
class BatchStep:
    """Step responses y_s(t) = y_inf[s] + sum_i coeffs[s, i] exp(poles[s, i] t) of m systems.

    ``closed_form`` marks the systems the closed form covers (all poles distinct and off the
    origin); for the others the coefficients are meaningless and the caller falls back.
    """

    poles: CArray          # (m, n)
    coeffs: CArray         # (m, n)
    y_inf: Array           # (m,)
    closed_form: npt.NDArray[np.bool_]
    half_poles: CArray     # (m, k): the real poles and one of each conjugate pair ...
    half_coeffs: CArray    # ... with that pair's coefficient doubled: y = y_inf + Re sum(half)

    @staticmethod
    def _halve(poles: CArray, coeffs: CArray) -> tuple[CArray, CArray]:
        """Real systems' poles come in exact conjugate pairs (LAPACK returns them so) with
        conjugate coefficients: c e^(pt) + conj(c) e^(conj(p) t) = 2 Re(c e^(pt)), so half the
        exponentials suffice. Unused slots get the pole -1 and coefficient 0."""
        keep = poles.imag >= 0.0
        order = np.argsort(~keep, axis=1, kind="stable")
        k = int(np.max(np.sum(keep, axis=1))) if len(poles) else 0
        hp = np.take_along_axis(poles, order, axis=1)[:, :k]
        hc = np.take_along_axis(np.where(poles.imag > 0.0, 2.0, 1.0) * coeffs, order, axis=1)[:, :k]
        used = np.take_along_axis(keep, order, axis=1)[:, :k]
        return np.where(used, hp, -1.0 + 0j), np.where(used, hc, 0j)

    @classmethod
    def from_tf(cls, num: Array, den: Array, poles: CArray | None = None) -> "BatchStep":
        """From row-wise strictly proper num (m, k) / den (m, n+1), descending powers."""
        poles = roots_rows(den) if poles is None else poles
        gaps = np.abs(poles[:, :, None] - poles[:, None, :])
        n = poles.shape[1]
        gaps[:, np.arange(n), np.arange(n)] = np.inf
        scale = np.maximum(1.0, np.max(np.abs(poles), axis=1))
        ok = np.min(np.abs(poles), axis=1) >= 1e-12
        if n > 1:
            ok &= np.min(gaps, axis=(1, 2)) >= 1e-6 * scale
        with np.errstate(divide="ignore", invalid="ignore"):
            res = polyval_rows(num, poles) / polyval_rows(polyder_rows(den), poles)
            coeffs = np.where(ok[:, None], res / poles, 0.0)
        hp, hc = cls._halve(poles, coeffs)
        return cls(poles=poles, coeffs=coeffs, y_inf=num[:, -1] / den[:, -1], closed_form=ok,
                   half_poles=hp, half_coeffs=hc)

    def horizon(self) -> Array:
        """12 time constants of each system's slowest pole [s] (as ModalStep.horizon)."""
        return 12.0 / np.min(np.abs(self.poles.real), axis=1)

    def value(self, sid: npt.NDArray[np.intp], t: Array) -> Array:
        """y_sid(t), elementwise."""
        e = np.exp(t[:, None] * self.half_poles[sid])
        return self.y_inf[sid] + (e * self.half_coeffs[sid]).real.sum(axis=1)

    def _deriv(self, sid, t, order: int) -> Array:
        p = self.half_poles[sid]
        return (np.exp(t[:, None] * p) * (self.half_coeffs[sid] * p**order)).real.sum(axis=1)

    def grid(self, rows: npt.NDArray[np.intp], t_end: Array | None = None
             ) -> tuple[npt.NDArray[np.intp], Array]:
        """Flat (sid, t) samples of the systems ``rows``, sorted by system then time: per system
        the grid of :meth:`lti.ModalStep.grid` (200 points over the horizon, and for each pole
        60 points plus 8 per period over 15 of its time constants, at most 20000). With
        ``t_end`` (one per row) only the points up to it and the first one past it are kept, so
        the brackets before t_end are those of the full grid."""
        p = self.poles[rows]
        hor = self.horizon()[rows]
        span = np.minimum(15.0 / np.abs(p.real), hor[:, None])
        periods = span * np.abs(p.imag) / (2.0 * math.pi)
        count = np.minimum(60.0 + 8.0 * periods, GRID_MAX_PER_POLE).astype(int)
        spans = np.concatenate([hor[:, None], span], axis=1).ravel()
        counts = np.concatenate([np.full((len(rows), 1), GRID_BASE_POINTS), count], axis=1).ravel()
        step = spans / np.maximum(counts - 1, 1)
        seg_sid = np.repeat(rows, p.shape[1] + 1)
        full = counts.copy()
        if t_end is not None:
            cut = np.repeat(t_end, p.shape[1] + 1)
            counts = np.minimum(counts, np.floor(cut / step).astype(int) + 2)
        total = int(counts.sum())
        seg = np.repeat(np.arange(len(counts)), counts)
        first = np.cumsum(counts) - counts
        k = np.arange(total) - first[seg]
        t = k * step[seg]
        last = k == full[seg] - 1
        t[last] = spans[seg[last]]           # linspace puts the end point exactly
        sid = seg_sid[seg]
        order = np.lexsort((t, sid))
        sid, t = sid[order], t[order]
        keep = np.ones(len(t), dtype=bool)      # a conjugate pair adds the same points twice
        keep[1:] = (sid[1:] != sid[:-1]) | (t[1:] != t[:-1])
        return sid[keep], t[keep]

    def settled_after(self, rows: npt.NDArray[np.intp]) -> Array:
        """For each row, a time after which |y(t) - y_inf| < |y_inf| for certain: each term of
        the envelope sum |k_i| exp(Re p_i t) is below |y_inf|/n from then on (0 if already)."""
        k = np.abs(self.coeffs[rows])
        n = k.shape[1]
        with np.errstate(divide="ignore"):
            t = np.log(n * k / np.abs(self.y_inf[rows])[:, None]) / np.abs(self.poles[rows].real)
        return np.maximum(np.max(t, axis=1), 0.0)

    def _newton(self, sid, lo: Array, hi: Array) -> Array:
        """Zeros of y' in the brackets [lo, hi], by safeguarded Newton (a step leaving the
        bracket is replaced by bisection), each bracket frozen once converged."""
        x = 0.5 * (lo + hi)
        flo = self._deriv(sid, lo, 1)
        active = np.ones(len(x), dtype=bool)
        for _ in range(NEWTON_ITERATIONS):
            i = np.nonzero(active)[0]
            if len(i) == 0:
                break
            s, xi = sid[i], x[i]
            fx, dfx = self._deriv(s, xi, 1), self._deriv(s, xi, 2)
            same = np.sign(fx) == np.sign(flo[i])
            lo[i] = np.where(same, xi, lo[i])
            flo[i] = np.where(same, fx, flo[i])
            hi[i] = np.where(same, hi[i], xi)
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = xi - fx / dfx
            ok = np.isfinite(newton) & (newton >= lo[i]) & (newton <= hi[i])
            x_new = np.where(ok, newton, 0.5 * (lo[i] + hi[i]))
            tol = 4e-16 * np.abs(x_new) + 1e-300
            done = (np.abs(x_new - xi) <= tol) | (hi[i] - lo[i] <= tol) | (fx == 0.0)
            x[i] = x_new
            active[i[done]] = False
        return x

    def extrema(self, rows: npt.NDArray[np.intp], t_end: Array | None = None) -> "Extrema":
        """Every local extremum of the systems ``rows`` over their horizons (or up to
        ``t_end``, one per row), found exactly."""
        sid, t = self.grid(rows, t_end)
        p, c = self.half_poles[sid], self.half_coeffs[sid]
        e = np.exp(t[:, None] * p) * c
        y = self.y_inf[sid] + e.real.sum(axis=1)
        dy = (e * p).real.sum(axis=1)
        m = len(self.y_inf)
        dmax = np.zeros(m)
        np.maximum.at(dmax, sid, np.abs(dy))
        noise = 1e-11 * dmax              # sign changes of y' well above its round-off
        same = sid[:-1] == sid[1:]
        flips = np.sign(dy[:-1]) * np.sign(dy[1:]) < 0
        big = np.minimum(np.abs(dy[:-1]), np.abs(dy[1:])) > noise[sid[:-1]]
        idx = np.nonzero(same & flips & big)[0]
        esid = sid[idx]
        times = self._newton(esid, t[idx].copy(), t[idx + 1].copy())
        return Extrema(sid=sid, t=t, y=y, ext_sid=esid, ext_t=times, ext_y=self.value(esid, times))


@dataclass(frozen=True)
class Extrema:
    """Flat samples (sid, t, y) and extrema (ext_sid, ext_t, ext_y), sorted by system then time."""

    sid: npt.NDArray[np.intp]
    t: Array
    y: Array
    ext_sid: npt.NDArray[np.intp]
    ext_t: Array
    ext_y: Array


def segment_min(m: int, sid: npt.NDArray[np.intp], values: Array, initial: Array | float = math.inf) -> Array:
    """Per-system minimum of ``values`` (one per element of ``sid``), ``initial`` where none."""
    out = np.broadcast_to(np.asarray(initial, dtype=float), (m,)).copy()
    np.minimum.at(out, sid, values)
    return out
