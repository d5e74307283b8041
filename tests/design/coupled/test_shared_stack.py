"""The gate builds each pose's open loop once a file and shares it: the flow-gain cases, the
noise path and the deadband computed on the coupled proof's PoseStack give exactly what each
computes on its own (fresh models, fresh pose matrices, one eigenproblem a pose)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from umbilical_design.design.coupled.coupled import CoupledModel
from umbilical_design.laws.platform.decoupling import LegSpaceDecoupling
from umbilical_design.design.coupled.noise_path import noise_paths, path_options
from umbilical_design.design.coupled.sampled import runtime_sampling
from umbilical_design.design.coupled.workspace import analyse_workspace, pose_stack, prove_workspace, with_flow_gain
from umbilical_design.gainfile.file import load_gainfile

from tests.conftest import REPO


@pytest.fixture(scope="module")
def case():
    """The shipped gain file on a small grid (27 poses): its proof, model and sampling."""
    gf = load_gainfile(REPO / "examples" / "gains.toml")
    ws = dataclasses.replace(gf.plant.workspace, translation_points=3, rotation_points=1)
    plant = gf.plant.replace(workspace=ws)
    h = gf.hydraulic
    proof = prove_workspace(plant, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=h.decoupling,
                            omega_h_rad_s=h.omega_h_rad_s, zeta_h=h.zeta_h, k_sh=h.k_sh, observer_pole=h.observer_pole)
    return plant, h, proof, runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, plant, h.observer_pole)


def _model(plant, h, flow_direction=None):
    dec = LegSpaceDecoupling(plant, omega_nom_rad_s=h.omega_h_rad_s, k_sh=h.k_sh)
    return CoupledModel(plant, (h.k_df, h.k_vf, h.k_af), cylinder_model="asymmetric", compensated=h.compensated,
                        valve_dynamics=True, decoupling=dec, flow_direction=flow_direction)


def _records(res):
    return [(r.least_damping, r.sampled_least_damping, r.max_real_part_rad_s, r.worst_pole, r.sampled_worst_pole,
             r.lowest_platform_frequency_rad_s, tuple(r.modal_masses_kg), r.stroke_margin_m) for r in res.records]


def _per_pose_platform(res):
    """The lowest platform mode and the modal masses one pose at a time (the former path)."""
    out = []
    for m, j, legs in zip(res.stack.m, res.stack.j, res.stack.legs):
        ji = np.linalg.inv(j)
        ml = ji.T @ m @ ji
        modal = np.linalg.eigvalsh(0.5 * (ml + ml.T))
        w2 = np.linalg.eigvals(np.linalg.solve(m, j.T @ (legs.stiffness_n_per_m[:, None] * j))).real
        out.append((modal, float(np.sqrt(max(float(np.min(w2)), 0.0)))))
    return out


def test_the_proof_is_the_mean_flow_case(case):
    plant, h, proof, sampled = case
    fresh = analyse_workspace(plant, None, model=_model(plant, h, "mean"), sampled=sampled)
    assert _records(fresh) == _records(proof)


@pytest.mark.parametrize("direction", ["extend", "retract"])
def test_a_flow_case_on_the_proofs_stack_is_the_fresh_analysis(case, direction):
    plant, h, proof, sampled = case
    model = _model(plant, h, direction)
    shared = analyse_workspace(plant, None, model=model, sampled=sampled, stack=with_flow_gain(proof.stack, model))
    fresh = analyse_workspace(plant, None, model=model, sampled=sampled)
    assert _records(shared) == _records(fresh)
    assert _records(shared) != _records(proof)                # the flow gain does change the loop
    rebuilt = pose_stack(model, proof.stack.poses)
    assert np.array_equal(with_flow_gain(proof.stack, model).a_p, rebuilt.a_p)


def test_the_batched_platform_figures_are_the_per_pose_ones(case):
    plant, h, proof, _ = case
    for r, (modal, w) in zip(proof.records, _per_pose_platform(proof)):
        np.testing.assert_allclose(r.modal_masses_kg, modal, rtol=1e-12)
        assert r.lowest_platform_frequency_rad_s == pytest.approx(w, rel=1e-12)


def test_the_noise_path_and_the_deadband_on_the_stack_are_the_fresh_ones(case):
    plant, h, proof, (observer, dt) = case
    poses = proof.stack.poses
    s = plant.sensors
    opts = path_options(dt, anti_alias_hz=s.force_filter_hz,
                        accel_noise_m_s2=s.accel_noise_m_s2 if s.front_accelerometer else None,
                        accel_scale_error=s.accel_scale_error)
    stack = dataclasses.replace(proof.stack, cache={})
    fresh = noise_paths(_model(plant, h), poses, observer, dt, **opts)
    shared = noise_paths(_model(plant, h), poses, observer, dt, stack=stack, **opts)
    assert len(stack.cache) == 1                              # the covariance, kept
    again = noise_paths(_model(plant, h), poses, observer, dt, stack=stack, **opts)
    plain = noise_paths(_model(plant, h), poses, observer, dt)      # no filter states: the loop's own covariance
    for f, s_, a, p in zip(fresh, shared, again, plain):
        assert np.array_equal(f.command_v_per_m, s_.command_v_per_m)
        assert np.array_equal(f.command_v_per_m, a.command_v_per_m)
        assert f.gate_residual_n_per_m == s_.gate_residual_n_per_m
        np.testing.assert_allclose(p.command_v_per_m, f.command_v_per_m, rtol=1e-12)


@pytest.mark.parametrize("decoupled", [True, False])
def test_the_law_rederived_for_other_gains_is_the_fresh_models(decoupled):
    """workspace.with_gains: the open loops of one model with another model's three-state gains
    give that model's own pose matrices (law to 1e-12 relative), decoupled through D(q) or not."""
    from umbilical_design.design.coupled.workspace import with_gains

    gf = load_gainfile(REPO / "examples" / "gains.toml")
    h, plant = gf.hydraulic, gf.plant
    dec = LegSpaceDecoupling(plant, omega_nom_rad_s=h.omega_h_rad_s, k_sh=h.k_sh) if decoupled else None
    poses = plant.workspace.offsets()[[0, 5, 100, 216]] + CoupledModel(plant, (1.0, 1.0, 1.0)).stewart.home
    a = CoupledModel(plant, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=dec)
    b = CoupledModel(plant, (0.6 * h.k_df, 0.8 * h.k_vf, 0.5 * h.k_af), compensated=h.compensated, decoupling=dec)
    fresh = pose_stack(b, poses)
    got = with_gains(pose_stack(a, poses), b)
    scale = np.max(np.abs(fresh.law))
    assert np.max(np.abs(got.law - fresh.law)) <= 1e-12 * scale
    assert np.array_equal(got.a_p, fresh.a_p) and np.array_equal(got.b_p, fresh.b_p)


@pytest.mark.parametrize("decoupled", [True, False])
def test_kept_open_loops_give_each_model_its_own_pose_matrices_to_the_bit(decoupled):
    """pose_stack keeps the gain-independent open loops by value: a second model differing in
    its gains only is served from them and gets exactly its own pose_matrices (law included);
    a model on another plant is not served from them."""
    from umbilical_design.design.coupled import workspace as ws

    gf = load_gainfile(REPO / "examples" / "gains.toml")
    h, plant = gf.hydraulic, gf.plant
    dec = LegSpaceDecoupling(plant, omega_nom_rad_s=h.omega_h_rad_s, k_sh=h.k_sh) if decoupled else None
    a = CoupledModel(plant, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=dec)
    b = CoupledModel(plant, (0.6 * h.k_df, 0.8 * h.k_vf, 0.5 * h.k_af), compensated=h.compensated, decoupling=dec)
    assert a.open_loop_key() == b.open_loop_key()
    poses = plant.workspace.offsets()[[0, 5, 100, 216]] + a.stewart.home
    ws.pose_stack(a, poses)
    got = ws.pose_stack(b, poses)
    fresh = [b.pose_matrices(q) for q in poses]
    for k, name in enumerate(("a_p", "b_p", "law", "m", "j")):
        assert np.array_equal(getattr(got, name), np.array([f[k] for f in fresh])), name
    heavier = plant.replace(body=dataclasses.replace(plant.body, mass_kg=1.1 * plant.body.mass_kg))
    c = CoupledModel(heavier, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=dec)
    assert c.open_loop_key() != a.open_loop_key()
    assert not np.array_equal(ws.pose_stack(c, poses).a_p, got.a_p)


def test_a_model_given_its_own_dynamics_shares_no_open_loop():
    """A model (or a decoupling law) built on dynamics of its own is not a function of its plant
    alone: nothing is kept for it."""
    from umbilical_design.laws.platform.rigid_body import PlatformDynamics

    gf = load_gainfile(REPO / "examples" / "gains.toml")
    h, plant = gf.hydraulic, gf.plant
    dyn = PlatformDynamics.from_plant(plant)
    assert CoupledModel(plant, (h.k_df, h.k_vf, h.k_af), dynamics=dyn).open_loop_key() is None
    dec = LegSpaceDecoupling(plant, omega_nom_rad_s=h.omega_h_rad_s, k_sh=h.k_sh, dynamics=dyn)
    assert CoupledModel(plant, (h.k_df, h.k_vf, h.k_af), decoupling=dec).open_loop_key() is None
