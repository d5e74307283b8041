"""The approach's lateral tracking chain without the plant (paper §5.2): a cheap model for
choosing the port tracker's free discount and the following's acceleration limit.

One lateral axis, tick by tick at the servo rate: the port (the target simulator's rounded
triangle wave through the port's mount, ``design.tracking_floor.PortReversal``), vision frames
every ``1 / vision_hz`` s with Gaussian noise arriving ``latency`` s after capture with their
stamp, the runtime's own :class:`~umbilical_design.laws.impedance.port_tracker.PortTracker`
(free of the pins: its free discount) extrapolated to the tick, the runtime's own
:meth:`~umbilical_design.runtime.reference.ReferenceGenerator.follow_port` (built by
``runtime.activation.reference_from`` from the gain file's runtime configuration), and the
platform as the designed leg loop: the reference through the unity-gain all-pole loop of
``[hydraulic] poles_re, poles_im`` (exact zero-order-hold discretisation of the reference each
tick makes, which is where the platform is to be a tick later: ``lead_s`` is the loop's ramp lag
less that tick). Left out: the legs' nonlinearity and coupling, the
vision pose's dependence on the platform's own motion (capture-time pose, ``runtime.pose``),
the pose screen. The closed-loop run (``simulate-docking --scenario tracking``) checks what it
leaves out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.signal import cont2discrete, tf2ss

from ..design.tracking_floor import PortReversal
from ..laws.impedance.accel_tracker import AccelPortTracker
from ..laws.impedance.port_tracker import PortTracker
from ..runtime.activation import reference_from
from ..runtime.config import RuntimeConfig
from .target_simulator import rounded_triangle_wave

__all__ = ["ChainResult", "simulate_chain", "port_wave", "SETTLE_S"]

SETTLE_S = 1.5
"""The chain's errors are judged from this time [s] on: the tracker's and the reference's
start-up (the port starts at rest, the wave a quarter period in) is the convergence, which the
closed-loop criterion judges apart."""


@dataclass(frozen=True)
class ChainResult:
    """Max and RMS |port - platform| [m] after :data:`SETTLE_S`, and the error series."""

    max_m: float
    rms_m: float
    t_s: np.ndarray
    error_m: np.ndarray


def port_wave(rev: PortReversal, t_s: np.ndarray, sub: int = 4) -> np.ndarray:
    """The port's position [m] at ``t_s`` (a uniform grid): the rounded triangle wave of
    ``rev`` (about 0, rising from t = 0) through the mount, RK4 on ``sub`` steps a grid step."""
    dt = float(t_s[1] - t_s[0]) / sub
    v, a, amp = rev.speed_m_s, rev.accel_m_s2, rev.amplitude_m

    def base(t):
        return rounded_triangle_wave(t, amp, v, a)

    if not math.isfinite(rev.mount_wn_rad_s):
        return np.array([base(t)[0] for t in t_s])
    wn, z = rev.mount_wn_rad_s, rev.mount_zeta
    x = xd = 0.0
    out = np.empty(len(t_s))

    def f(t, xx, vv):
        b, bd = base(t)
        return vv, wn * wn * (b - xx) + 2.0 * z * wn * (bd - vv)

    t = float(t_s[0])
    for i in range(len(t_s)):
        out[i] = x
        for _ in range(sub):
            k1 = f(t, x, xd)
            k2 = f(t + 0.5 * dt, x + 0.5 * dt * k1[0], xd + 0.5 * dt * k1[1])
            k3 = f(t + 0.5 * dt, x + 0.5 * dt * k2[0], xd + 0.5 * dt * k2[1])
            k4 = f(t + dt, x + dt * k3[0], xd + dt * k3[1])
            x += dt / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            xd += dt / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            t += dt
    return out


def _loop(cfg: RuntimeConfig):
    """(A, B, C) of the leg loop's unity-gain all-pole transfer, zero-order-hold discretised at the tick."""
    poles = np.array(cfg.loop_poles_re) + 1j * np.array(cfg.loop_poles_im)
    den = np.real(np.poly(poles))
    a, b, c, d = tf2ss([den[-1]], den)
    ad, bd, cd, _, _ = cont2discrete((a, b, c, d), cfg.servo_period_s, method="zoh")
    return ad, bd, cd


def simulate_chain(cfg: RuntimeConfig, rev: PortReversal, *, vision_period_s: float, duration_s: float = 8.0, noise_m: float = 0.0,
                   latency_s: float = 0.02, seed: int = 0, free_discount: float | None = None,
                   accel_max_m_s2: float | None = None, phase_s: float = 0.0, dropout: float = 0.0,
                   lost_s: tuple = (), tracker: str = "alpha-beta",
                   port: np.ndarray | None = None) -> ChainResult:
    """One lateral axis of the chain (module docstring) on the runtime configuration ``cfg``
    (``RuntimeConfig.from_gain_file``), its free discount and tracking acceleration limit
    overridden by ``free_discount`` and ``accel_max_m_s2``; vision noise ``noise_m`` [m]
    (standard deviation), ``latency_s`` [s], captures every ``vision_period_s`` [s] from ``phase_s``,
    each lost with probability ``dropout`` (``[sensors] vision_dropout``) and every one captured in
    a window ``(start, end)`` [s] of ``lost_s``;
    ``tracker``: 'alpha-beta' (the runtime's) or 'alpha-beta-gamma'
    (:class:`~umbilical_design.laws.impedance.accel_tracker.AccelPortTracker` with the free discount);
    ``port``: the port's path on the tick grid (default :func:`port_wave`, computed once by
    the caller to save time)."""
    if free_discount is not None or accel_max_m_s2 is not None:
        cfg = replace(cfg, free_tracker_discount=cfg.free_tracker_discount if free_discount is None else free_discount,
                      tracking_accel_max_m_s2=(cfg.tracking_accel_max_m_s2 if accel_max_m_s2 is None
                                               else accel_max_m_s2))
    dt = cfg.servo_period_s
    n = int(round(duration_s / dt))
    t = np.arange(n) * dt
    p = port_wave(rev, t) if port is None else port
    period = vision_period_s
    lat_ticks = int(round(latency_s / dt))
    rng = np.random.default_rng(seed)
    if tracker == "alpha-beta-gamma":
        trk = AccelPortTracker(cfg.free_tracker_discount, cfg.tracker_speed_max_m_s)
        speed = trk.speed_at
    elif tracker == "alpha-beta":
        trk = PortTracker(cfg.tracker_discount, cfg.tracker_speed_max_m_s, cfg.free_tracker_discount)
        speed = lambda _t: trk.speed                # noqa: E731 (the sample's speed: it extrapolates at it)
    else:
        raise ValueError(f"tracker {tracker!r}: 'alpha-beta' or 'alpha-beta-gamma'")
    ref = reference_from(cfg, (0.0,) * 6)
    ref.start([0.0] * 6)
    a, b, c = _loop(cfg)
    xs = np.zeros((a.shape[0], 1))
    err = np.empty(n)
    pending: list[tuple[int, float, float]] = []      # (arrival tick, capture stamp, sample)
    next_capture = phase_s
    for i in range(n):
        ti = t[i]
        while next_capture <= ti + 1e-12:
            k = int(round(next_capture / dt))
            z = float(p[min(k, n - 1)] + noise_m * rng.standard_normal())
            lost = rng.random() < dropout or any(a0 <= k * dt < a1 for a0, a1 in lost_s)
            if not lost:
                pending.append((k + lat_ticks, k * dt, z))
            next_capture += period
        while pending and pending[0][0] <= i:
            _, stamp, z = pending.pop(0)
            trk.sample(stamp, [0.0, z, 0.0], free=True)
        err[i] = p[i] - float((c @ xs)[0, 0])
        if trk.ready:
            est = trk.position(ti)
            ref.follow_port(1, est[1], speed(ti)[1])
        xs = a @ xs + b * ref.state.ref[1]          # this tick's reference, held to the next
    keep = t >= SETTLE_S
    e = err[keep]
    return ChainResult(max_m=float(np.max(np.abs(e))), rms_m=float(np.sqrt(np.mean(e * e))), t_s=t, error_m=err)
