"""The one RK4 step (``integrate.rk4_step``) against closed forms: its local error is O(h^5)."""

from __future__ import annotations

import math

import numpy as np

from umbilical_design.numerics.integrate import rk4_step


def test_decay_local_error_is_the_fifth_order_taylor_term():
    # x' = -x: RK4 gives exactly the Taylor series of exp(-h) to h^4; the error is h^5/120 + O(h^6)
    for h in (0.1, 0.05):
        x, k4 = rk4_step(lambda x: -x, np.array([1.0]), h)
        err = x[0] - math.exp(-h)
        assert abs(err - h**5 / 120.0) < h**6 / 600.0, (h, err)
        assert k4[0] == -(1.0 - h * (1.0 - h / 2 * (1.0 - h / 2)))    # f(x + h k3)


def test_oscillator_over_one_period_matches_the_closed_form():
    w, h, n = 2.0 * math.pi, 1e-3, 1000        # one period of x'' = -w^2 x
    x = np.array([1.0, 0.0])
    f = lambda s: np.array([s[1], -w * w * s[0]])      # noqa: E731
    for _ in range(n):
        x, _ = rk4_step(f, x, h)
    # global error ~ n * (w h)^5 / 120 relative: 1e3 * 9.8e-11 / 120 < 1e-9
    assert abs(x[0] - 1.0) < 1e-8 and abs(x[1]) < 1e-7
