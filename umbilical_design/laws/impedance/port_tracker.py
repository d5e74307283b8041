"""The port tracker: the port's position and speed per translation axis from the 25 Hz vision
samples, for eq. 45's X_d and X_d' (erratum, docs/errata.md: with a moving port the target impedance
acts on the error relative to it).

A critically damped alpha-beta filter (one parameter theta, ``[following] tracker_discount``)
per axis, updated at each vision sample with the sample's capture stamp, and extrapolated to
the tick's time with its speed (the sample's age, its latency included, is then no lag for a
port at constant speed). Two discounts: ``tracker_discount`` while the port is held by the pins
or the latch (vision then sees the connector's own motion, and the speed feeds the admittance:
a slow tracker), ``free_tracker_discount`` while the port moves free of them (the approach, the
pins' tips in the chamfers: vision's noise, 0.3 mm, is small against the 4 mm a port reversing
at 100 mm/s moves in a frame, and each frame's lag costs the tracking that speed change times
40 ms). The free discount applies to y and z only (``free_x`` False, the default): x keeps the
held one in every phase, because
docking advances eq. 80's x set point at the tracked x speed, which the x damper b_d turns into
contact force when the pins meet the chamfers. The requirement (:func:`speed_noise_m_s`): the
speed estimate's noise on vision's x noise keeps b_d (v_insertion + z sigma_v) within the
docking's force budget (:func:`x_speed_noise_ok`; 0.05 on x read the chord of two frames, +-78 mm/s
at 3 sigma on the shipped rig's 0.83 mm, and the pins met the chamfers at up to 50 mm/s, 219 N;
0.5, 17 mm/s). A sample updates the state (p, v) with the gains that apply at it: the switch
never steps the estimate::

    predict  p- = p + v dt           (dt: time since the last sample)
    correct  r = z - p-,  p = p- + alpha r,  v = v + (beta / dt) r
    alpha = 1 - theta^2,  beta = (1 - theta)^2
    now      p^(t) = p + v (t - t_k),  v^(t) = v

Its speed's stationary noise on white position noise sigma sampled every T (the alpha-beta
filter's closed form, Kalata): sigma_v^2 = sigma^2 2 beta^2 / (T^2 alpha (4 - 2 alpha - beta)).

Its steady errors (true minus estimate), used by the following verdicts
(``impedance.following``): zero for a port at constant speed; for a constant acceleration a at
the sample period T, at the sample (Kalata's alpha-beta biases)::

    e_p = a T^2 (1 - alpha) / beta,   e_v = a T (alpha - beta / 2) / beta

and at an age s after it, e_v(s) = e_v + a s, e_p(s) = e_p + e_v s + a s^2 / 2. X_d'' is not
estimated (its term m_d a is the verdicts' residual). Plain floats: the runtime runs it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...core.statefields import delegate, state_field as _f

__all__ = ["PortTracker", "TrackerState", "X_SPEED_EXCEED_Z", "speed_noise_m_s", "tracker_errors", "tracker_gains",
           "x_speed_noise_ok"]

X_SPEED_EXCEED_Z = 3.09
"""The x speed estimate's noise may exceed the force budget's speed allowance on at most one
vision frame in 10^3 (one-sided normal tail at 3.09 sigma): about one docking in a hundred, with
the pins in the chamfers for ~10 frames."""


@dataclass(slots=True, kw_only=True)
class TrackerState:
    """The tracker's working values (three axes x, y, z in {B}); the fields' metadata give
    their units and meaning."""

    p: list = _f("m", "the port's position estimate at the last sample (x, y, z; NaN: none)",
                 factory=lambda: [math.nan] * 3)
    speed: list = _f("m/s", "the port's speed estimate (x, y, z; zero before two samples)",
                     factory=lambda: [0.0] * 3)
    t: float = _f("s", "the capture stamp of the last sample (NaN: none)", math.nan)
    n: int = _f("-", "samples taken since the reset", 0)


def tracker_gains(theta: float) -> tuple[float, float]:
    """(alpha, beta) of the critically damped alpha-beta filter with discount ``theta`` (0 < theta < 1).

    Examples
    --------
    >>> tracker_gains(0.5)
    (0.75, 0.25)
    """
    return 1.0 - theta * theta, (1.0 - theta) ** 2


def tracker_errors(accel: float, period_s: float, age_s: float, theta: float) -> tuple[float, float]:
    """Steady (position [m], speed [m/s]) errors, true minus estimate, of the tracker for a port
    at constant acceleration ``accel`` [m/s^2], sampled every ``period_s`` [s], read ``age_s``
    [s] after a sample's capture (module docstring).

    Examples
    --------
    >>> tracker_errors(0.0, 0.04, 0.08, 0.5)
    (0.0, 0.0)
    """
    alpha, beta = tracker_gains(theta)
    t = period_s
    e_p = accel * t * t * (1.0 - alpha) / beta
    e_v = accel * t * (alpha - 0.5 * beta) / beta
    return e_p + e_v * age_s + 0.5 * accel * age_s * age_s, e_v + accel * age_s


def speed_noise_m_s(theta: float, sigma_m: float, period_s: float) -> float:
    """The stationary standard deviation [m/s] of the tracker's speed estimate at discount
    ``theta`` on white position noise ``sigma_m`` [m] sampled every ``period_s`` [s] (module
    docstring's closed form).

    Examples
    --------
    >>> round(speed_noise_m_s(0.5, 1e-3, 0.04) * 1e3, 3)       # mm/s
    6.804
    """
    alpha, beta = tracker_gains(theta)
    return sigma_m / period_s * math.sqrt(2.0 * beta * beta / (alpha * (4.0 - 2.0 * alpha - beta)))


def x_speed_noise_ok(theta: float, sigma_x_m: float, period_s: float, damping_x_n_s_per_m: float,
                     insertion_speed_m_s: float, force_budget_n: float) -> tuple[bool, float, float]:
    """Whether the x speed estimate at ``theta`` meets the docking's force budget: the x damper
    ``damping_x_n_s_per_m`` meets a stiff face at the insertion speed plus the speed noise at
    :data:`X_SPEED_EXCEED_Z` sigma with at most ``force_budget_n`` [N]. Returns (ok, that force
    [N], the speed noise [m/s]).

    Examples
    --------
    >>> ok, f, s = x_speed_noise_ok(0.5, 0.83e-3, 0.04, 4640.0, 0.01, 150.0)
    >>> ok, round(f, 1)
    (True, 127.4)
    """
    sv = speed_noise_m_s(theta, sigma_x_m, period_s)
    force = damping_x_n_s_per_m * (insertion_speed_m_s + X_SPEED_EXCEED_Z * sv)
    return force <= force_budget_n, force, sv


@delegate("p", "speed", "t", "n")
class PortTracker:
    """Three axes (x, y, z in {B}) of the alpha-beta tracker; allocation-free, never raises on
    finite input. Before two samples the speed is zero.

    Parameters
    ----------
    theta
        The discount (``[following] tracker_discount``): the port held by the pins or the latch.
    speed_max
        Speed estimates are clipped to +-this [m/s] (a wild sample is the pose screen's fault,
        not a reason for a wild feedforward).
    free_theta
        The discount on y and z while the port is free of the pins (``[following]
        free_tracker_discount``; default ``theta``): :meth:`sample` with ``free=True``.
    state
        The :class:`TrackerState` it works in (default: its own); ``p``, ``speed``, ``t`` and
        ``n`` read and write it.
    free_x
        True: x takes the free gains too (the tracker before x kept the held ones; for
        comparisons).

    Examples
    --------
    >>> tr = PortTracker(0.5, 1.0)
    >>> for k in range(60):
    ...     tr.sample(k * 0.04, [0.0, 0.05 * k * 0.04, 0.0])
    >>> round(tr.speed[1], 9), round(tr.position(2.4)[1] - 0.05 * 2.4, 9)
    (0.05, 0.0)
    """

    __slots__ = ("alpha", "beta", "free_alpha", "free_beta", "speed_max", "state", "_out", "free_x")
    SCRATCH = ("_out",)     # position()'s output, rewritten by every call

    def __init__(self, theta: float, speed_max: float, free_theta: float | None = None,
                 state: TrackerState | None = None, free_x: bool = False) -> None:
        self.alpha, self.beta = tracker_gains(theta)
        self.free_alpha, self.free_beta = tracker_gains(theta if free_theta is None else free_theta)
        self.speed_max = speed_max
        self.free_x = free_x
        self.state = TrackerState() if state is None else state
        self._out = [0.0] * 3
        self.reset()

    def reset(self) -> None:
        """Forget the port."""
        s = self.state
        s.p[:] = [math.nan] * 3
        s.speed[:] = [0.0] * 3
        s.t = math.nan
        s.n = 0

    @property
    def ready(self) -> bool:
        """At least two samples: the speed is an estimate."""
        return self.state.n >= 2

    def sample(self, t_s: float, port, free: bool = False) -> None:
        """A vision sample of the port (x, y, z [m]) captured at ``t_s`` [s]; ``free``: the port
        moves free of the pins (the free discount's gains on y and z; x keeps the held gains,
        module docstring)."""
        s = self.state
        n = s.n
        if n == 0 or not t_s > s.t:
            if n == 0:
                s.p[:] = port[:3]
                s.t = t_s
                s.n = 1
            return
        dt = t_s - s.t
        p, v, vm = s.p, s.speed, self.speed_max
        alpha, beta = self.alpha, self.beta            # x: the held gains in every phase
        for i in range(3):
            if free and (i == 1 or self.free_x):
                alpha, beta = self.free_alpha, self.free_beta
            if n == 1:
                vi = (port[i] - p[i]) / dt
                p[i] = port[i]
            else:
                pred = p[i] + v[i] * dt
                r = port[i] - pred
                p[i] = pred + alpha * r
                vi = v[i] + beta / dt * r
            v[i] = vm if vi > vm else (-vm if vi < -vm else vi)
        s.t = t_s
        s.n = n + 1

    def position(self, t_s: float) -> list:
        """The port extrapolated to ``t_s`` [s] (a list reused between calls)."""
        s = self.state
        out, p, v = self._out, s.p, s.speed
        age = t_s - s.t if s.n else 0.0
        for i in range(3):
            out[i] = p[i] + v[i] * age
        return out
