"""The coupled proof batched over the grid (dynamics.workspace, dynamics.sampled) against an
independent per-pose construction: SciPy's matrix exponential for the zero-order hold, the
closed loop assembled pose by pose from the same open loop, one eigenproblem at a time."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from umbilical_design.design.coupled.coupled import least_damping
from umbilical_design.design.coupled.sampled import runtime_sampling, sampled_matrices
from umbilical_design.numerics.zoh import expm_taylor as expm
from umbilical_design.design.coupled.workspace import prove_workspace
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.verify.coupled import coupled_model

from tests.conftest import REPO

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps


@pytest.fixture(scope="module")
def shipped():
    return load_gainfile(REPO / "examples" / "gains.toml")


def _reference_sampled(cm, a, bp, j, d, observer, dt):
    """[x; x^] transition matrix at one pose, written out from the equations of dynamics.sampled
    with SciPy's expm (the observers driven by v = -K x^, the valves by u = -K_u x^)."""
    n = a.shape[0]
    aug = np.zeros((n + 6, n + 6))
    aug[:n, :n], aug[:n, n:] = a * dt, bp * dt
    e = sla.expm(aug)
    phi_p, gam_p = e[:n, :n], e[:n, n:]
    phi_o, gam_o, gain = observer
    k = np.zeros((6, 18))
    for i in range(6):
        k[i, 3 * i:3 * i + 3] = (cm.k_df[i], cm.k_vf[i], cm.k_af[i])
    k_u = k.copy()
    if d is not None:
        sel = np.zeros((6, 18))
        sel[np.arange(6), 3 * np.arange(6) + 1] = 1.0 / cm.decoupling.k_sh
        k_u = d @ k - (np.eye(6) - d) @ sel
    out = np.zeros((n + 18, n + 18))
    out[:n, :n], out[:n, n:] = phi_p, -gam_p @ k_u
    for i in range(6):                                  # leg i's observer, block by block
        r = slice(n + 3 * i, n + 3 * i + 3)
        c_row = np.zeros(n)
        c_row[:6] = j[i]
        meas_x = c_row @ phi_p                          # l_i at k+1 from the plant
        meas_u = -(c_row @ gam_p) @ k_u                 # and from the valves' command
        pred = np.zeros((3, 18))
        pred[:, 3 * i:3 * i + 3] = phi_o
        pred -= np.outer(gam_o, k[i])
        out[r, :n] = np.outer(gain, meas_x)
        out[r, n:] = pred - np.outer(gain, pred[0]) + np.outer(gain, meas_u)
    return out


def test_batched_sampled_loops_equal_the_per_pose_construction(shipped):
    cm = coupled_model(shipped)
    h = shipped.hydraulic
    obs, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, shipped.plant, h.observer_pole)
    offs = shipped.plant.workspace.offsets()[[0, 1, 57, 130, 216]]
    parts = [cm.pose_matrices(cm.stewart.home + o) for o in offs]
    a, bp, j = (np.array([p[i] for p in parts]) for i in (0, 1, 4))
    d = np.array([p[6] for p in parts])
    batch = sampled_matrices(cm, a, bp, j, d, obs, dt)
    for k, p in enumerate(parts):
        ref = _reference_sampled(cm, p[0], p[1], p[4], p[6], obs, dt)
        # to 1e-8 of the largest entry (the p_L rows in Pa: 9e8), as test_coupled holds the
        # numpy expm to SciPy's; a wrong block would be off by its own size
        assert np.max(np.abs(batch[k] - ref)) <= 1e-8 * np.max(np.abs(ref))
    # the stack's one scaling for the exponential loses nothing against SciPy's per matrix
    aug = np.zeros((len(parts), 36, 36))
    aug[:, :30, :30], aug[:, :30, 30:] = a * dt, bp * dt
    for k in range(len(parts)):
        ref = sla.expm(aug[k])
        assert np.max(np.abs(expm(aug)[k] - ref)) <= 1e-8 * np.max(np.abs(ref))


def test_the_proof_over_the_grid_is_the_per_pose_one(shipped):
    """prove_workspace's least damping (continuous and sampled) at each of a few grid poses
    equals the eigenvalues of the per-pose matrices, and D's peak entry is max |D_ij|."""
    cm = coupled_model(shipped)
    h = shipped.hydraulic
    res = prove_workspace(shipped.plant, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated,
                          decoupling=h.decoupling, omega_h_rad_s=h.omega_h_rad_s, zeta_h=h.zeta_h, k_sh=h.k_sh,
                          observer_pole=h.observer_pole)
    obs, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, shipped.plant, h.observer_pole)
    for i in (0, 3, 100, 216):
        rec = res.records[i]
        a, bp, law, _, j, _, d = cm.pose_matrices(rec.pose)
        assert rec.least_damping == pytest.approx(least_damping(np.linalg.eigvals(a + bp @ law)), abs=1e-9)
        z = np.linalg.eigvals(_reference_sampled(cm, a, bp, j, d, obs, dt))
        assert rec.sampled_least_damping == pytest.approx(least_damping(np.log(z.astype(complex)) / dt), abs=1e-7)
    peak = max(np.max(np.abs(cm.decoupling.matrix(r.pose))) for r in res.records)
    assert res.decoupling_peak_entry == pytest.approx(peak, rel=1e-12)
