"""The alpha-beta-gamma port tracker: exact on a port at constant acceleration, sampled at any
steady period, and its gains the critically damped filter's."""

from __future__ import annotations

import math

import pytest

from umbilical_design.laws.impedance.accel_tracker import AccelPortTracker, accel_tracker_gains


@pytest.mark.parametrize("theta", [0.05, 0.3, 0.7])
def test_exact_on_constant_acceleration_after_the_transient(theta):
    tr = AccelPortTracker(theta, 100.0)
    a, v0, period = -1.5, 0.1, 0.04
    for k in range(400):
        t = k * period
        tr.sample(t, [0.0, v0 * t + 0.5 * a * t * t, 0.0])
    t = 399 * period + 0.06                 # 60 ms after the last capture
    assert tr.position(t)[1] == pytest.approx(v0 * t + 0.5 * a * t * t, abs=1e-9)
    assert tr.speed_at(t)[1] == pytest.approx(v0 + a * t, abs=1e-7)


def test_gains_are_the_critically_damped_filters():
    # a triple root theta of the error's characteristic polynomial: (z - theta)^3
    for theta in (0.1, 0.5, 0.9):
        al, be, ga = accel_tracker_gains(theta)
        g2 = 2.0 * ga                        # the filter's gamma in the a dt^2 / 2 convention's 2 gamma
        # the polynomial z^3 + (al + be + g2/2 - 3) z^2 + (3 - 2 al - be + g2/2) z + (al - 1)
        c2, c1, c0 = al + be + g2 / 2 - 3, 3 - 2 * al - be + g2 / 2, al - 1
        assert (c2, c1, c0) == pytest.approx((-3 * theta, 3 * theta ** 2, -theta ** 3), abs=1e-12)


def test_speed_is_clipped_and_not_ready_before_three_samples():
    tr = AccelPortTracker(0.3, 0.2)
    tr.sample(0.0, [0.0, 0.0, 0.0])
    tr.sample(0.04, [0.0, 1.0, 0.0])
    assert not tr.ready and tr.speed_at(0.04)[1] == 0.2
    tr.sample(0.04, [0.0, 5.0, 0.0])        # not later than the last: ignored
    assert tr.n == 2 and math.isfinite(tr.position(0.1)[1])
