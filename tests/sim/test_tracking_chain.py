"""The tracking chain model and the free discount's design: no lag on a port at constant speed,
above the floor on §5.2's sway, and the chosen discount better than the shipped one."""

from __future__ import annotations

import pytest

from umbilical_design.design.tracking_floor import PortReversal, tracking_floor
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime.config import RuntimeConfig
from umbilical_design.sim.tracking_chain import simulate_chain
from umbilical_design.sim.tracking_design import DISCOUNT_BOUNDS, chain_max_error, vision_noise_m
from tests.conftest import REPO

T = 0.04


@pytest.fixture(scope="module")
def rig():
    g = load_gainfile(REPO / "examples" / "gains.toml")
    return g, RuntimeConfig.from_gain_file(g)


def _revs_kw(g):
    revs = tuple(PortReversal.from_plant(g.plant, ax, v, 1.0, 0.1) for ax, v in ((1, 0.1), (2, 0.08)))
    kw = dict(period_s=T, latency_s=g.plant.sensors.vision_latency_s, noise_m=vision_noise_m(g.plant, 0.6), seeds=(0,))
    return revs, kw


@pytest.fixture(scope="module")
def least(rig):
    """The chain's (lost-frame, noisy) max errors with the runtime's tracker at the least discount."""
    g, cfg = rig
    revs, kw = _revs_kw(g)
    return chain_max_error(cfg, revs, free_discount=DISCOUNT_BOUNDS[0], **kw)


def test_a_port_at_constant_speed_is_met_without_lag(rig):
    g, cfg = rig
    rev = PortReversal(speed_m_s=0.1, accel_m_s2=1.0, amplitude_m=10.0)     # no reversal within the run
    r = simulate_chain(cfg, rev, vision_period_s=T, duration_s=3.0)
    assert r.max_m < 0.1 * 2e-3     # no lag but the hold of the tick's reference (< v dt): tracker and lead exact


def test_the_chain_stays_above_the_floor(rig):
    g, cfg = rig
    rev = PortReversal.from_plant(g.plant, 1, 0.1, 1.0, 0.1)
    f = tracking_floor(rev, T, g.plant.sensors.vision_latency_s)
    r = simulate_chain(cfg, rev, vision_period_s=T, duration_s=4.0)
    assert r.max_m >= f.max_m and r.max_m >= f.oracle_max_m


def test_the_least_discount_lowers_the_worst_error_of_the_shipped_one(rig, least):
    g, cfg = rig
    revs, kw = _revs_kw(g)
    lost_lo, noisy_lo = least
    lost_sh, noisy_sh = chain_max_error(cfg, revs, free_discount=cfg.free_tracker_discount, **kw)
    # measured at the legs' lateral capacity (3.23 m/s^2 on the Table-1 rig): one frame lost 18.5 mm
    # worst (14.7 mm at the former 8 m/s^2 cap); the lost frame dominates
    for lo, sh in zip(lost_lo, lost_sh):
        assert lo <= sh - 0.2e-3
    assert max(lost_lo) > max(noisy_lo)
    assert max(lost_lo) == pytest.approx(18.5e-3, abs=1.0e-3)


def test_an_acceleration_estimate_lowers_the_lost_frame_error(rig, least):
    """The alpha-beta-gamma tracker (not the runtime's) against the runtime's alpha-beta on the
    same chain: measured 9.6 / 10.7 mm (theta 0.1) against 14.4 / 14.1 mm (theta 0.001), y / z."""
    g, cfg = rig
    revs, kw = _revs_kw(g)
    lost_abg, _ = chain_max_error(cfg, revs, free_discount=0.1, tracker="alpha-beta-gamma", **kw)
    lost_ab, _ = least
    for abg, ab in zip(lost_abg, lost_ab):
        assert abg <= ab - 3e-3


def test_the_chain_refuses_an_unknown_tracker(rig):
    g, cfg = rig
    with pytest.raises(ValueError, match="tracker"):
        simulate_chain(cfg, PortReversal(speed_m_s=0.1, accel_m_s2=1.0, amplitude_m=0.1), vision_period_s=T,
                       duration_s=0.1, tracker="kalman")
