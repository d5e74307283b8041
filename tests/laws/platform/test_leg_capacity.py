"""The legs' lateral limits (laws.platform.leg_capacity) against independent methods: the
valve's orifice law solved numerically for the chamber pressures, eq. 14's forward dynamics,
and a search over the directions of the lateral acceleration."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from umbilical_design.laws.hydraulic.valve import ValveModel
from umbilical_design.laws.platform.leg_capacity import (lateral_limits, leg_force_window_n, leg_speed_max_m_s,
                                                          open_valve_flow_coefficient)
from umbilical_design.laws.platform.rigid_body import PlatformDynamics
from umbilical_design.laws.platform.stewart import Stewart
from umbilical_design.plant.file import default_plant

PLANT = default_plant()
A1, A2 = PLANT.cylinder.cap_area_m2, PLANT.cylinder.rod_side_area_m2
PS = PLANT.supply.supply_pressure_pa


def _steady_pressures(speed_m_s: float, spool_fraction: float, plant=PLANT) -> tuple[float, float]:
    """(p1, p2) at which the valve's chamber flows (eqs. 15-16) carry a piston moving at
    ``speed_m_s`` with the spool at ``spool_fraction`` of its stroke (same sign as the speed):
    solved numerically on the valve law itself."""
    valve = ValveModel.from_plant(plant)
    x = spool_fraction * plant.valve.spool_stroke_m
    p1 = brentq(lambda p: valve.chamber_flows(x, p, 0.0)[0] - A1 * speed_m_s, -5 * PS, 5 * PS, xtol=1e-3)
    p2 = brentq(lambda p: valve.chamber_flows(x, 0.0, p)[1] - A2 * speed_m_s, -5 * PS, 5 * PS, xtol=1e-3)
    return p1, p2


def test_open_valve_coefficient_is_the_valve_laws():
    """K sqrt(drop) is one land's flow at full spool (the valve law, 1e-9)."""
    valve = ValveModel.from_plant(PLANT)
    q1, _ = valve.chamber_flows(PLANT.valve.spool_stroke_m, PS - 2e6, 0.0)
    assert math.isclose(q1, open_valve_flow_coefficient(PLANT) * math.sqrt(2e6), rel_tol=1e-9)


@pytest.mark.parametrize("speed", [0.02, 0.1, 0.2])
def test_force_window_edges_are_the_orifice_balance(speed):
    """At full spool the extending leg's force is the window's upper edge at that speed, and
    the retracting leg's the lower edge (1 N of 17 kN)."""
    p1, p2 = _steady_pressures(speed, 1.0)
    lo, hi = leg_force_window_n(PLANT, speed, PS)
    assert A1 * p1 - A2 * p2 == pytest.approx(float(hi), abs=1.0)
    p1, p2 = _steady_pressures(-speed, -1.0)
    assert A1 * p1 - A2 * p2 == pytest.approx(float(lo), abs=1.0)


@pytest.mark.parametrize("fraction", [0.9, 0.7])
def test_force_window_keeps_the_load_pressure(fraction):
    """Every force inside the window, on either branch the speed's sign picks and at any spool
    opening that gives it, has |p1 - p2| within the allowed pressure; the edges reach it or the
    spool's end (solved on the valve law)."""
    pm = fraction * PS
    speed = 0.05
    lo, hi = leg_force_window_n(PLANT, speed, pm)
    for sign in (1.0, -1.0):
        for frac in np.linspace(0.05, 1.0, 40):
            p1, p2 = _steady_pressures(sign * speed, sign * frac)
            f = A1 * p1 - A2 * p2
            if lo - 1e-6 <= f <= hi + 1e-6:
                assert abs(p1 - p2) <= pm * (1 + 1e-6)


def test_leg_speed_is_the_cylinders_or_the_valves():
    """The shipped rig's legs are held by the cylinder's 0.25 m/s; a 10 L/min valve halves the
    flow: the valve's no-load speed K sqrt(A2 p_s / S3) binds (closed form)."""
    assert leg_speed_max_m_s(PLANT) == (0.25, "cylinder.max_speed_m_s")
    import dataclasses
    small = dataclasses.replace(PLANT, valve=dataclasses.replace(PLANT.valve,
                                                                 rated_flow_m3_per_s=PLANT.valve.rated_flow_m3_per_s / 2))
    v, bound = leg_speed_max_m_s(small)
    k = open_valve_flow_coefficient(small)
    assert bound == "valve flow Q/A"
    assert v == pytest.approx(k * math.sqrt(A2 * PS / (A1 ** 3 + A2 ** 3)), rel=1e-12)
    p1, p2 = _steady_pressures(-v, -1.0, small)     # retracting at it against no load: A1 p1 = A2 p2
    assert A1 * p1 - A2 * p2 == pytest.approx(0.0, abs=1.0)


def test_home_limit_by_direction_search_and_forward_dynamics():
    """At home: the limit is the least, over 360 directions of (a_y, a_z), of the largest
    acceleration that keeps every leg's force f = J^-T (M a + G) + friction inside its window
    (bisection on each direction); at it the binding leg's forces, through eq. 14's forward
    dynamics, give back that acceleration."""
    st = Stewart.from_plant(PLANT)
    dyn = PlatformDynamics.from_plant(PLANT, st)
    q = st.home.copy()
    v_cap = 0.1
    lim = lateral_limits(PLANT, pressure_fraction=0.95, speed_cap_m_s=v_cap, poses=[q])
    s = dyn.state(q)
    speed = np.hypot(s.jacobian[:, 1], s.jacobian[:, 2]) * v_cap
    lo, hi = leg_force_window_n(PLANT, speed, 0.95 * PS)
    b = PLANT.cylinder.viscous_friction_n_s_per_m * speed

    def forces(a_vec):
        acc = np.zeros(6)
        acc[1:3] = a_vec
        return np.linalg.solve(s.jacobian.T, dyn.mass_matrix(q, s) @ acc + dyn.gravity_force(q, s))

    def inside(a_vec):
        f = forces(a_vec)
        return bool(np.all(f + b <= hi) and np.all(f - b >= lo))

    best, worst_dir = math.inf, None
    for th in np.linspace(0.0, 2 * math.pi, 360, endpoint=False):
        d = np.array([math.cos(th), math.sin(th)])
        a = brentq(lambda r: 0.5 - inside(r * d), 0.0, 100.0, xtol=1e-6)
        if a < best:
            best, worst_dir = a, d
    assert lim.accel_m_s2 == pytest.approx(best, rel=2e-3)          # 360 directions: within 1 - cos(0.5 deg)
    assert lim.accel_m_s2 <= best * (1 + 1e-6)
    acc = dyn.accelerations(q, np.zeros(6), forces(best * worst_dir))
    assert np.allclose(acc[1:3], best * worst_dir, atol=1e-9) and np.allclose(acc[[0, 3, 4, 5]], 0.0, atol=1e-9)


def test_limit_falls_with_mass_and_pressure():
    """Heavier or with less pressure allowed, the legs allow less; the speed is the legs' over
    the largest lateral share of a leg's axis."""
    nominal = lateral_limits(PLANT, pressure_fraction=1.0, speed_cap_m_s=0.2)
    heavy = lateral_limits(PLANT, pressure_fraction=1.0, mass_factor=1.1, speed_cap_m_s=0.2)
    low = lateral_limits(PLANT, pressure_fraction=0.95, speed_cap_m_s=0.2)
    assert heavy.accel_m_s2 < nominal.accel_m_s2 and low.accel_m_s2 < nominal.accel_m_s2
    assert 0.25 <= nominal.speed_m_s and 0 <= nominal.worst_leg < 6
    with pytest.raises(ValueError):
        lateral_limits(PLANT, pressure_fraction=0.0)
