"""Flow law (eqs. 15, 16, 20) and flow compensation h(p_L) (eqs. 22-24) with its guards."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.laws.hydraulic.valve import FlowCompensation, ValveModel


@pytest.fixture()
def valve(plant):
    return ValveModel.from_plant(plant)


@pytest.fixture()
def comp(plant):
    return FlowCompensation.from_plant(plant)


def test_rated_flow_is_reproduced(plant, valve):
    # the valve's own chamber law (eqs. 15-16, 2/rho per land) at full spool, each land dropping
    # half the rated drop (p_r = 0: p1 = p_s - dp/2, p2 = dp/2), delivers the catalogue's rated
    # flow through both chambers; so does the load-flow law (eq. 20) at p_s - p_L = dp
    v = plant.valve
    ps, dp = plant.supply.supply_pressure_pa, v.rated_pressure_drop_pa
    q1, q2 = valve.chamber_flows(v.spool_stroke_m, ps - dp / 2, dp / 2)
    assert q1 == pytest.approx(v.rated_flow_m3_per_s, rel=1e-12)
    assert q2 == pytest.approx(v.rated_flow_m3_per_s, rel=1e-12)
    assert valve.load_flow(v.spool_stroke_m, ps - dp) == pytest.approx(v.rated_flow_m3_per_s, rel=1e-12)


@pytest.mark.parametrize("xv", [2e-4, -2e-4])
def test_chamber_flows_closed_form(plant, valve, xv):
    p1, p2 = 9e6, 4e6
    k = valve.discharge_coefficient * valve.area_gradient_m * math.sqrt(2 / valve.density_kg_per_m3)
    ps = plant.supply.supply_pressure_pa
    q1, q2 = valve.chamber_flows(xv, p1, p2)
    if xv >= 0:   # eq. 15, 16 upper lines
        assert q1 == pytest.approx(k * xv * math.sqrt(ps - p1), rel=1e-12)
        assert q2 == pytest.approx(k * xv * math.sqrt(p2), rel=1e-12)
    else:         # lower lines
        assert q1 == pytest.approx(k * xv * math.sqrt(p1), rel=1e-12)
        assert q2 == pytest.approx(k * xv * math.sqrt(ps - p2), rel=1e-12)


@pytest.mark.parametrize("xv", [3e-4, -3e-4, 1e-6])
@pytest.mark.parametrize("pl_ratio", [-0.6, 0.0, 0.3, 0.8])
def test_load_flow_is_mean_of_chamber_flows(plant, valve, xv, pl_ratio):
    # eq. 20 follows from eqs. 15-16 with p1 + p2 = p_s, p_r = 0: q_L = (q1 + q2)/2
    ps = plant.supply.supply_pressure_pa
    pl = pl_ratio * ps
    p1, p2 = (ps + pl) / 2, (ps - pl) / 2
    q1, q2 = valve.chamber_flows(xv, p1, p2)
    assert valve.load_flow(xv, pl) == pytest.approx(0.5 * (q1 + q2), rel=1e-12)


def test_compensated_flow_is_linear_in_spool(plant, valve, comp):
    # eq. 24: inside the guard q_L(h x_v, p_L) = C_d w x_v sqrt(p_s/rho) exactly (no deadband)
    from dataclasses import replace
    comp = replace(comp, deadband_v=0.0)
    ps = plant.supply.supply_pressure_pa
    kq = valve.flow_gain_m2_s
    ksv = valve.spool_gain_m_per_v
    rng = np.random.default_rng(1)
    for _ in range(2000):
        u = rng.uniform(-1.0, 1.0) * comp.input_max_v * 0.2
        if abs(u) < comp.deadband_v:
            continue
        pl = rng.uniform(-0.9, 0.9) * ps
        h = comp.gain(u, pl)
        if h * abs(u) > comp.input_max_v or (ps - math.copysign(1, u) * pl) < comp.guard_fraction * ps:
            continue
        q = valve.load_flow(ksv * h * u, pl)
        assert abs(q - kq * ksv * u) <= 1e-12 * abs(kq * ksv * u)


@pytest.mark.parametrize("pl_ratio", [0.95, 0.999, 1.0, 1.5, 10.0, 1e6])
def test_guard_holds_at_and_beyond_supply(plant, comp, pl_ratio):
    ps = plant.supply.supply_pressure_pa
    for sign in (1.0, -1.0):
        h = comp.gain(sign * 1.0, sign * pl_ratio * ps)
        assert math.isfinite(h) and 1.0 <= h <= comp.max_gain * (1 + 1e-15)
        u = comp.apply(sign * 5.0, sign * pl_ratio * ps)
        assert abs(u) <= comp.input_max_v
    assert comp.max_gain == pytest.approx(1 / math.sqrt(plant.compensation.guard_fraction))


def test_deadband_and_saturation(plant, comp):
    ps = plant.supply.supply_pressure_pa
    assert comp.gain(0.5 * comp.deadband_v, 0.8 * ps) == 1.0
    assert comp.gain(0.0, 0.8 * ps) == 1.0
    # opposing load raises the gain, assisting load lowers it (eq. 23)
    assert comp.branch_gain(1.0, 0.5 * ps) == pytest.approx(math.sqrt(2.0), rel=1e-12)
    assert comp.branch_gain(-1.0, 0.5 * ps) == pytest.approx(math.sqrt(1 / 1.5), rel=1e-12)
    # beyond the deadband the effective gain is 1 + (h - 1)(1 - d/|u|)
    d = comp.deadband_v
    assert comp.gain(1.0, 0.5 * ps) == pytest.approx(1 + (math.sqrt(2.0) - 1) * (1 - d), rel=1e-12)
    assert comp.apply(9.0, 0.5 * ps) == comp.input_max_v
    assert comp.apply(-9.0, -0.5 * ps) == -comp.input_max_v
