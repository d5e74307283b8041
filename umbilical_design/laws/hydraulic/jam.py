"""A jammed valve spool, told from the leg observer's innovation (the LVDT reading less its
one-tick prediction, ``hydraulic.observer``): faster than the watchdog's 0.25 s averages.

A leg whose valve no longer follows its command moves as the stuck spool drives it, while the
observer predicts the motion of the commanded input. Per leg the detector keeps two first-order
averages,

    s = LP_w(l - l-)                                     (the innovation, over ``window_s``)
    a = LP_m(tolerance (g_u |u| + g_v |l'^|))            (the allowance, over ``memory_s``)

(u the command the prediction assumed, l'^ the observer's speed) and reports the leg when

    |s| > z sigma_s sigma_n + g_v dv_load + a

- ``g_u`` [m/V]: the steady innovation per volt of command that does not reach the leg,
  C (I - Phi (I - L C))^-1 Gamma (a constant input error through the prediction error's
  dynamics, :func:`innovation_per_volt`). A spool jammed at u_s gives s -> g_u (u_s - u) once
  the command u has moved on.
- ``g_v`` [m per m/s]: the same for a leg moving at a constant speed off the prediction
  (:func:`innovation_per_speed`).
- the allowance: a healthy leg's model error (the valve's flow and the legs' coupled loads off
  the linearised servo model) is less than :data:`FLOW_TOLERANCE` of what its command and its
  speed account for; it outlasts the command that caused it by the leg loop's settling, so the
  allowance remembers over ``memory_s`` = 4 / the slowest loop pole's decay rate (2 % settling).
- ``g_v dv_load`` [m]: a load the servo model does not carry, up to the contact-force limit F on
  one leg, slows the leg by dv_load = k_c F / A^2 (the valve's flow-pressure coefficient k_c of
  the linearised eq. 20, the cap area A).
- ``sigma_s`` [1]: the innovation average's stationary standard deviation per unit of white
  LVDT noise (sigma_n, ``[sensors] lvdt_noise_m``), from the prediction error's dynamics by the
  discrete Lyapunov equation (:func:`window_noise_gain`); ``z`` the normal quantile at the stated
  false-alarm rate (:data:`FALSE_ALARMS_PER_HOUR`, each tick of each of the six legs a trial:
  :func:`false_alarm_z`).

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

FLOW_TOLERANCE = 0.5
"""The requirement on a healthy leg: its motion departs from the observer's prediction by less
than half of what its command and its speed account for (g_u |u| + g_v |l'|); a jammed spool
departs by all of its command's change once the command has moved on."""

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
    On the servo model of eq. 25 with the observer at 0.65: 10 mm/s off reads 0.14 mm.

    >>> from umbilical_design.numerics.zoh import zoh
    >>> from umbilical_design.laws.hydraulic.servo import servo_state_matrices
    >>> from umbilical_design.laws.hydraulic.observer import observer_gain
    >>> phi, _ = zoh(*servo_state_matrices(278.0, 0.04, 0.0375), 0.002)
    >>> round(innovation_per_speed(phi, observer_gain(phi, 0.65), 0.002) * 0.01 * 1e3, 3)
    0.137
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
    window_gain, memory_gain
        Steps of the innovation's and the allowance's first-order averages [1]: servo period /
        ``window_s``, servo period / ``memory_s``.
    floor_m
        z sigma_s sigma_n + g_v dv_load [m]: the innovation average's noise part at the
        false-alarm rate and the unmodelled load's.
    volt_gain_m_per_v, speed_gain_s
        ``tolerance`` g_u [m/V] and ``tolerance`` g_v [s]: the allowance per volt of command and
        per m/s of the leg's speed.
    window_s
        The innovation's averaging time [s] (for messages).
    """

    window_gain: float
    memory_gain: float
    floor_m: float
    volt_gain_m_per_v: float
    speed_gain_s: float
    window_s: float = JAM_WINDOW_S


def jam_settings(phi: np.ndarray, gamma: np.ndarray, gain: np.ndarray, servo_period_s: float,
                 lvdt_noise_m: float, memory_s: float, load_speed_m_s: float = 0.0, window_s: float = JAM_WINDOW_S,
                 tolerance: float = FLOW_TOLERANCE, rate_per_hour: float = FALSE_ALARMS_PER_HOUR) -> JamSettings:
    """The detector's settings from the observer (Phi, Gamma, L), the servo period [s], the
    LVDT noise [m], the allowance's memory [s] (the leg loop's settling), the speed a load the
    model does not carry costs the leg [m/s] (k_c F / A^2) and the stated requirements (module
    docstring).

    Examples
    --------
    >>> from umbilical_design.numerics.zoh import zoh
    >>> from umbilical_design.laws.hydraulic.servo import servo_state_matrices
    >>> from umbilical_design.laws.hydraulic.observer import observer_gain
    >>> phi, gam = zoh(*servo_state_matrices(278.0, 0.04, 0.0375), 0.002)
    >>> s = jam_settings(phi, gam[:, 0], observer_gain(phi, 0.65), 0.002, 2e-6, 0.064)
    >>> round(s.floor_m * 1e6, 2), round(s.volt_gain_m_per_v * 1e6, 1)        # um, um/V
    (1.92, 257.7)
    """
    g = min(1.0, servo_period_s / window_s)
    z = false_alarm_z(rate_per_hour, 1.0 / servo_period_s)
    sigma = window_noise_gain(phi, gain, g)
    g_v = abs(innovation_per_speed(phi, gain, servo_period_s))
    return JamSettings(window_gain=g, memory_gain=min(1.0, servo_period_s / memory_s),
                       floor_m=z * sigma * lvdt_noise_m + g_v * load_speed_m_s,
                       volt_gain_m_per_v=tolerance * abs(innovation_per_volt(phi, gamma, gain)),
                       speed_gain_s=tolerance * g_v, window_s=window_s)


class JamDetector:
    """The six legs' averaged innovations and allowances, and the jam test (module docstring);
    allocation-free, never raises (a NaN innovation or input: that leg's averages hold).

    Parameters
    ----------
    settings
        :class:`JamSettings`.
    state
        An object with list attributes ``innovation_avg`` and ``allowance_avg`` (six each, [m])
        the detector works in.

    Examples
    --------
    >>> class S: innovation_avg = [0.0] * 6; allowance_avg = [0.0] * 6
    >>> d = JamDetector(JamSettings(0.1, 0.05, 1e-5, 1e-4, 1e-3), S())
    >>> [d.update([2e-5] * 6, [0.5] * 6, [0.01] * 6) for _ in range(100)][-1]    # 20 um against 70 um
    -1
    >>> [d.update([2e-4, 0, 0, 0, 0, 0], [0.5] * 6, [0.01] * 6) for _ in range(100)][-1]
    0
    """

    __slots__ = ("settings", "state")

    def __init__(self, settings: JamSettings, state) -> None:
        self.settings, self.state = settings, state

    def reset(self) -> None:
        st = self.state
        st.innovation_avg[:] = [0.0] * 6
        st.allowance_avg[:] = [0.0] * 6

    def update(self, innovation_m, command_v, speed_m_s) -> int:
        """One tick: the innovations [m] (NaN: that leg had no reading), the commands the
        prediction assumed [V] and the observer's speeds [m/s]. Returns the first jammed leg's
        index, or -1."""
        st = self.settings
        g, gm, floor, per_volt, per_speed = st.window_gain, st.memory_gain, st.floor_m, st.volt_gain_m_per_v, st.speed_gain_s
        s, a = self.state.innovation_avg, self.state.allowance_avg
        jammed = -1
        for i in range(6):
            e, u, v = innovation_m[i], command_v[i], speed_m_s[i]
            allow = per_volt * (u if u >= 0.0 else -u) + per_speed * (v if v >= 0.0 else -v)
            if e == e and allow == allow:
                s[i] += g * (e - s[i])
                a[i] += gm * (allow - a[i])
            lim = floor + a[i]
            if jammed < 0 and (s[i] > lim or s[i] < -lim):
                jammed = i
        return jammed

    def excess_m(self, i: int) -> tuple[float, float]:
        """Leg ``i``'s averaged innovation and its limit now [m] (for the fault's message)."""
        return self.state.innovation_avg[i], self.settings.floor_m + self.state.allowance_avg[i]
