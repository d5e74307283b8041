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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import lti
from .servo import servo_state_matrices


def observer_gain(phi: np.ndarray, pole: float) -> np.ndarray:
    """Gain L (3) of the current estimator, placing eig((I - L C) Phi) at ``pole`` (x3), by
    Ackermann's formula on the dual pair (Phi^T, (C Phi)^T)."""
    n = 3
    a = phi.T
    b = phi[0:1, :].T                      # (C Phi)^T
    ctrb = np.hstack([np.linalg.matrix_power(a, i) @ b for i in range(n)])
    coeff = np.poly([pole] * n)
    phi_a = sum(c * np.linalg.matrix_power(a, n - i) for i, c in enumerate(coeff))
    return np.linalg.solve(ctrb, phi_a)[-1]   # last row of ctrb^-1 phi(A)


@dataclass(frozen=True)
class SampledLoop:
    """The discrete servo model, the observer, and the closed loop's spectral radii."""

    phi: np.ndarray                 # 3 x 3
    gamma: np.ndarray               # 3
    gain: np.ndarray                # L, 3
    radius: float                   # spectral radius of the whole loop [x; x^]
    feedback_radius: float          # of Phi - Gamma K (exact state feedback)
    observer_radius: float          # of (I - L C) Phi


def sampled_loop(omega_h_rad_s: float, zeta_h: float, k_sh: float, k_df: float, k_vf: float, k_af: float,
                 dt_s: float, pole: float) -> SampledLoop:
    """The runtime's sampled three-state loop with the observer, at the period ``dt_s``."""
    a, b = servo_state_matrices(omega_h_rad_s, zeta_h, k_sh)
    phi, gam = lti.zoh(a, b, dt_s)
    g = gam[:, 0]
    gain = observer_gain(phi, pole)
    k = np.array([k_df, k_vf, k_af])
    c_phi = phi[0]                                  # C Phi
    top = np.hstack([phi, -np.outer(g, k)])
    bottom = np.hstack([np.outer(gain, c_phi), phi - np.outer(g, k) - np.outer(gain, c_phi)])
    whole = np.vstack([top, bottom])

    def rho(m: np.ndarray) -> float:
        return float(np.max(np.abs(np.linalg.eigvals(m))))

    return SampledLoop(phi=phi, gamma=g, gain=gain, radius=rho(whole),
                       feedback_radius=rho(phi - np.outer(g, k)),
                       observer_radius=rho(phi - np.outer(gain, c_phi)))
