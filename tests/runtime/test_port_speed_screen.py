"""The approach's port-speed screen (runtime.pose): the chord over [runtime] port_speed_window_s
admits §5.3's sway with reversals on a compliant mount and the laser noise, and §5.2's 128 mm/s;
a jump of the estimate still stops on the frame it arrives."""

from __future__ import annotations

import math

import numpy as np

from umbilical_design.laws.platform.stewart import Stewart
from umbilical_design.runtime.phases import Phase
from umbilical_design.runtime.pose import PoseEstimator


def _estimator(plant):
    st = Stewart.from_plant(plant)
    pe = PoseEstimator(st, use_forward_kinematics=False, fault_ticks=3, port_speed_max_m_s=0.1, off_axis_max_m=0.01,
                       approach_speed_max_m_s=0.2, speed_window_s=0.2)
    pe.start(st.home.tolist())
    return pe, st.home.tolist()


def _feed(pe, home, offsets, period=0.04):
    faults = []
    for k, off in enumerate(offsets):
        faults.append(pe.update(None, home, list(off), k * period, Phase.APPROACH))
    return faults


def test_the_sway_with_overshooting_reversals_and_noise_passes(plant):
    """§5.2's 100 / 80 mm/s (128 mm/s combined) reversing every 2 s with a 30 % overshoot of the
    speed at each reversal (a compliant mount's ringing) and 1 mm of position noise per axis and frame
    (the laser noise through the target-to-port offset): no fault over 10 s; the per-frame
    speed of the same stream exceeds 0.2 m/s (what the single-frame screen stopped on)."""
    rng = np.random.default_rng(3)
    t = np.arange(0, 10, 0.04)
    shape = np.sign(np.sin(math.pi * t / 2.0)) * (1 + 0.3 * np.exp(-((t % 2.0) / 0.15)) * np.cos(t % 2.0 * 30))
    vy, vz = 0.100 * shape, 0.080 * shape
    y, z = np.cumsum(vy) * 0.04, np.cumsum(vz) * 0.04
    offs = np.c_[np.full_like(t, 0.2), y, z] + rng.normal(0, 0.001, (len(t), 3))
    pe, home = _estimator(plant)
    faults = _feed(pe, home, offs)
    bad = [(i, f) for i, f in enumerate(faults) if f]
    assert not bad, bad[:3]
    frame = np.hypot.reduce(np.diff(offs, axis=0), axis=1) / 0.04
    assert frame.max() > 0.2


def test_a_jump_stops_on_its_frame_and_a_fast_port_stops(plant):
    """A 30 mm jump of the estimate in one frame stops there; a port moving at 0.25 m/s stops
    once the window's chord shows it."""
    pe, home = _estimator(plant)
    offs = [(0.2, 0.001 * k, 0.0) for k in range(10)] + [(0.2, 0.039, 0.0)]
    faults = _feed(pe, home, offs)
    assert faults[:-1] == [""] * 10 and "jumped" in faults[-1]
    pe, home = _estimator(plant)
    faults = _feed(pe, home, [(0.2, 0.01 * k, 0.0) for k in range(12)])
    assert any("port moving at" in f for f in faults)
