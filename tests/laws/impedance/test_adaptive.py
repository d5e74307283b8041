"""The adaptive law (eqs. 71-82): Lyapunov decrease, independent integration, gating, bounds."""

from __future__ import annotations


import numpy as np
import pytest
from scipy.integrate import solve_ivp

from umbilical_design.laws.impedance.adaptive import (AdaptiveEstimator, AdaptiveParams, adaptive_update,
                                                      desired_position, lyapunov)

PAPER = AdaptiveParams(gamma1=400.0, gamma2=3.4, stiffness_min=10.0, stiffness_max=1e7,
                       contact_gate_n=0.5, freeze_out_of_contact=True)
K_E, X_E = 1e4, 0.05


def test_one_step_lyapunov_change_is_exact():
    # in contact: V' - V = -2 e^2 dt + e^2 dt^2 (gamma1 x^2 + gamma2)
    rng = np.random.default_rng(0)
    for _ in range(500):
        k, xe_est = rng.uniform(5e3, 2e4), rng.uniform(0.04, 0.06)
        kx = k * xe_est
        x = X_E + rng.uniform(1e-5, 5e-3)
        f = K_E * (x - X_E)
        dt = rng.uniform(1e-4, 1e-2)
        e = k * x - kx - f
        v0 = lyapunov(k, kx, K_E, X_E, PAPER.gamma1, PAPER.gamma2)
        k1, kx1 = adaptive_update(k, kx, x, f, dt, PAPER.gamma1, PAPER.gamma2, 1.0, 1e9, 0.0, 1.0)
        v1 = lyapunov(k1, kx1, K_E, X_E, PAPER.gamma1, PAPER.gamma2)
        expected = -2 * e * e * dt + e * e * dt * dt * (PAPER.gamma1 * x * x + PAPER.gamma2)
        assert v1 - v0 == pytest.approx(expected, rel=1e-6, abs=1e-9)


def test_eq79_follows_from_the_phi_update():
    # x_e~' = (f~ - f)/k_e~ (gamma1 x x_e~ + gamma2): the phi step reproduces it to O(dt)
    k, xe_est, x, f = 9000.0, 0.049, 0.0505, 5.0
    e = k * (x - xe_est) - f
    dt = 1e-6
    k1, kx1 = adaptive_update(k, k * xe_est, x, f, dt, PAPER.gamma1, PAPER.gamma2, 1.0, 1e9, 0.0, 1.0)
    # finite differences over dt = 1e-6 s: round-off ~1e-8, truncation O(dt)
    assert (k1 - k) / dt == pytest.approx(-PAPER.gamma1 * x * e, rel=1e-6)              # eq. 78
    assert (kx1 / k1 - xe_est) / dt == pytest.approx(e / k * (PAPER.gamma1 * x * xe_est + PAPER.gamma2), rel=1e-4)


def test_estimator_matches_an_independent_integration(paper_run):
    # recorded x(t), f(t) (held over each tick), integrated as the ODE of eqs. 78-79 in
    # (k_e~, x_e~) by RK45 at tight tolerance, against the discrete law at dt and dt/10
    res = paper_run.adaptive
    dt = res.model.dt_s
    x, f = res["x_m"], res["force_measured_n"]
    n = len(x)
    g1, g2, gate = PAPER.gamma1, PAPER.gamma2, PAPER.contact_gate_n

    def rhs(t, y):
        i = min(int(t / dt), n - 1)
        if f[i] <= gate:
            return [0.0, 0.0]
        k, xe = y
        e = k * (x[i] - xe) - f[i]
        return [-g1 * x[i] * e, e / k * (g1 * x[i] * xe + g2)]

    y0 = [res.model.k_e_initial, res.model.x_e_initial]
    sol = solve_ivp(rhs, (0, n * dt), y0, t_eval=np.arange(1, n + 1) * dt, rtol=1e-10, atol=[1e-8, 1e-12], max_step=dt)

    def discrete(sub):
        est = AdaptiveEstimator(PAPER, k_e_initial=y0[0], x_e_initial=y0[1], f_r=10.0)
        ks, xs = np.empty(n), np.empty(n)
        for i in range(n):
            for _ in range(sub):
                est.update(x[i], f[i], dt / sub)
            ks[i], xs[i] = est.stiffness_estimate, est.position_estimate
        return ks, xs

    k1, x1 = discrete(1)
    k10, x10 = discrete(10)
    err1 = np.max(np.abs(k1 - sol.y[0]))
    err10 = np.max(np.abs(k10 - sol.y[0]))
    assert err1 < 1.0, "dt = 1 ms already agrees within 1 N/m (measured 0.074)"
    assert err10 < err1 / 5, "a ten times finer step converges towards the ODE"
    ex1, ex10 = np.max(np.abs(x1 - sol.y[1])), np.max(np.abs(x10 - sol.y[1]))
    assert ex1 < 1e-5 and ex10 < ex1 / 5   # first order: measured 1.6 um and 0.16 um
    # and the simulation's own estimates are the dt run
    np.testing.assert_allclose(res["k_e_estimate_n_per_m"], k1, rtol=1e-12)


def test_gating_freezes_out_of_contact():
    est = AdaptiveEstimator(PAPER, k_e_initial=1e4, x_e_initial=0.048, f_r=10.0)
    for _ in range(100):
        est.update(0.03, 0.0, 1e-3)           # free space: f = 0
    assert est.stiffness_estimate == 1e4 and est.position_estimate == pytest.approx(0.048)
    loose = AdaptiveParams(**{**PAPER.__dict__, "freeze_out_of_contact": False})
    est = AdaptiveEstimator(loose, k_e_initial=1e4, x_e_initial=0.048, f_r=10.0)
    v0 = est.lyapunov(K_E, X_E)
    for _ in range(100):
        est.update(0.03, 0.0, 1e-3)
    assert est.lyapunov(K_E, X_E) > v0, "without gating V grows out of contact (eq. 73 needs contact)"


def test_bounds_hold():
    p = AdaptiveParams(gamma1=1e6, gamma2=3.4, stiffness_min=5e3, stiffness_max=2e4,
                       contact_gate_n=0.0, freeze_out_of_contact=True)
    est = AdaptiveEstimator(p, k_e_initial=1e4, x_e_initial=0.048, f_r=10.0)
    rng = np.random.default_rng(1)
    for _ in range(2000):
        est.update(rng.uniform(0.04, 0.06), rng.uniform(0, 200), 1e-3)
        assert 5e3 <= est.stiffness_estimate <= 2e4
    assert desired_position(est.k_est, est.kx_est, 10.0) == pytest.approx(est.position_estimate + 10.0 / est.k_est)


def test_paper_eq83_is_outside_what_the_lyapunov_function_allows():
    # eq. 83 reports x_e~ = 0.0501 m, k_e~ = 10 891 N/m from x_e~(0) = 0.048, k_e~(0) = 1e4;
    # V can only fall in contact, and V(eq. 83) > V(0)
    v0 = lyapunov(1e4, 1e4 * 0.048, K_E, X_E, PAPER.gamma1, PAPER.gamma2)
    v83 = lyapunov(10891.0, 10891.0 * 0.0501, K_E, X_E, PAPER.gamma1, PAPER.gamma2)
    assert v0 == pytest.approx(20.0**2 / 3.4)
    assert v83 > 10 * v0
