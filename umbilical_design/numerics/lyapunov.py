"""The stationary covariance of a stable discrete linear system, P = A P A^T + B B^T (the
discrete Lyapunov equation), by Smith's doubling: how white noise through a sampled loop
settles (the leg observer's command noise, the coupled loop's noise path)."""

from __future__ import annotations

import numpy as np

from .stacks import map_stack

__all__ = ["stationary_covariance"]


def stationary_covariance(a: np.ndarray, bbt: np.ndarray, *, max_doublings: int = 60) -> np.ndarray:
    """P = sum_k A^k BB^T A^kT, the solution of P = A P A^T + BB^T for a stable A, by Smith's
    doubling (P <- P + A P A^T, A <- A^2): numpy only, and well-behaved whatever the state
    scaling (the legs' l'' is 1e5 times l). ``a``, ``bbt`` may be stacks (..., n, n): a stack
    (N x n x n) is split over the CPUs (``numerics.stacks``), each slice doubled until its own
    steps fall below 1e-16 of its entries. All entries inf when A is not stable (for a stack:
    when any matrix is not)."""
    if a.ndim == 3 and bbt.ndim == 3 and len(a) == len(bbt):
        p = map_stack(lambda x, q: _smith(x, q, max_doublings), a, bbt)
        return p if np.all(np.isfinite(p)) else np.full_like(p, np.inf)
    return _smith(a, bbt, max_doublings)


def _smith(a: np.ndarray, bbt: np.ndarray, max_doublings: int) -> np.ndarray:
    p, ak = bbt.copy(), a.copy()
    for _ in range(max_doublings):
        step = ak @ p @ np.swapaxes(ak, -1, -2)
        p = p + step
        if not np.all(np.isfinite(p)):
            break
        if np.all(np.abs(step) <= 1e-16 * np.abs(p) + 1e-300):
            return p
        ak = ak @ ak
    return np.full_like(p, np.inf)
