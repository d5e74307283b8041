"""The coupled loop as the runtime runs it: sampled at the servo rate, the valve command held
(exact ZOH of the coupled plant), and each leg's l, l', l'' from the runtime's leg-state
observer (``hydraulic.observer``: a current estimator on the per-leg servo model of the gain
file, LVDT only) -- not the true states the continuous analysis (``coupled``) feeds back.

With x the plant state (``CoupledModel.plant_matrices``), x^ the six observers' states (leg by
leg: l, l', l''), u_k = -K x^_k per leg:

    x_{k+1}  = Phi_p x_k - Gamma_p K x^_k
    x^_{k+1} = (I - L C) (Phi_o - gamma_o K) x^_k + L J (Phi_p x_k - Gamma_p K x^_k)

The per-leg observer model is right only when each leg carries the design mass; on the
platform the legs carry M_l(q), so without decoupling the observer's l'' -- and with it the
acceleration feedback -- is wrong by the difference. With the leg law decoupled through M_l(q)
(``decoupling``: the valves get u = -K_u x^ = l'^/k_sh + D (v - l'^/k_sh)) the observers are
driven by v = -K x^, the command of the nominal per-leg plant they are built on, and the plant
by u. Poles are reported as s = ln(z) / dt.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ...numerics.zoh import zoh, zoh_stack
from .coupled import CoupledModel, least_damping
from ...laws.hydraulic.observer import observer_gain, stationary_covariance
from ...laws.hydraulic.servo import servo_state_matrices

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class SampledCoupledLoop:
    z_poles: npt.NDArray[np.complex128]
    s_poles: npt.NDArray[np.complex128]     # ln(z) / dt [rad/s]
    radius: float
    least_damping: float
    decay_rate_rad_s: float = float("inf")     # -ln(radius) / dt: the slowest pole's decay rate [rad/s]


def observer_matrices(omega_h_rad_s: float, zeta_h: float, k_sh: float, dt_s: float, pole: float):
    """(Phi_o, gamma_o, L) of the runtime's per-leg observer (``hydraulic.observer``)."""
    a, b = servo_state_matrices(omega_h_rad_s, zeta_h, k_sh)
    phi, gam = zoh(a, b, dt_s)
    return phi, gam[:, 0], observer_gain(phi, pole)


def sampled_matrix(cm: CoupledModel, pose: Array, observer, dt_s: float) -> Array:
    """The closed-loop transition matrix on [x; x^] at ``pose``."""
    a, bp, _, _, j, _, d = cm.pose_matrices(pose)
    return sampled_matrices(cm, a[None], bp[None], j[None], None if d is None else d[None], observer, dt_s)[0]


def sampled_matrices(cm: CoupledModel, a: Array, bp: Array, j: Array, d: Array | None, observer,
                     dt_s: float, *, delay_ticks: int = 0) -> Array:
    """:func:`sampled_matrix` for a stack of poses from their open loops (A_p, B_p, J and D(q) of
    :meth:`CoupledModel.pose_matrices`, stacked: N x n x n, N x n x 6, N x 6 x 6, N x 6 x 6 or
    None): N x (n + 18) x (n + 18). ``delay_ticks`` = 1: the command computed at tick k is
    written at the end of its period (read, compute, write within the period: the worst case)
    and acts over the next one; the observers propagate with the command in effect. The state
    then carries the held valve commands u and observer inputs v: N x (n + 30) x (n + 30)."""
    if delay_ticks not in (0, 1):
        raise ValueError(f"delay_ticks = {delay_ticks!r}: 0 or 1")
    if delay_ticks:
        return _delayed_matrices(cm, a, bp, j, d, observer, dt_s)
    phi_p, gam_p, kmat, kmat_u, big_phi, big_gam, corr, l_meas = _loop_parts(cm, a, bp, j, d, observer, dt_s)
    n_poses, n = a.shape[0], a.shape[-1]
    out = np.empty((n_poses, n + 18, n + 18))
    out[:, :n, :n] = phi_p
    out[:, :n, n:] = -gam_p @ kmat_u
    out[:, n:, :n] = l_meas @ phi_p
    out[:, n:, n:] = corr @ (big_phi - big_gam @ kmat) - l_meas @ gam_p @ kmat_u
    return out


def _loop_parts(cm: CoupledModel, a: Array, bp: Array, j: Array, d: Array | None, observer, dt_s: float) -> tuple:
    """What both loops of :func:`sampled_matrices` are built from: the plants' ZOH (Phi_p,
    Gamma_p), the gains on the observers' states (K, and K_u of the valves: with decoupling
    u = l'^/k_sh + D (v - l'^/k_sh); the observers are driven by v = -K x^, their per-leg model
    being the nominal plant from v), the six observers' Phi, gamma, I - L C and L J."""
    phi_p, gam_p = zoh_stack(a, bp, dt_s)
    phi_o, gam_o, gain = observer
    n_poses, n = a.shape[0], a.shape[-1]
    kmat = _gain_matrix(cm)
    big_phi = np.kron(np.eye(6), phi_o)
    big_gam = np.kron(np.eye(6), gam_o[:, None])
    big_l = np.kron(np.eye(6), gain[:, None])
    big_c = np.kron(np.eye(6), np.array([[1.0, 0.0, 0.0]]))
    meas = np.zeros((n_poses, 6, n))
    meas[:, :, 0:6] = j
    kmat_u = np.broadcast_to(kmat, (n_poses, 6, 18)) if d is None else _decoupled_feedback_at(cm, d, kmat)
    corr = np.eye(18) - big_l @ big_c
    return phi_p, gam_p, kmat, kmat_u, big_phi, big_gam, corr, big_l @ meas        # L J: N x 18 x n


def _delayed_matrices(cm: CoupledModel, a: Array, bp: Array, j: Array, d: Array | None, observer,
                      dt_s: float) -> Array:
    """The one-tick-delay loop on [x; x^; u_held; v_held] (``sampled_matrices``)."""
    phi_p, gam_p, kmat, kmat_u, big_phi, big_gam, corr, l_meas = _loop_parts(cm, a, bp, j, d, observer, dt_s)
    n_poses, n = a.shape[0], a.shape[-1]
    o, u, v = n, n + 18, n + 24
    out = np.zeros((n_poses, n + 30, n + 30))
    out[:, :n, :n] = phi_p                                   # x+ = Phi x + Gamma u_held
    out[:, :n, u:v] = gam_p
    out[:, o:u, :n] = l_meas @ phi_p                         # x^+ = corr (Phi_o x^ + gam_o v_held) + L J x+
    out[:, o:u, u:v] = l_meas @ gam_p
    out[:, o:u, o:u] = corr @ big_phi
    out[:, o:u, v:] = corr @ big_gam
    out[:, u:v, o:u] = -kmat_u                               # u_held+ = -K_u x^ (written at the period's end)
    out[:, v:, o:u] = -kmat                                  # v_held+ = -K x^
    return out


def _gain_matrix(cm: CoupledModel) -> Array:
    """K (6 x 18): leg i's three-state gains on its observer's l, l', l''."""
    kmat = np.zeros((6, 18))
    for i in range(6):
        kmat[i, 3 * i:3 * i + 3] = (cm.k_df[i], cm.k_vf[i], cm.k_af[i])
    return kmat


def _decoupled_feedback(cm: CoupledModel, pose: Array, kmat: Array) -> Array:
    """K_u with u = -K_u x^ = l'^/k_sh + D (-K x^ - l'^/k_sh) on the observers' states."""
    return _decoupled_feedback_at(cm, cm.decoupling.matrix(pose), kmat)


def _decoupled_feedback_at(cm: CoupledModel, d: Array, kmat: Array) -> Array:
    """K_u for D = ``d`` (6 x 6, or a stack N x 6 x 6)."""
    sel_v = np.zeros((6, 18))
    sel_v[np.arange(6), 3 * np.arange(6) + 1] = 1.0
    return d @ kmat - (np.eye(6) - d) @ sel_v * cm.decoupling.inv_k_sh


def command_noise_gain(cm: CoupledModel, pose: Array, observer, dt_s: float) -> float:
    """RMS valve command per RMS LVDT noise [V/m] of the coupled sampled loop at ``pose`` (white,
    independent noise on each leg's LVDT; the largest over the six valves), from the stationary
    covariance as ``hydraulic.observer`` computes it per leg -- with decoupling the valves get
    u = -K_u x^, which D amplifies. inf if the loop is unstable."""
    big = sampled_matrix(cm, pose, observer, dt_s)
    if np.max(np.abs(np.linalg.eigvals(big))) >= 1.0:
        return float("inf")
    n = big.shape[0] - 18
    gain = observer[2]
    b = np.zeros((big.shape[0], 6))
    b[n:] = np.kron(np.eye(6), gain[:, None])
    cov = stationary_covariance(big, b @ b.T)
    k_u = _feedback(cm, pose)
    var = np.einsum("ij,jk,ik->i", k_u, cov[n:, n:], k_u)
    return float(np.sqrt(np.max(var)))


def _feedback(cm: CoupledModel, pose: Array) -> Array:
    kmat = _gain_matrix(cm)
    return kmat if cm.decoupling is None else _decoupled_feedback(cm, pose, kmat)


def sampled_loop_at(cm: CoupledModel, pose: Array, observer, dt_s: float) -> SampledCoupledLoop:
    z = np.linalg.eigvals(sampled_matrix(cm, pose, observer, dt_s))
    return _result(z, dt_s)


def _result(z, dt_s) -> SampledCoupledLoop:
    from .decay import sampled_decay_rate

    s = np.log(z.astype(complex)) / dt_s
    return SampledCoupledLoop(z_poles=z, s_poles=s, radius=float(np.max(np.abs(z))), least_damping=least_damping(s),
                              decay_rate_rad_s=sampled_decay_rate(z, dt_s))


def runtime_sampling(omega_h_rad_s: float, zeta_h: float, k_sh: float, plant, observer_pole: float) -> tuple:
    """(observer matrices, period) of the runtime for a servo model and observer pole (a gain
    file's ``[hydraulic] observer_pole``; a design's candidate), at the plant's [rates] (the
    gain file's copy equals them: check-gains holds it to it)."""
    dt = 1.0 / plant.rates.servo_hz
    return observer_matrices(omega_h_rad_s, zeta_h, k_sh, dt, float(observer_pole)), dt
