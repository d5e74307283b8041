"""The tracking floor against closed forms and an independent oracle-delayed tracker, and every
tracker of the runtime's family above it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.design.tracking_floor import PortReversal, tracking_floor
from umbilical_design.laws.impedance.port_tracker import PortTracker
from umbilical_design.plant.file import default_plant
from umbilical_design.sim.target_simulator import rounded_triangle_wave

T, L = 0.04, 0.02          # the rig's 25 Hz vision, 20 ms late
RIGID = PortReversal(speed_m_s=0.1, accel_m_s2=1.0, amplitude_m=0.1)


def test_rigid_port_floor_is_a_quarter_of_a_times_the_oldest_age_squared():
    f = tracking_floor(RIGID, T, L)
    assert f.max_m == pytest.approx(1.0 * (L + T) ** 2 / 4, rel=1e-3)          # 0.9 mm
    # RMS closed form: (2 / P) (1 / T) int_0^{L+T} (a u^2 / 2)^2 min(T, L + T - u) du
    a, age = 1.0, L + T
    inner = (a * a / 4) * (T * L ** 5 / 5 + (age * (age ** 5 - L ** 5) / 5 - (age ** 6 - L ** 6) / 6))
    assert f.rms_m == pytest.approx(math.sqrt(2.0 / 4.0 * inner / T), rel=2e-3)
    assert f.oracle_max_m == pytest.approx(2 * f.max_m, rel=0.01)             # a (L + T)^2 / 2
    assert f.peak_accel_m_s2 == pytest.approx(1.0, rel=1e-6)


def _oracle_on_wave(period_s, latency_s, speed, accel, amp, dt=1e-4, t_end=4.5):
    """An independent oracle-delayed tracker on the target simulator's own rounded wave: the
    true position and speed at each capture, extrapolated at constant speed to the time."""
    t = np.arange(0.0, t_end, dt)
    pv = np.array([rounded_triangle_wave(x, amp, speed, accel) for x in t])
    err = []
    for phase in np.linspace(0.0, period_s, 8, endpoint=False):
        k = np.floor((t - latency_s - phase) / period_s)
        tk = k * period_s + phase
        ok = tk > 1.5
        idx = np.round(tk[ok] / dt).astype(int)
        est = pv[idx, 0] + pv[idx, 1] * (t[ok] - tk[ok])
        err.append(np.max(np.abs(pv[ok, 0] - est)))
    return max(err)


def test_oracle_matches_an_independent_run_on_the_target_simulators_wave():
    f = tracking_floor(RIGID, T, L)
    assert _oracle_on_wave(T, L, 0.1, 1.0, 0.1) == pytest.approx(f.oracle_max_m, rel=0.02)


def _tracker_max(theta, wave_t, wave_p, dt):
    """The runtime's alpha-beta tracker (free discount theta) alone, noise-free, read at every
    grid time at the age its newest sample has; its max |error| after 1.5 s."""
    tr = PortTracker(0.5, 1.0, theta)
    n_per = int(round(T / dt))
    lat = int(round(L / dt))
    worst = 0.0
    for i in range(len(wave_t)):
        j = i - lat
        if j >= 0 and j % n_per == 0:
            tr.sample(wave_t[j], [0.0, wave_p[j], 0.0], free=True)
        if wave_t[i] > 1.5 and tr.ready:
            worst = max(worst, abs(wave_p[i] - tr.position(wave_t[i])[1]))
    return worst


def test_every_tracker_of_the_runtimes_family_stays_above_the_floor_on_the_mounted_port():
    from umbilical_design.sim.tracking_chain import port_wave
    rev = PortReversal.from_plant(default_plant(), 1, 0.1, 1.0, 0.1)
    f = tracking_floor(rev, T, L)
    assert 0.1e-3 < f.max_m < f.oracle_max_m          # the mount smooths the onset, rings after
    dt = 1e-3
    t = np.arange(0.0, 3.6, dt)
    p = port_wave(rev, t)
    best = min(_tracker_max(th, t, p, dt) for th in (0.001, 0.05, 0.2, 0.5))
    assert best >= f.max_m
    assert best >= 0.9 * f.oracle_max_m               # model-free: no better than the oracle (10 % grid slack)
    # the oracle on the chain's whole wave of the mounted port (an independent integration)
    fine = 1e-4
    tf = np.arange(0.0, 3.6, fine)
    pf = port_wave(rev, tf, sub=1)
    vf = np.gradient(pf, fine)
    worst = 0.0
    for phase in np.linspace(0.0, T, 8, endpoint=False):
        tk = np.floor((tf - L - phase) / T) * T + phase
        ok = tk > 1.5
        idx = np.round(tk[ok] / fine).astype(int)
        worst = max(worst, float(np.max(np.abs(pf[ok] - pf[idx] - vf[idx] * (tf[ok] - tk[ok])))))
    assert worst == pytest.approx(f.oracle_max_m, rel=0.03)


def test_a_lost_frame_is_the_floor_of_a_sample_one_period_older():
    a = tracking_floor(RIGID, T, L + T)
    assert a.max_m == pytest.approx(1.0 * (L + 2 * T) ** 2 / 4, rel=1e-3)      # 2.5 mm
