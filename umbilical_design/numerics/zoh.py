"""Exact zero-order-hold discretisation, the one module of it: ``zoh`` for a small,
well-conditioned system (numpy's eigen-decomposition, SciPy's exponential as the fallback) and
``zoh_stack`` for a stack of systems whose A dt is far from normal (numpy's scaled Taylor
exponential)."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .stacks import map_stack

Array = npt.NDArray[np.float64]

__all__ = ["expm_taylor", "zoh", "zoh_stack"]


def zoh(a: Array, b: Array, dt: float) -> tuple[Array, Array]:
    """Exact zero-order-hold discretisation: (Phi, Gamma) with x[k+1] = Phi x[k] + Gamma u[k]
    for x' = A x + B u and u held over dt. A diagonalisable, well-conditioned, non-singular A
    is done by its eigen-decomposition with numpy alone (so the runtime needs no SciPy);
    otherwise by SciPy's matrix exponential of the augmented system."""
    a = np.atleast_2d(np.asarray(a, dtype=float))
    b = np.asarray(b, dtype=float).reshape(a.shape[0], -1)
    lam, v = np.linalg.eig(a)
    if np.linalg.cond(v) < 1e6:
        vinv = np.linalg.inv(v)
        x = lam * dt
        e = np.exp(x)
        small = np.abs(x) < 1e-6
        # (e^x - 1)/lam, with its series dt (1 + x/2 + x^2/6) where x is tiny (lam = 0: an integrator)
        safe = np.where(small, 1.0, lam)
        f = np.where(small, dt * (1.0 + x / 2.0 + x * x / 6.0), (e - 1.0) / safe)
        phi = (v * e) @ vinv
        gam = (v * f) @ (vinv @ b)
        return phi.real, gam.real
    from scipy.linalg import expm

    return _zoh_expm(a, b, dt, expm)


def _zoh_expm(a: Array, b: Array, dt: float, expm) -> tuple[Array, Array]:
    n, m = b.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = a
    aug[:n, n:] = b
    e = expm(aug * dt)
    return e[:n, :n], e[:n, n:]


def expm_taylor(a: Array, *, terms: int = 14, norm: float | None = None) -> Array:
    """Matrix exponential by scaling and squaring of a Taylor series (numpy only: check-gains and
    place-poles load no SciPy). The coupled plant's A dt is far from normal (the valve's
    w_v^2 ~ 1.6e6 next to unit entries), which defeats the eigen-decomposition :func:`zoh` tries
    first; scaling to ||A|| / 2^s <= 0.5 makes the 14-term series exact to rounding (its
    remainder 0.5^15 / 15! ~ 2e-17). ``a`` may be a stack (..., n, n): one scaling for the stack
    (the largest norm's, or ``norm`` when given: a slice of a stack scaled as the whole one). The series is summed by Paterson and Stockmeyer's scheme: the powers
    X^2 ... X^b once (b ~ sqrt(terms)), then a Horner recursion in X^b whose coefficients are
    polynomials of degree < b in X (sums of those powers): 2 sqrt(terms) matrix products in
    place of ``terms``, the same series."""
    a = np.asarray(a, dtype=float)
    if norm is None:
        norm = float(np.max(np.sum(np.abs(a), axis=-1))) if a.size else 0.0
    s = max(0, int(np.ceil(np.log2(norm / 0.5)))) if norm > 0.5 else 0
    x = a / (2.0**s)
    eye = np.eye(a.shape[-1])
    coef = [1.0]
    for k in range(1, terms + 1):
        coef.append(coef[-1] / k)                     # 1 / k!
    b = max(1, int(round(math.sqrt(terms))))
    powers = [None, x]                                # powers[j] = X^j, j = 1 .. b
    for _ in range(2, b + 1):
        powers.append(powers[-1] @ x)

    def block(lo: int) -> Array:
        """sum_{j < b, lo + j <= terms} coef[lo + j] X^j."""
        out = coef[lo] * eye + np.zeros_like(x)
        for j in range(1, min(b, terms - lo + 1)):
            out = out + coef[lo + j] * powers[j]
        return out

    starts = list(range(0, terms + 1, b))             # the series as sum_i block(i b) (X^b)^i
    out = block(starts[-1])
    for lo in reversed(starts[:-1]):
        out = out @ powers[b] + block(lo)
    for _ in range(s):
        out = out @ out
    return out


def zoh_stack(a: Array, b: Array, dt_s: float) -> tuple[Array, Array]:
    """Exact zero-order hold (Phi, Gamma) through the augmented exponential
    (:func:`expm_taylor`, numpy only), for a stack of systems: ``a`` (..., n, n), ``b`` (..., n, m)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n, m = a.shape[-1], b.shape[-1]
    aug = np.zeros(a.shape[:-2] + (n + m, n + m))
    aug[..., :n, :n], aug[..., :n, n:] = a * dt_s, b * dt_s
    if aug.ndim < 3 or not aug.size:
        e = expm_taylor(aug)
    else:                                   # split over the CPUs, scaled as one stack
        norm = float(np.max(np.sum(np.abs(aug), axis=-1)))
        flat = aug.reshape((-1,) + aug.shape[-2:])
        e = map_stack(lambda x: expm_taylor(x, norm=norm), flat).reshape(aug.shape)
    return e[..., :n, :n], e[..., :n, n:]
