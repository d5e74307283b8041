"""The noise path with the front part's accelerometer (``[sensors] front_accelerometer``): the
residual wrench map against the runtime's own PlateInertia, the force residual (white: the
plate's noise and m_f times the accelerometer's) against a Monte-Carlo run through the
runtime's ContactGateFilter, the moment residual against SciPy's discrete Lyapunov solver."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.design.coupled.noise_path import noise_path_at
from umbilical_design.design.coupled.noise_verdict import noise_verdict
from umbilical_design.design.coupled.plate_residual import residual_wrench_map, white_residual
from umbilical_design.design.coupled.sampled import runtime_sampling, sampled_matrix
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.laws.impedance.plate_inertia import ContactGateFilter, PlateInertia, low_pass_gain
from umbilical_design.verify.coupled import coupled_model


@pytest.fixture(scope="module")
def shipped():
    gf = load_gainfile("examples/gains.toml")
    h = gf.hydraulic
    observer, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, gf.plant, h.observer_pole)
    return gf, coupled_model(gf), observer, dt


def test_residual_wrench_map_is_what_the_runtime_subtracts(shipped):
    """At rest at a tilted pose, W q'' (no accelerometer) is PlateInertia.wrench's change with
    q'' (it is linear in q'' at zero rates), to 1e-9; with the accelerometer the runtime's
    contact_wrench_measured, given the true specific force, leaves exactly the I_B E phi'' part
    of the wrench when its model's accelerations are zero: W's moment rows, its force rows zero."""
    gf, cm, _, _ = shipped
    body = gf.plant.body
    pose = cm.stewart.home + np.array([0.03, -0.05, 0.02, 0.04, -0.03, 0.05])
    pi = PlateInertia.from_body(body)
    rng = np.random.default_rng(3)
    full = residual_wrench_map(body, pose, measured_force=False)
    meas = residual_wrench_map(body, pose, measured_force=True)
    zero = np.array(pi.wrench(pose, [0.0] * 6, [0.0] * 6))
    for _ in range(4):
        qdd = rng.normal(size=6)
        w = np.array(pi.wrench(pose, [0.0] * 6, qdd.tolist()))
        assert w - zero == pytest.approx(full @ qdd, rel=1e-9, abs=1e-9)
        # the true reading (tared at this pose) and the true specific force a_f - g; the model at rest
        pi.tare(pose)
        reading = (w - np.array(pi.rest)).tolist()
        specific = (w[:3] / body.front_mass_kg).tolist()
        left = np.array(pi.contact_wrench_measured(reading, specific, pose, [0.0] * 6, [0.0] * 6))
        assert left == pytest.approx(meas @ qdd, rel=1e-9, abs=1e-9)
    assert not np.any(meas[:3])


def test_force_residual_is_white_plate_and_accelerometer_noise(shipped):
    """With the accelerometer the LVDT noise leaves no force residual (per unit noise exactly 0);
    the gate sees the plate's and m_f times the accelerometer's white noise through its low-pass:
    the verdict against a Monte-Carlo of those samples through ContactGateFilter (2 %), and the
    raw sample's RMS hypot(sigma_f, m_f sigma_a) against the draws (1 %)."""
    gf, cm, observer, dt = shipped
    s, rt = gf.plant.sensors, gf.runtime
    period = int(round(gf.rates.servo_hz / gf.rates.force_hz))
    poses = np.array([cm.stewart.home, cm.stewart.home + np.array([0.05, 0.1, -0.1, 0.05, 0.0, 0.0])])
    v = noise_verdict(cm, poses, observer, dt, lvdt_noise_m=s.lvdt_noise_m, plate_noise_n=s.force_noise_n,
                      gate_n=3.0, force_limit_n=300.0, force_period=period, contact_filter_s=rt.contact_filter_s,
                      anti_alias_hz=s.force_filter_hz, accel_noise_m_s2=s.accel_noise_m_s2)
    assert v.accelerometer and v.worst.residual_norm_n_per_m == 0.0 and v.worst.gate_residual_n_per_m == 0.0
    assert math.isinf(v.max_lvdt_noise_m)
    m = gf.plant.body.front_mass_kg
    rng = np.random.default_rng(11)
    n = 200_000
    samples = rng.normal(0.0, s.force_noise_n, n) + m * rng.normal(0.0, s.accel_noise_m_s2, n)
    gate = ContactGateFilter(rt.contact_filter_s, period * dt)
    filt = np.array([gate(k * period * dt, x) for k, x in enumerate(samples)])
    assert np.std(samples) == pytest.approx(v.residual_x_n, rel=0.01)
    assert np.std(filt[100:]) == pytest.approx(v.gate_residual_n, rel=0.02)
    assert v.residual_x_n == pytest.approx(math.hypot(s.force_noise_n, m * s.accel_noise_m_s2), rel=1e-12)
    assert v.residual_norm_n == pytest.approx(math.sqrt(3.0) * v.residual_x_n, rel=1e-12)
    alpha = low_pass_gain(rt.contact_filter_s, period * dt)
    assert v.gate_residual_n == pytest.approx(math.sqrt(alpha / (2 - alpha)) * v.residual_x_n, rel=1e-12)
    # without the accelerometer the same call keeps the LVDT noise's residual, far larger
    w = noise_verdict(cm, poses, observer, dt, lvdt_noise_m=s.lvdt_noise_m, plate_noise_n=s.force_noise_n,
                      gate_n=3.0, force_limit_n=300.0, force_period=period, contact_filter_s=rt.contact_filter_s,
                      anti_alias_hz=s.force_filter_hz)
    assert w.residual_norm_n > 10 * v.residual_norm_n and math.isfinite(w.max_lvdt_noise_m)


def test_moment_residual_matches_scipy_lyapunov(shipped):
    """The moment residual per unit LVDT noise (no anti-aliasing filter, so it is C P C^T of the
    loop's own states) against scipy.linalg.solve_discrete_lyapunov on the balanced loop (1e-6),
    with the accelerometer (I_B E phi'') and without (the lever's s x F as well)."""
    import scipy.linalg as sla

    gf, cm, observer, dt = shipped
    pose = cm.stewart.home + np.array([0.05, -0.1, 0.1, 0.05, -0.05, 0.05])
    big = sampled_matrix(cm, pose, observer, dt)
    n = big.shape[0] - 18
    b = np.zeros((big.shape[0], 6))
    b[n:] = np.kron(np.eye(6), observer[2][:, None])
    t = np.diag(sla.matrix_balance(big, permute=False, separate=True)[1][0])
    ti = np.linalg.inv(t)
    p = t @ sla.solve_discrete_lyapunov(ti @ big @ t, ti @ b @ b.T @ ti, method="direct") @ t
    acc = cm.pose_matrices(pose)[0][6:12]
    for measured in (True, False):
        c = np.zeros((3, big.shape[0]))
        c[:, :n] = residual_wrench_map(gf.plant.body, pose, measured_force=measured)[3:] @ acc
        path = noise_path_at(cm, pose, observer, dt, measured_force=measured, components=range(6))
        assert path.moment_n_m_per_m == pytest.approx(np.sqrt(np.diag(c @ p @ c.T)), rel=1e-6)
        if measured:
            assert not np.any(path.residual_n_per_m)


def test_white_residual_moments_carry_the_lever():
    """The white moment noise: the plate's 0.1 m times its force noise, plus m_f sigma_a through
    the lever s x n (|s|^2 - s_i^2 per component, s the centre of gravity from the plate)."""
    gf = load_gainfile("examples/gains.toml")
    body = gf.plant.body
    home = np.zeros(6)
    w = white_residual(body, home, plate_noise_n=0.05, accel_noise_m_s2=1.5e-3)
    s = np.asarray(body.front_cog_m) - np.asarray(body.force_plate_m)
    m_n = body.front_mass_kg * 1.5e-3
    assert w[:3] == pytest.approx(np.hypot(0.05, m_n), rel=1e-12)
    assert w[3:] == pytest.approx(np.sqrt(0.005**2 + m_n**2 * (s @ s - s**2)), rel=1e-12)
    assert white_residual(body, home, plate_noise_n=0.05, accel_noise_m_s2=None) == pytest.approx([0.05] * 3 + [0.005] * 3)


def test_scale_error_leaves_its_share_of_the_measured_inertia(shipped):
    """The accelerometer's sensitivity error e ([sensors] accel_scale_error: it reads s_rest +
    (1 + e)(s - s_rest)): the runtime's contact_wrench_measured given that reading leaves
    -e [F; s x F] q'' beside I_B E phi'' -- residual_wrench_map with the scale error (1e-9); the
    noise path's force residual is then |e| times the modelled one's, exactly (1e-9)."""
    gf, cm, observer, dt = shipped
    body = gf.plant.body
    pose = cm.stewart.home + np.array([0.02, 0.04, -0.03, -0.03, 0.02, 0.04])
    pi = PlateInertia.from_body(body)
    pi.tare(pose)
    rest = np.array(pi.rest)
    s_rest = rest[:3] / body.front_mass_kg
    e = 0.01
    qdd = np.random.default_rng(5).normal(size=6)
    w = np.array(pi.wrench(pose, [0.0] * 6, qdd.tolist()))
    specific = s_rest + (1.0 + e) * (w[:3] / body.front_mass_kg - s_rest)
    left = np.array(pi.contact_wrench_measured((w - rest).tolist(), specific.tolist(), pose, [0.0] * 6, [0.0] * 6))
    assert left == pytest.approx(residual_wrench_map(body, pose, measured_force=True, scale_error=e) @ qdd,
                                 rel=1e-9, abs=1e-9)
    with_e = noise_path_at(cm, pose, observer, dt, measured_force=True, scale_error=e)
    modelled = noise_path_at(cm, pose, observer, dt)
    assert with_e.residual_n_per_m == pytest.approx(e * modelled.residual_n_per_m, rel=1e-9)
