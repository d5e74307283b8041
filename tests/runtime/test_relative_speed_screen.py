"""The latched relative-speed screen (runtime.pose): the chord of vision's offset over [runtime]
port_speed_window_s, so that the shipped rig's vision noise (0.83 mm along x, derived from
[sensors] and [vision]) does not stop a latched connector that is not moving relative to the
port, while a port that really moves away from it at the limit or faster still stops."""

from __future__ import annotations

import numpy as np

from umbilical_design.laws.platform.stewart import Stewart
from umbilical_design.laws.vision.noise import offset_noise_m
from umbilical_design.runtime.phases import Phase
from umbilical_design.runtime.pose import PoseEstimator

LIMIT_M_S = 0.1          # [limits] relative_speed_max_m_s of both shipped rigs
PERIOD_S = 0.04          # 25 Hz vision


def _estimator(plant):
    st = Stewart.from_plant(plant)
    pe = PoseEstimator(st, use_forward_kinematics=False, fault_ticks=3, port_speed_max_m_s=LIMIT_M_S,
                       off_axis_max_m=0.01, approach_speed_max_m_s=0.2, speed_window_s=0.2)
    pe.start(st.home.tolist())
    return pe, st.home.tolist()


def _sigma(plant):
    st = Stewart.from_plant(plant)
    s = plant.sensors
    return np.array(offset_noise_m(plant.vision, st.home.tolist(), plant.docking.connector_face_m,
                                   s.vision_noise_px, s.laser_noise_m))


def _feed(pe, home, offsets):
    return [pe.update(None, home, list(off), k * PERIOD_S, Phase.FOLLOWING) for k, off in enumerate(offsets)]


def test_the_derived_noise_is_what_the_simulated_vision_shows(plant):
    """The offset's noise at the latched face: along x the lasers' (tilt through the target's
    lever), 0.83 mm; sideways 0.19-0.23 mm -- the simulated docking's latched frames show 0.86,
    0.19, 0.18 mm (seed 11, which includes the latched connector's own small motion)."""
    sx, sy, sz = _sigma(plant)
    assert 0.7e-3 < sx < 0.95e-3 and 0.1e-3 < sy < 0.3e-3 and 0.1e-3 < sz < 0.3e-3


def test_vision_noise_alone_never_stops_a_still_latched_connector(plant):
    """30 s of latched frames (750) with the derived noise and no relative motion: no stop,
    while one frame's difference of the same stream exceeds the limit (what stopped seeds 11,
    12 and 17 of inserting)."""
    rng = np.random.default_rng(11)
    sigma = _sigma(plant)
    offs = np.array(plant.docking.connector_face_m) + rng.normal(0.0, 1.0, (750, 3)) * sigma
    pe, home = _estimator(plant)
    faults = _feed(pe, home, offs)
    assert not any(faults), [f for f in faults if f][:2]
    frame = np.hypot.reduce(np.diff(offs, axis=0), axis=1) / PERIOD_S
    assert frame.max() > LIMIT_M_S


def test_a_port_moving_away_from_the_latched_connector_stops(plant):
    """The latch slips: from frame 50 on the port moves away along x at 1.5 times the limit
    (with the same noise): the screen stops within the window (5 frames) and says why; at
    half the limit it does not stop."""
    sigma = _sigma(plant)
    for speed, stops in ((1.5 * LIMIT_M_S, True), (0.5 * LIMIT_M_S, False)):
        rng = np.random.default_rng(5)
        t = np.arange(120) * PERIOD_S
        drift = np.clip(t - 50 * PERIOD_S, 0.0, None) * speed
        offs = np.c_[drift, np.zeros_like(t), np.zeros_like(t)] + rng.normal(0.0, 1.0, (120, 3)) * sigma
        pe, home = _estimator(plant)
        faults = _feed(pe, home, offs)
        first = next((k for k, f in enumerate(faults) if f), None)
        if stops:
            assert first is not None and 50 < first <= 56, first
            assert "relative to the latched connector" in faults[first]
        else:
            # (a slow drift sideways is the off-axis screen's; along x the latch's own)
            assert first is None, faults[first]
