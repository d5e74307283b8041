"""Eq. 14 against an independent derivation (a Lagrangian differentiated by CasADi), energy in free motion on
spring legs, and the static leg forces against the force and moment balance."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.laws.platform.rigid_body import PlatformDynamics
from umbilical_design.laws.platform.stewart import rotation


@pytest.fixture(scope="module")
def dyn(plant):
    return PlatformDynamics.from_plant(plant)


@pytest.fixture(scope="module")
def lagrangian(dyn):
    """M(q) and C q' + G from L = T - V, differentiated by CasADi's algorithmic
    differentiation (exact to rounding; ``dynamics.rigid_body_sx.lagrangian_sx``): T = m |v_c|^2/2 + omega^T I_B omega/2 + m_leg |l'|^2/2,
    V = -m g . (c + R r_c), with v_c = d(c + R r_c)/dq q', omega from the skew part of R' R^T
    (not from the E matrix the package uses) and l' = dl/dq q' with l = |R a + c - b|
    differentiated by AD (not the package's analytic Jacobian)."""
    import casadi as ca

    from umbilical_design.laws.platform.rigid_body_sx import lagrangian_sx

    q, qd = ca.SX.sym("q", 6), ca.SX.sym("qd", 6)
    sym = lagrangian_sx(dyn, q, qd)
    mass, rest = sym.mass, sym.rest
    fn = ca.Function("lagrange", [q, qd], [mass, rest])

    def mass_fn(*args):
        return fn(args[:6], args[6:])[0].full()

    def rest_fn(*args):
        return fn(args[:6], args[6:])[1].full()

    return mass_fn, rest_fn


def _states(dyn, n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = dyn.stewart.home + np.concatenate([rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.3, 0.3, 3)])
        qd = np.concatenate([rng.uniform(-0.5, 0.5, 3), rng.uniform(-1.0, 1.0, 3)])
        yield q, qd


def test_eq14_matches_a_lagrangian_by_algorithmic_differentiation(dyn, lagrangian):
    mass_fn, rest_fn = lagrangian
    for q, qd in _states(dyn, 20, 1):
        args = list(q) + list(qd)
        m_ref = np.array(mass_fn(*args), dtype=float)
        rest_ref = np.array(rest_fn(*args), dtype=float).ravel()
        m = dyn.mass_matrix(q)
        rest = dyn.bias(q, qd) + dyn.gravity_force(q)
        # relative to the largest entry: M spans kg to kg m^2, C q' + G N to N m
        assert np.max(np.abs(m - m_ref)) <= 1e-9 * np.max(np.abs(m_ref))
        assert np.max(np.abs(rest - rest_ref)) <= 1e-9 * np.max(np.abs(rest_ref))
        # and each part alone (bias at zero gravity: the velocity terms are not swamped by G)
        assert np.max(np.abs(dyn.bias(q, qd) - (rest_ref - dyn.gravity_force(q)))) <= 1e-9 * np.max(np.abs(rest_ref))
        np.testing.assert_allclose(m, m.T, rtol=0, atol=1e-12 * np.max(np.abs(m)))
        assert np.all(np.linalg.eigvalsh(m) > 0)


def test_energy_is_conserved_on_spring_legs(dyn):
    """Free motion: the platform on six linear springs (200 kN/m, no damping: a conservative
    system with the legs' coupling of eq. 14) from a displaced, spinning start, 10 s by DOP853
    at rtol 1e-10. T + V_gravity + V_springs may drift by at most 1e-7 of the energy of the
    motion (the total above the rest state)."""
    from scipy.integrate import solve_ivp

    st = dyn.stewart
    k = 2.0e5
    q0 = st.home.copy()
    l0 = st.inverse(q0) - dyn.static_leg_forces(q0) / k      # springs preloaded to carry the weight
    q_start = q0 + np.array([0.01, -0.02, 0.015, 0.02, -0.01, 0.03])
    qd_start = np.array([0.05, 0.1, -0.05, 0.3, -0.2, 0.1])

    def rhs(_t, x):
        q, qd = x[:6], x[6:]
        f = -k * (st.inverse(q) - l0)
        return np.concatenate([qd, dyn.accelerations(q, qd, f)])

    def energy(x):
        t, v = dyn.energy(x[:6], x[6:])
        return t + v + 0.5 * k * float(np.sum((st.inverse(x[:6]) - l0) ** 2))

    sol = solve_ivp(rhs, (0.0, 10.0), np.concatenate([q_start, qd_start]), method="DOP853",
                    rtol=1e-10, atol=1e-12, dense_output=False, t_eval=np.linspace(0, 10, 201))
    assert sol.success
    e = np.array([energy(x) for x in sol.y.T])
    motion = e[0] - energy(np.concatenate([q0, np.zeros(6)]))     # energy above the rest state
    assert motion > 1.0                                            # a real motion, not a rest
    assert np.max(np.abs(e - e[0])) <= 1e-7 * motion


def test_static_leg_forces_balance_force_and_moment(dyn, plant):
    """f = J^-T G against Newton-Euler statics written with the leg unit vectors and moment
    arms (no Jacobian): sum n_i f_i + m g = 0 and sum (R a_i) x n_i f_i + (R r_c) x m g = 0
    (moments about the platform origin), with an external wrench too."""
    st = dyn.stewart
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = st.home + np.concatenate([rng.uniform(-0.08, 0.08, 3), rng.uniform(-0.1, 0.1, 3)])
        push = rng.normal(0, 200, 3)                    # a force at the platform origin [N]
        from umbilical_design.laws.platform.rigid_body import euler_rate_matrix
        ext = np.concatenate([push, np.zeros(3)])
        f = dyn.static_leg_forces(q, external=ext)
        r = rotation(*q[3:])
        ra = r @ st.platform
        v = ra + q[:3, None] - st.base
        n = v / np.linalg.norm(v, axis=0)
        weight = dyn.mass_kg * dyn.gravity
        force = n @ f + weight + push
        moment = np.cross(ra.T, n.T).T @ f + np.cross(r @ dyn.cog_m, weight)
        assert np.max(np.abs(force)) <= 1e-9 * dyn.mass_kg * 9.81
        assert np.max(np.abs(moment)) <= 1e-9 * dyn.mass_kg * 9.81
        assert euler_rate_matrix(*q[3:]).shape == (3, 3)
    # the shipped rig at home: 2.6-5.7 kN on the legs, p_L up to a third of p_s
    f = dyn.static_leg_forces(st.home)
    assert 2.0e3 < np.min(np.abs(f)) and np.max(np.abs(f)) < 6.0e3
    ratio = np.max(np.abs(f)) / plant.cylinder.cap_area_m2 / plant.supply.supply_pressure_pa
    assert 0.25 < ratio < 0.35


def test_modal_masses_at_home(dyn):
    """M_l = J^-T M J^-1 at home: symmetric pairs (the rig's three-fold symmetry), spanning more
    than a decade; the x translation alone gives m / (6 n_x^2) plus the leg masses."""
    mm = dyn.modal_masses(dyn.stewart.home)
    assert mm[0] == pytest.approx(mm[1], rel=1e-9) and mm[4] == pytest.approx(mm[5], rel=1e-9)
    assert mm[-1] / mm[0] > 10
    nx = dyn.stewart.jacobian(dyn.stewart.home)[0, 0]
    assert any(abs(v - (dyn.mass_kg / (6 * nx**2) + dyn.leg_mass_kg)) < 1e-6 for v in mm)
