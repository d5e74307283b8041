"""The force loop closed around the force plate's residual (paper Fig. 19c in the loop of
Fig. 17): per Cartesian axis, is the impedance stable with what the plate's compensation leaves
of the front part's inertial wrench?

The runtime's impedance turns the contact wrench the plate reports into the reference pose; the
platform follows the reference; the plate reads the front part's inertial wrench; the
compensation (``runtime.plate``) takes out what it measures (the accelerometer's force, with
``[sensors] front_accelerometer``) and what it MODELS (the reference through the designed servo
poles and the plate's low-pass, ``impedance.plate_inertia.ModelRates``). What it leaves is the
residual

    r = W [z^-d AA(z) G_true(z) - G_model(z)] q_ref

with W the unmeasured part of the wrench map (``dynamics.plate_residual``: m_f [I, -[rho]x E] and
its moment for the translations without the accelerometer, zero with it; I_B E for the
rotations either way), G_true the coupled sampled loop's response (legs, valves, platform, leg
observers, the leg law D(q): ``dynamics.sampled``) of the pose acceleration to the reference,
AA the plate's anti-aliasing low-pass, d the plate's latency in servo ticks, G_model the model's
acceleration: the reference's rate through ``ModelRates`` (per-leg poles and AA), differenced,
one tick old (the runtime advances the model after the compensation has used it). The residual
is the force the impedance answers: per axis i, 1 + P_i(z) A_i(z) = 0 with

- P_i the plate's samples of r_i (every ``force_period`` servo ticks) per unit of the impedance's
  output x_c held over the force period, the reference moving toward it by ``1 /
  force_period`` of the way each servo tick (``runtime.reference.follow``): the exact lifted
  (multirate) model, a linear system at the force rate, one force period of delay;
- A_i the runtime's impedance (``impedance.target``: the exact ZOH of m_d x'' + b_d x' + k_d x
  = -f at the force rate) or its engaged admittance ([compliance]: m_f x'' + (b_f + b_h) x' + k x
  = b_h u - f, u the washed-out speed, k = k_d on the chamfers or 0 in the bores and latched).

Verdict per axis and impedance: the closed loop's eigenvalues inside the unit circle (exact for
the linear model) and the modulus margin min |1 + L| over the force rate's band, L = P A (the
distance of the Nyquist curve from -1: a margin m guarantees a gain margin 1 / (1 - m) and a
phase margin 2 asin(m / 2)). The single-axis loops leave out the cross-axis terms of W G_true
(a translation's reference moving the orientation), the adaptive estimator's set point on x
(frozen or slow: eq. 80's gamma) and every saturation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .coupled import CoupledModel
from ...numerics.zoh import zoh_stack
from .sampled import sampled_matrices
from .noise_path import sections_state_space
from .plate_residual import measured_wrench_map, residual_wrench_map
from ...laws.impedance.target import impedance_filter

Array = npt.NDArray[np.float64]

AXES = ("x", "y", "z", "roll", "pitch", "yaw")

__all__ = ["AXES", "Impedance", "PlateLoopResult", "lifted_plant", "plate_loop_at", "reference_response"]


@dataclass(frozen=True)
class Impedance:
    """One axis' impedance at the force rate: m x'' + (b + b_h) x' + k x = b_h u - f, u += g (x' - u).

    Attributes
    ----------
    name
        What it is (``docking``, ``chamfer``, ``engaged``: shown in the verdict).
    mass, damping, stiffness
        m [kg | kg m^2], b [N s/m | N m s/rad], k [N/m | N m/rad] (0: free, the admittance).
    damping_hf, washout_gain
        b_h [N s/m] and g = 1 - exp(-w_u T) of the washout (0, 0: none).
    """

    name: str
    mass: float
    damping: float
    stiffness: float
    damping_hf: float = 0.0
    washout_gain: float = 0.0

    def matrices(self, dt_s: float) -> tuple[Array, Array, Array]:
        """(Phi, Gamma, C) on the filter's state (x_c, x_c'[, u]) for the drive -f: e+ = Phi e +
        Gamma (-f), the servo's target x_c+ = C e+ (the runtime's ``impedance_step``)."""
        f = impedance_filter(self.mass, self.damping + self.damping_hf, self.stiffness, dt_s)
        phi2 = np.array([[f.a00, f.a01], [f.a10, f.a11]])
        gam2 = np.array([f.g0, f.g1])
        if self.damping_hf == 0.0:
            return phi2, gam2, np.array([1.0, 0.0])
        g, bh = self.washout_gain, self.damping_hf
        phi = np.zeros((3, 3))
        phi[:2, :2], phi[:2, 2] = phi2, gam2 * bh
        phi[2, :] = g * phi[1, :]
        phi[2, 2] += 1.0 - g
        gam = np.r_[gam2, g * gam2[1]]
        return phi, gam, np.array([1.0, 0.0, 0.0])


def reference_response(cm: CoupledModel, pose: Array, observer, dt_s: float) -> tuple[Array, Array, Array]:
    """(Phi, B, C) of the coupled sampled loop at ``pose`` with the pose reference as its input:
    z+ = Phi z + B q_ref, q'' = C z (pose accelerations [m/s^2, rad/s^2] at the samples), z =
    [plant; the six observers] as ``dynamics.sampled``. The reference enters as the runtime's leg
    law has it: v = k_df (J q_ref - l^) - ..., the valves u = D v (+ terms on the estimates)."""
    a, bp, _, _, j, _, d = cm.pose_matrices(pose)
    big = sampled_matrices(cm, a[None], bp[None], j[None], None if d is None else d[None], observer, dt_s)[0]
    _, gam_p = zoh_stack(a, bp, dt_s)
    phi_o, gam_o, gain = observer
    n = a.shape[0]
    kd = np.diag(cm.k_df) @ j                     # v per unit pose reference (6 x 6)
    ku = kd if d is None else d @ kd              # the valves' part of it
    big_l = np.kron(np.eye(6), gain[:, None])
    big_c = np.kron(np.eye(6), np.array([[1.0, 0.0, 0.0]]))
    big_g = np.kron(np.eye(6), gam_o[:, None])
    meas = np.zeros((6, n))
    meas[:, :6] = j
    b = np.zeros((n + 18, 6))
    b[:n] = gam_p @ ku
    b[n:] = (np.eye(18) - big_l @ big_c) @ big_g @ kd + big_l @ meas @ gam_p @ ku
    c = np.zeros((6, n + 18))
    c[:, :n] = a[6:12]
    return big, b, c


def _series(blocks):
    """The cascade of SISO state-space blocks (F, G, H, D), the first block's input first."""
    f, g, h, d = blocks[0]
    for f2, g2, h2, d2 in blocks[1:]:
        n1, n2 = len(g), len(g2)
        fn = np.zeros((n1 + n2, n1 + n2))
        fn[:n1, :n1], fn[n1:, :n1], fn[n1:, n1:] = f, np.outer(g2, h), f2
        f, g, h, d = fn, np.r_[g, g2 * d], np.r_[d2 * h, h2], d2 * d
    return f, g, h, d


def lifted_plant(phi: Array, b: Array, c: Array, weights: Array, own: float, *, aa_sections, model_sections,
                 latency_ticks: int, force_period: int, dt_s: float, extra: Array | None = None) -> tuple:
    """(Phi_f, Gamma_f, C_f) of P for one axis at the force rate: e+ = Phi_f e + Gamma_f x_c,
    r = C_f e (the plate's sample of that axis' residual, before the runtime reads it).

    ``phi, b, c``: :func:`reference_response` with ``b`` that axis' column (n,); ``weights``: the
    axis' row of the residual map W (6,); ``own``: its diagonal entry (the model's share);
    ``aa_sections``, ``model_sections``: ``ModelRates`` sections (the plate's low-pass; the
    model's poles and that low-pass); ``latency_ticks``: the plate's delay in servo ticks;
    ``extra``: a second row of W (the accelerometer's scale error's share), whose output row
    C_e is returned as well, (Phi_f, Gamma_f, C_f, C_e): r = (C_f + e C_e) e."""
    nz = phi.shape[0]
    fr = 1.0 / force_period                       # the reference's share of the way per tick
    # the true path's output chain on W q'': the low-pass, then the latency (a delay line)
    chain = [sections_state_space(aa_sections)]
    if latency_ticks:
        fd = np.eye(latency_ticks, k=-1)
        gd = np.zeros(latency_ticks)
        gd[0] = 1.0
        hd = np.zeros(latency_ticks)
        hd[-1] = 1.0
        chain.append((fd, gd, hd, 0.0))
    ft, gt, ht, dt_ = _series(chain)
    # the model: rate (ref - ref_prev)/dt through its sections, differenced; used one tick on
    fm, gm, hm, dm = sections_state_space(model_sections)
    nt, nm = len(gt), len(gm)
    # state: [z, ref_prev, chain, model, y_prev, acc_prev]
    iz, ir, it = slice(0, nz), nz, slice(nz + 1, nz + 1 + nt)
    im = slice(nz + 1 + nt, nz + 1 + nt + nm)
    iy, ia = nz + 1 + nt + nm, nz + 2 + nt + nm
    ns = ia + 1 + (0 if extra is None else nt)
    s = np.zeros((ns, ns))
    bv = np.zeros(ns)
    wc = weights @ c                              # W q'' on z
    # ref_m = (1 - fr) ref_prev + fr v: the plant and the model see it in the same tick
    s[iz, iz] = phi
    s[iz, ir] = (1.0 - fr) * b
    bv[iz] = fr * b
    s[ir, ir], bv[ir] = 1.0 - fr, fr
    s[it, iz] = np.outer(gt, wc)
    s[it, it] = ft
    # rate_m = fr (v - ref_prev) / dt; y_m = H w + D rate; acc_m = (y_m - y_prev) / dt
    k = fr / dt_s
    s[im, im] = fm
    s[im, ir], bv[im] = -gm * k, gm * k
    s[iy, im], s[iy, ir], bv[iy] = hm, -dm * k, dm * k
    s[ia, im], s[ia, ir], bv[ia] = hm / dt_s, -dm * k / dt_s, dm * k / dt_s
    s[ia, iy] = -1.0 / dt_s
    cv = np.zeros(ns)
    cv[iz] = dt_ * wc
    cv[it] = ht
    cv[ia] = -own
    if extra is not None:                         # the same chain on the second row
        ie = slice(ia + 1, ns)
        we = extra @ c
        s[ie, iz], s[ie, ie] = np.outer(gt, we), ft
        ce = np.zeros(ns)
        ce[iz], ce[ie] = dt_ * we, ht
    # held over force_period ticks, sampled at the first
    phi_f, gam_f = np.eye(ns), np.zeros(ns)
    for _ in range(force_period):
        gam_f = s @ gam_f + bv
        phi_f = s @ phi_f
    return (phi_f, gam_f, cv) if extra is None else (phi_f, gam_f, cv, ce)


@dataclass(frozen=True)
class AxisLoop:
    """One axis' loop with one impedance (SI)."""

    axis: int
    impedance: str
    radius: float                 # the closed loop's spectral radius at the force rate [1]
    margin: float                 # min |1 + L| over the band [1]
    margin_hz: float              # where [Hz]
    peak_gain: float              # max |L| (the small-gain figure) [1]
    peak_hz: float
    mode_hz: float = math.nan     # the frequency of the closed loop's largest eigenvalue [Hz]

    @property
    def stable(self) -> bool:
        return self.radius < 1.0


@dataclass(frozen=True)
class PlateLoopResult:
    pose: Array
    loops: tuple[AxisLoop, ...]


def _closed_loop(phi_f, gam_f, cv, imp_phi, imp_gam, imp_c) -> Array:
    """e+ = Phi_f e + Gamma_f x_c, r = C e; i+ = Phi_A i + Gamma_A (-r), x_c = C_A i+."""
    ne, na = len(gam_f), len(imp_gam)
    m = np.zeros((ne + na, ne + na))
    ca_phi, ca_gam = imp_c @ imp_phi, float(imp_c @ imp_gam)
    m[:ne, :ne] = phi_f - ca_gam * np.outer(gam_f, cv)
    m[:ne, ne:] = np.outer(gam_f, ca_phi)
    m[ne:, :ne] = -np.outer(imp_gam, cv)
    m[ne:, ne:] = imp_phi
    return m


def plate_loop_at(cm: CoupledModel, pose: Array, observer, dt_s: float, impedances, *, measured_force: bool,
                  aa_sections, model_sections, latency_ticks: int, force_period: int, scale_error: float = 0.0,
                  n_freq: int = 48) -> PlateLoopResult:
    """The six axes' loops at ``pose`` (``impedances``: per axis a sequence of :class:`Impedance`,
    every one checked; with the accelerometer and its ``scale_error`` e, at +e and -e: the error
    is a tolerance). ``n_freq`` frequencies span the force rate's band, (0, Nyquist]."""
    phi, b, c = reference_response(cm, pose, observer, dt_s)
    w = residual_wrench_map(cm.plant.body, pose, measured_force=measured_force)
    we = measured_wrench_map(cm.plant.body, pose) if measured_force and scale_error else None
    errors = (0.0,) if we is None else (abs(scale_error), -abs(scale_error))
    dt_f = force_period * dt_s
    omega = np.linspace(math.pi / n_freq, math.pi, n_freq)          # [rad per force sample]
    zs = np.exp(1j * omega)
    out = []
    for i in range(6):
        if not np.any(w[i]) and (we is None or not np.any(we[i])):   # nothing left of it
            for imp in impedances[i]:
                rad, lam = _radius(_impedance_only(imp, dt_f), imp)
                out.append(AxisLoop(i, imp.name, rad, 1.0, math.nan, 0.0, math.nan, _hz(lam, dt_f)))
            continue
        lifted = lifted_plant(phi, b[:, i], c, w[i], float(w[i, i]), aa_sections=aa_sections,
                              model_sections=model_sections, latency_ticks=latency_ticks,
                              force_period=force_period, dt_s=dt_s, extra=None if we is None else we[i])
        pf, gf = lifted[0], lifted[1]
        x = _resolvent(pf, gf, zs)
        for e in errors:
            cf = lifted[2] if we is None else lifted[2] + e * lifted[3]
            p = x @ cf
            tag = "" if we is None else f", scale error {e:+.3g}"
            for imp in impedances[i]:
                ap, ag, ac = imp.matrices(dt_f)
                na = len(ag)
                a = zs * (np.linalg.solve(zs[:, None, None] * np.eye(na)[None] - ap[None],
                                          np.broadcast_to(ag, (n_freq, na))[..., None])[..., 0] @ ac)
                loop = p * a
                dist = np.abs(1.0 + loop)
                j, jp = int(np.argmin(dist)), int(np.argmax(np.abs(loop)))
                w_min, d_min = _refine(pf, gf, cf, (ap, ag, ac), omega, j, float(dist[j]))
                radius, lam = _radius(_closed_loop(pf, gf, cf, ap, ag, ac), imp)
                out.append(AxisLoop(i, imp.name + tag, radius, d_min, w_min / (2 * math.pi * dt_f),
                                    float(np.abs(loop[jp])), float(omega[jp] / (2 * math.pi * dt_f)), _hz(lam, dt_f)))
    return PlateLoopResult(np.asarray(pose, dtype=float), tuple(out))


def _refine(pf, gf, cf, imp_mats, omega, j: int, d_j: float, steps: int = 10) -> tuple[float, float]:
    """The minimum of |1 + L| near the grid's j-th frequency: golden-section search between its
    neighbours (the grid's spacing, shrunk 0.618^steps). Returns (omega [rad per sample], min)."""
    ap, ag, ac = imp_mats
    n, na = len(gf), len(ag)

    def dist(w: float) -> float:
        z = complex(math.cos(w), math.sin(w))
        p = cf @ np.linalg.solve(z * np.eye(n) - pf, gf.astype(complex))
        a = z * (ac @ np.linalg.solve(z * np.eye(na) - ap, ag.astype(complex)))
        return float(abs(1.0 + p * a))

    lo, hi = omega[max(j - 1, 0)], omega[min(j + 1, len(omega) - 1)]
    g = (math.sqrt(5.0) - 1.0) / 2.0
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = dist(x1), dist(x2)
    for _ in range(steps):
        if f1 < f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo)
            f1 = dist(x1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo)
            f2 = dist(x2)
    best = min((d_j, float(omega[j])), (f1, x1), (f2, x2))
    return best[1], best[0]


def _resolvent(pf: Array, gf: Array, zs: npt.NDArray[np.complex128], chunk: int = 16) -> npt.NDArray[np.complex128]:
    """(z I - Phi_f)^-1 Gamma_f at every z (rows), solved a few frequencies at a time (a stack
    of a few MB of complex matrices runs several times slower per matrix on this machine)."""
    n = len(gf)
    out = np.empty((len(zs), n), dtype=complex)
    rhs = gf.astype(complex)
    for k in range(0, len(zs), chunk):
        z = zs[k:k + chunk]
        m = np.empty((len(z), n, n), dtype=complex)
        m[:] = -pf
        m[:, np.arange(n), np.arange(n)] += z[:, None]
        out[k:k + chunk] = np.linalg.solve(m, np.broadcast_to(rhs, (len(z), n))[..., None])[..., 0]
    return out


def _impedance_only(imp: Impedance, dt_f: float) -> Array:
    return imp.matrices(dt_f)[0]


def _hz(lam: complex, dt_f: float) -> float:
    return abs(float(np.angle(lam))) / (2.0 * math.pi * dt_f)


def _radius(m: Array, imp: Impedance) -> tuple[float, complex]:
    """Spectral radius; a free admittance (k = 0) keeps its position's eigenvalue at 1 whatever
    the loop does (the residual is an acceleration's: P(1) = 0), which is not the loop's: left
    out. Returns (radius, the largest eigenvalue)."""
    lam = np.linalg.eigvals(m)
    if imp.stiffness == 0.0:
        k = int(np.argmin(np.abs(lam - 1.0)))
        if abs(lam[k] - 1.0) < 1e-6:
            lam = np.delete(lam, k)
    if not len(lam):
        return 0.0, 0j
    k = int(np.argmax(np.abs(lam)))
    return float(np.abs(lam[k])), complex(lam[k])
