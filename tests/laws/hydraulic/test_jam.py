"""The jam detector (``laws.hydraulic.jam``): its gains against a simulation of the observer, its
noise gain against Monte Carlo, its false-alarm quantile against the normal tail, a jammed leg
found within the bound the averages give, and a healthy noisy leg that never trips."""

from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np
import pytest

from umbilical_design.laws.hydraulic.jam import (FALSE_ALARMS_PER_HOUR, JamDetector, false_alarm_z,
                                                 innovation_per_speed, innovation_per_volt, jam_settings,
                                                 window_noise_gain)
from umbilical_design.laws.hydraulic.observer import observer_gain
from umbilical_design.laws.hydraulic.servo import servo_state_matrices
from umbilical_design.numerics.zoh import zoh

DT = 0.002


@pytest.fixture(scope="module")
def model():
    """The servo model of eq. 25 at the shipped rig's order of numbers, sampled at 500 Hz, the
    observer at 0.65 (x3)."""
    phi, gam = zoh(*servo_state_matrices(124.0, 0.02, 0.075), DT)
    return phi, gam[:, 0], observer_gain(phi, 0.65)


class _State:
    def __init__(self):
        self.innovation_avg = [0.0] * 6
        self.allowance_avg = [0.0] * 6


def _observe(phi, gam, gain, n, u_obs, u_leg, noise=None, extra_step=0.0):
    """The observer on a leg that obeys the same model but receives ``u_leg(k)`` (and moves
    ``extra_step`` [m] more each tick) while the observer assumes ``u_obs(k)``: the innovations."""
    x = np.zeros(3)          # the leg
    xh = np.zeros(3)         # the observer's estimate
    out = np.empty(n)
    for k in range(n):
        x = phi @ x + gam * u_leg(k)
        x[0] += extra_step
        pred = phi @ xh + gam * u_obs(k)
        y = x[0] + (0.0 if noise is None else noise[k])
        e = y - pred[0]
        xh = pred + gain * e
        out[k] = e
    return out


def test_innovation_per_volt_is_the_steady_innovation_of_a_volt_that_does_not_reach_the_leg(model):
    phi, gam, gain = model
    e = _observe(phi, gam, gain, 400, lambda k: 1.0, lambda k: 0.0)
    assert e[-1] == pytest.approx(-innovation_per_volt(phi, gam, gain), rel=1e-9)


def test_innovation_per_speed_is_the_steady_innovation_of_a_speed_error(model):
    phi, gam, gain = model
    e = _observe(phi, gam, gain, 400, lambda k: 0.0, lambda k: 0.0, extra_step=0.01 * DT)    # 10 mm/s more
    assert e[-1] == pytest.approx(0.01 * innovation_per_speed(phi, gain, DT), rel=1e-9)


def test_window_noise_gain_matches_monte_carlo(model):
    phi, gam, gain = model
    rng = np.random.default_rng(7)
    n, g = 60_000, 0.1
    e = _observe(phi, gam, gain, n, lambda k: 0.0, lambda k: 0.0, noise=rng.normal(size=n))
    s, avg = 0.0, np.empty(n)
    for k in range(n):
        s += g * (e[k] - s)
        avg[k] = s
    assert np.std(avg[1000:]) == pytest.approx(window_noise_gain(phi, gain, g), rel=0.05)


def test_false_alarm_z_is_the_normal_tail_at_the_stated_rate():
    z = false_alarm_z(FALSE_ALARMS_PER_HOUR, 500.0)
    trials_per_hour = 6 * 500.0 * 3600.0
    assert 2.0 * (1.0 - NormalDist().cdf(z)) * trials_per_hour == pytest.approx(FALSE_ALARMS_PER_HOUR, rel=1e-6)


def test_a_leg_jammed_shut_is_found_within_the_averages_bound(model):
    """The spool stuck at 0 V while the command steps to 1 V: the averaged innovation rises as
    g_u (1 - exp(-t / w)) toward g_u, the allowance as tolerance g_u (1 - exp(-t / m)) plus the
    floor; the first crossing of those two first-order curves is the bound (plus the observer's
    own settling, a few ticks at its 0.65 pole)."""
    phi, gam, gain = model
    st = jam_settings(phi, gam, gain, DT, 2e-6, memory_s=0.064)
    det = JamDetector(st, _State())
    rng = np.random.default_rng(3)
    x, xh = np.zeros(3), np.zeros(3)
    found = None
    for k in range(500):
        x = phi @ x                                   # the leg: its spool jammed shut
        pred = phi @ xh + gam * 1.0
        e = x[0] + 2e-6 * rng.normal() - pred[0]
        xh = pred + gain * e
        jammed = det.update([e] * 6, [1.0] * 6, [float(xh[1])] * 6)
        if jammed >= 0:
            found = k
            break
    g_u = abs(innovation_per_volt(phi, gam, gain))
    w, m = DT / st.window_gain, DT / st.memory_gain
    t = np.arange(1, 500) * DT
    crossing = t[np.argmax(g_u * (1 - np.exp(-t / w)) > st.floor_m + st.volt_gain_m_per_v * (1 - np.exp(-t / m)))]
    assert found is not None and found * DT <= crossing + 10 * DT, (found, crossing)


def test_a_healthy_noisy_leg_never_trips(model):
    """A leg on the observer's own model, commanded through 2 Hz swings of +-2 V, with the
    LVDT's white noise: 200 000 ticks (400 s) and no report."""
    phi, gam, gain = model
    st = jam_settings(phi, gam, gain, DT, 2e-6, memory_s=0.064)
    det = JamDetector(st, _State())
    rng = np.random.default_rng(11)
    x, xh = np.zeros(3), np.zeros(3)
    worst = 0.0
    for k in range(200_000):
        u = 2.0 * math.sin(2.0 * math.pi * 2.0 * k * DT)
        x = phi @ x + gam * u
        pred = phi @ xh + gam * u
        e = x[0] + 2e-6 * rng.normal() - pred[0]
        xh = pred + gain * e
        assert det.update([e] * 6, [u] * 6, [float(xh[1])] * 6) == -1, k
        worst = max(worst, abs(det.state.innovation_avg[0]) / (st.floor_m + det.state.allowance_avg[0]))
    assert worst < 1.0


def test_a_missing_reading_holds_the_averages(model):
    phi, gam, gain = model
    det = JamDetector(jam_settings(phi, gam, gain, DT, 2e-6, memory_s=0.064), _State())
    det.update([1e-5] * 6, [1.0] * 6, [0.0] * 6)
    before = list(det.state.innovation_avg)
    assert det.update([math.nan] * 6, [1.0] * 6, [0.0] * 6) == -1
    assert det.state.innovation_avg == before
