"""PID baseline on the same valve-cylinder plant, tuned by a documented rule (for Fig. 11).

Rule: Ziegler-Nichols ultimate-gain (closed-loop) tuning. For L/U = k_sh w_h^2 /
(s (s^2 + 2 z_h w_h s + w_h^2)) a proportional loop reaches -180 deg at w = w_h, where
|L/U| = k_sh / (2 z_h w_h); so the ultimate gain and period are exactly

    K_u = 2 z_h w_h / k_sh,   T_u = 2 pi / w_h,

and the classic Ziegler-Nichols PID is K_p = 0.6 K_u, T_i = T_u / 2, T_d = T_u / 8, with the
derivative filtered at T_d/N (N = 10). The rule is the one a hydraulics engineer would try
first; its weakness on a lightly damped plant is exactly the paper's point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ...numerics import lti
from ...laws.hydraulic.servo import ServoModel
from .three_state import sort_poles, step_horizon_s

Array = npt.NDArray[np.float64]

DERIVATIVE_FILTER_N = 10.0


@dataclass(frozen=True, kw_only=True)
class PidDesign:
    """PID gains on the servo and the closed-loop evidence.

    C(s) = K_p + K_i/s + K_d s/(1 + T_f s); units V/m, V/(m s), V s/m, s.
    """

    rule: str
    kp: float
    ki: float
    kd: float
    tf_s: float
    ultimate_gain_v_per_m: float
    ultimate_period_s: float
    poles: npt.NDArray[np.complex128]
    stable: bool
    bandwidth_rad_s: float
    overshoot_pct: float
    rise_time_s: float
    settling_time_s: float

    def closed_loop_tf(self, servo: ServoModel) -> tuple[Array, Array]:
        return pid_closed_loop_tf(servo, self.kp, self.ki, self.kd, self.tf_s)

    def frequency_response(self, servo: ServoModel, w: Array) -> npt.NDArray[np.complex128]:
        """Closed-loop r -> l at s = jw [rad/s]."""
        return lti.tf_freq_response(*self.closed_loop_tf(servo), w)

    def step(self, servo: ServoModel, t: Array) -> Array:
        """Closed-loop unit-step response at times t [s]."""
        return lti.tf_step_response(*self.closed_loop_tf(servo), t)

    def controller_tf(self) -> tuple[Array, Array]:
        """C(s) = kp + ki/s + kd s/(1 + tf s) as num/den [V/m]."""
        return pid_controller_tf(self.kp, self.ki, self.kd, self.tf_s)

    def command_step(self, servo: ServoModel, t: Array) -> Array:
        """Valve command u(t) [V per m of reference step]: U/R = C/(1 + C G)."""
        num_c, den_c = self.controller_tf()
        num_g, den_g = servo.transfer_coefficients()
        num = np.polymul(num_c, den_g)
        den = np.polyadd(np.polymul(den_c, den_g), np.polymul(num_c, num_g))
        num = np.concatenate([np.zeros(len(den) - len(num)), num])
        direct = num[0] / den[0]        # U/R is biproper: the direct term plus a strictly proper rest
        return direct + lti.tf_step_response(num[1:] - direct * den[1:], den, t)


def pid_controller_tf(kp: float, ki: float, kd: float, tf_s: float) -> tuple[Array, Array]:
    """C = [kp s (1 + tf s) + ki (1 + tf s) + kd s^2] / [s (1 + tf s)]."""
    num_c = np.polyadd(np.polyadd(kp * np.array([tf_s, 1.0, 0.0]), ki * np.array([tf_s, 1.0])),
                       kd * np.array([1.0, 0.0, 0.0]))
    return num_c, np.array([tf_s, 1.0, 0.0])


def pid_closed_loop_tf(servo: ServoModel, kp: float, ki: float, kd: float, tf_s: float
                       ) -> tuple[Array, Array]:
    """Unity-feedback closed loop r -> l with C(s) = kp + ki/s + kd s/(1 + tf s)."""
    num_c, den_c = pid_controller_tf(kp, ki, kd, tf_s)
    num_g, den_g = servo.transfer_coefficients()
    num_l = np.polymul(num_c, num_g)
    den_l = np.polymul(den_c, den_g)
    return num_l, np.polyadd(den_l, num_l)


def ziegler_nichols_pid(servo: ServoModel) -> PidDesign:
    """Classic Ziegler-Nichols PID from the exact ultimate gain and period (module docstring)."""
    w, z, k = servo.omega_h_rad_s, servo.zeta_h, servo.k_sh
    ku = 2.0 * z * w / k
    tu = 2.0 * math.pi / w
    kp = 0.6 * ku
    ti, td = 0.5 * tu, 0.125 * tu
    ki, kd = kp / ti, kp * td
    tf_s = td / DERIVATIVE_FILTER_N
    num, den = pid_closed_loop_tf(servo, kp, ki, kd, tf_s)
    poles = sort_poles(np.roots(den))
    stable = bool(np.all(poles.real < 0))
    bw = lti.bandwidth_of(lambda w: lti.tf_freq_response(num, den, w))
    modal = lti.ModalStep.from_tf(num, den)
    if modal is not None:
        m = modal.metrics()
    else:  # pragma: no cover - repeated poles: sampled figures
        t = np.linspace(0.0, step_horizon_s(poles), 40001)
        m = lti.step_metrics(t, lti.tf_step_response(num, den, t), 1.0)
    return PidDesign(rule="Ziegler-Nichols ultimate gain: Kp = 0.6 Ku, Ti = Tu/2, Td = Tu/8, N = 10",
                     kp=kp, ki=ki, kd=kd, tf_s=tf_s, ultimate_gain_v_per_m=ku,
                     ultimate_period_s=tu, poles=poles, stable=stable, bandwidth_rad_s=bw,
                     overshoot_pct=m.overshoot_pct, rise_time_s=m.rise_time_s,
                     settling_time_s=m.settling_time_s)
