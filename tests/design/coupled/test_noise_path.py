"""The LVDT noise path (dynamics.noise_path): the covariance against SciPy's discrete Lyapunov
solver and python-control's dlyap, the filters against their closed forms, the gate's residual
against a Monte-Carlo run of the same sampled loop through the runtime's own filter class, and
the verdict's closed-form tolerable noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.design.coupled.noise_path import (filtered_variance, front_force_map, noise_path_at,
                                                        sections_state_space)
from umbilical_design.design.coupled.noise_verdict import noise_verdict, tolerable_lvdt_noise
from umbilical_design.design.coupled.sampled import command_noise_gain, runtime_sampling, sampled_matrix
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.laws.impedance.plate_inertia import ContactGateFilter, ModelRates, anti_alias_poles, low_pass_gain
from umbilical_design.verify.coupled import coupled_model


@pytest.fixture(scope="module")
def shipped():
    gf = load_gainfile("examples/gains.toml")
    h = gf.hydraulic
    observer, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, gf.plant, h.observer_pole)
    cm = coupled_model(gf)
    return gf, cm, observer, dt


def _loop(cm, pose, observer, dt):
    big = sampled_matrix(cm, pose, observer, dt)
    n = big.shape[0] - 18
    b = np.zeros((big.shape[0], 6))
    b[n:] = np.kron(np.eye(6), observer[2][:, None])
    c = np.zeros((3, big.shape[0]))
    c[:, :n] = front_force_map(cm, pose) @ cm.pose_matrices(pose)[0][6:12, :]
    return big, b, c, n


def test_residual_covariance_matches_scipy_and_python_control(shipped):
    """Without the anti-aliasing filter, the residual per unit LVDT noise is sqrt(diag(C P C^T))
    with P = A P A^T + B B^T: Smith's doubling (numpy) against scipy.linalg.solve_discrete_lyapunov
    and control.dlyap, to 1e-6; the valve noise is dynamics.sampled.command_noise_gain's."""
    import control
    import scipy.linalg as sla

    gf, cm, observer, dt = shipped
    pose = cm.stewart.home + np.array([0.05, -0.1, 0.1, 0.05, -0.05, 0.05])
    path = noise_path_at(cm, pose, observer, dt)
    big, b, c, _ = _loop(cm, pose, observer, dt)
    # the loop's states span ~1e5 in scale (l'' next to l): both solvers get it balanced by
    # scipy.linalg.matrix_balance's diagonal similarity T (P = T P' T), unbalanced they lose it
    t = np.diag(sla.matrix_balance(big, permute=False, separate=True)[1][0])
    ti = np.linalg.inv(t)
    a_bal, q_bal = ti @ big @ t, ti @ b @ b.T @ ti
    p_scipy = t @ sla.solve_discrete_lyapunov(a_bal, q_bal, method="direct") @ t
    p_control = t @ np.asarray(control.dlyap(a_bal, q_bal)) @ t
    for p in (p_scipy, p_control):
        assert path.residual_n_per_m == pytest.approx(np.sqrt(np.diag(c @ p @ c.T)), rel=1e-6)
    assert np.max(path.command_v_per_m) == pytest.approx(command_noise_gain(cm, pose, observer, dt), rel=1e-9)
    # the force residual is the front mass times its centre's acceleration: along x at home, m_f x''
    home = noise_path_at(cm, cm.stewart.home, observer, dt)
    assert home.residual_n_per_m[0] == pytest.approx(gf.plant.body.front_mass_kg * home.acceleration_per_m[0],
                                                     rel=1e-6)


def test_sections_state_space_is_the_filter_the_runtime_runs():
    """The state-space form of ModelRates' Tustin sections reproduces ModelRates itself on random
    input, for the 40 Hz anti-aliasing pair and for a servo loop's three poles (1e-12)."""
    rng = np.random.default_rng(4)
    for poles in (anti_alias_poles(40.0), ((-124.3, -62.2, -62.2), (0.0, -107.7, 107.7))):
        mr = ModelRates(*poles, 0.002)
        f, g, h, d = sections_state_space(mr.sections)
        w = np.zeros(len(g))
        for u in rng.normal(size=300):
            y = h @ w + d * u
            w = f @ w + g * u
            assert y == pytest.approx(mr.update([u, 0, 0, 0, 0, 0])[0], abs=1e-12)


def test_anti_alias_filter_gain_is_the_tustin_butterworth():
    """|H| of the discrete 40 Hz Butterworth at 500 Hz, from the filter's steady response to a
    sine: 1 / sqrt(1 + (W / w_c)^4) with W = (2/T) tan(w T / 2) (Tustin's frequency map), to
    1e-3; DC passes unchanged."""
    dt, fc = 0.002, 40.0
    for f_hz in (5.0, 40.0, 89.0, 200.0):
        mr = ModelRates(*anti_alias_poles(fc), dt)
        t = np.arange(6000) * dt
        y = np.array([mr.update([math.sin(2 * math.pi * f_hz * tk)] + [0] * 5)[0] for tk in t])
        gain = np.sqrt(2.0 * np.mean(y[3000:] ** 2))
        warped = 2.0 / dt * math.tan(math.pi * f_hz * dt)
        assert gain == pytest.approx(1.0 / math.sqrt(1.0 + (warped / (2 * math.pi * fc)) ** 4), rel=1e-3)
    mr = ModelRates(*anti_alias_poles(fc), dt)
    for _ in range(500):
        out = mr.update([7.0] * 6)
    assert out[0] == pytest.approx(7.0, rel=1e-9)


def test_filtered_variance_closed_forms():
    """First-order low-pass y += a (r - y) of white noise: a / (2 - a) sigma^2; of an AR(1) with
    c_m = rho^m: a^2 / (1 - b^2) (1 + 2 b rho / (1 - b rho)); and a Monte-Carlo run (3 %)."""
    a = low_pass_gain(0.1, 0.01)
    assert filtered_variance(np.r_[4.0, np.zeros(50)], a) == pytest.approx(4.0 * a / (2.0 - a), rel=1e-12)
    rho, b = 0.8, 1.0 - a
    c = rho ** np.arange(2000)
    assert filtered_variance(c, a) == pytest.approx(a * a / (1 - b * b) * (1 + 2 * b * rho / (1 - b * rho)), rel=1e-9)
    rng = np.random.default_rng(1)
    e = rng.normal(size=400_000) * math.sqrt(1 - rho * rho)
    r = np.empty_like(e)
    r[0] = 0.0
    for k in range(1, len(e)):
        r[k] = rho * r[k - 1] + e[k]
    g, y = ContactGateFilter(0.1, 0.01), []
    for k, rk in enumerate(r):
        y.append(g(k * 0.01, rk))
    assert np.var(y[1000:]) == pytest.approx(filtered_variance(c, a), rel=0.03)


@pytest.mark.slow
def test_gate_residual_matches_a_monte_carlo_of_the_sampled_loop(shipped):
    """The loop with the plate's anti-aliasing filter, driven by white LVDT noise (1 m RMS, it is
    linear), the x residual sampled every force period and passed through the runtime's own
    ContactGateFilter: its RMS, and the raw samples', against the covariance prediction (4 %)."""
    gf, cm, observer, dt = shipped
    pose = cm.stewart.home
    period = int(round(gf.rates.servo_hz / gf.rates.force_hz))
    sections = ModelRates(*anti_alias_poles(gf.plant.sensors.force_filter_hz), dt).sections
    alpha = low_pass_gain(gf.runtime.contact_filter_s, period * dt)
    path = noise_path_at(cm, pose, observer, dt, force_period=period, contact_filter=alpha,
                         anti_alias_sections=sections)
    big, b, c, _ = _loop(cm, pose, observer, dt)
    f, g, h, d = sections_state_space(sections)
    rng = np.random.default_rng(7)
    z, w = np.zeros(big.shape[0]), np.zeros(len(g))
    gate = ContactGateFilter(gf.runtime.contact_filter_s, period * dt)
    raw, filt = [], []
    noise = rng.normal(size=(150_000, 6))
    for k in range(len(noise)):
        r = c[0] @ z
        y = h @ w + d * r
        w = f @ w + g * r
        if k % period == 0 and k > 5000:
            raw.append(y)
            filt.append(gate(k * dt, y))
        z = big @ z + b @ noise[k]
    assert np.sqrt(np.mean(np.square(raw))) == pytest.approx(path.residual_n_per_m[0], rel=0.04)
    assert np.sqrt(np.mean(np.square(filt[200:]))) == pytest.approx(path.gate_residual_n_per_m, rel=0.04)
    assert path.gate_plate_factor == pytest.approx(math.sqrt(alpha / (2 - alpha)), rel=1e-12)


def test_verdict_is_linear_in_the_noise_and_its_tolerable_noise_is_the_bound(shipped):
    """The verdict's residuals scale with the LVDT noise (no plate noise); at the tolerable noise
    it reports, the binding verdict sits exactly on its bound; beyond it, it fails."""
    gf, cm, observer, dt = shipped
    poses = np.array([cm.stewart.home, cm.stewart.home + np.array([0.05, 0.1, -0.1, 0, 0, 0])])
    kw = dict(plate_noise_n=0.0, gate_n=3.0, force_limit_n=300.0, force_period=5, contact_filter_s=0.1,
              anti_alias_hz=40.0)
    one = noise_verdict(cm, poses, observer, dt, lvdt_noise_m=1e-6, **kw)
    two = noise_verdict(cm, poses, observer, dt, lvdt_noise_m=2e-6, **kw)
    assert two.gate_residual_n == pytest.approx(2 * one.gate_residual_n, rel=1e-12)
    assert two.residual_norm_n == pytest.approx(2 * one.residual_norm_n, rel=1e-12)
    edge = noise_verdict(cm, poses, observer, dt, lvdt_noise_m=one.max_lvdt_noise_m, **kw)
    k = edge.sigma_margin
    assert max(k * edge.gate_residual_n / 3.0, k * edge.residual_norm_n / 300.0) == pytest.approx(1.0, rel=1e-9)
    beyond = noise_verdict(cm, poses, observer, dt, lvdt_noise_m=1.01 * one.max_lvdt_noise_m, **kw)
    assert not (beyond.gate_ok and beyond.limit_ok)
    assert tolerable_lvdt_noise(2.0, 0.6, 3.0, 5.0) == pytest.approx(0.0)   # the plate alone fills the gate
    assert tolerable_lvdt_noise(2.0, 0.0, 3.0, 5.0) == pytest.approx(0.3)


def test_the_shipped_rigs_hold_their_noise_verdicts():
    """check-gains' coupled.plate_noise on both shipped gain files: both verdicts hold at the
    declared noise, with room (the tolerable LVDT noise above the declared by 1.3x at least)."""
    from umbilical_design.verify.noise import noise_checks, noise_verdict_for

    for path in ("examples/gains.toml", "examples/section5/gains.toml"):
        gf = load_gainfile(path)
        v = noise_verdict_for(gf)
        assert v.gate_ok and v.limit_ok, v.summary()
        assert v.max_lvdt_noise_m > 1.3 * gf.plant.sensors.lvdt_noise_m, v.summary()
        checks = {c.name: c for c in noise_checks(gf)}
        assert checks["coupled.plate_noise"].ok and checks["runtime.contact_gate"].ok
