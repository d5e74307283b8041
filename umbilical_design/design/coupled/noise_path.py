"""The LVDT noise path of the runtime's sampled coupled loop: noise -> leg observers -> valve
commands -> platform acceleration -> the force plate's residual (paper Fig. 17's inner loop and
Fig. 19c's plate).

The model is the coupled proof's (``dynamics.sampled``: eq. 14's platform on six single-rod legs
with the valve's dynamics, the 500 Hz loop with exact ZOH, the leg observers and the leg law
D(q)), linearised at rest at a pose. White LVDT noise n_k (independent per leg, RMS sigma_l)
enters each observer's correction through L, so on the loop state z = [x; x^]

    z_{k+1} = A z_k + B n_{k+1},   B = [0; blockdiag(L)]

and the stationary covariance is P = A P A^T + sigma_l^2 B B^T (discrete Lyapunov; solved by
Smith's doubling, numpy only: check-gains loads no SciPy; the tests cross-check it with
scipy.linalg.solve_discrete_lyapunov). From P:

- the valve commands u = -K_u x^ (RMS per valve);
- the platform acceleration q'' = A_p[6:12] x (the plant's acceleration rows at the sample
  instants; the commanded valve enters through the spool states, not directly);
- the plate residual: holding still (or moving as designed) the runtime's compensation
  (``runtime.plate``) takes out the inertia the noise-free reference implies, so what the noise
  adds is the front part's inertial force m_f a_f with a_f = c'' + alpha x rho_f (linearised at
  rest: no centripetal term), rho_f = R front_cog_m, alpha = E(q) phi''. It passes the plate's
  anti-aliasing low-pass (``[sensors] force_filter_hz``; its Tustin sections at the servo rate,
  as the simulated plate runs them: the filter's states join the loop's), the plate samples
  that stationary process at its own rate (a sample of it has the same variance) and adds its
  own noise sigma_f per component. The contact gate sees those samples through its own
  low-pass (``[runtime] contact_filter_s``): its variance is the weighted sum of the samples'
  autocovariance c A^(p m) P c^T (:func:`filtered_variance`).

The verdict: k sigma of the x residual (what the contact gate ``[adaptive] contact_gate_n``
compares, once armed within ``[runtime] contact_window_m``) must stay under the gate, and k
times the RMS magnitude of the force residual (sqrt of the trace) under ``[limits]
contact_force_limit_n`` (what the runtime's force screen compares in every phase). Both grow
linearly with sigma_l (plus the plate's own noise in quadrature), so the largest LVDT noise the
design tolerates is closed-form.

With the front accelerometer the force is measured (``dynamics.plate_residual``): the noise
leaves its scale error's share, and white noise per sample. The residual while the platform
moves is ``dynamics.plate_loop``'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from .coupled import CoupledModel
from .sampled import _decoupled_feedback_at, _gain_matrix, sampled_matrices
from ...laws.platform.stewart import rotation
from ...laws.platform.rigid_body import euler_rate_matrix, skew
from ...laws.hydraulic.observer import stationary_covariance
from .plate_residual import residual_wrench_map
from ...laws.impedance.plate_inertia import ModelRates, anti_alias_poles

Array = npt.NDArray[np.float64]

NOISE_SIGMA_MARGIN = 5.0
"""k of the k-sigma verdicts [1]: a Gaussian residual passes k sigma on 5.7e-7 of its samples;
over a 70 s docking sampled at 100 Hz (7 000 samples) that is an expected 0.004 crossings."""


@dataclass(frozen=True)
class NoisePath:
    """What white LVDT noise of unit RMS does at one pose (per metre of LVDT noise), SI.

    Attributes
    ----------
    pose
        The pose [m, rad].
    command_v_per_m
        RMS valve command per valve [V/m] (6).
    acceleration_per_m
        RMS platform acceleration per pose axis [(m/s^2)/m, (rad/s^2)/m] (6).
    residual_n_per_m
        RMS plate force residual per component x, y, z [N/m] (3): what the compensation leaves.
    residual_norm_n_per_m
        RMS magnitude of the force residual, sqrt(trace) of its covariance [N/m].
    gate_residual_n_per_m
        RMS of the x residual as the contact gate sees it [N/m]: the plate's samples (every
        ``force_period`` servo ticks) through the gate's first-order low-pass (``contact_filter``).
    gate_plate_factor
        The plate's own white noise through that filter, RMS per unit RMS [1].
    moment_n_m_per_m
        RMS moment residual per component about the plate's origin [N m/m] (3).
    """

    pose: Array
    command_v_per_m: Array
    acceleration_per_m: Array
    residual_n_per_m: Array
    residual_norm_n_per_m: float
    gate_residual_n_per_m: float = math.nan
    gate_plate_factor: float = 1.0
    moment_n_m_per_m: Array = field(default_factory=lambda: np.zeros(3))

    def at(self, lvdt_noise_m: float, plate_noise_n: float = 0.0) -> tuple[float, float, float]:
        """(RMS x residual, RMS residual magnitude, RMS x residual the gate sees) [N] at an LVDT
        noise [m] and the plate's own noise per component [N]."""
        x = math.hypot(self.residual_n_per_m[0] * lvdt_noise_m, plate_noise_n)
        norm = math.sqrt((self.residual_norm_n_per_m * lvdt_noise_m) ** 2 + 3.0 * plate_noise_n**2)
        gate = math.hypot(self.gate_residual_n_per_m * lvdt_noise_m, self.gate_plate_factor * plate_noise_n)
        return x, norm, gate


def front_force_map(cm: CoupledModel, pose: Array) -> Array:
    """F (3 x 6): the front part's inertial force m_f a_f = F q'' at rest at ``pose`` [N per
    m/s^2, rad/s^2] (a_f = c'' + alpha x rho_f, alpha = E(q) phi'')."""
    body = cm.plant.body
    q = np.asarray(pose, dtype=float)
    rho = rotation(q[3], q[4], q[5]) @ np.asarray(body.front_cog_m, dtype=float)
    out = np.zeros((3, 6))
    out[:, :3] = np.eye(3)
    out[:, 3:] = -skew(rho) @ euler_rate_matrix(*q[3:])
    return body.front_mass_kg * out


def filtered_variance(autocovariance: Array, alpha: float) -> float:
    """Stationary variance of y_j = y_{j-1} + alpha (r_j - y_{j-1}) for a stationary r with
    autocovariance c_m (m = 0, 1, ... samples; c_m negligible beyond the array):
    alpha^2 / (1 - b^2) (c_0 + 2 sum_{m>=1} c_m b^m), b = 1 - alpha."""
    b = 1.0 - alpha
    c = np.asarray(autocovariance, dtype=float)
    weights = b ** np.arange(len(c))
    weights[1:] *= 2.0
    return float(alpha * alpha / (1.0 - b * b) * np.dot(weights, c)) if b > 0.0 else float(c[0])


def sections_state_space(sections) -> tuple[Array, Array, Array, float]:
    """(F, G, H, D) of the cascade of :class:`~umbilical_design.laws.impedance.plate_inertia.ModelRates`
    sections (its Tustin biquads, direct form: states u_{k-1}, u_{k-2}, y_{k-1}, y_{k-2} each):
    w_{k+1} = F w_k + G u_k, y_k = H w_k + D u_k -- the same numbers the filter runs on."""
    f, g, h, d = np.zeros((0, 0)), np.zeros(0), np.zeros(0), 1.0
    for b0, b1, b2, a0, a1, a2 in sections:
        if a2 == 0.0 and b2 == 0.0 and b1 == 0.0:          # first order: y (K+a) = y1 (K-a) + a (u+u1)
            b1 = b0
        e = np.array([b1, b2, -a1, -a2]) / a0              # y = e . w + (b0/a0) u
        ds = b0 / a0
        fs = np.zeros((4, 4))
        fs[1, 0], fs[2], fs[3, 2] = 1.0, e, 1.0
        gs = np.array([1.0, 0.0, ds, 0.0])
        # series: this section's input is the cascade's output so far (y = h w + d u)
        n = len(g)
        f_new = np.zeros((n + 4, n + 4))
        f_new[:n, :n] = f
        f_new[n:, :n] = np.outer(gs, h)
        f_new[n:, n:] = fs
        g, h, d = np.r_[g, gs * d], np.r_[ds * h, e], ds * d
        f = f_new
    return f, g, h, d


def noise_path_at(cm: CoupledModel, pose: Array, observer, dt_s: float, *, force_period: int = 1,
                  contact_filter: float = 1.0, anti_alias_sections=(), measured_force: bool = False,
                  components=(0, 1, 2), scale_error: float = 0.0) -> NoisePath:
    """The noise path at ``pose`` (``observer``: ``dynamics.sampled.runtime_sampling``'s
    matrices; ``dt_s`` the servo period; ``force_period`` servo ticks between plate samples;
    ``contact_filter``: the gate filter's alpha, ``impedance.plate_inertia.low_pass_gain``;
    ``anti_alias_sections``: the plate's anti-aliasing low-pass as ``ModelRates`` sections at the
    servo rate, on each wrench component; ``measured_force``, ``scale_error``: the front
    accelerometer, ``dynamics.plate_residual``). Every entry is inf when the loop is unstable."""
    return noise_paths(cm, np.atleast_2d(pose), observer, dt_s, force_period=force_period,
                       contact_filter=contact_filter, anti_alias_sections=anti_alias_sections,
                       measured_force=measured_force, components=components, scale_error=scale_error)[0]


def noise_paths(cm: CoupledModel, poses: Array, observer, dt_s: float, *, force_period: int = 1,
                contact_filter: float = 1.0, anti_alias_sections=(), measured_force: bool = False,
                components=(0, 1, 2), scale_error: float = 0.0, stack=None) -> list[NoisePath]:
    """:func:`noise_path_at` at every pose of ``poses`` (N x 6), the loops solved as one stack;
    ``components``: the wrench components computed (0-5: Fx ... Mz; default the force; the
    others are zero; the gate's needs Fx). ``stack``: the coupled proof's
    ``dynamics.workspace.PoseStack`` of ``cm`` at these poses, with its sampled loops (the
    proof's ``WorkspaceResult.stack``): its open and sampled loops are used, not rebuilt."""
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    use_stack = stack is not None and stack.sampled is not None and np.array_equal(stack.poses, poses)
    if use_stack:
        a_p, dec, big, z = stack.a_p, stack.d, stack.sampled, stack.sampled_z
    else:
        mats = [cm.pose_matrices(q) for q in poses]                 # once a pose: the loop and its outputs
        a_p = np.stack([m[0] for m in mats])
        dec = None if mats[0][6] is None else np.stack([m[6] for m in mats])
        big = sampled_matrices(cm, a_p, np.stack([m[1] for m in mats]), np.stack([m[4] for m in mats]), dec,
                               observer, dt_s)
        z = np.linalg.eigvals(big)
    nz = big.shape[-1]
    n = nz - 18
    inf = np.full(6, math.inf)
    out: list[NoisePath | None] = [None] * len(poses)
    stable = np.max(np.abs(z), axis=-1) < 1.0
    for k in np.flatnonzero(~stable):
        out[k] = NoisePath(poses[k], inf, inf, inf[:3], math.inf, math.inf, moment_n_m_per_m=inf[:3])
    keep = np.flatnonzero(stable)
    if len(keep):
        c_acc = a_p[keep, 6:12, :]
        # the wrench components computed (the others zero): one identically zero costs no filter states
        comps = [c for c in components if not (measured_force and scale_error == 0.0 and c < 3)]
        c_force = np.zeros((len(keep), len(comps), nz))
        body = cm.plant.body
        c_force[:, :, :n] = np.stack([residual_wrench_map(body, poses[k], measured_force=measured_force,
                                                          scale_error=scale_error)[comps]
                                      for k in keep]) @ c_acc
        # the plate's anti-aliasing filter on each wrench component: [z; w_Fx; ...; w_Mz]
        ff, gf, hf, df = sections_state_space(anti_alias_sections)
        nf = len(gf)
        nc = len(comps)
        a = np.zeros((len(keep), nz + nc * nf, nz + nc * nf))
        a[:, :nz, :nz] = big[keep]
        c_out = np.zeros((len(keep), nc, nz + nc * nf))
        for i in range(nc):
            sl = slice(nz + i * nf, nz + (i + 1) * nf)
            a[:, sl, :nz] = gf[None, :, None] * c_force[:, i, None, :]
            a[:, sl, sl] = ff
            c_out[:, i, :nz] = df * c_force[:, i]
            c_out[:, i, sl] = hf
        b = np.zeros((nz + nc * nf, 6))
        b[n:nz] = np.kron(np.eye(6), observer[2][:, None])
        # the covariance depends on the loops, the observer's gain, the filter and the wrench map
        # only (not on the gate's filter nor the plate's period): kept on the proof's stack
        key = ("covariance", keep.tobytes(), observer[2].tobytes(), ff.tobytes(), gf.tobytes(), tuple(comps),
               bool(measured_force), float(scale_error))
        cov = None if not use_stack else stack.cache.get(key)
        if cov is None:
            cov = stationary_covariance(a, np.broadcast_to(b @ b.T, a.shape).copy())
            if use_stack:
                stack.cache[key] = cov
        kmat = _gain_matrix(cm)
        k_u = np.broadcast_to(kmat, (len(keep), 6, 18)) if dec is None else _decoupled_feedback_at(cm, dec[keep], kmat)
        u_var = np.einsum("pij,pjk,pik->pi", k_u, cov[:, n:nz, n:nz], k_u)
        acc_var = np.einsum("pij,pjk,pik->pi", c_acc, cov[:, :n, :n], c_acc)
        res_cov = c_out @ cov @ np.swapaxes(c_out, -1, -2)
        # the gate's view: Fx at the plate's samples, autocovariance c A^(p m) P c^T, then its low-pass
        c_x = c_out[:, 0, :] if comps and comps[0] == 0 else np.zeros((len(keep), a.shape[-1]))
        decay = 1.0 - contact_filter
        lags = 1 if decay <= 0.0 else int(min(20000, max(1, math.ceil(math.log(1e-12) / math.log(decay)))))
        step = np.linalg.matrix_power(a, force_period)
        auto, v = np.empty((len(keep), lags)), np.einsum("pij,pj->pi", cov, c_x)
        for m in range(lags):
            auto[:, m] = np.einsum("pi,pi->p", c_x, v)
            v = np.einsum("pij,pj->pi", step, v)
        plate = math.sqrt(contact_filter / (2.0 - contact_filter))     # white noise through the low-pass
        for r, k in enumerate(keep):
            res = np.zeros(6)
            res[comps] = np.maximum(np.diagonal(res_cov[r]), 0.0)
            out[k] = NoisePath(pose=poses[k], command_v_per_m=np.sqrt(np.maximum(u_var[r], 0.0)),
                               acceleration_per_m=np.sqrt(np.maximum(acc_var[r], 0.0)),
                               residual_n_per_m=np.sqrt(res[:3]),
                               residual_norm_n_per_m=float(np.sqrt(np.sum(res[:3]))),
                               gate_residual_n_per_m=math.sqrt(max(filtered_variance(auto[r], contact_filter), 0.0)),
                               gate_plate_factor=plate, moment_n_m_per_m=np.sqrt(res[3:]))
    return out


def path_options(dt_s: float, *, anti_alias_hz: float = 0.0, accel_noise_m_s2: float | None = None,
                 accel_scale_error: float = 0.0) -> dict:
    """The keywords of :func:`noise_paths` that shape the noise covariance -- the plate's
    anti-aliasing filter at the servo rate, the accelerometer (``measured_force``, its scale
    error) and the wrench components computed -- as :func:`noise_verdict` passes them (the
    deadband asks for the same, so the two share one covariance)."""


    measured = accel_noise_m_s2 is not None
    eps = float(accel_scale_error) if measured else 0.0
    return dict(anti_alias_sections=ModelRates(*anti_alias_poles(anti_alias_hz), dt_s).sections,
                measured_force=measured, scale_error=eps,
                components=(3, 4, 5) if measured and eps == 0.0 else (0, 1, 2))
