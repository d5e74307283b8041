"""A port tracker that estimates the port's acceleration too: the critically damped
alpha-beta-gamma filter per axis, on stamped vision samples, predicted to the tick with it.

The runtime's :class:`~umbilical_design.laws.impedance.port_tracker.PortTracker` extrapolates a
sample at its speed, so a port changing speed (§5.2's reversals at 100 mm/s) is met late by the
change over the sample's age, latency and one period (two when a frame is lost). This one
carries the acceleration a as well (one parameter theta)::

    predict  p- = p + v dt + a dt^2 / 2,  v- = v + a dt
    correct  r = z - p-,  p = p- + alpha r,  v = v- + (beta / dt) r,  a = a + (2 gamma / dt^2) r
    alpha = 1 - theta^3,  beta = 1.5 (1 - theta)^2 (1 + theta),  gamma = (1 - theta)^3 / 2
    now      p^(t) = p + v s + a s^2 / 2,  v^(t) = v + a s   (s = t - t_k)

It is exact on a port at constant acceleration (the filter's steady errors vanish to second
order). Not wired into the runtime: the chain model (``sim.tracking_chain``) compares it with the
alpha-beta tracker on the §5.2 sway.
"""

from __future__ import annotations

import math

__all__ = ["AccelPortTracker", "accel_tracker_gains"]


def accel_tracker_gains(theta: float) -> tuple[float, float, float]:
    """(alpha, beta, gamma) of the critically damped alpha-beta-gamma filter, discount theta.

    Examples
    --------
    >>> accel_tracker_gains(0.5)
    (0.875, 0.5625, 0.0625)
    """
    return 1.0 - theta ** 3, 1.5 * (1.0 - theta) ** 2 * (1.0 + theta), 0.5 * (1.0 - theta) ** 3


class AccelPortTracker:
    """Three axes (x, y, z) of the alpha-beta-gamma tracker with discount ``theta``; speeds
    clipped to +-``speed_max`` [m/s]. Ready after three samples.

    Examples
    --------
    >>> tr = AccelPortTracker(0.3, 10.0)
    >>> for k in range(80):
    ...     t = k * 0.04
    ...     tr.sample(t, [0.0, 0.5 * 0.8 * t * t, 0.0])
    >>> round(tr.position(3.2)[1] - 0.4 * 3.2 ** 2, 9) + 0.0, round(tr.speed_at(3.2)[1] - 0.8 * 3.2, 9) + 0.0
    (0.0, 0.0)
    """

    __slots__ = ("alpha", "beta", "gamma", "speed_max", "p", "v", "a", "t", "n", "_out", "_vout")

    def __init__(self, theta: float, speed_max: float) -> None:
        self.alpha, self.beta, self.gamma = accel_tracker_gains(theta)
        self.speed_max = speed_max
        self.p, self.v, self.a = [math.nan] * 3, [0.0] * 3, [0.0] * 3
        self.t, self.n = math.nan, 0
        self._out, self._vout = [0.0] * 3, [0.0] * 3

    @property
    def ready(self) -> bool:
        """Three samples: speed and acceleration are estimates."""
        return self.n >= 3

    def sample(self, t_s: float, port, free: bool = True) -> None:
        """A vision sample (x, y, z [m]) captured at ``t_s`` [s] (``free``: accepted, unused)."""
        n = self.n
        if n == 0 or not t_s > self.t:
            if n == 0:
                self.p[:] = port[:3]
                self.t, self.n = t_s, 1
            return
        dt = t_s - self.t
        vm = self.speed_max
        for i in range(3):
            if n == 1:
                vi = (port[i] - self.p[i]) / dt
                self.p[i] = port[i]
            else:
                pred = self.p[i] + self.v[i] * dt + 0.5 * self.a[i] * dt * dt
                r = port[i] - pred
                self.p[i] = pred + self.alpha * r
                vi = self.v[i] + self.a[i] * dt + self.beta / dt * r
                self.a[i] += 2.0 * self.gamma / (dt * dt) * r
            self.v[i] = vm if vi > vm else (-vm if vi < -vm else vi)
        self.t, self.n = t_s, n + 1

    def position(self, t_s: float) -> list:
        """The port predicted to ``t_s`` [s] (a list reused between calls)."""
        s = t_s - self.t if self.n else 0.0
        for i in range(3):
            self._out[i] = self.p[i] + self.v[i] * s + 0.5 * self.a[i] * s * s
        return self._out

    def speed_at(self, t_s: float) -> list:
        """The port's speed predicted to ``t_s`` [s], clipped (a list reused between calls)."""
        s = t_s - self.t if self.n else 0.0
        vm = self.speed_max
        for i in range(3):
            vi = self.v[i] + self.a[i] * s
            self._vout[i] = vm if vi > vm else (-vm if vi < -vm else vi)
        return self._vout
