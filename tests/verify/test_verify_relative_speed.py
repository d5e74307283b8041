"""check-gains' relative-speed screen check (``verify.operating``): the latched screen's false
stops on the rig's vision noise per frame, from [sensors] and [vision] and the chord over
[runtime] port_speed_window_s; both shipped files pass, a window of two frames (a chord of one
frame) fails, as do noisier lasers."""

from __future__ import annotations

import dataclasses

import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.verify.checks import Checks
from umbilical_design.verify.operating import RELATIVE_SPEED_FALSE_ALARM, verify_runtime

from tests.conftest import REPO

NAME = "runtime.relative_speed_screen"


def _check(gf):
    c = Checks()
    verify_runtime(gf, c)
    return {ch.name: ch for ch in c.items}[NAME]


@pytest.mark.parametrize("path", ["examples/gains.toml", "examples/section5/gains.toml"])
def test_the_shipped_files_pass(path):
    ch = _check(load_gainfile(REPO / path))
    assert ch.ok and ch.value <= RELATIVE_SPEED_FALSE_ALARM and ch.limit == RELATIVE_SPEED_FALSE_ALARM
    assert "mm/s per axis" in ch.message


def test_one_frame_chord_or_noisy_lasers_fail():
    gf = load_gainfile(REPO / "examples" / "gains.toml")
    rt = dataclasses.replace(gf.runtime, port_speed_window_s=0.08)      # two frames: a chord of one
    short = dataclasses.replace(gf, sections={**gf.sections, "runtime": rt})
    ch = _check(short)
    assert not ch.ok and ch.value > 1e-3, ch       # about 0.9 % per frame: the false stops seen
    noisy = dataclasses.replace(gf, plant=dataclasses.replace(
        gf.plant, sensors=dataclasses.replace(gf.plant.sensors, laser_noise_m=0.004)))
    assert not _check(noisy).ok
