"""The target simulator of paper §5.1: the rocket's fuel port moved along x, y and z by three
stepper-driven slideways, each a triangle wave of its own amplitude and speed about a start
point (§5.2: +-100 mm at 100 mm/s in y and 80 mm/s in z; §5.3: +-100 mm at 50 and 40 mm/s).

:class:`TargetSimulator` is a ``PortMotion`` for :class:`~umbilical_design.sim.world.DockingWorld`:
a callable ``t_s -> (pose6, twist6)`` of the port's rocket-side mount in {B}.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.errors import ParameterError

__all__ = ["TargetSimulator", "rounded_triangle_wave", "triangle_wave"]


def triangle_wave(t_s: float, amplitude_m: float, speed_m_s: float) -> tuple[float, float]:
    """A triangle wave starting at 0 moving up: (position [m], velocity [m/s]) at ``t_s``.

    It rises at ``speed_m_s`` to ``+amplitude_m``, falls to ``-amplitude_m`` and returns; the
    period is ``4 amplitude / speed``.

    Parameters
    ----------
    t_s
        Time [s], >= 0 (before 0 the wave stands at 0).
    amplitude_m
        Half the peak-to-peak travel [m], >= 0.
    speed_m_s
        The slideway's speed [m/s], >= 0.

    Returns
    -------
    tuple of float
        Position [m] and velocity [m/s].

    Examples
    --------
    >>> triangle_wave(1.0, 0.1, 0.05)          # a quarter period is 2 s
    (0.05, 0.05)
    >>> [round(v, 12) for v in triangle_wave(3.0, 0.1, 0.05)]
    [0.05, -0.05]
    """
    if amplitude_m <= 0.0 or speed_m_s <= 0.0 or t_s <= 0.0:
        return 0.0, 0.0
    quarter = amplitude_m / speed_m_s
    phase = math.fmod(t_s, 4.0 * quarter)
    if phase < quarter:
        return speed_m_s * phase, speed_m_s
    if phase < 3.0 * quarter:
        return amplitude_m - speed_m_s * (phase - quarter), -speed_m_s
    return -amplitude_m + speed_m_s * (phase - 3.0 * quarter), speed_m_s


def _triangle_integral(t_s: float, amplitude_m: float, speed_m_s: float) -> float:
    """The integral from 0 to ``t_s`` of :func:`triangle_wave` [m s] (0 before 0; periodic, the
    wave has zero mean over its period 4 A / v)."""
    if amplitude_m <= 0.0 or speed_m_s <= 0.0 or t_s <= 0.0:
        return 0.0
    a, v = amplitude_m, speed_m_s
    q = a / v
    phase = math.fmod(t_s, 4.0 * q)
    if phase < q:
        return 0.5 * v * phase * phase
    if phase < 3.0 * q:
        u = phase - q
        return 0.5 * a * q + a * u - 0.5 * v * u * u
    u = phase - 3.0 * q
    return 0.5 * a * q - a * u + 0.5 * v * u * u


def rounded_triangle_wave(t_s: float, amplitude_m: float, speed_m_s: float,
                          accel_m_s2: float) -> tuple[float, float]:
    """:func:`triangle_wave` as a slideway with a finite acceleration drives it: (position [m],
    velocity [m/s]) at ``t_s``.

    The ideal wave averaged over the last tau = 2 v / a seconds: its velocity then changes at
    ``accel_m_s2`` from +v to -v over tau at each corner (and from 0 to v over tau / 2 at the
    start, tau / 2 late), the position peaks at A - v^2 / (2 a) (a parabola over the corner), the
    period is the same 4 A / v. ``accel_m_s2`` = inf: the ideal wave.

    Examples
    --------
    >>> rounded_triangle_wave(1.0, 0.1, 0.05, math.inf) == triangle_wave(1.0, 0.1, 0.05)
    True
    >>> p, v = rounded_triangle_wave(2.05, 0.1, 0.05, 1.0)       # at the top corner, tau = 0.1 s
    >>> round(p, 6), round(v, 9) + 0.0
    (0.09875, 0.0)
    """
    if not accel_m_s2 < math.inf or amplitude_m <= 0.0 or speed_m_s <= 0.0:
        return triangle_wave(t_s, amplitude_m, speed_m_s)
    tau = 2.0 * speed_m_s / accel_m_s2
    p = (_triangle_integral(t_s, amplitude_m, speed_m_s) - _triangle_integral(t_s - tau, amplitude_m, speed_m_s)) / tau
    v = (triangle_wave(t_s, amplitude_m, speed_m_s)[0] - triangle_wave(t_s - tau, amplitude_m, speed_m_s)[0]) / tau
    return p, v


@dataclass(frozen=True, kw_only=True)
class TargetSimulator:
    """The port's mount driven by triangle waves per axis about ``start_m`` (the port level).

    Parameters
    ----------
    start_m
        Where the port starts (the waves' midpoint) in {B}, x, y, z [m].
    amplitude_m
        Triangle amplitude per axis [m] (the §5 simulator: at most 0.12 m).
    speed_m_s
        Slideway speed per axis [m/s] (the §5 simulator: at most 0.1 m/s).
    hold_s
        The port stands at ``start_m`` until this time [s], then the waves start.
    accel_m_s2
        The slideways' acceleration [m/s^2] (:func:`rounded_triangle_wave`); inf: ideal
        triangle waves, the velocity stepping at each corner.

    Examples
    --------
    >>> sim = TargetSimulator(start_m=(1.0, 0.0, 0.0), amplitude_m=(0.0, 0.1, 0.1), speed_m_s=(0.0, 0.05, 0.04))
    >>> pose, twist = sim(1.0)
    >>> [round(v, 9) for v in pose[:3]], [round(v, 9) for v in twist[:3]]
    ([1.0, 0.05, 0.04], [0.0, 0.05, 0.04])
    """

    start_m: tuple[float, float, float]
    amplitude_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    speed_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    hold_s: float = 0.0
    accel_m_s2: float = math.inf

    def __post_init__(self) -> None:
        for name in ("start_m", "amplitude_m", "speed_m_s"):
            v = getattr(self, name)
            if len(v) != 3 or not all(math.isfinite(float(x)) for x in v):
                raise ParameterError(name, list(v), "three finite numbers (x, y, z)")
        for name in ("amplitude_m", "speed_m_s"):
            if any(float(x) < 0.0 for x in getattr(self, name)):
                raise ParameterError(name, list(getattr(self, name)), "non-negative per axis")
        if not (self.hold_s >= 0.0):
            raise ParameterError("hold_s", self.hold_s, "a time >= 0 s (inf: held until started)")
        if not self.accel_m_s2 > 0.0:
            raise ParameterError("accel_m_s2", self.accel_m_s2, "> 0 m/s^2 (inf: ideal triangles)")

    def start_waves(self, t_s: float) -> None:
        """Start the waves at ``t_s`` [s] (the port held at ``start_m`` until then): a target
        simulator started by the operator, e.g. once the connector is latched."""
        if not (math.isfinite(t_s) and t_s >= 0.0):
            raise ParameterError("t_s", t_s, "a finite time >= 0 s")
        object.__setattr__(self, "hold_s", float(t_s))

    def position(self, t_s: float) -> tuple[float, float, float]:
        """The port's position at ``t_s`` [m]."""
        return self(t_s)[0][:3]

    def __call__(self, t_s: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(pose6, twist6) of the port's mount at ``t_s``: x, y, z [m], level (0 rad); the
        velocities [m/s] (and 0 rad/s)."""
        tau = t_s - self.hold_s
        pos, vel = [], []
        for i in range(3):
            p, v = rounded_triangle_wave(tau, self.amplitude_m[i], self.speed_m_s[i], self.accel_m_s2)
            pos.append(self.start_m[i] + p)
            vel.append(v)
        return (pos[0], pos[1], pos[2], 0.0, 0.0, 0.0), (vel[0], vel[1], vel[2], 0.0, 0.0, 0.0)
