"""The three-state servo of a gain file (paper Fig. 11): its step response and its closed-loop
magnitude, computed from the file's [plant] copy and [hydraulic] gains, as check-gains re-derives
them (``verify.hydraulic``), and drawn on a given axes.

``servo_step_data`` / ``servo_bode_data`` return the numbers; ``servo_step_plot`` /
``servo_bode_plot`` draw them. The step's overshoot and the −3 dB bandwidth the figures show are
read from the curves drawn, so a test can hold them to the verdict's figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["ServoBodeData", "ServoStepData", "servo_bode_data", "servo_bode_plot", "servo_step_data",
           "servo_step_plot"]

TWO_PI = 2.0 * math.pi


def _design(gf: Any):
    """The [hydraulic] design re-derived from the file (the model check-gains re-derives)."""
    from ...design.servo.flow_gain import placed_servo_model
    from ...design.servo.three_state import RigLimits, place_three_state

    h = gf.hydraulic
    servo = placed_servo_model(gf.plant, cylinder_model=h.cylinder_model, compensated=h.compensated)
    return place_three_state(servo, omega_nc_rad_s=h.omega_nc_rad_s, limits=RigLimits.from_plant(gf.plant))


@dataclass(frozen=True)
class ServoStepData:
    """Step response of r -> l for the file's reference step. Arrays of shape (n,)."""

    t_s: np.ndarray
    position_m: np.ndarray
    command_v: np.ndarray
    step_m: float
    input_max_v: float
    settling_time_s: float          # the file's [hydraulic] settling time (check-gains re-derives it)

    @property
    def overshoot_pct(self) -> float:
        """Overshoot of the curve drawn [%]."""
        return float((np.max(self.position_m) / self.step_m - 1.0) * 100.0)

    @property
    def peak_command_v(self) -> float:
        return float(np.max(np.abs(self.command_v)))


def servo_step_data(gf: Any, *, n: int = 4000) -> ServoStepData:
    """The closed loop's response to the file's ``reference_step_m`` over 3 settling times."""
    from ...numerics import lti

    d = _design(gf)
    a, b, c, dd = d.closed_loop()
    t = np.linspace(0.0, 3.0 * d.settling_time_s, n)
    k = np.array([d.gains])
    y = lti.step_response(a, b, c, dd, t) * d.reference_step_m
    u = lti.step_response(a, b, -k, np.array([[d.k_df]]), t) * d.reference_step_m    # u = k_df r - K x
    return ServoStepData(t_s=t, position_m=y, command_v=u, step_m=d.reference_step_m,
                         input_max_v=gf.hydraulic.input_max_v, settling_time_s=gf.hydraulic.settling_time_s)


def servo_step_plot(data: ServoStepData, ax: Any) -> None:
    """Piston position [mm] against time [ms] with the 2 % band and the settling time; the valve
    command [V] on a right-hand axis against the input range."""
    s = data.step_m * 1e3
    t_ms = data.t_s * 1e3
    ax.axhspan(0.98 * s, 1.02 * s, color="C2", alpha=0.18, lw=0, label="2 % band")
    ax.plot(t_ms, data.position_m * 1e3, "C0-", lw=1.6,
            label=f"position: overshoot {data.overshoot_pct:.2f} %")
    ax.axvline(data.settling_time_s * 1e3, color="C0", lw=0.8, ls=":",
               label=f"settling {data.settling_time_s * 1e3:.1f} ms")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("piston position [mm]")
    ax.set_ylim(0.0, 1.3 * s)
    ax.grid(True, alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(t_ms, data.command_v, "C1--", lw=1.0, label=f"valve command: peak {data.peak_command_v:.2f} V")
    ax2.axhline(data.input_max_v, color="C3", lw=0.8, label=f"input range {data.input_max_v:g} V")
    ax2.set_ylim(-1.1 * data.input_max_v, 1.1 * data.input_max_v)
    ax2.set_ylabel("valve command [V]")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="lower right")
    ax.set_title(f"Step response to a {s:g} mm reference (Fig. 11b analogue)", fontsize=9)


@dataclass(frozen=True)
class ServoBodeData:
    """|l/r| of the closed loop: frequency [Hz], magnitude [dB]; and the file's bandwidth."""

    f_hz: np.ndarray
    magnitude_db: np.ndarray
    plant_db: np.ndarray            # the cylinder alone, omega_h^2/(s^2 + 2 zeta_h omega_h s + omega_h^2)
    omega_h_rad_s: float
    stored_bandwidth_rad_s: float   # [hydraulic] bandwidth_rad_s (check-gains re-derives it)

    @property
    def bandwidth_hz(self) -> float:
        """The −3 dB crossing of the curve drawn [Hz] (log-linear interpolation)."""
        level = -10.0 * math.log10(2.0)
        below = np.flatnonzero(self.magnitude_db < level)
        if below.size == 0 or below[0] == 0:
            return math.nan
        i = int(below[0])
        m0, m1 = self.magnitude_db[i - 1], self.magnitude_db[i]
        x0, x1 = math.log(self.f_hz[i - 1]), math.log(self.f_hz[i])
        return math.exp(x0 + (level - m0) * (x1 - x0) / (m1 - m0))


def servo_bode_data(gf: Any, *, n: int = 2000) -> ServoBodeData:
    """The closed-loop magnitude from 0.01 to 20 omega_h."""
    from ...numerics import lti

    d = _design(gf)
    s = d.servo
    w = np.geomspace(1e-2 * s.omega_h_rad_s, 20.0 * s.omega_h_rad_s, n)
    g = lti.freq_response(*d.closed_loop(), w)
    wh, zh = s.omega_h_rad_s, s.zeta_h
    gp = lti.tf_freq_response(np.array([wh * wh]), np.array([1.0, 2.0 * zh * wh, wh * wh]), w)
    return ServoBodeData(f_hz=w / TWO_PI, magnitude_db=20.0 * np.log10(np.abs(g)),
                         plant_db=20.0 * np.log10(np.abs(gp)), omega_h_rad_s=wh,
                         stored_bandwidth_rad_s=gf.hydraulic.bandwidth_rad_s)


def servo_bode_plot(data: ServoBodeData, ax: Any) -> None:
    """Magnitude [dB] against frequency [Hz] with the −3 dB line and the bandwidth."""
    ax.semilogx(data.f_hz, data.magnitude_db, "C0-", lw=1.6, label="three-state closed loop l/r (eq. 41)")
    ax.semilogx(data.f_hz, data.plant_db, "C7:", lw=1.2, label="cylinder alone (resonance f_h)")
    ax.axhline(-3.0103, color="k", lw=0.7, ls="--", label="−3 dB")
    bw = data.bandwidth_hz
    ax.axvline(bw, color="C0", lw=0.8, alpha=0.7, label=f"bandwidth {bw:.2f} Hz")
    ax.axvline(data.omega_h_rad_s / TWO_PI, color="C7", lw=0.8, ls=(0, (2, 4)),
               label=f"f_h {data.omega_h_rad_s / TWO_PI:.2f} Hz")
    ax.set_ylim(-60.0, 40.0)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("magnitude [dB]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title("Closed-loop magnitude (Fig. 11a analogue)", fontsize=9)
