"""The hydraulic servo's figures: closed-loop Bode plot with margins (paper Fig. 11a) and the
step response with the valve command (Fig. 11b)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ...numerics import lti
from ...design.servo.three_state import valve_loop_matrix
from ...numerics.margins import Margins, stability_margins
from ._figure import new_figure, quiet

TWO_PI = 2.0 * math.pi


def _valve_tf(limits: Any) -> tuple[np.ndarray, np.ndarray]:
    wv, zv = limits.valve_natural_frequency_rad_s, limits.valve_damping_ratio
    return np.array([wv * wv]), np.array([1.0, 2.0 * zv * wv, wv * wv])


def loop_margins(design: Any, pid: Any, limits: Any | None) -> dict[str, Margins]:
    """Margins of each loop broken at the valve input: three-state with the ideal valve of
    eq. 25, with the valve's second-order dynamics, and the PID."""
    s = design.servo
    k = np.array([design.gains])
    a, b = s.a_matrix, s.b_matrix

    def three_state(w):  # L = K_f (jw I - A)^-1 B
        m = 1j * w[:, None, None] * np.eye(3)[None] - a[None]
        return (k[None] @ np.linalg.solve(m, np.broadcast_to(b, (len(w), 3, 1))))[:, 0, 0]

    num_g, den_g = s.transfer_coefficients()
    num_c, den_c = pid.controller_tf()
    w_lo, w_hi = 1e-2 * s.omega_h_rad_s, 1e3 * s.omega_h_rad_s
    out = {"three-state, ideal valve": stability_margins(three_state, w_lo, w_hi)}
    if limits is not None:
        nv, dv = _valve_tf(limits)
        out["three-state with valve dynamics"] = stability_margins(
            lambda w: three_state(w) * lti.tf_freq_response(nv, dv, w), w_lo, w_hi)
    out["PID"] = stability_margins(lambda w: lti.tf_freq_response(np.polymul(num_c, num_g),
                                                                   np.polymul(den_c, den_g), w), w_lo, w_hi)
    return out


def _fmt_margin(m: Margins) -> str:
    gm = "inf" if math.isinf(m.gain_margin_db) else f"{m.gain_margin_db:.1f} dB at {m.phase_crossover_rad_s / TWO_PI:.1f} Hz"
    pm = "inf" if math.isinf(m.phase_margin_deg) else f"{m.phase_margin_deg:.1f} deg at {m.gain_crossover_rad_s / TWO_PI:.1f} Hz"
    return f"GM {gm}, PM {pm}"


@quiet
def servo_bode_figure(design: Any, pid: Any, *, limits: Any | None = None) -> Figure:
    """Closed-loop Bode plot r -> l: three-state (ideal valve and, given the rig ``limits``,
    with the valve's dynamics), PID, and the plant's own resonance; the loop margins."""
    servo = design.servo
    w_h, z_h = servo.omega_h_rad_s, servo.zeta_h
    w = np.geomspace(w_h * 1e-2, w_h * 20, 1500)
    f_hz = w / TWO_PI
    f_nc = design.omega_nc_rad_s / TWO_PI
    fig = new_figure(8.5, 8.2, left=0.09, right=0.97, top=0.94, bottom=0.27, hspace=0.08)
    ax_m, ax_p = fig.subplots(2, 1, sharex=True)
    curves = [("three-state, ideal valve (eq. 41)", lti.freq_response(*design.closed_loop(), w), "C0", "-")]
    if limits is not None:
        av = valve_loop_matrix(servo, design.gains, valve_natural_frequency_rad_s=limits.valve_natural_frequency_rad_s,
                               valve_damping_ratio=limits.valve_damping_ratio)
        bv = np.zeros((5, 1))
        bv[4, 0] = limits.valve_natural_frequency_rad_s**2 * design.k_df
        cv = np.zeros((1, 5))
        cv[0, 0] = 1.0
        curves.append((f"three-state with the valve ({limits.valve_natural_frequency_rad_s / TWO_PI:.0f} Hz, "
                       f"zeta {limits.valve_damping_ratio:g})", lti.freq_response(av, bv, cv, np.zeros((1, 1)), w),
                       "C2", "-."))
    curves += [("PID (Ziegler-Nichols)", pid.frequency_response(servo, w), "C1", "--"),
               ("plant alone: s L/(k_sh U) = w_h^2/(s^2 + 2 z_h w_h s + w_h^2)",
                lti.tf_freq_response(np.array([w_h * w_h]), np.array([1.0, 2 * z_h * w_h, w_h * w_h]), w), "C7", ":")]
    for label, g, color, style in curves:
        ax_m.semilogx(f_hz, 20.0 * np.log10(np.abs(g)), style, color=color, label=label)
        ax_p.semilogx(f_hz, np.degrees(np.unwrap(np.angle(g))), style, color=color)
    ax_m.axhline(-3.0103, color="k", lw=0.7, ls=(0, (4, 3)), label="-3 dB")
    for ax in (ax_m, ax_p):
        ax.axvline(f_nc, color="C0", lw=0.9, alpha=0.6, label=f"f_nc = {f_nc:.1f} Hz" if ax is ax_m else None)
        ax.axvline(w_h / TWO_PI, color="C7", lw=1.2, ls=(0, (2, 4)), alpha=0.9,
                   label=f"f_h = omega_h/2pi = {w_h / TWO_PI:.1f} Hz" if ax is ax_m else None)
        ax.grid(True, which="both", alpha=0.3)
    ax_m.set_ylabel("magnitude [dB]")
    ax_m.set_ylim(-60, 30)
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    fig.legend(*ax_m.get_legend_handles_labels(), loc="lower left", bbox_to_anchor=(0.08, 0.1), fontsize=7.5,
               ncol=2, frameon=False)
    ax_m.set_title(f"Closed-loop position response r -> l: f_nc = {f_nc:.1f} Hz (omega_nc = {design.omega_nc_rad_s:.1f} "
                   f"rad/s), f_h = {w_h / TWO_PI:.1f} Hz, zeta_h = {z_h:.3f}", fontsize=9.5)
    lines = ["loop margins, broken at the valve input:"]
    lines += [f"  {name}: {_fmt_margin(m)}" for name, m in loop_margins(design, pid, limits).items()]
    fig.text(0.09, 0.02, "\n".join(lines), fontsize=8, family="monospace", va="bottom")
    return fig


@quiet
def servo_step_figure(design: Any, pid: Any, *, input_max_v: float | None = None) -> Figure:
    """Step responses of the three-state and PID loops for the stated reference step
    (the paper's Fig. 11b) in mm against ms: the whole PID transient, a zoom on the
    three-state response with its 2 % band, and the valve command against the input range."""
    servo = design.servo
    step_m = design.reference_step_m
    step_mm = step_m * 1e3
    t_long = np.linspace(0.0, max(8.0 * design.settling_time_s, 1.2 * min(pid.settling_time_s, 1.0)), 4000)
    t_zoom = np.linspace(0.0, 3.0 * design.settling_time_s, 2000)
    a, b, c, d = design.closed_loop()
    k = np.array([design.gains])
    fig = new_figure(9.0, 8.6, left=0.09, right=0.97, top=0.95, bottom=0.07, hspace=0.42)
    ax_all, ax_zoom, ax_u = fig.subplots(3, 1)
    y3 = lti.step_response(a, b, c, d, t_long) * step_mm
    yp = pid.step(servo, t_long) * step_mm
    lab3 = f"three-state: overshoot {design.overshoot_pct:.1f} %, settling {design.settling_time_s * 1e3:.1f} ms"
    labp = f"PID: overshoot {pid.overshoot_pct:.1f} %, settling {pid.settling_time_s * 1e3:.0f} ms"
    for ax, t, ys in ((ax_all, t_long, (y3, yp)),
                      (ax_zoom, t_zoom, (lti.step_response(a, b, c, d, t_zoom) * step_mm, pid.step(servo, t_zoom) * step_mm))):
        ax.axhspan(step_mm * 0.98, step_mm * 1.02, color="C2", alpha=0.18, lw=0, label="2 % band")
        for edge in (0.98, 1.02):
            ax.axhline(step_mm * edge, color="C2", lw=0.6)
        ax.plot(t * 1e3, ys[0], "C0-", lw=1.6, label=lab3)
        ax.plot(t * 1e3, ys[1], "C1--", lw=1.2, label=labp)
        ax.set_ylabel("piston position [mm]")
        ax.grid(True, alpha=0.3)
    ax_all.set_title(f"Step response to a {step_mm:g} mm reference step: both loops", fontsize=10)
    ax_all.set_xlabel("time [ms]")
    ax_all.legend(fontsize=8, loc="upper right")
    ax_zoom.axvline(design.settling_time_s * 1e3, color="C0", lw=0.8, ls=":")
    ax_zoom.set_ylim(0.0, step_mm * max(1.25, 1.0 + design.overshoot_pct / 100.0 + 0.05))
    ax_zoom.set_title(f"Zoom on the first {t_zoom[-1] * 1e3:.0f} ms (dotted: three-state settling time)", fontsize=10)
    # valve command: three-state u = k_df r - K_f x; PID u = C (r - l)
    u3 = lti.step_response(a, b, -k, np.array([[design.k_df]]), t_zoom) * step_m
    up = pid.command_step(servo, t_zoom) * step_m
    ax_u.plot(t_zoom * 1e3, u3, "C0-", lw=1.4, label=f"three-state: peak {np.max(np.abs(u3)):.2f} V")
    ax_u.plot(t_zoom * 1e3, up, "C1--", lw=1.2, label=f"PID: peak {np.max(np.abs(up)):.2f} V")
    if input_max_v is not None:
        for sgn in (1, -1):
            ax_u.axhline(sgn * input_max_v, color="C3", lw=1.0, label=f"input range +-{input_max_v:g} V" if sgn > 0 else None)
        ax_u.set_ylim(-1.15 * input_max_v, 1.15 * input_max_v)
    ax_u.set_ylabel("valve command u [V]")
    ax_u.set_xlabel("time [ms]")
    ax_u.set_title("Valve command over the zoomed interval", fontsize=10)
    ax_u.grid(True, alpha=0.3)
    ax_u.legend(fontsize=8, loc="upper right")
    ax_zoom.set_xlabel("time [ms]")
    return fig
