"""The leg-space decoupling law (dynamics.decoupling): with the effects the linearisation drops
switched off, every leg of the coupled platform is the per-leg design (its Butterworth poles);
the decoupled linear loop against a finite-difference linearisation of the nonlinear plant
under the same law; the sampled loop with the observer driven by v; the runtime's lists."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from umbilical_design.design.coupled.coupled import CoupledModel
from umbilical_design.laws.platform.decoupling import (LegSpaceDecoupling, decoupled_commands, decoupling_matrix,
                                                       observer_inputs)
from umbilical_design.design.servo.flow_gain import placed_servo_model
from umbilical_design.design.servo.three_state import RigLimits, place_three_state
from umbilical_design.laws.hydraulic.valve import FlowCompensation

from tests.design.coupled.test_coupled import POSES, SHIPPED_GAINS, _closed_loop_rhs, _compare, _fd_jacobian, _no_deadband, three_state_command

OFFSETS = POSES + [np.array([0.05, 0.1, 0.1, 0.05, 0.05, -0.05]), np.array([0.0, 0.0, -0.1, 0.0, 0.0, 0.05])]


def _ideal(plant):
    """No gravity, friction, leakage or k_c: the linearisation then drops nothing."""
    c = dataclasses.replace(plant.cylinder, viscous_friction_n_s_per_m=0.0, internal_leakage_m3_per_s_pa=0.0,
                            external_leakage_m3_per_s_pa=0.0)
    v = dataclasses.replace(plant.valve, flow_pressure_coefficient_m3_per_s_pa=0.0)
    return plant.replace(cylinder=c, valve=v, body=dataclasses.replace(plant.body, gravity_m_s2=(0.0, 0.0, 0.0)))


@pytest.mark.parametrize("offset", OFFSETS, ids=["home", "c1", "c2", "c3", "low"])
def test_decoupled_coupled_loop_has_the_per_leg_design_poles(plant, offset):
    """18-state loop (ideal valve), single-rod legs at each extension, the 600 kg platform: the
    undecoupled loop is unstable at these gains, the decoupled one has exactly the per-leg
    design's three poles, six times each (to 1e-7 relative)."""
    p = _ideal(plant)
    servo = placed_servo_model(p, cylinder_model="symmetric", flow_gain="no-load")
    assert servo.zeta_h == 0.0
    d = place_three_state(servo, omega_nc_rad_s=servo.omega_h_rad_s, limits=RigLimits.from_plant(p))
    dec = LegSpaceDecoupling(p, omega_nom_rad_s=servo.omega_h_rad_s, k_sh=servo.k_sh)
    # the poses were chosen about the mid-stroke pose (home until [stewart] home_offset_m), where
    # the undecoupled loop is unstable at c2 too
    pose = np.r_[dec.stewart.mid_stroke_height_m, 0, 0, 0, 0, 0] + offset
    law = "symmetric-law"          # the per-leg model's flow gain (eq. 24's no-load k_q)
    plain = CoupledModel(p, d.gains, valve_dynamics=False, compensated=False, flow_direction=law).loop(pose)
    assert plain.max_real_part_rad_s > 0.0
    poles = CoupledModel(p, d.gains, valve_dynamics=False, compensated=False, decoupling=dec,
                         flow_direction=law).loop(pose).poles
    design = np.asarray(d.poles)
    for p_ in design:
        assert np.sum(np.abs(poles - p_) <= 1e-7 * abs(p_)) == 6
    for p_ in poles:
        assert np.min(np.abs(design - p_)) <= 1e-7 * abs(p_)


def test_decoupling_matrix_is_identity_for_the_design_mass_on_each_leg(plant):
    """M_l = m_nom I and K_i = k_nom -> D = I; D scales with M_l / K as eq. (D = w^2 K^-1 M_l)."""
    ml = 100.0 * np.eye(6)
    k = np.full(6, 100.0 * 278.0**2)
    assert np.allclose(decoupling_matrix(ml, k, 278.0), np.eye(6), rtol=0, atol=1e-12)
    dec = LegSpaceDecoupling(plant, omega_nom_rad_s=278.0, k_sh=0.0375)
    q = dec.stewart.home + OFFSETS[1]
    s = dec.dyn.state(q)
    ji = np.linalg.inv(s.jacobian)
    ref = 278.0**2 * np.diag(1.0 / dec.stiffness(q)) @ ji.T @ dec.dyn.mass_matrix(q) @ ji
    assert np.allclose(dec.matrix(q), ref, rtol=1e-10, atol=0)
    # its eigenvalues are real, positive (similar to K^-1/2 M_l K^-1/2)
    ev = np.linalg.eigvals(dec.matrix(q))
    assert np.all(np.abs(ev.imag) < 1e-9 * np.abs(ev)) and np.all(ev.real > 0)


@pytest.mark.parametrize("offset", POSES, ids=["home", "corner-1", "corner-2"])
def test_decoupled_linear_loop_matches_finite_differences(plant, offset):
    """The nonlinear platform (eq. 14, gravity's operating point, compensated valve flow) run by
    the decoupled law with D held at the pose (as the runtime holds it between refreshes):
    its finite-difference Jacobian equals the decoupled linear loop's matrix to 1e-6."""
    p = _no_deadband(plant)
    gains = SHIPPED_GAINS
    dec = LegSpaceDecoupling(p, omega_nom_rad_s=278.05, k_sh=0.0375131798)
    cm = CoupledModel(p, gains, compensated=True, valve_dynamics=False, decoupling=dec,
                      flow_direction="symmetric-law")   # dynamics.nonlinear: eq. 20 law
    pose = cm.stewart.home + offset
    cp, x0, _ = _closed_loop_rhs(p, gains, pose, ideal_valve=True)
    comp = FlowCompensation.from_plant(p)
    dmat = dec.matrix(pose)
    # the reference that makes rest an equilibrium: u = D v at rest must be the holding opening
    y0 = x0[18:24]
    u_pre = np.array([y / comp.gain(y, pl) if y != 0 else 0.0 for y, pl in zip(y0, x0[12:18])])
    ref = cp.stewart.inverse(pose) + np.linalg.solve(dmat, u_pre) / gains[0]

    def law(lengths, ld, ldd, p_l):
        v = np.array([three_state_command(*gains, ref[i], lengths[i], ld[i], ldd[i]) for i in range(6)])
        u = ld * dec.inv_k_sh + dmat @ (v - ld * dec.inv_k_sh)
        return np.array([comp.apply(u[i], p_l[i]) for i in range(6)])

    def f(x):
        return cp.derivatives(x, law)[0]

    r0 = f(x0)
    assert np.max(np.abs(r0[:12])) < 1e-9 and np.max(np.abs(r0[12:18])) < 1.0
    _compare(_fd_jacobian(f, x0, 18), cm.state_matrix(pose)[0], 1e-6)


def test_sampled_decoupled_loop_drives_the_observer_with_v(plant):
    """On legs that each carry the design mass (M = m J^T J, no gravity, ideal valve, the
    symmetric stiffness the design used) D = I and the decoupled sampled loop is the
    undecoupled one; on the platform it differs, and its observers are fed v: the transition
    matrix's observer block uses the three-state gains, the plant's block the decoupled ones."""
    from umbilical_design.design.coupled.sampled import runtime_sampling, sampled_matrix

    p = plant.replace(body=dataclasses.replace(plant.body, gravity_m_s2=(0.0, 0.0, 0.0), leg_moving_mass_kg=0.0))
    servo = placed_servo_model(p, cylinder_model="symmetric", compensated=True, flow_gain="no-load")
    m_l = p.cylinder.load_mass_kg
    dec = LegSpaceDecoupling(p, omega_nom_rad_s=servo.omega_h_rad_s, k_sh=servo.k_sh, cylinder_model="symmetric")
    for obj in (dec,):
        obj.dyn.mass_matrix = lambda q, s=None: m_l * obj.stewart.jacobian(q).T @ obj.stewart.jacobian(q)
    home = np.array([dec.stewart.mid_stroke_height_m, 0, 0, 0, 0, 0])
    # at the mid-stroke pose (home stands [stewart] home_offset_m back from it) the symmetric
    # stiffness is the design's (equal legs at mid-stroke) -> D ~ I
    d = dec.matrix(home)
    k_ratio = dec.stiffness(home) / (servo.omega_h_rad_s**2 * m_l)
    assert np.allclose(d, np.diag(1.0 / k_ratio), rtol=1e-9, atol=1e-12)
    samp = runtime_sampling(servo.omega_h_rad_s, servo.zeta_h, servo.k_sh, p, p.runtime.observer_pole)
    plain = CoupledModel(p, SHIPPED_GAINS, cylinder_model="symmetric", compensated=True, valve_dynamics=False,
                         dynamics=dec.dyn)
    coupled = CoupledModel(p, SHIPPED_GAINS, cylinder_model="symmetric", compensated=True, valve_dynamics=False,
                           dynamics=dec.dyn, decoupling=dec)
    a0 = sampled_matrix(plain, home, *samp)
    a1 = sampled_matrix(coupled, home, *samp)
    assert np.allclose(a0, a1, rtol=0, atol=1e-9 * np.max(np.abs(a0)) + 1e-6 * np.max(np.abs(k_ratio - 1)) * np.max(np.abs(a0)))
    # the real platform: D != I, and the observer block is built on v (the same in both)
    real = LegSpaceDecoupling(plant, omega_nom_rad_s=servo.omega_h_rad_s, k_sh=servo.k_sh)
    cm0 = CoupledModel(plant, SHIPPED_GAINS, valve_dynamics=False)
    cm1 = CoupledModel(plant, SHIPPED_GAINS, valve_dynamics=False, decoupling=real)
    b0, b1 = sampled_matrix(cm0, home, *samp), sampled_matrix(cm1, home, *samp)
    n = b0.shape[0] - 18
    assert not np.allclose(b0[:n, n:], b1[:n, n:])                    # the valves get u != v
    # the observers' own propagation (x^ on x^, less the measured plant's part) is driven by v:
    # it differs between the two only through L J Gamma_p (K_u - K), which the LVDT sees
    from umbilical_design.numerics.zoh import zoh_stack
    a, bp, _, _, j, _ = cm1.plant_matrices(home)
    _, gam_p = zoh_stack(a, bp, samp[1])
    phi_o, gam_o, gain = samp[0]
    big_l = np.kron(np.eye(6), gain[:, None])
    meas = np.zeros((6, n))
    meas[:, :6] = j
    lhs0 = b0[n:, n:] - big_l @ meas @ b0[:n, n:]
    lhs1 = b1[n:, n:] - big_l @ meas @ b1[:n, n:]
    assert np.allclose(lhs0, lhs1, rtol=0, atol=1e-9 * np.max(np.abs(lhs0)))


def test_runtime_lists_equal_the_matrix_law():
    rng = np.random.default_rng(3)
    d = np.eye(6) + 0.3 * rng.normal(size=(6, 6))
    v, ld = rng.normal(size=6), 0.01 * rng.normal(size=6)
    inv_k = 1.0 / 0.0375
    out = [0.0] * 6
    assert not decoupled_commands(d.tolist(), v.tolist(), ld.tolist(), inv_k, 1e3, out)
    ref = ld * inv_k + d @ (v - ld * inv_k)
    assert np.allclose(out, ref, rtol=1e-12, atol=1e-12)
    # saturated: the observer's input is the v the clipped u corresponds to
    assert decoupled_commands(d.tolist(), (100 * v).tolist(), ld.tolist(), inv_k, 1.0, out)
    assert max(abs(x) for x in out) == 1.0
    back = [0.0] * 6
    observer_inputs(np.linalg.inv(d).tolist(), out, ld.tolist(), inv_k, back)
    assert np.allclose(ld * inv_k + d @ (np.array(back) - ld * inv_k), out, rtol=0, atol=1e-10)
