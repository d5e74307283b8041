"""A jammed valve spool, told from the leg observer's innovation (the LVDT reading less its
one-tick prediction, ``hydraulic.observer``): faster than the watchdog's 0.25 s averages.

A leg whose valve no longer follows its command moves as the stuck spool drives it, while the
observer predicts the motion of the commanded input. Over the window of a first-order average
(time constant ``window_s``) the detector compares per leg

    s = LP(l - l-)          (the innovation, averaged)
    a = LP(|u|)             (the command the observer was driven by, averaged)

and reports the leg when

    |s| > z sigma_s sigma_n + g_v dv_load + tolerance g_u a

- ``g_u`` [m/V]: the steady innovation per volt of command that does not reach the leg,
  C (I - Phi (I - L C))^-1 Gamma (a constant input error through the observer's error
  dynamics, :func:`innovation_per_volt`). A jammed spool at u_s gives s -> g_u (u_s - u) once the
  command u has moved on; a healthy leg's model error (the valve's flow off the linearised
  servo model) is a part of its command's effect: ``tolerance`` (:data:`FLOW_TOLERANCE`) of it.
- ``g_v dv_load`` [m]: a load the servo model does not carry (up to the contact-force limit F on
  one leg) slows the leg by dv_load = k_c F / A^2 (the valve's flow-pressure coefficient k_c of the
  linearised eq. 20, the cap area A), which the observer sees as the steady innovation of a speed
  error, g_v = C (I - Phi (I - L C))^-1 [T, 0, 0] per m/s (:func:`innovation_per_speed`).
- ``sigma_s`` [1]: the average's stationary standard deviation per unit of white LVDT noise
  (sigma_n, ``[sensors] lvdt_noise_m``), from the observer's error dynamics by the discrete
  Lyapunov equation (:func:`window_noise_gain`).
- ``z``: the normal quantile at the stated false-alarm rate (:data:`FALSE_ALARMS_PER_HOUR` per
  hour of operation, each tick of each of the six legs a trial: :func:`false_alarm_z`).

Plain floats: the runtime's tick runs :meth:`JamDetector.update`.
"""

from __future__ import annotations

import math
from statistics import NormalDist
from typing import NamedTuple

import numpy as np

from ...numerics.lyapunov import stationary_covariance

__all__ = ["FALSE_ALARMS_PER_HOUR", "FLOW_TOLERANCE", "JAM_WINDOW_S", "JamDetector", "JamSettings",
           "false_alarm_z", "innovation_per_speed", "innovation_per_volt", "jam_settings", "window_noise_gain"]

FALSE_ALARMS_PER_HOUR = 1e-3
"""The requirement on false stops: at most one in 1000 hours of operation from LVDT noise alone."""

FLOW_TOLERANCE = 0.75
"""The requirement on a healthy leg: its motion departs from its command's modelled effect by
less than three quarters of that effect (the valve's flow against the linearised servo model
across the load pressures, with its compensation's guard and the chambers' compressibility); a
jammed spool departs by all of it once the command has moved on."""

JAM_WINDOW_S = 0.02
"""The innovation's averaging time [s]: ten ticks at 500 Hz, a tenth of the watchdog's, a few
times the observer's own error time constant (its triple pole 0.65 at 2 ms: 4.6 ms)."""


def false_alarm_z(rate_per_hour: float, servo_hz: float, legs: int = 6) -> float:
    """The two-sided normal quantile z at which ``legs`` independent trials per tick at
    ``servo_hz`` false-alarm at ``rate_per_hour`` (a conservative count: successive averages are
    correlated, so they cross less often than independent trials would).

    Examples
    --------
    >>> round(false_alarm_z(1e-3, 500.0), 2)
    6.48
    """
    p = rate_per_hour / (3600.0 * servo_hz * legs)
    return NormalDist().inv_cdf(1.0 - 0.5 * p)


def _error_matrices(phi: np.ndarray, gamma: np.ndarray, gain: np.ndarray):
    c = np.array([1.0, 0.0, 0.0])
    a = phi @ (np.eye(3) - np.outer(gain, c))       # the prediction error's transition
    return c, a


def innovation_per_volt(phi: np.ndarray, gamma: np.ndarray, gain: np.ndarray) -> float:
    """g_u [m/V]: the steady innovation when the leg receives a constant volt less than the
    observer assumes, C (I - Phi (I - L C))^-1 Gamma (the prediction error e- obeys
    e-' = Phi (I - L C) e- + Gamma du).

    Examples
    --------
    >>> phi = np.array([[1.0, 0.002, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    >>> round(innovation_per_volt(phi, np.array([0.0, 1e-3, 0.0]), np.array([0.5, 50.0, 0.0])) * 1e6, 3)
    20.0
    """
    c, a = _error_matrices(phi, gamma, gain)
    return float(c @ np.linalg.solve(np.eye(3) - a, np.asarray(gamma, dtype=float)))


def innovation_per_speed(phi: np.ndarray, gain: np.ndarray, period_s: float) -> float:
    """g_v [m per m/s]: the steady innovation when the leg moves a constant m/s slower than the
    observer predicts, in magnitude (a position error of ``period_s`` per tick through the prediction error's
    dynamics).

    Examples
    --------
    >>> phi = np.array([[1.0, 0.002, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    >>> abs(innovation_per_speed(phi, np.array([0.5, 50.0, 0.0]), 0.002)) > 0.0
    True
    """
    return innovation_per_volt(phi, np.array([period_s, 0.0, 0.0]), gain)


def window_noise_gain(phi: np.ndarray, gain: np.ndarray, window_gain: float) -> float:
    """sigma_s [1]: the stationary standard deviation of the innovation's first-order average
    (step ``window_gain``) per unit of white LVDT noise. The state [e-; s] steps as
    e-' = A e- - Phi L n, s' = (1 - g) s + g (C e- + n): the discrete Lyapunov equation of that
    pair, its s entry.

    Examples
    --------
    A deadbeat-free observer that ignores the LVDT (L = 0) leaves the noise alone in the
    innovation: the average of white noise, g / (2 - g) of its variance:

    >>> phi = np.eye(3)
    >>> round(window_noise_gain(0.5 * phi, np.zeros(3), 0.1) ** 2, 6), round(0.1 / 1.9, 6)
    (0.052632, 0.052632)
    """
    c, a = _error_matrices(phi, np.zeros(3), gain)
    g = float(window_gain)
    m = np.zeros((4, 4))
    m[:3, :3] = a
    m[3, :3] = g * c
    m[3, 3] = 1.0 - g
    b = np.r_[-(phi @ gain), g]
    cov = stationary_covariance(m, np.outer(b, b))
    return math.sqrt(max(float(cov[3, 3]), 0.0))


class JamSettings(NamedTuple):
    """The detector's numbers (SI).

    Attributes
    ----------
    window_gain
        Step of the first-order averages [1]: servo period / :data:`JAM_WINDOW_S`.
    noise_threshold_m
        z sigma_s sigma_n + g_v dv_load [m]: the averaged innovation's noise part at the
        false-alarm rate and the unmodelled load's.
    volt_gain_m_per_v
        ``tolerance`` g_u [m/V]: the allowance per volt of the averaged command.
    window_s
        The averaging time [s] (for messages).
    """

    window_gain: float
    noise_threshold_m: float
    volt_gain_m_per_v: float
    window_s: float = JAM_WINDOW_S


def jam_settings(phi: np.ndarray, gamma: np.ndarray, gain: np.ndarray, servo_period_s: float,
                 lvdt_noise_m: float, load_speed_m_s: float = 0.0, window_s: float = JAM_WINDOW_S, tolerance: float = FLOW_TOLERANCE,
                 rate_per_hour: float = FALSE_ALARMS_PER_HOUR) -> JamSettings:
    """The detector's settings from the observer (Phi, Gamma, L), the servo period [s], the
    LVDT noise [m], the speed a load the model does not carry costs the leg [m/s] (k_c F / A^2)
    and the stated requirements (module docstring).

    Examples
    --------
    >>> phi = np.array([[1.0, 0.002, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    >>> s = jam_settings(phi, np.array([0.0, 1e-3, 0.0]), np.array([0.5, 50.0, 0.0]), 0.002, 2e-6)
    >>> round(s.volt_gain_m_per_v * 1e6, 3), s.noise_threshold_m > 0.0
    (15.0, True)
    """
    g = min(1.0, servo_period_s / window_s)
    z = false_alarm_z(rate_per_hour, 1.0 / servo_period_s)
    sigma = window_noise_gain(phi, gain, g)
    floor = z * sigma * lvdt_noise_m + abs(innovation_per_speed(phi, gain, servo_period_s)) * load_speed_m_s
    return JamSettings(window_gain=g, noise_threshold_m=floor,
                       volt_gain_m_per_v=tolerance * abs(innovation_per_volt(phi, gamma, gain)), window_s=window_s)


class JamDetector:
    """The six legs' averaged innovations and commands, and the jam test (module docstring);
    allocation-free, never raises on finite input (a NaN innovation: no update).

    Parameters
    ----------
    settings
        :class:`JamSettings`.
    state
        An object with list attributes ``innovation_avg`` and ``command_avg`` (six each) the
        detector works in.

    Examples
    --------
    >>> class S: innovation_avg = [0.0] * 6; command_avg = [0.0] * 6
    >>> d = JamDetector(JamSettings(0.1, 1e-5, 1e-4), S())
    >>> [d.update([0.0] * 6, [1.0] * 6) for _ in range(50)][-1]
    -1
    >>> [d.update([5e-4, 0, 0, 0, 0, 0], [1.0] * 6) for _ in range(50)][-1]      # 500 um against 110 um
    0
    """

    __slots__ = ("settings", "state")

    def __init__(self, settings: JamSettings, state) -> None:
        self.settings, self.state = settings, state

    def reset(self) -> None:
        st = self.state
        st.innovation_avg[:] = [0.0] * 6
        st.command_avg[:] = [0.0] * 6

    def update(self, innovation_m, command_v) -> int:
        """One tick: the innovations [m] (NaN: that leg had no reading) and the observer's
        commands [V]. Returns the first jammed leg's index, or -1."""
        st = self.settings
        g, noise, per_volt = st.window_gain, st.noise_threshold_m, st.volt_gain_m_per_v
        s, a = self.state.innovation_avg, self.state.command_avg
        jammed = -1
        for i in range(6):
            e = innovation_m[i]
            if e == e:
                s[i] += g * (e - s[i])
                u = command_v[i]
                a[i] += g * ((u if u >= 0.0 else -u) - a[i])
            lim = noise + per_volt * a[i]
            if jammed < 0 and (s[i] > lim or s[i] < -lim):
                jammed = i
        return jammed

    def excess_m(self, i: int) -> tuple[float, float]:
        """Leg ``i``'s averaged innovation and its limit now [m] (for the fault's message)."""
        st = self.settings
        return (self.state.innovation_avg[i],
                st.noise_threshold_m + st.volt_gain_m_per_v * self.state.command_avg[i])
