"""The flow compensation's deadband law against noise: the eq. 24 flow beyond the deadband, the
noise it rectifies (closed form against quadrature of the law itself), continuity."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, stats

from umbilical_design.laws.hydraulic.valve import FlowCompensation, ValveModel


@pytest.fixture()
def valve(plant):
    return ValveModel.from_plant(plant)


def _comp(plant, d):
    return FlowCompensation(supply_pressure_pa=plant.supply.supply_pressure_pa, guard_fraction=0.05,
                            deadband_v=d, input_max_v=plant.valve.input_max_v)


@pytest.mark.parametrize("pl_ratio", [-0.6, -0.2, 0.3, 0.7])
def test_flow_beyond_the_deadband_has_the_no_load_slope(plant, valve, pl_ratio):
    # q_L(u*) = k_q k_sv (u - (1 - 1/h) d sign u): the eq. 24 flow gain beyond d, offset by a constant
    comp = _comp(plant, 0.4)
    pl = pl_ratio * plant.supply.supply_pressure_pa
    kq, ksv = valve.flow_gain_m2_s, valve.spool_gain_m_per_v
    for sign in (1.0, -1.0):
        h = comp.branch_gain(sign, pl)
        for u in (0.5, 1.0, 3.0):
            q = valve.load_flow(ksv * comp.apply(sign * u, pl), pl)
            assert q == pytest.approx(kq * ksv * sign * (u - (1 - 1 / h) * 0.4), rel=1e-12)


def test_the_law_is_continuous_and_its_slope_stays_between_1_and_h(plant):
    comp = _comp(plant, 0.3)
    pl = 0.5 * plant.supply.supply_pressure_pa
    u = np.linspace(-2.0, 2.0, 40001)
    us = np.array([comp.apply(x, pl) for x in u])
    slope = np.diff(us) / np.diff(u)
    h_max = max(comp.branch_gain(1.0, pl), comp.branch_gain(-1.0, pl))
    h_min = min(comp.branch_gain(1.0, pl), comp.branch_gain(-1.0, pl))
    assert np.max(np.abs(np.diff(us))) < 2 * h_max * (u[1] - u[0])     # no step at +-d
    assert np.all(slope <= h_max + 1e-9) and np.all(slope >= h_min - 1e-9)


@pytest.mark.parametrize("d, sigma", [(0.0, 0.2), (0.02, 0.19), (0.3, 0.19), (0.57, 0.19), (0.2, 0.075)])
@pytest.mark.parametrize("pl_ratio", [0.3, -0.5])
def test_rectified_noise_closed_form_against_quadrature(plant, d, sigma, pl_ratio):
    comp = _comp(plant, d)
    pl = pl_ratio * plant.supply.supply_pressure_pa
    f = lambda u: (comp.apply(u, pl) - u) * stats.norm.pdf(u, scale=sigma)    # noqa: E731
    num = sum(integrate.quad(f, a, b, epsabs=1e-14, limit=200)[0] for a, b in ((-12 * sigma, -d), (-d, d), (d, 12 * sigma)))
    assert comp.noise_flow_v(sigma, pl) == pytest.approx(num, rel=1e-7, abs=1e-15)


def test_sign_switch_rectifies_sigma_over_sqrt_2pi_and_3_sigma_removes_it(plant):
    ps = plant.supply.supply_pressure_pa
    sign_law, dead = _comp(plant, 0.0), _comp(plant, 3 * 0.19)
    hp, hm = sign_law.branch_gain(1.0, 0.3 * ps), sign_law.branch_gain(-1.0, 0.3 * ps)
    assert sign_law.noise_flow_v(0.19, 0.3 * ps) == pytest.approx((hp - hm) * 0.19 / math.sqrt(2 * math.pi), rel=1e-12)
    # phi(3) - 3 Q(3) = 3.82e-4: a 3-sigma deadband leaves 1/1000 of the sign switch's bias
    ratio = dead.noise_flow_v(0.19, 0.3 * ps) / sign_law.noise_flow_v(0.19, 0.3 * ps)
    assert ratio == pytest.approx((stats.norm.pdf(3) - 3 * stats.norm.sf(3)) * math.sqrt(2 * math.pi), rel=1e-9)
    assert ratio < 1e-3
