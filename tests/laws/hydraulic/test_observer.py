"""The leg-state observer and the sampled three-state loop (hydraulic.observer)."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.numerics.zoh import zoh
from umbilical_design.laws.hydraulic.observer import observer_gain, sampled_loop
from umbilical_design.laws.hydraulic.servo import servo_state_matrices

W, Z, K = 278.05, 0.0377, 0.0467          # the shipped rig's omega_h, zeta_h, k_sh (about)


@pytest.mark.parametrize("pole", [0.0, 0.3, 0.8])
def test_observer_error_poles_are_placed(pole):
    a, b = servo_state_matrices(W, Z, K)
    phi, _ = zoh(a, b, 0.002)
    gain = observer_gain(phi, pole)
    err = phi - np.outer(gain, phi[0])    # (I - L C) Phi
    np.testing.assert_allclose(np.sort(np.abs(np.linalg.eigvals(err))), [pole] * 3, atol=2e-4)
    # characteristic polynomial exactly (z - pole)^3
    np.testing.assert_allclose(np.poly(err), np.poly([pole] * 3), atol=1e-9)


def test_an_estimate_converges_on_a_simulated_leg():
    """Driven by an arbitrary command, the observer's error dies out as pole^k from any start."""
    a, b = servo_state_matrices(W, Z, K)
    phi, gam = zoh(a, b, 0.002)
    g = gam[:, 0]
    gain = observer_gain(phi, 0.3)
    x = np.array([1.4, 0.01, -0.2])
    xh = np.array([1.3, 0.0, 0.0])
    rng = np.random.default_rng(0)
    for _ in range(40):
        u = rng.normal(0, 1)
        x = phi @ x + g * u
        pred = phi @ xh + g * u
        xh = pred + gain * (x[0] - pred[0])
    np.testing.assert_allclose(xh, x, rtol=1e-10, atol=1e-12)   # from a 0.1 m error: rounding only


def test_sampled_loop_radius_is_separated():
    """The whole loop's eigenvalues (6 x 6, no separation assumed) are those of the state
    feedback and of the observer; for the shipped design the loop is stable, and the state
    feedback's eigenvalues are the images exp(s dt) of the continuous closed-loop poles."""
    from umbilical_design.gainfile.file import load_gainfile

    from tests.conftest import REPO

    h = load_gainfile(REPO / "examples" / "gains.toml").hydraulic
    args = (h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af)
    for pole in (0.0, 0.3, 0.9):
        loop = sampled_loop(*args, 0.002, pole)
        assert loop.radius == pytest.approx(max(loop.feedback_radius, pole), abs=1e-4)
        assert loop.radius < 1.0
    a, b = servo_state_matrices(h.omega_h_rad_s, h.zeta_h, h.k_sh)
    k = np.array([[h.k_df, h.k_vf, h.k_af]])
    s = np.linalg.eigvals(a - b @ k)
    np.testing.assert_allclose(s.real, h.poles_re, rtol=1e-6)
    # ZOH state feedback is not exp(s dt) exactly (the input is held), but close at 500 Hz
    # sampling of a 44 Hz loop: within 20 % in radius
    loop = sampled_loop(*args, 0.002, 0.3)
    assert loop.feedback_radius == pytest.approx(np.max(np.abs(np.exp(s * 0.002))), rel=0.2)
    # too slow a servo rate destabilises the sampled loop
    assert sampled_loop(*args, 0.01, 0.3).radius > 1.0


def _shipped():
    from umbilical_design.gainfile.file import load_gainfile

    from tests.conftest import REPO

    h = load_gainfile(REPO / "examples" / "gains.toml").hydraulic
    return (h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af), np.array([h.k_df, h.k_vf, h.k_af])


@pytest.mark.parametrize("pole", [0.0, 0.3, 0.65, 0.9])
def test_noise_gain_against_scipy_and_a_monte_carlo_run(pole):
    """The command-noise gain (Smith doubling) equals scipy's discrete Lyapunov solution (on
    states scaled to comparable size) and the RMS command of a simulated loop fed white LVDT
    noise (200 000 ticks: 1 % statistical accuracy, asserted to 3 %)."""
    import scipy.linalg as sl

    args, k = _shipped()
    loop = sampled_loop(*args, 0.002, pole)
    phi, g, gain = loop.phi, loop.gamma, loop.gain
    a = np.block([[phi, -np.outer(g, k)], [np.outer(gain, phi[0]), phi - np.outer(g, k) - np.outer(gain, phi[0])]])
    w = args[0]
    s = np.diag([1.0, 1 / w, 1 / w**2] * 2)
    si = np.linalg.inv(s)
    b = s @ np.r_[np.zeros(3), gain]
    p = sl.solve_discrete_lyapunov(s @ a @ si, np.outer(b, b))
    cu = np.r_[np.zeros(3), -k] @ si
    assert loop.command_noise_gain == pytest.approx(np.sqrt(cu @ p @ cu), rel=1e-6)
    assert loop.length_noise_gain == pytest.approx(np.sqrt(p[0, 0]), rel=1e-6)
    rng = np.random.default_rng(5)
    noise = rng.normal(0.0, 1e-6, 200_000)
    x, xh, u_sq = np.zeros(3), np.zeros(3), 0.0
    u = 0.0
    for n in noise:
        x = phi @ x + g * u
        pred = phi @ xh + g * u
        xh = pred + gain * (x[0] + n - pred[0])
        u = -float(k @ xh)
        u_sq += u * u
    assert np.sqrt(u_sq / len(noise)) / 1e-6 == pytest.approx(loop.command_noise_gain, rel=0.03)


def test_the_shipped_observer_pole_trades_damping_against_noise_on_the_coupled_platform():
    """The shipped [hydraulic] observer_pole keeps the per-leg 500 Hz loop's spectral radius at the
    state feedback's, and on the coupled, decoupled platform (the runtime's sampled loop over the
    217 workspace poses) it keeps the required damping, which 0.7 (unstable) does not. The slower
    0.68 damps a little more there, but stands next to 0.7. The faster 0.6 passes over 50 % more LVDT noise to the valves per leg and, with the
    design placed for the single-rod legs' largest flow gain over the box the rig proves now
    (x -20 ... +150 mm from a home 80 mm back), damps less than the required 0.15."""
    from umbilical_design.design.coupled.sampled import observer_matrices
    from umbilical_design.design.coupled.workspace import analyse_workspace
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.verify.coupled import coupled_model

    from tests.conftest import REPO

    args, _ = _shipped()
    gf = load_gainfile(REPO / "examples" / "gains.toml")
    shipped = gf.hydraulic.observer_pole
    best = sampled_loop(*args, 0.002, shipped)
    assert best.radius == pytest.approx(best.feedback_radius)
    assert sampled_loop(*args, 0.002, 0.7).command_noise_gain < best.command_noise_gain
    assert sampled_loop(*args, 0.002, 0.6).command_noise_gain > 1.5 * best.command_noise_gain
    h, model = gf.hydraulic, coupled_model(gf)

    def least(pole):
        obs = observer_matrices(h.omega_h_rad_s, h.zeta_h, h.k_sh, 0.002, pole)
        return analyse_workspace(gf.plant, (h.k_df, h.k_vf, h.k_af), model=model, sampled=(obs, 0.002)).min_least_damping

    here = least(shipped)
    assert here >= gf.plant.workspace.min_coupled_damping
    # placed for the single-rod legs' largest flow gain (dynamics.flow_gain) over the box about
    # home 80 mm back: 0.65 keeps 0.163; the faster 0.6 loses damping (0.126, under the required
    # 0.15); the slower 0.68 holds 0.172 (and passes less noise) but stands next to 0.7, unstable
    assert least(0.6) < gf.plant.workspace.min_coupled_damping <= here < least(0.68)
    assert least(0.7) < 0
