"""Verdicts of the engaged admittance (``[compliance]``): the connector latched to the
port -- or its guide pins in the bores -- following the rocket through the force alone.

One translation axis, linear, SI. The runtime's law (``runtime.cartesian``) at zero force target::

    m_f x_c'' + b_f x_c' + b_h (x_c' - u) = -f,    u' = w_u (x_c' - u)

i.e. x_c = -f / (s Z(s)) with Z(s) = m_f s + b_f + b_h s / (s + w_u); the platform follows x_c
through the position servo G(s) (the verified three-state closed loop, ``impedance.check.
hydraulic_servo``) after the force loop's delay T (one force period plus half of one: the sample's
age and the hold; a second-order Pade); the port held in the latch is its mass m_p on its mount
(k, b_m) to the rocket B ([docking] port_mass, mount_damping; k over ``latched_stiffness_min/max_n_per_m``)::

    f = (m_p s^2 + b_m s + k) x - (b_m s + k) B

so the force the rocket's motion costs is

    F(s) / B(s) = -(b_m s + k) s Z(s) / (s Z(s) + G(s) e^{-sT} (m_p s^2 + b_m s + k)).

Verdicts per axis: the closed loop is stable over the whole latched stiffness range (its poles),
and the peak force of the declared latched port motion (triangle waves of ``latched_port_speed_m_s``
and ``latched_port_amplitude_m``: the speed reverses at each end) stays within
``[limits] contact_force_limit_n`` at every stiffness of the range. At constant speed the force is
b_f v exactly (the final value theorem on F(s) B(s) with B = v / s^2); a reversal of the speed by dv
into a stiff mount costs about dv sqrt(k (m_p + m_f)) (the mount against the two masses). Both
closed forms are the tests' independent checks of the simulation here; ``examples/
following_vs_simulation.py`` holds these predictions against ``simulate-docking``'s world.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["LatchedAxis", "LatchedVerdict", "felt_mount_stiffness", "latched_force_tf", "latched_verdicts",
           "predicted_peak_force", "triangle", "AXES3"]

AXES3 = ("x", "y", "z")
STIFFNESS_POINTS = 5
"""Stiffnesses (log-spaced over the latched range, both ends included) each verdict is taken at."""


def force_delay_s(force_hz: float) -> float:
    """The force loop's delay [s]: the sample's age up to one period plus the hold's half."""
    return 1.5 / force_hz


def _poly(*coeffs: float) -> np.ndarray:
    return np.array(coeffs, dtype=float)


def latched_force_tf(servo: Any, m_f: float, b_f: float, b_h: float, w_u: float, m_p: float, b_m: float, k: float,
                     delay_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(num, den) of F(s)/B'(s) = F(s) / (s B(s)) (module docstring), descending powers, the
    delay as a second-order Pade. Every polynomial is multiplied through by (s + w_u) and the Pade
    denominator, so the result is one rational function."""
    T = delay_s
    pn, pd = _poly(T * T / 12.0, -T / 2.0, 1.0), _poly(T * T / 12.0, T / 2.0, 1.0)
    # s Z(s) (s + w_u) = m_f s^2 (s + w_u) + b_f s (s + w_u) + b_h s^2
    sz = _poly(m_f, m_f * w_u + b_f + b_h, b_f * w_u, 0.0)
    su = _poly(1.0, w_u)
    env = _poly(m_p, b_m, k)
    mount = _poly(b_m, k)
    num_p, den_p = np.asarray(servo.num, float), np.asarray(servo.den, float)
    # F/B = -mount * sZ / (sZ + G e env) with G = num_p/den_p, e = pn/pd, sZ = sz/su; returned
    # as F/B' (one factor s out of sZ's numerator: F/B is improper by one, the mount's damper)
    num = -np.polymul(np.polymul(mount, sz[:-1]), np.polymul(den_p, pd))
    den = np.polyadd(np.polymul(np.polymul(sz, den_p), pd), np.polymul(np.polymul(num_p, pn), np.polymul(env, su)))
    return num, np.trim_zeros(den, "f")


def triangle(t: np.ndarray, amplitude_m: float, speed_m_s: float) -> np.ndarray:
    """The target simulator's triangle wave (``sim.target_simulator.triangle_wave``, vectorised)."""
    if speed_m_s <= 0.0 or amplitude_m <= 0.0:
        return np.zeros_like(t)
    period = 4.0 * amplitude_m / speed_m_s
    ph = np.mod(t, period) * speed_m_s
    return np.where(ph < amplitude_m, ph, np.where(ph < 3.0 * amplitude_m, 2.0 * amplitude_m - ph, ph - 4.0 * amplitude_m))


def _peak_force(num: np.ndarray, den: np.ndarray, amplitude_m: float, speed_m_s: float, dt: float = 2e-3) -> float:
    """The largest |f| over the triangle wave's first 0.8 period from rest at 0 (its first
    reversal, +v to -v at the amplitude, is every reversal's; the ramp before it settles). F/B is improper by one (the mount's damper
    passes B' straight through), so the input is B' -- the square wave of the speed, exact under a
    zero-order hold at ``dt`` that divides its half-period edges -- and F/B' = (F/B)/s, discretised
    exactly (ZOH, scipy.signal)."""
    from scipy import signal

    if speed_m_s <= 0.0 or amplitude_m <= 0.0:
        return 0.0
    period = 4.0 * amplitude_m / speed_m_s
    t = np.arange(0.0, 0.8 * period, dt)
    v = np.diff(np.concatenate(([0.0], triangle(t + dt, amplitude_m, speed_m_s)))) / dt   # the mean speed over each step
    a, b, c, d = signal.tf2ss(num, den)
    ad, bd, cd, dd, _ = signal.cont2discrete((a, b, c, d), dt, method="zoh")
    x = np.zeros(ad.shape[0])
    bd, cd = bd[:, 0], cd[0]
    peak = 0.0
    for vk in v:                     # (plain loop: a few thousand steps of a ~9-state system)
        y = cd @ x + dd[0, 0] * vk
        peak = max(peak, abs(y))
        x = ad @ x + bd * vk
    return float(peak)


@dataclass(frozen=True)
class LatchedAxis:
    """One translation axis of the engaged admittance and what it is judged against (SI)."""

    axis: str
    m_f: float
    b_f: float
    b_h: float
    w_u: float
    m_p: float
    b_m: float
    k_min: float
    k_max: float
    speed: float
    amplitude: float


@dataclass(frozen=True)
class LatchedVerdict:
    """The engaged admittance's verdicts on one axis."""

    spec: LatchedAxis
    stable: bool
    least_margin_1_per_s: float      # -max Re(pole) over the range [1/s]: > 0 stable
    worst_k: float                   # the stiffness of the largest force [N/m]
    peak_force_n: float              # of the declared motion, the largest over the range [N]
    steady_force_n: float            # b_f v [N]
    limit_n: float
    failures: tuple[str, ...]

    @property
    def ok(self) -> bool:
        return not self.failures

    def to_json(self) -> dict[str, Any]:
        s = self.spec
        return {"axis": s.axis, "latched_mass_kg": s.m_f, "latched_damping_n_s_per_m": s.b_f,
                "latched_damping_hf_n_s_per_m": s.b_h, "latched_washout_rad_s": s.w_u,
                "port_mass_kg": s.m_p, "stiffness_range_n_per_m": [s.k_min, s.k_max],
                "port_speed_m_s": s.speed, "port_amplitude_m": s.amplitude, "stable": self.stable,
                "least_margin_1_per_s": self.least_margin_1_per_s, "latched_force_n": self.peak_force_n,
                "latched_force_worst_k_n_per_m": self.worst_k, "steady_force_n": self.steady_force_n,
                "limit_n": self.limit_n, "latched_ok": self.ok, "latched_failures": list(self.failures)}


def felt_mount_stiffness(plant: Any) -> tuple[float, float, float]:
    """The port's mount as the latched connector feels it, per translation axis [N/m]: the latch
    in series with the mount ([docking] latch_stiffness, mount_stiffness), the stiffness the
    docking world puts behind the latched connector."""
    d = plant.docking
    return tuple(1.0 / (1.0 / d.latch_stiffness[i] + 1.0 / d.mount_stiffness[i]) for i in range(3))


def axes_from_plant(plant: Any) -> tuple[LatchedAxis, ...]:
    """The three translation axes of a plant's ``[compliance]`` and ``[docking]``; each axis's
    stiffness range is ``[compliance]``'s widened to hold :func:`felt_mount_stiffness` (a rig
    whose mount lies outside the declared range is judged on its own mount too)."""
    c, d = plant.compliance, plant.docking
    k_lo, k_hi = c.latched_stiffness_min_n_per_m, c.latched_stiffness_max_n_per_m
    felt = felt_mount_stiffness(plant)
    return tuple(LatchedAxis(axis=a, m_f=c.latched_mass[i], b_f=c.latched_damping[i], b_h=c.latched_damping_hf[i],
                             w_u=c.latched_washout_rad_s, m_p=d.port_mass[i], b_m=d.mount_damping[i],
                             k_min=min(k_lo, felt[i]), k_max=max(k_hi, felt[i]), speed=c.latched_port_speed_m_s[i],
                             amplitude=c.latched_port_amplitude_m[i])
                 for i, a in enumerate(AXES3))


def judge_axis(spec: LatchedAxis, servo: Any, delay_s: float, limit_n: float, *,
               points: int = STIFFNESS_POINTS) -> LatchedVerdict:
    """Stability over the stiffness range and the peak force of the declared motion."""
    margin, peak, worst, k_bad = math.inf, 0.0, spec.k_max, math.nan
    for k in np.geomspace(spec.k_min, spec.k_max, points) if spec.k_max > spec.k_min else [spec.k_max]:
        num, den = latched_force_tf(servo, spec.m_f, spec.b_f, spec.b_h, spec.w_u, spec.m_p, spec.b_m, float(k),
                                    delay_s)
        poles = np.roots(den)
        if float(-np.max(poles.real)) < margin:
            margin, k_bad = float(-np.max(poles.real)), float(k)
        if np.max(poles.real) < 0.0:
            f = _peak_force(num, den, spec.amplitude, spec.speed)
            if f >= peak:
                peak, worst = f, float(k)
    stable = margin > 0.0
    fails = []
    if not stable:
        fails.append(f"{spec.axis}: the latched loop is unstable at k = {k_bad:.4g} N/m (a pole at Re = {-margin:.3g} "
                     f"1/s; the range {spec.k_min:g}..{spec.k_max:g} N/m)")
    elif not peak <= limit_n:
        fails.append(f"{spec.axis}: following the port at {spec.speed * 1e3:g} mm/s (+-{spec.amplitude * 1e3:g} mm) "
                     f"latched costs {peak:.4g} N at k = {worst:.4g} N/m > {limit_n:g} N")
    return LatchedVerdict(spec, stable, margin, worst, peak, spec.b_f * spec.speed, limit_n, tuple(fails))


def latched_verdicts(plant: Any, servo: Any) -> tuple[LatchedVerdict, ...]:
    """The three translation axes' verdicts for a plant (its ``[rates] force_hz`` delay and
    ``[limits] contact_force_limit_n``)."""
    delay = force_delay_s(plant.rates.force_hz)
    return tuple(judge_axis(a, servo, delay, plant.limits.contact_force_limit_n) for a in axes_from_plant(plant))


def predicted_peak_force(spec: LatchedAxis, servo: Any, delay_s: float, k: float, speed_m_s: float,
                         amplitude_m: float) -> float:
    """The peak force [N] of following triangle waves of ``speed_m_s`` and ``amplitude_m``
    latched, on axis ``spec`` at mount stiffness ``k`` [N/m] (module docstring)."""
    num, den = latched_force_tf(servo, spec.m_f, spec.b_f, spec.b_h, spec.w_u, spec.m_p, spec.b_m, k, delay_s)
    return _peak_force(num, den, amplitude_m, speed_m_s)
