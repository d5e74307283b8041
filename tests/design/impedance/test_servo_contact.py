"""The batched hydraulic contact verdict against the one-environment-at-a-time algorithm it
replaced (tests/impedance/reference_contact.py, the code of commit b8d9bd9): the same margins
to 1e-9, the same failures, the same worst k_e, and a stability-map boundary that brackets the
verdict's switch."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from umbilical_design.design.impedance import check as ck
from umbilical_design.design.impedance import servo_contact as sc
from umbilical_design.design.impedance import stability as st
from umbilical_design.design.impedance import stability_map as smap

from tests.design.impedance.reference_contact import contact_margin_reference, hydraulic_contact_reference

SERVO = st.ServoTF.butterworth3(278.05)


def _random_cases(seed: int, n: int, zeta_decades=(-3.0, 1.5)):
    rng = np.random.default_rng(seed)
    m_d = 10 ** rng.uniform(-0.5, 1.5, n)
    k_d = 10 ** rng.uniform(2.5, 4, n)
    k_e = 10 ** rng.uniform(1, 6, n)
    b_d = 10 ** rng.uniform(*zeta_decades, n) * 2 * np.sqrt(m_d * k_d)
    b_e = 10 ** rng.uniform(-1, 3, n) * rng.integers(0, 2, n)
    m_e = 10 ** rng.uniform(-2, 1, n) * rng.integers(0, 2, n)
    return m_d, b_d, k_d, k_e, b_e, m_e


def test_margins_equal_the_old_algorithm_on_random_cases():
    cases = _random_cases(11, 160)
    ref = np.array([contact_margin_reference(SERVO, *c) for c in zip(*cases)])
    stable, new = sc.contact_margins(SERVO, *cases)
    assert np.array_equal(np.isfinite(ref), np.isfinite(new))
    assert np.array_equal(stable, np.isfinite(new))
    fin = np.isfinite(ref)
    assert fin.sum() > 50 and (ref[fin] < -1e-9).sum() >= 5 and (ref[fin] > 0).sum() > 10  # both verdicts occur
    np.testing.assert_allclose(new[fin], ref[fin], rtol=0, atol=1e-9)


def test_verdict_only_path_agrees_with_the_margins():
    # contact_ok stops searching once the envelope proves p > 0; it must give the same verdict
    cases = _random_cases(12, 400)
    stable, margin = sc.contact_margins(SERVO, *cases)
    assert np.array_equal(sc.contact_ok(SERVO, *cases), stable & (margin >= -sc.CONTACT_TOLERANCE))


def test_scalar_wrapper_and_shapes():
    r = st.contact_servo(SERVO, 5.0, 2540.0, 2000.0, 1e5, with_series=True)
    assert r.stable and r.min_penetration == pytest.approx(
        contact_margin_reference(SERVO, 5.0, 2540.0, 2000.0, 1e5), abs=1e-12)
    assert len(r.t_s) == len(r.penetration) > 100
    k_e = np.geomspace(1e3, 1e5, 12).reshape(3, 4)
    stable, m = sc.contact_margins(SERVO, 5.0, 2540.0, 2000.0, k_e)
    assert stable.shape == m.shape == (3, 4)
    assert st.contact_ok_servo(SERVO, 5.0, 2540.0, 2000.0, k_e).shape == (3, 4)


def test_unstable_loop_has_minus_infinite_margin():
    # zero target damping and a heavy environment: the servo's phase lag destabilises the loop
    stable, m = sc.contact_margins(SERVO, 5.0, 0.0, 2000.0, 1e6)
    assert not stable and m == -math.inf
    assert contact_margin_reference(SERVO, 5.0, 0.0, 2000.0, 1e6) == -math.inf


@pytest.mark.parametrize("seed", range(6))
def test_hydraulic_contact_of_a_design_equals_the_old_algorithm(plant, seed):
    """Six designs (random impedance and environment around the shipped x axis): the worst
    margin over the 9 k_e points and the k_e it occurs at are the old ones."""
    rng = np.random.default_rng(100 + seed)
    x = ck.axes_from_plant(plant)[0]
    spec = dataclasses.replace(x, m_d=10 ** rng.uniform(-0.5, 1.5), b_d=10 ** rng.uniform(1.5, 3.8),
                               k_d=10 ** rng.uniform(2.5, 4), b_e=float(rng.choice([0.0, 50.0])),
                               m_e=float(rng.choice([0.0, 0.5])))
    servo, _, _ = ck.hydraulic_servo(plant, None)
    new = ck.hydraulic_contact(spec, servo)
    old = hydraulic_contact_reference(spec, servo)
    assert new[1] == old[1]
    assert new[0] == pytest.approx(old[0], abs=1e-9)


def test_shipped_design_numbers_equal_the_old_algorithm(plant):
    servo, _, _ = ck.hydraulic_servo(plant, None)
    for spec in (ck.axes_from_plant(plant)[0], ck.axes_from_plant(plant)[3]):
        for b in (0.5 * spec.b_d, spec.b_d, 2.0 * spec.b_d):
            new = ck.hydraulic_contact(spec, servo, b)
            old = hydraulic_contact_reference(spec, servo, b)
            assert new[1] == old[1] and new[0] == pytest.approx(old[0], abs=1e-9)


def test_dense_hydraulic_boundary_brackets_the_verdict(plant):
    servo, _, _ = ck.hydraulic_servo(plant, None)
    spec = ck.axes_from_plant(plant)[0]
    m = smap.stability_map(spec, servo, n=80, n_servo=60)
    assert len(m.kappa) == 80 and len(m.kappa_servo) == 60
    assert m.kappa_servo[0] == m.kappa[0] and m.kappa_servo[-1] == pytest.approx(m.kappa[-1], rel=1e-12)
    z = m.contact_hydraulic
    assert np.all(np.isfinite(z)) and np.all(z > 0)
    scale = 2 * math.sqrt(spec.m_d * spec.k_d)
    ke = m.kappa_servo * spec.k_d
    # the boundary passes and 0.2 % below it fails, at every point (bisection to 0.15 %)
    assert np.all(sc.contact_ok(servo, spec.m_d, z * scale, spec.k_d, ke, spec.b_e, spec.m_e))
    assert not np.any(sc.contact_ok(servo, spec.m_d, 0.998 * z * scale, spec.k_d, ke, spec.b_e, spec.m_e))
    # and the margins at kappa_max are those boundaries at kappa_max itself
    assert m.kappa_max == pytest.approx(spec.k_e_max / spec.k_d)
    eq54, freq, ideal, hyd = m.at_kappa_max
    assert eq54 == pytest.approx(float(st.eq54_min_zeta(spec.k_e_max, spec.k_d)), rel=1e-12)
    assert sc.contact_ok(servo, spec.m_d, hyd * scale, spec.k_d, spec.k_e_max, spec.b_e, spec.m_e)
    assert not sc.contact_ok(servo, spec.m_d, 0.998 * hyd * scale, spec.k_d, spec.k_e_max, spec.b_e, spec.m_e)
