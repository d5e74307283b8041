"""The runtime's activation (``runtime.activation``): every part built from the runtime's config
alone, with the file's numbers, wired as the controller uses them."""

from __future__ import annotations

import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller
from umbilical_design.runtime.activation import LVDT_PLAUSIBLE_M, build_parts
from umbilical_design.runtime.config import RuntimeConfig

from tests.conftest import REPO


@pytest.fixture(scope="module")
def gains():
    return load_gainfile(REPO / "examples" / "gains.toml")


def test_the_parts_carry_the_files_numbers(gains):
    p = build_parts(gains)
    lim, rt, st = gains.limits, gains.runtime, p.stewart
    cfg = RuntimeConfig.from_gain_file(gains)
    low, high = cfg.stroke_low_m, cfg.stroke_high_m
    assert (low, high) == (st.length_min_m + lim.stroke_margin_m, st.length_max_m - lim.stroke_margin_m)
    sl = p.screen.limits
    assert (sl.stroke_low_m, sl.stroke_high_m, sl.force_limit_n) == (low, high, lim.contact_force_limit_n)
    assert sl.servo_period_s == 1.0 / gains.rates.servo_hz
    assert sl.pressure_max_pa == gains.plant.supply.supply_pressure_pa + rt.pressure_tolerance_pa
    ls = p.legs.settings
    assert ls.plausible_low_m == st.length_min_m - LVDT_PLAUSIBLE_M and ls.glitch_m == rt.lvdt_innovation_max_m
    assert p.impedance.x_e_initial == gains.adaptive.x_e_initial            # the verified field, not 0.0
    assert p.estimator.stiffness_estimate == min(max(gains.adaptive.k_e_initial, gains.adaptive.stiffness_min),
                                                 gains.adaptive.stiffness_max)
    assert p.reference.limits.approach_speed_m_s == lim.approach_speed_max_m_s
    assert (p.comp is None) == (not gains.hydraulic.compensated)
    assert (p.legs.decoupling is None) == (gains.hydraulic.decoupling != "leg-space-mass")


def test_the_plate_compensation_goes_into_the_screen_only_for_the_plate_sensor(gains):
    plate = build_parts(gains, force_sensor="plate")
    contact = build_parts(gains, force_sensor="contact")
    assert gains.plant.body.front_mass_kg > 0
    assert plate.plate is not None and plate.screen.compensation is plate.plate
    assert contact.plate is None and contact.screen.compensation is None
    # the plate reads the pose estimate the pose part updates (the same list, not a copy)
    assert plate.plate.pose is plate.pose_estimator.pose


def test_the_controller_holds_the_built_parts(gains):
    c = Controller(gains, unverified_for_tests=True)
    assert c.plate is not None and c.screen.compensation is c.plate
    assert c._screen == c.screen.screen and c._predict == c.legs.predict        # the tick's bound calls
    assert (c.config.stroke_low_m, c.config.stroke_high_m) == (c.stewart.length_min_m + gains.limits.stroke_margin_m,
                                                               c.stewart.length_max_m - gains.limits.stroke_margin_m)
    assert c.config.pin_out_m == gains.plant.docking.pin_length_m + gains.plant.following.pin_clear_margin_m
