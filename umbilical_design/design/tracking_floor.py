"""The floor of the approach's lateral tracking (paper §5.2): the least error with which any
causal tracker on the declared vision can hold a port that reverses as declared.

The port's motion, per lateral axis: the target simulator's slideway at a constant speed ``v``,
reversing to ``-v`` at a constant acceleration ``a`` (a parabolic corner of ``2 v / a`` s), seen
through the port's compliant mount (``[docking]`` port_mass, mount_stiffness, mount_damping: a
second-order response of natural frequency ``w_n`` and damping ``zeta``; ``w_n`` = inf: the port
is the slideway). Vision samples the port every ``T`` s; a sample reaches the tracker ``L`` s
after its capture, with its capture stamp (so its age, ``L`` to ``L + T``, is known).

Assumptions (stated, the floor holds only under them):

- the tracker knows the whole motion model -- the speed, the corner's shape, the mount -- except
  when a reversal begins (the onset): the wave's period is not used (a real port's sway has none);
- vision is noise-free: noise only adds (an estimator on noisy samples can be run on noise-free
  ones with noise added, so the noise-free least error bounds the noisy one from below);
- the platform meets whatever its reference asks (the reference's acceleration limit and the
  servo's lag are the chain's, judged by the cheap chain model, ``sim.tracking_chain``: here only
  :attr:`TrackingFloor.peak_accel_m_s2` is reported against the limit).

Derivation. Let ``d(u)`` be how far the port has left its constant-speed line ``u`` s after an
onset (``d(u) = a u^2 / 2`` for ``w_n`` = inf while ``u < 2 v / a``). At time ``t`` the newest
sample the tracker holds was captured at ``t_k``, ``t - t_k`` in ``[L, L + T)``. Every sample up to
``t_k`` is the same whether the onset came at any ``t0`` in ``(t_k, t]`` or not yet, so the port's
position at ``t`` is known only to lie in ``[p(t) - d(t - t_k), p(t)]`` (``d`` growing on
``[0, L + T]``): the best estimate, the interval's middle, errs by at most ``d(t - t_k) / 2``;
no estimate errs less for all onsets. The least achievable maximum error is therefore::

    e_max = d(L + T) / 2            (= a (L + T)^2 / 4 without the mount)

The RMS floor: a tracker exact on constant-speed stretches (the best on the overwhelmingly likely
hypothesis) still errs by ``d(u)`` from each onset until the first sample after it arrives, ``u``
in ``[0, T - phi + L)`` with the onset's phase ``phi`` uniform over ``[0, T)``; averaged over the
wave (two reversals per period ``4 A / v``)::

    e_rms^2 = (2 / P) (1 / T) int_0^T int_0^{T - phi + L} d(u)^2 du dphi

The oracle-delayed tracker (:func:`oracle_delayed_errors`: the port's true position and speed at
each capture, extrapolated at constant speed to the tick) is the model-free reference: its
maximum error ``max d_lin`` (``a (L + T)^2 / 2`` without the mount, twice the floor) is what a
tracker that knows nothing of the corner's shape reaches at best.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["PortReversal", "TrackingFloor", "tracking_floor", "reversal_path", "oracle_delayed_errors",
           "FLOOR_GRID_S"]

FLOOR_GRID_S = 1e-4
"""The time grid [s] the reversal's path is integrated on (the mount's 22 rad/s and the 25 Hz
vision are resolved 2 800 and 400 times over)."""


@dataclass(frozen=True, kw_only=True)
class PortReversal:
    """One lateral axis' declared motion (SI): slideway speed ``speed_m_s`` and reversal
    acceleration ``accel_m_s2``, sway amplitude ``amplitude_m`` (the period 4 A / v), and the
    mount's natural frequency ``mount_wn_rad_s`` (inf: rigid) and damping ratio ``mount_zeta``."""

    speed_m_s: float
    accel_m_s2: float
    amplitude_m: float
    mount_wn_rad_s: float = math.inf
    mount_zeta: float = 1.0

    @classmethod
    def from_plant(cls, plant: Any, axis: int, speed_m_s: float, accel_m_s2: float,
                   amplitude_m: float) -> "PortReversal":
        """The reversal of axis ``axis`` (1 = y, 2 = z) on a plant's port mount ([docking])."""
        d = plant.docking
        m, k, c = float(d.port_mass[axis]), float(d.mount_stiffness[axis]), float(d.mount_damping[axis])
        wn = math.sqrt(k / m)
        return cls(speed_m_s=speed_m_s, accel_m_s2=accel_m_s2, amplitude_m=amplitude_m,
                   mount_wn_rad_s=wn, mount_zeta=c / (2.0 * math.sqrt(k * m)))


def reversal_path(rev: PortReversal, duration_s: float, dt_s: float = FLOOR_GRID_S) -> tuple[np.ndarray, ...]:
    """(t, deviation from the constant-speed line, port speed) [s, m, m/s] on a grid of
    ``dt_s`` from an onset at t = 0 (the port at constant speed +v before it, the slideway's
    speed ramping to -v at the declared acceleration, then constant), through the mount.

    Examples
    --------
    >>> t, d, v = reversal_path(PortReversal(speed_m_s=0.1, accel_m_s2=1.0, amplitude_m=0.1), 0.1)
    >>> round(float(d[500]), 9)          # a t^2 / 2 at 50 ms
    0.00125
    """
    n = int(round(duration_s / dt_s)) + 1
    t = np.arange(n) * dt_s
    v, a = rev.speed_m_s, rev.accel_m_s2
    tau = 2.0 * v / a
    # the slideway's deviation from the line x = v t: -a t^2 / 2 on the corner, then a ramp at -2 v
    base = np.where(t < tau, -0.5 * a * t * t, -0.5 * a * tau * tau - 2.0 * v * (t - tau))
    base_rate = np.where(t < tau, -a * t, -2.0 * v)
    if not math.isfinite(rev.mount_wn_rad_s):
        return t, -base, v + base_rate
    wn, z = rev.mount_wn_rad_s, rev.mount_zeta
    # the mount: x'' = wn^2 (b - x) + 2 z wn (b' - x'), in deviations (zero before the onset);
    # RK4 on the grid with the base's acceleration piecewise constant (its kink falls on a node)
    acc_b = np.where(t < tau, -a, 0.0)
    x = np.zeros(n)
    xd = np.zeros(n)
    for i in range(n - 1):
        h = dt_s
        tb, tbd, ab = base[i], base_rate[i], acc_b[i]

        def f(s, xx, vv):
            bb = tb + tbd * s + 0.5 * ab * s * s
            bd = tbd + ab * s
            return vv, wn * wn * (bb - xx) + 2.0 * z * wn * (bd - vv)

        k1 = f(0.0, x[i], xd[i])
        k2 = f(0.5 * h, x[i] + 0.5 * h * k1[0], xd[i] + 0.5 * h * k1[1])
        k3 = f(0.5 * h, x[i] + 0.5 * h * k2[0], xd[i] + 0.5 * h * k2[1])
        k4 = f(h, x[i] + h * k3[0], xd[i] + h * k3[1])
        x[i + 1] = x[i] + h / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        xd[i + 1] = xd[i] + h / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return t, -x, v + xd


@dataclass(frozen=True)
class TrackingFloor:
    """The floor of one axis (SI): ``max_m`` the least achievable max |error| (module
    docstring), ``rms_m`` the RMS floor, ``oracle_max_m`` / ``oracle_rms_m`` the oracle-delayed
    tracker's figures (the model-free reference), ``peak_accel_m_s2`` the port's peak
    acceleration (through the mount: what the platform must match), the inputs."""

    max_m: float
    rms_m: float
    oracle_max_m: float
    oracle_rms_m: float
    peak_accel_m_s2: float
    period_s: float
    latency_s: float
    reversal: PortReversal

    def to_json(self) -> dict[str, Any]:
        r = self.reversal
        return {"floor_max_m": self.max_m, "floor_rms_m": self.rms_m, "oracle_max_m": self.oracle_max_m,
                "oracle_rms_m": self.oracle_rms_m, "port_peak_accel_m_s2": self.peak_accel_m_s2,
                "vision_period_s": self.period_s, "vision_latency_s": self.latency_s,
                "port_speed_m_s": r.speed_m_s, "port_reversal_accel_m_s2": r.accel_m_s2,
                "sway_amplitude_m": r.amplitude_m, "mount_wn_rad_s": r.mount_wn_rad_s, "mount_zeta": r.mount_zeta}


def _span_s(rev: PortReversal, period_s: float, latency_s: float) -> float:
    """How long after an onset the reversal's path is needed: the corner, the mount's ringing
    down to 1 % (4.6 / (zeta w_n)), and one frame's age beyond."""
    ring = 4.6 / (rev.mount_zeta * rev.mount_wn_rad_s) if math.isfinite(rev.mount_wn_rad_s) else 0.0
    return 2.0 * rev.speed_m_s / rev.accel_m_s2 + ring + 2.0 * (period_s + latency_s)


def oracle_delayed_errors(rev: PortReversal, period_s: float, latency_s: float, phases: int = 40,
                          dt_s: float = FLOOR_GRID_S) -> np.ndarray:
    """The oracle-delayed tracker's errors [m] (true minus estimate) over one reversal, for
    ``phases`` onset phases across a frame: at each grid time, the newest capture it holds is
    the latest ``t_k`` with ``t_k + latency <= t``; its estimate is the true position plus the
    true speed times the age. Rows: phases; columns: the grid from the onset."""
    t, d, vel = reversal_path(rev, _span_s(rev, period_s, latency_s), dt_s)
    pos = rev.speed_m_s * t - d                 # the port, its line through 0 at the onset
    out = np.empty((phases, len(t)))
    for j in range(phases):
        # captures at t_k = -phi + k T (phi in [0, T)): the last one at or before t - latency
        phi = period_s * j / phases
        k = np.floor((t - latency_s + phi) / period_s + 1e-12)
        tk = k * period_s - phi
        ik = np.clip(np.round(tk / dt_s).astype(int), None, len(t) - 1)
        before = ik < 0                         # before the onset: the constant-speed line
        p_k = np.where(before, rev.speed_m_s * tk, pos[np.maximum(ik, 0)])
        v_k = np.where(before, rev.speed_m_s, vel[np.maximum(ik, 0)])
        out[j] = pos - (p_k + v_k * (t - tk))
    return out


def tracking_floor(rev: PortReversal, period_s: float, latency_s: float,
                   dt_s: float = FLOOR_GRID_S) -> TrackingFloor:
    """The tracking floor of one axis for vision every ``period_s`` [s], ``latency_s`` [s] late
    (module docstring).

    Examples
    --------
    >>> f = tracking_floor(PortReversal(speed_m_s=0.1, accel_m_s2=1.0, amplitude_m=0.1), 0.04, 0.02)
    >>> round(f.max_m * 1e3, 6), round(f.oracle_max_m * 1e3, 1)       # a (L + T)^2 / 4, / 2
    (0.9, 1.8)
    """
    age = period_s + latency_s
    t, d, vel = reversal_path(rev, _span_s(rev, period_s, latency_s), dt_s)
    n_age = int(round(age / dt_s))
    max_m = 0.5 * float(np.max(np.abs(d[:n_age + 1])))
    # RMS: int_0^T int_0^{T - phi + L} d^2 du dphi = int_0^{L + T} d(u)^2 min(T, L + T - u) du
    u = t[:n_age + 1]
    w = np.minimum(period_s, age - u)
    sq = d[:n_age + 1] ** 2 * w
    inner = float(np.sum(0.5 * (sq[1:] + sq[:-1])) * dt_s)
    wave_s = 4.0 * rev.amplitude_m / rev.speed_m_s
    rms_m = math.sqrt(2.0 / wave_s * inner / period_s)
    orc = oracle_delayed_errors(rev, period_s, latency_s, dt_s=dt_s)
    orc_rms = math.sqrt(2.0 / wave_s * float(np.mean(np.sum(orc ** 2, axis=1) * dt_s)))
    acc = np.gradient(vel, dt_s)
    return TrackingFloor(max_m=max_m, rms_m=rms_m, oracle_max_m=float(np.max(np.abs(orc))), oracle_rms_m=orc_rms,
                         peak_accel_m_s2=float(np.max(np.abs(acc))), period_s=period_s, latency_s=latency_s,
                         reversal=rev)
