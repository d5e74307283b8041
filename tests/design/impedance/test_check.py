"""The impedance-check job: per-axis verdicts, failures named, suggestion minimal."""

from __future__ import annotations

import dataclasses

import pytest

from umbilical_design.design.impedance import check as ck
from umbilical_design.design.impedance import stability as st


@pytest.fixture(scope="module")
def servo():
    return st.ServoTF.butterworth3(278.05)


@pytest.fixture(scope="module")
def x_axis(plant):
    return ck.axes_from_plant(plant)[0]


def test_shipped_design_passes_everything(plant, servo):
    r = ck.run_impedance_check(ck.axes_from_plant(plant), servo=servo, servo_mode="both",
                               servo_omega_nc_rad_s=278.05, suggest=False, margin=0.2)
    assert r.ok, r.failures
    x = r.axes[0]
    assert x.bound_ok and x.frequency_ok and x.contact_ok_ideal and x.contact_ok_hydraulic
    # eq. 63 with dx_e = 2 mm, dk_e = 1000 N/m at k_e = 1e4, k_d = 2000, f_r = 10 N
    assert x.e_ss == pytest.approx(2000 / 12000 * (1e4 * 0.002 - 1000 / 9000 * 10), rel=1e-12)


def test_failures_name_axis_verdict_ke_value_and_limit(x_axis, servo):
    weak = dataclasses.replace(x_axis, b_d=300.0)
    v = ck.check_axis(weak, servo)
    assert not v.ok
    text = " ".join(v.failures)
    assert "x: eq. 54 bound fails at k_e = 100000" in text and "zeta_d = 1.5" in text
    assert "contact lost with the ideal servo" in text and "contact lost with the hydraulic servo" in text
    assert v.worst_ke == pytest.approx(1e5)


def test_suggest_is_the_smallest_passing_damping(x_axis, servo):
    b = ck.smallest_damping(x_axis, servo)
    assert ck.check_axis(dataclasses.replace(x_axis, b_d=b * 1.001), servo).ok
    assert not ck.check_axis(dataclasses.replace(x_axis, b_d=b * 0.99), servo).ok
    b_ideal = ck.smallest_damping(x_axis, None)
    assert b_ideal < b  # the hydraulic servo asks for more than the paper's ideal servo
    assert b_ideal > float(st.eq54_min_damping(x_axis.m_d, x_axis.k_d, x_axis.k_e_max))


def test_stability_map_boundaries(x_axis, servo):
    m = ck.stability_map(x_axis, None, n=60)
    # pure spring: the exact frequency boundary is the eq. 54 curve
    import numpy as np
    np.testing.assert_allclose(m.frequency, m.eq54, rtol=1e-9, atol=1e-12)
    # ideal contact needs nothing below kappa = 1 and more than eq. 54 well above it
    assert np.all(m.contact_ideal[m.kappa < 0.99] == 0.0)
    assert np.all(m.contact_ideal[m.kappa > 5] > m.eq54[m.kappa > 5])


def test_nine_point_hydraulic_verdict_matches_a_dense_one(x_axis, servo):
    """The hydraulic contact verdict samples k_e at SERVO_POINTS (9) log-spaced points, each
    exact; over 20 random impedances (m_d 0.3-30 kg, b_d 30-6000 N s/m, k_d 300-10^4 N/m) its
    worst margin agrees with a 121-point one (which contains the 9) to 0.02 and never differs
    in sign: the margin varies slowly in k_e (on the shipped design it is monotone)."""
    import numpy as np

    rng = np.random.default_rng(0)
    for _ in range(20):
        spec = dataclasses.replace(x_axis, m_d=10 ** rng.uniform(-0.5, 1.5), b_d=10 ** rng.uniform(1.5, 3.8),
                                   k_d=10 ** rng.uniform(2.5, 4))
        coarse, _ = ck.hydraulic_contact(spec, servo, points=ck.SERVO_POINTS)
        dense, _ = ck.hydraulic_contact(spec, servo, points=121)
        assert (coarse >= 0) == (dense >= 0)
        assert coarse == pytest.approx(dense, abs=0.02)
        assert coarse >= dense - 1e-12             # a subset's minimum is never below
