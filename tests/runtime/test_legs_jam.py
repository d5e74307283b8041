"""The leg servos with the jam detector on (``runtime.legs`` + ``laws.hydraulic.jam``): six legs
on the observer's own sampled model, closed by the three-state law; one valve jams and the
servos report that leg within 0.3 s, before anything else would (without the detector the
LVDT's glitch gate faults some 0.7 s after the jam, the observer by then far off the leg); the
healthy run before it reports nothing. The settings are the shipped rig's (its config)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime.activation import jam_from, legs_from
from umbilical_design.runtime.config import RuntimeConfig

from tests.conftest import REPO


@pytest.fixture(scope="module")
def cfg():
    c = RuntimeConfig.from_gain_file(load_gainfile(REPO / "examples" / "gains.toml"))
    return replace(c, decoupled=False, compensated=False)     # the per-leg law on the per-leg model


def _run(cfg, jam_tick: int, n: int, with_detector: bool = True):
    _, legs = legs_from(cfg)
    legs.settings = legs.settings._replace(jam=jam_from(cfg))
    if with_detector:
        from umbilical_design.laws.hydraulic.jam import JamDetector

        legs.jam = JamDetector(legs.settings.jam, legs.state)
    c = np.array(cfg.observer_coefficients)
    phi, gam = c[:9].reshape(3, 3), c[9:12]
    home = 0.5 * (cfg.leg_length_min_m + cfg.leg_length_max_m)
    x = [np.array([home, 0.0, 0.0]) for _ in range(6)]
    legs.start([home] * 6)
    rng = np.random.default_rng(4)
    valve = [0.0] * 6
    for k in range(n):
        t = k * cfg.servo_period_s
        ref = [home + 0.02 * np.sin(2.0 * np.pi * 0.5 * t + i) for i in range(6)]
        meas = [float(x[i][0] + cfg.lvdt_noise_m * rng.normal()) for i in range(6)]
        fault = legs.predict(meas) or legs.command(ref, meas, None)
        if fault:
            return k, fault
        valve = list(legs.state.valve) if k < jam_tick else [valve[0], *legs.state.valve[1:]]
        for i in range(6):
            x[i] = phi @ x[i] + gam * valve[i]
    return None, ""


def test_a_jammed_valve_is_reported_within_0_3_s_and_first(cfg):
    jam = 1000                                           # 2 s of healthy motion, then leg 1's spool sticks
    k, fault = _run(cfg, jam, 3000)
    assert k is not None and jam <= k <= jam + int(0.3 / cfg.servo_period_s), (k, fault)
    assert fault.startswith("leg 1 jammed"), fault
    k_other, other = _run(cfg, jam, jam + int(1.0 / cfg.servo_period_s), with_detector=False)
    assert k_other is None or k_other > k + int(0.2 / cfg.servo_period_s), (k_other, other)


def test_the_healthy_legs_report_nothing(cfg):
    assert _run(cfg, 10**9, 5000) == (None, "")
