"""The servo tick's six-leg forms of the laws (unrolled, the rig's joints in their frames' x = 0
planes) against the general forms, to the bit: the same products and sums in the same order.

Each is compared with an independent evaluation: the per-leg law on one leg at a time (its loop
form), the loop of u = l'/k_sh + D (v - l'/k_sh) written out here, and the kinematics with the
zero-x shortcut switched off. Inputs include NaN, infinities, signed zeros and saturation."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

from umbilical_design.laws.hydraulic.command import ThreeStateGains, three_state_commands
from umbilical_design.laws.hydraulic.observer import LegStates, ObserverCoefficients, observer_correct, observer_predict
from umbilical_design.laws.platform.decoupling import decoupled_commands
from umbilical_design.laws.platform.stewart import Stewart

TRIALS = 3000


def _value(rng: random.Random) -> float:
    r = rng.random()
    if r < 0.04:
        return math.nan
    if r < 0.08:
        return rng.choice([math.inf, -math.inf, 0.0, -0.0])
    return rng.uniform(-20.0, 20.0)


def _bits(values) -> list:
    """Each float as its bit pattern (NaN as one token): equal lists are equal to the bit."""
    return ["nan" if v != v else np.float64(v).tobytes().hex() for v in values]


@pytest.fixture(scope="module")
def rng():
    return random.Random(20261225)


def test_observer_six_legs_is_the_per_leg_law_on_each_leg(rng):
    for _ in range(TRIALS):
        c = ObserverCoefficients(*[_value(rng) for _ in range(15)])
        x = [[_value(rng) for _ in range(6)] for _ in range(3)]
        u = [_value(rng) for _ in range(6)]
        meas = [_value(rng) for _ in range(6)]
        pred6, est6 = LegStates.zeros(6), LegStates.zeros(6)
        observer_predict(c, LegStates(*x), u, pred6)
        observer_correct(c, LegStates(*x), meas, -5.0, 5.0, est6)
        for i in range(6):
            pred1, est1 = LegStates.zeros(1), LegStates.zeros(1)
            leg = LegStates([x[0][i]], [x[1][i]], [x[2][i]])
            observer_predict(c, leg, [u[i]], pred1)
            observer_correct(c, leg, [meas[i]], -5.0, 5.0, est1)
            assert _bits([v[i] for v in pred6]) == _bits([v[0] for v in pred1])
            assert _bits([v[i] for v in est6]) == _bits([v[0] for v in est1])


def test_three_state_six_legs_is_the_per_leg_law_on_each_leg(rng):
    for _ in range(TRIALS):
        gains = ThreeStateGains(_value(rng), _value(rng), _value(rng), 10.0)
        r, p, v, a = ([_value(rng) for _ in range(6)] for _ in range(4))
        out6 = [0.0] * 6
        three_state_commands(gains, r, p, v, a, out6)
        for i in range(6):
            out1 = [0.0]
            three_state_commands(gains, [r[i]], [p[i]], [v[i]], [a[i]], out1)
            assert _bits([out6[i]]) == _bits(out1)


def _decoupled_loop(d_rows, v, w, inv_k_sh, u_max, out):
    """u = sat(l'/k_sh + D (v - l'/k_sh)), the sums accumulated left to right."""
    ff = [wi * inv_k_sh for wi in w]
    e = [vi - fi for vi, fi in zip(v, ff)]
    sat = False
    for i, row in enumerate(d_rows):
        u = ff[i]
        for j in range(len(e)):
            u += row[j] * e[j]
        if u > u_max:
            u, sat = u_max, True
        elif u < -u_max:
            u, sat = -u_max, True
        out[i] = u
    return sat


def test_decoupled_commands_six_legs_is_the_loop(rng):
    for _ in range(TRIALS):
        rows = [[_value(rng) * 0.1 for _ in range(6)] for _ in range(6)]
        v, w = [_value(rng) for _ in range(6)], [_value(rng) for _ in range(6)]
        inv_k_sh = rng.uniform(1.0, 50.0)
        got, want = [0.0] * 6, [0.0] * 6
        assert decoupled_commands(rows, v, w, inv_k_sh, 10.0, got) == _decoupled_loop(rows, v, w, inv_k_sh, 10.0, want)
        assert _bits(got) == _bits(want)


def test_planar_kinematics_is_the_general_form(plant):
    """The rig's joints lie in x = 0 of their frames: leg lengths and J rows with the zero
    products skipped equal the general form's bits, and the general form (switched on here)
    still holds for a rig whose joints are off that plane."""
    st = Stewart.from_plant(plant)
    assert st._planar
    general = Stewart.from_plant(plant)
    general._planar = False
    rng = np.random.default_rng(7)
    for _ in range(500):
        q = (st.home + np.r_[rng.uniform(-0.12, 0.12), rng.uniform(-0.3, 0.3, 2), rng.uniform(-0.15, 0.15, 3)]).tolist()
        lengths = [0.0] * 6
        rows = st.jacobian_rows(q, lengths)
        assert _bits(st.leg_lengths(q)) == _bits(general.leg_lengths(q)) == _bits(lengths)
        assert _bits(sum(rows, [])) == _bits(sum(general.jacobian_rows(q), []))
    off = Stewart(st.base + [[0.01], [0.0], [0.0]], st.platform - [[0.02], [0.0], [0.0]],
                  length_min_m=st.length_min_m, length_max_m=st.length_max_m)
    assert not off._planar
    q = (off.home + [0.01, 0.02, -0.01, 0.02, -0.01, 0.03]).tolist()
    r = np.array(q[:3])[:, None] + _rot(q[3:]) @ off.platform - off.base
    np.testing.assert_allclose(off.leg_lengths(q), np.linalg.norm(r, axis=0), rtol=0, atol=1e-12)


def _rot(angles):
    from scipy.spatial.transform import Rotation

    return Rotation.from_euler("ZYX", angles[::-1]).as_matrix()
