"""The coupled linearised loop: against a finite-difference linearisation of the nonlinear
plant in closed loop with the three-state law, reduction to the per-leg design model, the
geometric stiffness, and the shipped gains on the coupled platform."""

from __future__ import annotations

import dataclasses
import tomllib

import numpy as np
import pytest

from umbilical_design.design.coupled.coupled import CoupledModel
from umbilical_design.laws.platform.nonlinear import CoupledPlant
from umbilical_design.laws.hydraulic.valve import FlowCompensation

from tests.conftest import REPO



def three_state_command(k_df, k_vf, k_af, ref, length, ld, ldd):
    """Eq. 36 for one leg, unsaturated (the runtime's hydraulic.command on one leg)."""
    from umbilical_design.laws.hydraulic.command import ThreeStateGains, three_state_commands

    out = [0.0]
    three_state_commands(ThreeStateGains(k_df, k_vf, k_af, float("inf")), [ref], [length], [ld], [ldd], out)
    return out[0]


SHIPPED = tomllib.loads((REPO / "examples" / "gains.toml").read_text())["hydraulic"]
SHIPPED_GAINS = (SHIPPED["k_df"], SHIPPED["k_vf"], SHIPPED["k_af"])
# the gains shipped before the decoupling (placed for 100 kg at omega_nc = omega_h = 278 rad/s,
# sent to the valves as they are): the hand check
OLD_GAINS = (7412.070150434179, 26.65729762895019, 0.18451076075691128)
POSES = [np.zeros(6), np.array([0.04, -0.08, 0.06, 0.03, -0.04, 0.05]),
         np.array([-0.05, 0.1, -0.1, -0.05, 0.05, -0.05])]


def _no_deadband(plant):
    return plant.replace(compensation=dataclasses.replace(plant.compensation, deadband_fraction=0.0))


def _closed_loop_rhs(plant, gains, pose, *, ideal_valve, gravity=True):
    if not gravity:
        plant = plant.replace(body=dataclasses.replace(plant.body, gravity_m_s2=(0.0, 0.0, 0.0)))
    cp = CoupledPlant(plant, ideal_valve=ideal_valve)
    x0 = cp.rest_state(pose)
    comp = FlowCompensation.from_plant(plant)
    st = cp.stewart
    l0 = st.inverse(pose)
    # the reference that makes the rest state an equilibrium: the law's command there is the
    # spool opening that feeds the leakage (u* = h u = y0)
    y0 = x0[18:24]
    u_pre = np.array([y / comp.gain(y, p) if y != 0 else 0.0 for y, p in zip(y0, x0[12:18])])
    ref = l0 + u_pre / gains[0]

    def law(lengths, ld, ldd, p_l):
        return np.array([comp.apply(three_state_command(*gains, ref[i], lengths[i], ld[i], ldd[i]), p_l[i])
                         for i in range(6)])

    return cp, x0, (lambda x: cp.derivatives(x, law)[0])


def _fd_jacobian(f, x0, n):
    steps = np.concatenate([np.full(12, 1e-7), np.full(6, 10.0), np.full(6, 1e-7), np.full(6, 1e-4)])[:n]
    a = np.empty((n, n))
    for j in range(n):
        dx = np.zeros_like(x0)
        dx[j] = steps[j]
        a[:, j] = (f(x0 + dx)[:n] - f(x0 - dx)[:n]) / (2 * steps[j])
    return a


def _compare(a_fd, a_lin, rel):
    # entry by entry, against the scale of its row and column (the states span m to MPa)
    scale = np.sqrt(np.outer(np.max(np.abs(a_lin), axis=1), np.max(np.abs(a_lin), axis=0))) + np.abs(a_lin)
    err = np.max(np.abs(a_fd - a_lin) / np.maximum(scale, 1e-300))
    assert err <= rel, err
    return err


@pytest.mark.parametrize("offset", POSES, ids=["home", "corner-1", "corner-2"])
def test_linear_loop_matches_finite_differences_with_gravity(plant, offset):
    """Gravity's operating point (p_L0 up to a third of p_s, compensated), geometric stiffness,
    single-rod leg stiffness at each extension, the three-state law with l'' from eq. 14: the
    18-state loop with an ideal valve (the compensated flow is then smooth about null)."""
    p = _no_deadband(plant)
    cm = CoupledModel(p, SHIPPED_GAINS, compensated=True, valve_dynamics=False,
                      flow_direction="symmetric-law")   # dynamics.nonlinear: eq. 20 law
    pose = cm.stewart.home + offset
    _, x0, f = _closed_loop_rhs(p, SHIPPED_GAINS, pose, ideal_valve=True)
    r0 = f(x0)
    assert np.max(np.abs(r0[:12])) < 1e-9 and np.max(np.abs(r0[12:18])) < 1.0     # an equilibrium (Pa/s)
    a_lin = cm.state_matrix(pose)[0]
    _compare(_fd_jacobian(f, x0, 18), a_lin, 1e-6)


@pytest.mark.parametrize("offset", POSES, ids=["home", "corner-1", "corner-2"])
def test_linear_loop_matches_finite_differences_with_the_valve(plant, offset):
    """The 30-state loop with the valve's dynamics (gravity off: with a load, the valve's flow
    and the compensation are not differentiable at null, see dynamics.legs)."""
    p = _no_deadband(plant)
    p = p.replace(body=dataclasses.replace(p.body, gravity_m_s2=(0.0, 0.0, 0.0)))
    cm = CoupledModel(p, SHIPPED_GAINS, compensated=True, valve_dynamics=True,
                      flow_direction="symmetric-law")
    pose = cm.stewart.home + offset
    _, x0, f = _closed_loop_rhs(p, SHIPPED_GAINS, pose, ideal_valve=False)
    a_lin = cm.state_matrix(pose)[0]
    _compare(_fd_jacobian(f, x0, 30), a_lin, 1e-6)


def test_geometric_stiffness_analytic_against_differences(plant):
    cm = CoupledModel(plant, SHIPPED_GAINS)
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = cm.stewart.home + np.concatenate([rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.2, 0.2, 3)])
        f0 = cm.dyn.static_leg_forces(q) + rng.normal(0, 1000, 6)
        a, b = cm.geometric_stiffness(q, f0), cm.geometric_stiffness_numeric(q, f0)
        assert np.max(np.abs(a - b)) <= 1e-7 * np.max(np.abs(b))


def test_equal_legs_and_a_point_mass_reduce_to_the_per_leg_design(plant):
    """With M_l = m_l I (a point mass whose leg-space mass is diagonal is not a Stewart
    platform, so impose it: M = m_l J^T J) and no gravity, the coupled loop is the per-leg
    valve loop of hydraulic.three_state six times over."""
    from umbilical_design.design.servo.flow_gain import placed_servo_model
    from umbilical_design.design.servo.three_state import valve_loop_matrix

    p = plant.replace(body=dataclasses.replace(plant.body, gravity_m_s2=(0.0, 0.0, 0.0), leg_moving_mass_kg=0.0))
    cm = CoupledModel(p, SHIPPED_GAINS, cylinder_model="symmetric", compensated=True)
    m_l = p.cylinder.load_mass_kg
    cm.dyn.mass_matrix = lambda q, s=None: m_l * cm.stewart.jacobian(q).T @ cm.stewart.jacobian(q)
    # at the pose with every leg at mid-stroke, where the per-leg design is taken ([cylinder]
    # design_position_m): home stands [stewart] home_offset_m back from it, its legs stiffer
    mid = np.array([cm.stewart.mid_stroke_height_m, 0, 0, 0, 0, 0])
    poles = np.linalg.eigvals(cm.state_matrix(mid)[0])
    servo = placed_servo_model(p, cylinder_model="symmetric", compensated=True, flow_gain="no-load")
    one = np.linalg.eigvals(valve_loop_matrix(servo, SHIPPED_GAINS,
                                              valve_natural_frequency_rad_s=cm.w_v, valve_damping_ratio=cm.z_v))
    # to 3e-4: hydraulic.servo's zeta_h (eq. 27 plus friction) drops the B_p k_ce K / A1^2 term
    # of omega_h^2 (2.5e-4 of it here), which the coupled model keeps
    for p_ in poles:
        assert np.min(np.abs(one - p_)) <= 3e-4 * abs(p_)
    for p_ in one:
        assert np.sum(np.abs(poles - p_) <= 3e-4 * abs(p_)) == 6


def test_shipped_gains_are_unstable_on_the_coupled_platform(plant):
    """The issue's hand check: eq. 26's symmetric legs and an ideal valve, the shipped gains at
    the mid-stroke pose (home when the check was made; home now stands [stewart] home_offset_m
    back from it) -> a pair near +28 +- 113j rad/s; with the single-rod stiffness and the valve
    it is worse. The modal masses span about 90-1 700 kg there."""
    cm = CoupledModel(plant, OLD_GAINS, cylinder_model="symmetric", valve_dynamics=False)
    mid = np.array([cm.stewart.mid_stroke_height_m, 0, 0, 0, 0, 0])
    loop = cm.loop(mid)
    top = loop.poles[np.argmax(loop.poles.real)]
    assert top.real == pytest.approx(28.0, abs=2.0) and abs(top.imag) == pytest.approx(116.0, abs=5.0)
    assert loop.modal_masses_kg[0] == pytest.approx(93.1, abs=0.5)
    assert loop.modal_masses_kg[-1] == pytest.approx(1673.5, abs=1.0)
    full = CoupledModel(plant, OLD_GAINS).loop(mid)
    assert full.least_damping < -0.25 and full.max_real_part_rad_s > 25.0


def test_sampled_loop_reduces_to_the_runtime_per_leg_loop(plant):
    """The coupled sampled loop with the runtime's observer, on legs that each carry the design
    mass (M = m_l J^T J), no gravity and an ideal valve: its eigenvalues are those of
    hydraulic.observer.sampled_loop six times over (its spectral radius to 1e-3: the zeta_h
    approximation above, through the sampling); and the numpy-only
    matrix exponential agrees with SciPy's."""
    import scipy.linalg as sla

    from umbilical_design.design.coupled.sampled import runtime_sampling, sampled_matrix
    from umbilical_design.numerics.zoh import expm_taylor as expm
    from umbilical_design.laws.hydraulic.observer import sampled_loop
    from umbilical_design.design.servo.flow_gain import placed_servo_model

    p = plant.replace(body=dataclasses.replace(plant.body, gravity_m_s2=(0.0, 0.0, 0.0), leg_moving_mass_kg=0.0))
    cm = CoupledModel(p, SHIPPED_GAINS, cylinder_model="symmetric", compensated=True, valve_dynamics=False)
    m_l = p.cylinder.load_mass_kg
    cm.dyn.mass_matrix = lambda q, s=None: m_l * cm.stewart.jacobian(q).T @ cm.stewart.jacobian(q)
    servo = placed_servo_model(p, cylinder_model="symmetric", compensated=True, flow_gain="no-load")
    obs, dt = runtime_sampling(servo.omega_h_rad_s, servo.zeta_h, servo.k_sh, p, p.runtime.observer_pole)
    # at the mid-stroke pose, where the per-leg design is taken (home stands home_offset_m back)
    z = np.linalg.eigvals(sampled_matrix(cm, np.array([cm.stewart.mid_stroke_height_m, 0, 0, 0, 0, 0]), obs, dt))
    one = sampled_loop(servo.omega_h_rad_s, servo.zeta_h, servo.k_sh, *SHIPPED_GAINS, dt, p.runtime.observer_pole)
    assert np.max(np.abs(z)) == pytest.approx(one.radius, rel=1e-3)     # 5e-4 here: zeta_h as above
    a, b, *_ = CoupledModel(plant, SHIPPED_GAINS).plant_matrices(CoupledModel(plant, SHIPPED_GAINS).stewart.home)
    aug = np.zeros((36, 36))
    aug[:30, :30], aug[:30, 30:] = a * dt, b * dt
    ref = sla.expm(aug)
    assert np.max(np.abs(expm(aug) - ref)) <= 1e-8 * np.max(np.abs(ref))
