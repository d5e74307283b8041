"""The port tracker's x axis: the held discount in every phase, its speed noise's closed form
against Monte Carlo, and the force-budget requirement on both shipped rigs."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.laws.impedance.port_tracker import PortTracker, speed_noise_m_s, x_speed_noise_ok
from umbilical_design.laws.platform.stewart import Stewart
from umbilical_design.laws.vision.noise import offset_noise_m
from umbilical_design.verify.docking_scenarios import SCENARIOS

from tests.conftest import REPO

RIGS = ("examples/gains.toml", "examples/section5/gains.toml")


@pytest.mark.parametrize("theta", [0.05, 0.5])
def test_speed_noise_closed_form_matches_monte_carlo(theta):
    rng = np.random.default_rng(5)
    sigma, period, n = 0.8e-3, 0.04, 40_000
    tr = PortTracker(theta, 10.0)
    speeds = np.empty(n)
    for k in range(n):
        tr.sample(k * period, [sigma * rng.normal(), 0.0, 0.0])
        speeds[k] = tr.speed[0]
    assert np.std(speeds[200:]) == pytest.approx(speed_noise_m_s(theta, sigma, period), rel=0.05)


def test_x_keeps_the_held_gains_while_y_z_take_the_free_ones():
    held, free = PortTracker(0.5, 10.0), PortTracker(0.5, 10.0, 0.05)
    plain_free = PortTracker(0.05, 10.0)
    rng = np.random.default_rng(2)
    for k in range(50):
        z = [1e-3 * rng.normal(), 1e-3 * rng.normal(), 0.0]
        held.sample(k * 0.04, z)
        free.sample(k * 0.04, z, free=True)
        plain_free.sample(k * 0.04, z)
    assert free.speed[0] == held.speed[0] and free.p[0] == held.p[0]
    assert free.speed[1] == plain_free.speed[1] and free.speed[1] != held.speed[1]


@pytest.mark.parametrize("rel", RIGS)
def test_the_held_discount_meets_the_force_budget_and_the_free_one_does_not(rel):
    """Vision's x noise at the connector's face (the rig's [sensors], [vision]) through the x
    speed estimate, met by the x damper at the insertion speed: within the docking's 150 N at
    the held discount; the free discount's chord of two frames is not."""
    g = load_gainfile(REPO / rel)
    plant = g.plant
    home = Stewart.from_plant(plant).home.tolist()
    sigma_x = offset_noise_m(plant.vision, home, plant.docking.connector_face_m, plant.sensors.vision_noise_px,
                             plant.sensors.laser_noise_m)[0]
    args = (sigma_x, 1.0 / g.rates.vision_hz, g.impedance.damping[0], plant.compliance.insertion_speed_m_s,
            SCENARIOS["inserting"].force_criterion_n)
    ok, force, _ = x_speed_noise_ok(plant.following.tracker_discount, *args)
    assert ok, force
    ok_free, force_free, _ = x_speed_noise_ok(plant.following.free_tracker_discount, *args)
    assert not ok_free and force_free > force
