"""The coupled sampled loop with one tick of compute delay against an independent construction:
python-control's ZOH of the platform's open loop at one pose, interconnected with the six leg
observers written as a discrete system (prediction state, current correction), the static
gains of the leg law and a z^-1 on every valve command and observer input. Its poles are the
delayed loop's (``sampled_matrices(delay_ticks=1)``): nearest-neighbour distance <= 1e-6 (the
loop has repeated poles near z = 0, whose computed values spread by ~eps^(1/m)), spectral
radius and least damping to 1e-6 relative: the two ZOHs differ by 5e-9 (relative, in Phi) --
the project's scaled Taylor exponential of the pose stack and scipy's expm in ``control.c2d``,
of an A dt whose norm is 5e7 (the pressure rows, in Pa) -- which the least-damped pole's
conditioning amplifies to 2e-7.
The held D(q) between refreshes is bounded at the reference's speed limits."""

from __future__ import annotations

import numpy as np
import pytest

control = pytest.importorskip("control")

from umbilical_design.design.coupled.coupled import least_damping, section_model  # noqa: E402
from umbilical_design.design.coupled.sampled import (_decoupled_feedback_at, _gain_matrix,  # noqa: E402
                                                     runtime_sampling, sampled_matrices)
from umbilical_design.gainfile.file import load_gainfile  # noqa: E402

from tests.conftest import REPO  # noqa: E402


@pytest.fixture(scope="module")
def shipped():
    return load_gainfile(REPO / "examples" / "gains.toml")


def _independent_delayed_poles(cm, pose, observer, dt):
    """The closed loop's z-poles built with python-control (module docstring)."""
    a, bp, _, _, j, _, d = cm.pose_matrices(pose)
    n = a.shape[0]
    c_meas = np.zeros((6, n))
    c_meas[:, 0:6] = j
    plant = control.c2d(control.ss(a, bp, c_meas, np.zeros((6, 6))), dt, method="zoh")
    phi_o, gam_o, gain = observer
    big_phi, big_gam = np.kron(np.eye(6), phi_o), np.kron(np.eye(6), gam_o[:, None])
    big_l, big_c = np.kron(np.eye(6), gain[:, None]), np.kron(np.eye(6), np.array([[1.0, 0.0, 0.0]]))
    corr = np.eye(18) - big_l @ big_c
    # observer state: the prediction p_k; estimate x^_k = (I - L C) p_k + L y_k;
    # p_{k+1} = Phi_o x^_k + Gamma_o v_held  (inputs: y, v_held; output: x^)
    obs = control.ss(big_phi @ corr, np.hstack([big_phi @ big_l, big_gam]), corr,
                     np.hstack([big_l, np.zeros((18, 6))]), dt)
    k = _gain_matrix(cm)
    k_u = k if d is None else _decoupled_feedback_at(cm, d, k)
    delay = control.ss(np.zeros((12, 12)), np.eye(12), np.eye(12), np.zeros((12, 12)), dt)   # z^-1 on u and v
    # the loop: x^ -> [u; v] = -[K_u; K] x^ -> z^-1 -> plant (u) and observer (v); plant y -> observer
    sys = control.append(plant, obs, delay)          # inputs [u_a(6), y(6), v_a(6), cmd(12)]; outputs [y(6), x^(18), held(12)]
    q = np.zeros((30, 36))
    q[0:6, 24:30] = np.eye(6)                        # plant input u_a <- held u
    q[6:12, 0:6] = np.eye(6)                         # observer's y <- plant output
    q[12:18, 30:36] = np.eye(6)                      # observer's v_held <- held v
    q[18:24, 6:24] = -k_u                            # delay input u <- -K_u x^
    q[24:30, 6:24] = -k                              # delay input v <- -K x^
    a_cl = sys.A + sys.B @ q @ np.linalg.solve(np.eye(36) - sys.D @ q, sys.C)
    return np.linalg.eigvals(a_cl)


@pytest.mark.parametrize("which", [0, 216])
def test_the_delayed_loop_is_the_interconnection_with_a_z_inverse(shipped, which):
    h, plant = shipped.hydraulic, shipped.plant
    cm = section_model(plant, h)
    observer, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, plant, h.observer_pole)
    pose = cm.stewart.home + plant.workspace.offsets()[which]
    a, bp, _, _, j, _, d = cm.pose_matrices(pose)
    big = sampled_matrices(cm, a[None], bp[None], j[None], None if d is None else d[None], observer, dt,
                           delay_ticks=1)[0]
    ours = np.linalg.eigvals(big)
    theirs = _independent_delayed_poles(cm, pose, observer, dt)
    assert len(ours) == len(theirs) == a.shape[0] + 30
    assert max(np.min(np.abs(theirs - z)) for z in ours) <= 1e-6
    assert max(np.min(np.abs(ours - z)) for z in theirs) <= 1e-6
    assert np.max(np.abs(ours)) == pytest.approx(np.max(np.abs(theirs)), rel=1e-6)
    s_ours, s_theirs = (np.log(z.astype(complex)) / dt for z in (ours, theirs))
    assert least_damping(s_ours) == pytest.approx(least_damping(s_theirs), rel=1e-6)


def test_the_delay_costs_the_shipped_design_damping_it_does_not_have(shipped):
    """Measured: 0.163 without the delay (the proof as shipped), 0.0744 with it, against 0.15."""
    from umbilical_design.design.coupled.workspace import analyse_workspace

    h, plant = shipped.hydraulic, shipped.plant
    cm = section_model(plant, h)
    observer, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, plant, h.observer_pole)
    z = {d: analyse_workspace(plant, (h.k_df, h.k_vf, h.k_af), model=cm, sampled=(observer, dt, d)).records
         for d in (0, 1)}
    undelayed = min(r.sampled_least_damping for r in z[0])
    delayed = min(r.sampled_least_damping for r in z[1])
    assert undelayed == pytest.approx(0.163, abs=0.002) and delayed == pytest.approx(0.0744, abs=0.002)
    assert delayed < plant.workspace.min_coupled_damping < undelayed


def test_the_held_decoupling_is_bounded_at_the_reference_speed_limits(shipped):
    """The staleness is the refresh threshold plus N ticks at the speed limits (1 mm + 0.2 m/s x
    20 ms = 5 mm; 2 mrad + 0.2 rad/s x 20 ms = 6 mrad); holding D that far from the pose costs the
    shipped design a few 1e-3 of damping, undelayed and delayed (measured 0.0064 and 0.0035)."""
    from umbilical_design.design.coupled.held_decoupling import held_decoupling_loss, held_offsets

    plant, h = shipped.plant, shipped.hydraulic
    lin, ang = held_offsets(plant)
    assert lin == pytest.approx(1e-3 + 0.2 * 10 / 500) and ang == pytest.approx(2e-3 + 0.2 * 10 / 500)
    now = held_decoupling_loss(plant, h, delay_ticks=0)
    late = held_decoupling_loss(plant, h, delay_ticks=1)
    assert now.proof_least_damping == pytest.approx(0.163, abs=0.002)
    assert 0.0 < now.loss < 0.01 and 0.0 < late.loss < 0.01
    assert now.held_least_damping >= plant.workspace.min_coupled_damping      # coupled.held_decoupling holds


def test_no_decoupling_holds_nothing(shipped):
    import dataclasses

    from umbilical_design.design.coupled.held_decoupling import held_decoupling_loss

    h = dataclasses.replace(shipped.hydraulic, decoupling="none")
    r = held_decoupling_loss(shipped.plant, h, delay_ticks=0)
    assert r.loss == 0.0
