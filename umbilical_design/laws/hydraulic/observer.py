"""The leg-state observer of the runtime's sampled three-state loop, and that loop's stability.

The three-state law (eq. 36) feeds back position, velocity and acceleration; the rig measures
only the leg length (LVDT) at the servo rate. Differentiating that twice does not do: with an
alpha-beta-gamma filter the 500 Hz loop at omega_nc = omega_h limit-cycles. A current
estimator on the servo model of eqs. 29-32 (exact ZOH of the valve command) does:

    x-  = Phi x^_{k-1} + Gamma u_{k-1}              (predict)
    x^  = x- + L (l_k - C x-),   C = [1, 0, 0]      (correct with the LVDT)

with L placing eig((I - L C) Phi) at one chosen z-plane pole (three times). With the law
u = k_df r - K x^ the sampled closed loop on [x; x^] is

    [[Phi, -Gamma K], [L C Phi, Phi - Gamma K - L C Phi]]

whose eigenvalues are those of the state feedback, eig(Phi - Gamma K), and of the observer
(the separation principle). ``sampled_loop`` forms that matrix and takes its eigenvalues
directly -- it does not assume the separation -- and check-gains compares the two.

The observer pole trades estimate speed against noise: white LVDT noise n (enters x^ through
L) reaches the valve command through K. ``SampledLoop.command_noise_gain`` is the stationary
RMS of u per unit RMS of n [V/m], from the discrete Lyapunov equation P = A P A^T + B B^T
(B = [0; L]) solved by Smith's doubling. On the shipped rig a deadbeat observer (pole 0)
turns 1 um of LVDT noise into 0.26 V of command noise, pole 0.3 into 0.055 V, pole 0.65 (the
least) into 0.0027 V -- with the loop's spectral radius still that of exact state feedback
(0.73); beyond that pole the observer is the slowest part of the loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ...core.ops import FLOAT_OPS
from ...numerics.lyapunov import stationary_covariance
from ...numerics.zoh import zoh
from .servo import servo_state_matrices

__all__ = ["LegStates", "ObserverCoefficients", "SampledLoop", "observer_coefficients", "observer_correct",
           "observer_gain", "observer_predict", "sampled_loop", "stationary_covariance"]


def observer_gain(phi: np.ndarray, pole: float) -> np.ndarray:
    """Gain L (3) of the current estimator, placing eig((I - L C) Phi) at ``pole`` (x3), by
    Ackermann's formula on the dual pair (Phi^T, (C Phi)^T).

    Parameters
    ----------
    phi
        3 x 3: the sampled servo model's transition matrix (state l [m], l' [m/s], l'' [m/s^2]).
    pole
        The z-plane pole [1], placed three times (0: deadbeat).

    Returns
    -------
    numpy.ndarray
        L (3): [1], [1/s], [1/s^2].

    Examples
    --------
    The observer's poles, computed independently by numpy's eigenvalues:

    >>> from umbilical_design.numerics.zoh import zoh
    >>> from umbilical_design.laws.hydraulic.servo import servo_state_matrices
    >>> phi, _ = zoh(*servo_state_matrices(278.0, 0.04, 0.0375), 0.002)
    >>> gain = observer_gain(phi, 0.3)
    >>> c = np.array([[1.0, 0.0, 0.0]])
    >>> np.sort(np.abs(np.linalg.eigvals((np.eye(3) - np.outer(gain, c)) @ phi))).round(4).tolist()
    [0.3, 0.3, 0.3]
    """
    n = 3
    a = phi.T
    b = phi[0:1, :].T                      # (C Phi)^T
    ctrb = np.hstack([np.linalg.matrix_power(a, i) @ b for i in range(n)])
    coeff = np.poly([pole] * n)
    phi_a = sum(c * np.linalg.matrix_power(a, n - i) for i, c in enumerate(coeff))
    return np.linalg.solve(ctrb, phi_a)[-1]   # last row of ctrb^-1 phi(A)


@dataclass(frozen=True)
class SampledLoop:
    """The discrete servo model, the observer, and the closed loop's spectral radii.

    Attributes
    ----------
    phi, gamma
        The zero-order-hold servo model at the servo period: 3 x 3 [1, s, s^2 / ...] and 3
        (per volt) for the state l [m], l' [m/s], l'' [m/s^2].
    gain
        The observer gain L (3).
    radius, feedback_radius, observer_radius
        Spectral radii [1] of the whole loop [x; x^], of Phi - Gamma K (exact state feedback)
        and of (I - L C) Phi.
    command_noise_gain
        RMS valve command per RMS LVDT noise [V/m] (inf if unstable).
    length_noise_gain
        RMS leg motion per RMS LVDT noise [m/m] (inf if unstable).

    Examples
    --------
    >>> loop = sampled_loop(278.0, 0.04, 0.0375, 7400.0, 26.6, 0.18, 0.002, 0.0)
    >>> loop.radius < 1.0, round(loop.observer_radius, 6)
    (True, 0.0)
    """

    phi: np.ndarray                 # 3 x 3
    gamma: np.ndarray               # 3
    gain: np.ndarray                # L, 3
    radius: float                   # spectral radius of the whole loop [x; x^]
    feedback_radius: float          # of Phi - Gamma K (exact state feedback)
    observer_radius: float          # of (I - L C) Phi
    command_noise_gain: float       # RMS valve command per RMS LVDT noise [V/m] (inf if unstable)
    length_noise_gain: float        # RMS leg motion per RMS LVDT noise [m/m] (inf if unstable)


def sampled_loop(omega_h_rad_s: float, zeta_h: float, k_sh: float, k_df: float, k_vf: float, k_af: float,
                 dt_s: float, pole: float) -> SampledLoop:
    """The runtime's sampled three-state loop with the observer, at the period ``dt_s``.

    Parameters
    ----------
    omega_h_rad_s, zeta_h, k_sh
        The servo model (eq. 25): omega_h [rad/s], zeta_h [1], k_sh [(m/s)/V].
    k_df, k_vf, k_af
        The three-state gains [V/m], [V/(m/s)], [V/(m/s^2)].
    dt_s
        The servo period [s].
    pole
        The observer's z-plane pole [1] (x3).

    Returns
    -------
    SampledLoop

    Examples
    --------
    By separation the whole loop's poles are the state feedback's and the observer's: the
    radius is the larger of the two (checked against numpy's eigenvalues of each part):

    >>> loop = sampled_loop(278.0, 0.04, 0.0375, 7400.0, 26.6, 0.18, 0.002, 0.5)
    >>> fb = np.abs(np.linalg.eigvals(loop.phi - np.outer(loop.gamma, [7400.0, 26.6, 0.18]))).max()
    >>> bool(abs(loop.radius - max(fb, 0.5)) < 1e-4)        # (a triple pole: eig to ~1e-5)
    True
    """
    a, b = servo_state_matrices(omega_h_rad_s, zeta_h, k_sh)
    phi, gam = zoh(a, b, dt_s)
    g = gam[:, 0]
    gain = observer_gain(phi, pole)
    k = np.array([k_df, k_vf, k_af])
    c_phi = phi[0]                                  # C Phi
    top = np.hstack([phi, -np.outer(g, k)])
    bottom = np.hstack([np.outer(gain, c_phi), phi - np.outer(g, k) - np.outer(gain, c_phi)])
    whole = np.vstack([top, bottom])

    def rho(m: np.ndarray) -> float:
        return float(np.max(np.abs(np.linalg.eigvals(m))))

    radius = rho(whole)
    if radius < 1.0:
        noise_in = np.r_[np.zeros(3), gain]
        cov = stationary_covariance(whole, np.outer(noise_in, noise_in))
        to_u = np.r_[np.zeros(3), -k]
        u_gain = math.sqrt(max(float(to_u @ cov @ to_u), 0.0))
        l_gain = math.sqrt(max(float(cov[0, 0]), 0.0))
    else:
        u_gain = l_gain = math.inf
    return SampledLoop(phi=phi, gamma=g, gain=gain, radius=radius,
                       feedback_radius=rho(phi - np.outer(g, k)),
                       observer_radius=rho(phi - np.outer(gain, c_phi)),
                       command_noise_gain=u_gain, length_noise_gain=l_gain)


class ObserverCoefficients(NamedTuple):
    """The numbers the observer step multiplies by, as plain floats.

    Attributes
    ----------
    p00 ... p22
        Phi of the sampled servo (row-major, 3 x 3) [1, s, s^2; ...].
    g0, g1, g2
        Gamma [m/V, m/(V s), m/(V s^2)].
    l0, l1, l2
        The observer gain L [1, 1/s, 1/s^2].

    Examples
    --------
    >>> ObserverCoefficients(*range(15)).l2
    14
    """

    p00: float
    p01: float
    p02: float
    p10: float
    p11: float
    p12: float
    p20: float
    p21: float
    p22: float
    g0: float
    g1: float
    g2: float
    l0: float
    l1: float
    l2: float


class LegStates(NamedTuple):
    """Per-leg observer states as three lists (one entry per leg), refilled in place.

    Attributes
    ----------
    length_m, velocity_m_s, accel_m_s2
        l [m], l' [m/s], l'' [m/s^2] per leg.

    Examples
    --------
    >>> LegStates.zeros(2).length_m
    [0.0, 0.0]
    """

    length_m: list
    velocity_m_s: list
    accel_m_s2: list

    @classmethod
    def zeros(cls, n: int = 6) -> "LegStates":
        """``n`` legs at l = l' = l'' = 0."""
        return cls([0.0] * n, [0.0] * n, [0.0] * n)


def observer_coefficients(loop: SampledLoop) -> ObserverCoefficients:
    """The floats of ``loop`` the observer step uses.

    Parameters
    ----------
    loop
        A :class:`SampledLoop` from :func:`sampled_loop`.

    Returns
    -------
    ObserverCoefficients

    Examples
    --------
    >>> loop = sampled_loop(200.0, 0.2, 0.5, 1.0e4, 5.0, 0.01, 0.002, 0.5)
    >>> observer_coefficients(loop).p00 == float(loop.phi[0, 0])
    True
    """
    return ObserverCoefficients(*loop.phi.ravel().tolist(), *loop.gamma.tolist(), *loop.gain.tolist())


def observer_predict(c: ObserverCoefficients, x: LegStates, u_v, out: LegStates) -> None:
    """The prediction x- = Phi x^ + Gamma u (one servo period, exact ZOH of u) per leg, into ``out``.

    ``+`` and ``*`` only: the same code runs on floats and on CasADi scalars (the generated C core).

    Parameters
    ----------
    c
        :class:`ObserverCoefficients`.
    x
        The last corrected estimates x^ [m, m/s, m/s^2] per leg.
    u_v
        The commands [V] applied over the period (the linearised valve's, before h(p_L)).
    out
        Overwritten with x- (may not be ``x``).

    Examples
    --------
    >>> c = ObserverCoefficients(1, 0.1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0.5, 0, 0)
    >>> out = LegStates.zeros(1)
    >>> observer_predict(c, LegStates([1.0], [2.0], [0.0]), [3.0], out)
    >>> out
    LegStates(length_m=[1.2], velocity_m_s=[5.0], accel_m_s2=[0.0])
    """
    p00, p01, p02, p10, p11, p12, p20, p21, p22, g0, g1, g2, _, _, _ = c
    x0, x1, x2 = x
    q0, q1, q2 = out
    if len(q0) == 6:              # the rig's six legs unrolled (the same sums in the same order)
        a0, a1, a2, a3, a4, a5 = x0
        b0, b1, b2, b3, b4, b5 = x1
        d0, d1, d2, d3, d4, d5 = x2
        u0, u1, u2, u3, u4, u5 = u_v
        q0[0] = p00 * a0 + p01 * b0 + p02 * d0 + g0 * u0
        q0[1] = p00 * a1 + p01 * b1 + p02 * d1 + g0 * u1
        q0[2] = p00 * a2 + p01 * b2 + p02 * d2 + g0 * u2
        q0[3] = p00 * a3 + p01 * b3 + p02 * d3 + g0 * u3
        q0[4] = p00 * a4 + p01 * b4 + p02 * d4 + g0 * u4
        q0[5] = p00 * a5 + p01 * b5 + p02 * d5 + g0 * u5
        q1[0] = p10 * a0 + p11 * b0 + p12 * d0 + g1 * u0
        q1[1] = p10 * a1 + p11 * b1 + p12 * d1 + g1 * u1
        q1[2] = p10 * a2 + p11 * b2 + p12 * d2 + g1 * u2
        q1[3] = p10 * a3 + p11 * b3 + p12 * d3 + g1 * u3
        q1[4] = p10 * a4 + p11 * b4 + p12 * d4 + g1 * u4
        q1[5] = p10 * a5 + p11 * b5 + p12 * d5 + g1 * u5
        q2[0] = p20 * a0 + p21 * b0 + p22 * d0 + g2 * u0
        q2[1] = p20 * a1 + p21 * b1 + p22 * d1 + g2 * u1
        q2[2] = p20 * a2 + p21 * b2 + p22 * d2 + g2 * u2
        q2[3] = p20 * a3 + p21 * b3 + p22 * d3 + g2 * u3
        q2[4] = p20 * a4 + p21 * b4 + p22 * d4 + g2 * u4
        q2[5] = p20 * a5 + p21 * b5 + p22 * d5 + g2 * u5
        return
    for i in range(len(q0)):
        a, b, d, u = x0[i], x1[i], x2[i], u_v[i]
        q0[i] = p00 * a + p01 * b + p02 * d + g0 * u
        q1[i] = p10 * a + p11 * b + p12 * d + g1 * u
        q2[i] = p20 * a + p21 * b + p22 * d + g2 * u


def observer_correct(c: ObserverCoefficients, pred: LegStates, lengths_m, low_m: float, high_m: float,
                     out: LegStates, ops=FLOAT_OPS) -> None:
    """The correction x^ = x- + L (l - x-_0) with each leg's LVDT length, into ``out``.

    A reading outside the open interval (``low_m``, ``high_m``) -- NaN included -- is no
    length: that leg runs on its prediction.

    Parameters
    ----------
    c
        :class:`ObserverCoefficients`.
    pred
        x- from :func:`observer_predict`.
    lengths_m
        Measured leg lengths [m].
    low_m, high_m
        Plausible lengths [m].
    out
        Overwritten with x^ (may be ``pred``).
    ops
        Arithmetic back-end (``core.ops.FLOAT_OPS``, or CasADi's for the generated C core).

    Examples
    --------
    >>> c = ObserverCoefficients(1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0.5, 10.0, 0.0)
    >>> out = LegStates.zeros(2)
    >>> observer_correct(c, LegStates([1.0, 1.0], [0.0, 0.0], [0.0, 0.0]), [1.2, float("nan")], 0.5, 2.0, out)
    >>> [round(v, 12) for v in out.length_m], [round(v, 12) for v in out.velocity_m_s]
    ([1.1, 1.0], [2.0, 0.0])
    """
    l0, l1, l2 = c[12], c[13], c[14]
    q0, q1, q2 = pred
    x0, x1, x2 = out
    if ops is FLOAT_OPS and len(q0) == 6:      # the servo tick's six legs, unrolled (the same arithmetic)
        m0, m1, m2, m3, m4, m5 = lengths_m
        a0, a1, a2, a3, a4, a5 = q0
        e0 = m0 - a0 if low_m < m0 < high_m else 0.0
        e1 = m1 - a1 if low_m < m1 < high_m else 0.0
        e2 = m2 - a2 if low_m < m2 < high_m else 0.0
        e3 = m3 - a3 if low_m < m3 < high_m else 0.0
        e4 = m4 - a4 if low_m < m4 < high_m else 0.0
        e5 = m5 - a5 if low_m < m5 < high_m else 0.0
        b0, b1, b2, b3, b4, b5 = q1
        d0, d1, d2, d3, d4, d5 = q2
        x0[0], x0[1], x0[2], x0[3], x0[4], x0[5] = (a0 + l0 * e0, a1 + l0 * e1, a2 + l0 * e2, a3 + l0 * e3,
                                                    a4 + l0 * e4, a5 + l0 * e5)
        x1[0], x1[1], x1[2], x1[3], x1[4], x1[5] = (b0 + l1 * e0, b1 + l1 * e1, b2 + l1 * e2, b3 + l1 * e3,
                                                    b4 + l1 * e4, b5 + l1 * e5)
        x2[0], x2[1], x2[2], x2[3], x2[4], x2[5] = (d0 + l2 * e0, d1 + l2 * e1, d2 + l2 * e2, d3 + l2 * e3,
                                                    d4 + l2 * e4, d5 + l2 * e5)
        return
    if ops is FLOAT_OPS:          # floats: the servo tick's form (no call per leg)
        for i in range(len(q0)):
            li, p0 = lengths_m[i], q0[i]
            e = li - p0 if low_m < li < high_m else 0.0
            x0[i] = p0 + l0 * e
            x1[i] = q1[i] + l1 * e
            x2[i] = q2[i] + l2 * e
        return
    for i in range(len(q0)):      # any back-end: the same law, its branch a selection
        li, p0 = lengths_m[i], q0[i]
        e = ops.if_else(ops.inside(low_m, li, high_m), li - p0, 0.0)
        x0[i] = p0 + l0 * e
        x1[i] = q1[i] + l1 * e
        x2[i] = q2[i] + l2 * e
