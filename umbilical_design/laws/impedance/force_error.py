"""Steady-state force error of force-tracking impedance control (paper §4.3, eqs. 55-64).

Target impedance eq. 45 driven by the force error E = f_r - f, contact f = k_e (x - x_e) for
x >= x_e (eq. 55). In steady state k_d (x - x_d) = f_r - f, hence (vectorised in all inputs):

    e_ss = k_d / (k_d + k_e) [f_r + k_e (x_e - x_d)]              eq. 58
    k_eq = k_d k_e / (k_d + k_e)                                  eq. 59
    f_ss = f_r - e_ss = k_eq (f_r / k_d + x_d - x_e)              eq. 60
    x_d  = x_e + f_r / k_e   gives e_ss = 0                       eq. 64 (eq. 61 corrected)
    e_ss = k_d / (k_d + k_e) (k_e dx_e - dk_e f_r / k_e~)         eq. 63, x_d = x_e~ + f_r/k_e~

Notes
-----
errata (docs/errata.md): eq. 57's first term is m_d e''; eq. 61 prints x_d = f_r/k_d + x_e, which
leaves e_ss = k_d f_r (1/k_d - 1/k_e) k_e/(k_d + k_e) != 0 unless k_d = k_e; the zero-error
trajectory is x_e + f_r/k_e (as eq. 64 has). The text before eq. 62 means x_e and k_e.
dx_e = x_e - x_e~ and dk_e = k_e - k_e~ (eq. 62).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]


def equivalent_stiffness(k_d, k_e):
    """k_eq = k_d k_e / (k_d + k_e) [N/m] (eq. 59)."""
    k_d, k_e = np.asarray(k_d, float), np.asarray(k_e, float)
    return k_d * k_e / (k_d + k_e)


def steady_state_error(x_d, x_e, k_e, k_d, f_r):
    """e_ss = f_r - f_ss [N] for a constant desired position x_d [m] (eq. 58)."""
    x_d, x_e, k_e, k_d, f_r = (np.asarray(v, float) for v in (x_d, x_e, k_e, k_d, f_r))
    return k_d / (k_d + k_e) * (f_r + k_e * (x_e - x_d))


def steady_state_force(x_d, x_e, k_e, k_d, f_r):
    """Steady contact force f_ss = k_eq (f_r/k_d + x_d - x_e) [N] (eq. 60)."""
    x_d, x_e, k_e, k_d, f_r = (np.asarray(v, float) for v in (x_d, x_e, k_e, k_d, f_r))
    return equivalent_stiffness(k_d, k_e) * (f_r / k_d + x_d - x_e)


def zero_error_trajectory(x_e, k_e, f_r):
    """The desired position that makes e_ss = 0: x_d = x_e + f_r/k_e [m] (eq. 64; eq. 61 corrected)."""
    return np.asarray(x_e, float) + np.asarray(f_r, float) / np.asarray(k_e, float)


def paper_eq61_trajectory(x_e, k_d, f_r):
    """Eq. 61 as printed, x_e + f_r/k_d: kept only to show it is wrong (see module notes)."""
    return np.asarray(x_e, float) + np.asarray(f_r, float) / np.asarray(k_d, float)


def error_from_estimates(dx_e, dk_e, k_e, k_d, f_r):
    """e_ss [N] when x_d = x_e~ + f_r/k_e~ uses estimates off by dx_e [m] and dk_e [N/m] (eq. 63).

    k_e~ = k_e - dk_e must be > 0.
    """
    dx_e, dk_e, k_e, k_d, f_r = (np.asarray(v, float) for v in (dx_e, dk_e, k_e, k_d, f_r))
    k_est = k_e - dk_e
    return k_d / (k_d + k_e) * (k_e * dx_e - dk_e * f_r / k_est)


@dataclass(frozen=True)
class ForceErrorMap:
    """e_ss over a grid of estimate errors (eq. 63): rows dk_e, columns dx_e."""

    dx_e_m: Array
    dk_e_n_per_m: Array
    e_ss_n: Array
    k_e_n_per_m: float
    k_d_n_per_m: float
    f_r_n: float


def force_error_map(k_e: float, k_d: float, f_r: float, *, dx_max_m: float = 0.005,
                    dk_max_fraction: float = 0.5, n: int = 81) -> ForceErrorMap:
    """e_ss over dx_e in [-dx_max, dx_max] and dk_e in [-f, f] k_e (eq. 63)."""
    dx = np.linspace(-dx_max_m, dx_max_m, n)
    dk = np.linspace(-dk_max_fraction, dk_max_fraction, n) * k_e
    e = error_from_estimates(dx[None, :], dk[:, None], k_e, k_d, f_r)
    return ForceErrorMap(dx_e_m=dx, dk_e_n_per_m=dk, e_ss_n=e, k_e_n_per_m=k_e, k_d_n_per_m=k_d, f_r_n=f_r)
