"""The single-rod legs' own flow gain (dynamics.legs.LegModel.single_rod_gain_factor), the design's
flow gain (dynamics.flow_gain) and check-gains' coupled.flow_gain (verify.flow_gain): the
section 5 rig's approach limit cycle (a design placed for eq. 24's no-load gain)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from umbilical_design.laws.hydraulic.chamber_legs import ChamberLegs
from umbilical_design.design.servo.flow_gain import design_flow_gain_factor
from umbilical_design.laws.hydraulic.legs import LegModel
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.design.servo.flow_gain import placed_servo_model
from umbilical_design.plant.file import load_plant
from umbilical_design.verify.flow_gain import flow_gain_check, section_flow_gain_check

from tests.conftest import REPO

S5 = REPO / "examples" / "section5"


@pytest.fixture(scope="module")
def s5_plant():
    return load_plant(S5 / "plant.toml").plant


@pytest.fixture(scope="module")
def s5_gains():
    return load_gainfile(S5 / "gains.toml")


def _world_gain(plant, positions, forces, spool_v):
    """The force rate per volt of the world's legs (sim.world's law, ChamberLegs.rates) at rest at
    the holding pressures, over (K / A1) k_sh0: the flow gain factor the legs have."""
    legs = ChamberLegs(plant, 0.0)
    model = LegModel(plant, cylinder_model="asymmetric", compensated=False)
    c = plant.cylinder
    p1, p2, _ = legs.hold_pressures(forces)
    zero = np.zeros(6)
    r0 = legs.rates(positions, zero, zero, p1, p2, plant.valve.input_max_v)
    r = legs.rates(positions, zero, np.full(6, spool_v), p1, p2, plant.valve.input_max_v)
    f_rate = c.cap_area_m2 * (r.p1_rate_pa_s - r0.p1_rate_pa_s) - c.rod_side_area_m2 * (r.p2_rate_pa_s - r0.p2_rate_pa_s)
    k = model.stiffness(positions, 0.0)
    return f_rate / (k / c.cap_area_m2) / (model.k_sh0 * c.cap_area_m2 * spool_v)


@pytest.mark.parametrize("direction,sign", [("extend", 1.0), ("retract", -1.0)])
def test_single_rod_gain_matches_the_world_legs(s5_plant, direction, sign):
    # an independent numeric check: the world's two-chamber law, a 50 mV step from null
    positions = np.array([0.05, 0.1, 0.225, 0.3, 0.4, 0.225])
    forces = np.array([-15000.0, -5000.0, 0.0, 5000.0, 20000.0, 10000.0])
    world = _world_gain(s5_plant, positions, forces, sign * 0.05)
    model = LegModel(s5_plant, cylinder_model="asymmetric", compensated=False)
    got = model.single_rod_gain_factor(positions, forces, direction)
    assert got == pytest.approx(world, rel=2e-3)       # the hold spool (a few mV) is the difference


def test_single_rod_gain_closed_forms(s5_plant):
    # unloaded at mid-stroke: the lands drop p_s A1/(A1+A2) extending, p_s A2/(A1+A2) retracting
    c = s5_plant.cylinder
    a1, a2 = c.cap_area_m2, c.rod_side_area_m2
    model = LegModel(s5_plant, cylinder_model="asymmetric", compensated=False)
    y = np.array([c.design_position_m])
    v1, v2 = c.dead_volume_cap_m3 + a1 * y[0], c.dead_volume_rod_m3 + a2 * (c.stroke_m - y[0])
    area = a1 * (a1 / v1 + a2 / v2) / (a1 * a1 / v1 + a2 * a2 / v2)
    assert 1.2 < area < 1.35                                          # 0.54 area ratio
    ext = model.single_rod_gain_factor(y, np.zeros(1), "extend")[0]
    ret = model.single_rod_gain_factor(y, np.zeros(1), "retract")[0]
    assert ext == pytest.approx(area * math.sqrt(2 * a1 / (a1 + a2)), rel=1e-12)
    assert ret == pytest.approx(area * math.sqrt(2 * a2 / (a1 + a2)), rel=1e-12)
    # equal areas and volumes: the symmetric law's no-load gain exactly
    sym = s5_plant.replace(cylinder=dataclasses.replace(c, rod_diameter_m=1e-9, dead_volume_rod_m3=c.dead_volume_cap_m3))
    m = LegModel(sym, cylinder_model="asymmetric", compensated=False)
    mid = np.array([sym.cylinder.stroke_m / 2])
    assert m.single_rod_gain_factor(mid, np.zeros(1), "mean")[0] == pytest.approx(1.0, abs=1e-6)
    # with compensation a land is never below its compensated factor 1
    comp = LegModel(s5_plant, cylinder_model="asymmetric", compensated=True)
    assert comp.single_rod_gain_factor(y, np.zeros(1), "retract")[0] == pytest.approx(area, rel=1e-12)


def test_design_takes_the_largest_gain(s5_plant):
    f = design_flow_gain_factor(s5_plant, True)
    assert 1.8 < f < 2.0                 # 1.89 on the section 5 rig: retracted legs extending
    s, s0 = placed_servo_model(s5_plant), placed_servo_model(s5_plant, flow_gain="no-load")
    assert s.k_sh == pytest.approx(f * s0.k_sh, rel=1e-12)
    assert s.omega_h_rad_s == s0.omega_h_rad_s and s.zeta_h == s0.zeta_h


def test_flow_gain_check_fails_the_no_load_design_and_passes_the_shipped(s5_gains):
    ok = flow_gain_check(s5_gains)
    assert ok.ok and ok.value >= 0.15, ok.message
    # the design as it was before: placed for eq. 24's no-load k_q (the same poles, k_sh and the
    # gains scaled back): the approach that limit-cycled at 11 Hz in simulate-docking
    h = s5_gains.hydraulic
    f = h.k_sh / placed_servo_model(s5_gains.plant, flow_gain="no-load").k_sh
    old = dataclasses.replace(h, k_sh=h.k_sh / f, k_df=h.k_df * f, k_vf=h.k_vf * f, k_af=h.k_af * f)
    bad = section_flow_gain_check(s5_gains.plant, old)
    assert not bad.ok and bad.value < 0.0 and "UNSTABLE" in bad.message


def test_the_factor_kept_by_value_is_the_one_computed_afresh(s5_plant):
    """The factor is kept on what it reads (the legs' geometry, supply, body, workspace): a plant
    differing elsewhere (the single-leg design mass, the leakage, the valve) gets the kept value,
    which is exactly what its own computation gives; one differing in what it reads does not."""
    from umbilical_design.design.servo import flow_gain as fg

    p = s5_plant
    other = p.replace(cylinder=dataclasses.replace(p.cylinder, load_mass_kg=1.7 * p.cylinder.load_mass_kg),
                      valve=dataclasses.replace(p.valve, natural_frequency_hz=0.8 * p.valve.natural_frequency_hz))
    kept = design_flow_gain_factor(p, True)
    assert design_flow_gain_factor(other, True) == kept == fg._factor(other, True)
    heavier = p.replace(body=dataclasses.replace(p.body, mass_kg=1.2 * p.body.mass_kg))
    assert design_flow_gain_factor(heavier, True) == fg._factor(heavier, True) != kept
