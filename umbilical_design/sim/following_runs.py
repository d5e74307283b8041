"""Simulations that check the following verdicts (``impedance.following``) on one axis, with
the laws the runtime runs: the port tracker fed vision samples at their rate and one latency
late, the target-impedance step at the force rate (an ideal servo), and on the insertion axis
the runtime's Cartesian impedance with the adaptive estimator -- or the design simulation
(``sim.single_axis``) for the law without the feedforward. Used by the tests and by
``examples/following_vs_simulation.py``."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..laws.impedance.adaptive import AdaptiveEstimator, AdaptiveParams
from ..laws.impedance.port_tracker import PortTracker
from ..laws.impedance.target import impedance_drive, impedance_filter, impedance_step
from ..runtime.cartesian import CartesianImpedance
from ..design.single_axis.single_axis import EnvironmentSeries, SingleAxisModel, simulate

__all__ = ["lateral_lag", "receding_contact", "receding_contact_design_sim", "PAPER_ADAPTIVE"]

PAPER_ADAPTIVE = AdaptiveParams(gamma1=400.0, gamma2=3.4, stiffness_min=10.0, stiffness_max=1e7, contact_gate_n=0.5,
                                freeze_out_of_contact=True)
"""§4.5's estimator gains with the shipped rig's bounds and gate."""


def _delivered(t: float, period: float, latency: float) -> int:
    """Index of the newest vision sample (captured every ``period``) delivered by ``t``."""
    return math.floor((t - latency) / period + 1e-9)


def lateral_lag(imp: Any, v: float, a: float, *, feedforward: bool, period_s: float = 0.04,
                latency_s: float = 0.04, theta: float = 0.5, dt_s: float = 0.01, seconds: float = 12.0) -> float:
    """Largest |port - connector| [m] over the last vision period of a lateral axis in free
    space, the port reaching speed ``v`` [m/s] at the end while accelerating at ``a`` [m/s^2];
    ``imp``: m_d, b_d, k_d. With ``feedforward`` the runtime's law (tracked port at mid-hold,
    b_d X_d'), else the last sample as the set point with no rate."""
    flt = impedance_filter(imp.m_d, imp.b_d, imp.k_d, dt_s)
    tr = PortTracker(theta, 10.0)
    v0 = v - a * seconds

    def p(t):
        return v0 * t + 0.5 * a * t * t

    x, xd, lags, last = 0.0, v0, [], None
    for k in range(int(seconds / dt_s)):
        t = k * dt_s
        k_cap = _delivered(t, period_s, latency_s)
        if k_cap >= 0 and k_cap != last:
            last = k_cap
            tr.sample(k_cap * period_s, [0.0, p(k_cap * period_s), 0.0])
        if tr.n == 0:
            w = 0.0
        elif feedforward:
            w = impedance_drive(imp.k_d, tr.position(t + 0.5 * dt_s)[1], 0.0, 0.0, imp.b_d, tr.speed[1])
        else:
            w = impedance_drive(imp.k_d, tr.p[1], 0.0, 0.0)
        x, xd = impedance_step(flt, x, xd, w)
        if t >= seconds - period_s - dt_s:
            lags.append(abs(p(t + dt_s) - x))
    return max(lags)


def receding_contact(imp: Any, v: float, a_max: float, *, k_e: float, f_r: float = 10.0,
                     adaptive: AdaptiveParams = PAPER_ADAPTIVE, period_s: float = 0.04, latency_s: float = 0.04,
                     theta: float = 0.5, dt_s: float = 0.01, tail_s: float = 8.0) -> tuple[float, float]:
    """(least, final) contact force [N] on x with the runtime's Cartesian impedance (estimator
    origin advanced at the tracked speed, b_d X_d'), ideal servo, a spring port at ``k_e`` that
    rests 1 s then speeds up smoothly (peak acceleration ``a_max``) to recede at ``v``, and
    holds that speed for ``tail_s``."""
    est = AdaptiveEstimator(adaptive, k_e_initial=k_e, x_e_initial=0.05, f_r=f_r)
    ci = CartesianImpedance([impedance_filter(imp.m_d, imp.b_d, imp.k_d, dt_s)] * 6, [imp.k_d] * 6,
                            [f_r, 0, 0, 0, 0, 0], est, k_e, 0.05, dt_s, damping=[imp.b_d] * 6)
    ci.engage(0.0, [0.05 + f_r / k_e, 0, 0, 0, 0, 0], [0.0] * 6)
    tr = PortTracker(theta, 1.0)
    ramp = 0.75 * v / a_max

    def port(t):
        s = 2.0 * min(max(t - 1.0, 0.0), ramp) / ramp
        return 0.05 + v * ramp / 2.0 * (s ** 3 / 4.0 - s ** 4 / 16.0) + v * max(t - 1.0 - ramp, 0.0)

    forces, last = [], None
    for k in range(int((1.0 + ramp + tail_s) / dt_s)):
        t = k * dt_s
        k_cap = _delivered(t, period_s, latency_s)
        if k_cap >= 0 and k_cap != last:
            last = k_cap
            tr.sample(k_cap * period_s, [port(k_cap * period_s), 0.0, 0.0])
        if tr.n == 0:
            continue
        x = ci.xc[0]
        f = max(k_e * (x - port(t)), 0.0)
        speed = (tr.speed[0], 0.0, 0.0) if tr.ready else (0.0, 0.0, 0.0)
        ci.step([f, 0, 0, 0, 0, 0], x, 0.0, 0.0, (0.0, 0.0, 0.0), True, tr.position(t)[0], speed)
        forces.append(f)
    return float(np.min(forces)), float(forces[-1])


def receding_contact_design_sim(imp: Any, v: float, *, k_e: float, f_r: float = 10.0,
                                adaptive: AdaptiveParams = PAPER_ADAPTIVE, dt_s: float = 0.01,
                                seconds: float = 40.0) -> float:
    """The final contact force [N] of the design simulation (``sim.single_axis``: the law
    without the feedforward, the estimator, ideal servo) with the port receding at ``v`` from 1 s."""
    model = SingleAxisModel(m_d=imp.m_d, b_d=imp.b_d, k_d=imp.k_d, f_r=f_r, servo=None, dt_s=dt_s, adaptive=adaptive,
                            adaptive_on=True, k_e_initial=k_e, x_e_initial=0.05, x_start_m=0.05 + f_r / k_e)
    n = int(seconds / dt_s)
    t = np.arange(n) * dt_s
    env = EnvironmentSeries(x_e_m=0.05 + v * np.clip(t - 1.0, 0.0, None), k_e_n_per_m=np.full(n, k_e),
                            force_noise_n=np.zeros(n), position_noise_m=np.zeros(n))
    return float(simulate(model, env, engine="python")["force_n"][-1])
