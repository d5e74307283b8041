"""Figure-returning plot functions. Each takes result objects and returns a
``matplotlib.figure.Figure`` built directly (never pyplot state); :func:`save_figure` writes
one atomically as PNG with the Agg canvas, headless.
"""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .. import lti
from ..atomic import write_bytes_atomic


def save_figure(fig: Figure, path: str | Path, *, dpi: int = 120) -> Path:
    """Render ``fig`` to PNG with Agg and write it atomically."""
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    write_bytes_atomic(path, buf.getvalue())
    return Path(path)


def _bode_data(g):
    return 20.0 * np.log10(np.abs(g)), np.unwrap(np.angle(g)) * 180.0 / math.pi


def servo_bode_figure(design: Any, pid: Any) -> Figure:
    """Closed-loop Bode plot r -> l: three-state vs PID, and the open-loop hydraulic resonance
    (velocity response normalised by k_sh), like the paper's Fig. 11a."""
    servo = design.servo
    w_h = servo.omega_h_rad_s
    w = np.geomspace(w_h * 1e-2, w_h * 20, 1500)
    f_hz = w / (2 * math.pi)
    fig = Figure(figsize=(8.0, 6.4), layout="constrained")
    ax_m, ax_p = fig.subplots(2, 1, sharex=True)
    ws, zs = servo.omega_h_rad_s, servo.zeta_h
    curves = [("three-state (eq. 41)", lti.freq_response(*design.closed_loop(), w), "C0", "-"),
              ("PID (Ziegler-Nichols)", pid.frequency_response(servo, w), "C1", "--"),
              ("open loop: s L / (k_sh U)",
               lti.tf_freq_response(np.array([ws * ws]), np.array([1.0, 2 * zs * ws, ws * ws]), w),
               "C7", ":")]
    for label, g, color, style in curves:
        mag, ph = _bode_data(g)
        ax_m.semilogx(f_hz, mag, style, color=color, label=label)
        ax_p.semilogx(f_hz, ph, style, color=color, label=label)
    for ax in (ax_m, ax_p):
        ax.axvline(design.omega_nc_rad_s / (2 * math.pi), color="C0", lw=0.8, alpha=0.5)
        ax.axvline(w_h / (2 * math.pi), color="C7", lw=0.8, alpha=0.5)
        ax.grid(True, which="both", alpha=0.3)
    ax_m.axhline(-3.0, color="k", lw=0.6, alpha=0.5)
    ax_m.set_ylabel("magnitude [dB]")
    ax_m.set_ylim(-60, 20)
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    ax_m.legend(loc="lower left", fontsize=8)
    ax_m.set_title(f"Closed-loop position response: omega_nc = {design.omega_nc_rad_s / (2 * math.pi):.1f} Hz, "
                   f"omega_h = {w_h / (2 * math.pi):.1f} Hz, zeta_h = {zs:.3f}", fontsize=10)
    return fig


def servo_step_figure(design: Any, pid: Any) -> Figure:
    """Step responses of the three-state and PID loops for the stated reference step
    (the paper's Fig. 11b), in mm against ms."""
    servo = design.servo
    horizon = max(8.0 * design.settling_time_s, 1.2 * min(pid.settling_time_s, 1.0))
    t = np.linspace(0.0, horizon, 4000)
    step_mm = design.reference_step_m * 1e3
    fig = Figure(figsize=(8.0, 4.5), layout="constrained")
    ax = fig.subplots()
    y3 = lti.step_response(*design.closed_loop(), t) * step_mm
    yp = pid.step(servo, t) * step_mm
    ax.plot(t * 1e3, y3, "C0-", label=f"three-state: overshoot {design.overshoot_pct:.1f} %, "
            f"settling {design.settling_time_s * 1e3:.1f} ms")
    ax.plot(t * 1e3, yp, "C1--", label=f"PID: overshoot {pid.overshoot_pct:.1f} %, "
            f"settling {pid.settling_time_s * 1e3:.1f} ms")
    ax.axhline(step_mm, color="k", lw=0.6)
    ax.axhspan(step_mm * 0.98, step_mm * 1.02, color="k", alpha=0.06, label="2 % band")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("piston position [mm]")
    ax.set_title(f"Step response to a {step_mm:g} mm reference step", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return fig


def flow_tracking_figure(study: Any) -> Figure:
    """Acceleration tracking with and without h(p_L), one panel a frequency (Fig. 8)."""
    n = len(study.tones)
    cols = 2 if n > 1 else 1
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(10.0, 3.2 * rows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    for ax, tone in zip(axes, study.tones):
        t_ms = tone.t_s * 1e3
        ax.plot(t_ms, tone.reference_accel_m_s2, "k:", lw=1.0, label="reference r''")
        ax.plot(t_ms, tone.accel_uncompensated_m_s2, "C3-", lw=1.0,
                label=f"without h(p_L): THD {tone.thd_uncompensated_pct:.2f} %")
        ax.plot(t_ms, tone.accel_compensated_m_s2, "C0-", lw=1.0,
                label=f"with h(p_L): THD {tone.thd_compensated_pct:.2f} %")
        ax.set_title(f"{tone.frequency_hz:g} Hz, amplitude {tone.amplitude_m * 1e3:.2f} mm", fontsize=10)
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("acceleration [m/s^2]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    for ax in axes[n:]:
        ax.set_visible(False)
    fig.suptitle(f"Acceleration tracking under a load holding p_L at {study.load_pressure_ratio:g} p_s "
                 f"({study.load_force_n / 1e3:.2f} kN)", fontsize=11)
    return fig


def flow_distortion_figure(study: Any) -> Figure:
    """Acceleration THD per frequency with and without compensation (Fig. 9)."""
    f = np.array([t.frequency_hz for t in study.tones])
    x = np.arange(len(f))
    fig = Figure(figsize=(7.0, 4.0), layout="constrained")
    ax = fig.subplots()
    ax.bar(x - 0.2, [t.thd_uncompensated_pct for t in study.tones], 0.4, color="C3", label="without h(p_L)")
    ax.bar(x + 0.2, [t.thd_compensated_pct for t in study.tones], 0.4, color="C0", label="with h(p_L)")
    ax.set_xticks(x, [f"{v:g}" for v in f])
    ax.set_xlabel("reference frequency [Hz]")
    ax.set_ylabel("acceleration THD [%]")
    ax.set_title("Acceleration distortion, harmonics 2-10", fontsize=10)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def stability_map_figure(smap: Any) -> Figure:
    """zeta_d against kappa = k_e/k_d: the eq. 54 curve, the frequency-domain boundary, the
    contact boundaries (ideal and hydraulic servo) and the design over its k_e range."""
    s = smap.spec
    fig = Figure(figsize=(8.0, 5.2), layout="constrained")
    ax = fig.subplots()
    ax.loglog(smap.kappa, smap.eq54, "k-", label="eq. 54 bound: (sqrt(1+kappa) - 1)/2")
    ax.loglog(smap.kappa, smap.frequency, "C0--", label="eq. 53 frequency-domain boundary (exact)")
    ax.loglog(smap.kappa, smap.contact_ideal, "C2-.", label="contact kept, ideal servo (eq. 52)")
    if np.any(np.isfinite(smap.contact_hydraulic)):
        ax.loglog(smap.kappa_servo, smap.contact_hydraulic, "C3o-", ms=4,
                  label="contact kept, hydraulic three-state servo")
    z = s.b_d / (2.0 * math.sqrt(s.m_d * s.k_d))
    k_lo, k_hi = s.k_e_min / s.k_d, s.k_e_max / s.k_d
    ax.plot([k_lo, k_hi], [z, z], color="C1", lw=4, solid_capstyle="butt",
            label=f"design: zeta_d = {z:.3g} over k_e = {s.k_e_min:.3g} to {s.k_e_max:.3g}")
    ax.set_xlabel("kappa = k_e / k_d [1]")
    ax.set_ylabel("zeta_d = b_d / (2 sqrt(m_d k_d)) [1]")
    ax.set_title(f"Contact stability, axis {s.axis}: m_d = {s.m_d:g}, k_d = {s.k_d:g}, "
                 f"b_e = {s.b_e:g}, m_e = {s.m_e:g} (SI); pass = above a curve", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return fig


def force_error_map_figure(fmap: Any, *, stated: tuple[float, float] | None = None) -> Figure:
    """Steady-state force error (eq. 63) over the estimate errors dx_e and dk_e."""
    fig = Figure(figsize=(7.5, 5.2), layout="constrained")
    ax = fig.subplots()
    x_mm = fmap.dx_e_m * 1e3
    y_pct = fmap.dk_e_n_per_m / fmap.k_e_n_per_m * 100.0
    vmax = float(np.max(np.abs(fmap.e_ss_n)))
    cs = ax.contourf(x_mm, y_pct, fmap.e_ss_n, levels=21, cmap="RdBu_r", vmin=-vmax, vmax=vmax)
    ax.contour(x_mm, y_pct, fmap.e_ss_n, levels=[0.0], colors="k", linewidths=1.0)
    fig.colorbar(cs, ax=ax, label="steady-state force error e_ss [N]")
    if stated is not None:
        ax.plot(stated[0] * 1e3, stated[1] / fmap.k_e_n_per_m * 100.0, "k*", ms=12, label="stated estimates")
        ax.legend(fontsize=8, loc="upper right")
    ax.set_xlabel("position estimate error dx_e = x_e - x_e~ [mm]")
    ax.set_ylabel("stiffness estimate error dk_e / k_e [%]")
    ax.set_title(f"Eq. 63: k_e = {fmap.k_e_n_per_m:g} N/m, k_d = {fmap.k_d_n_per_m:g} N/m, "
                 f"f_r = {fmap.f_r_n:g} N", fontsize=10)
    return fig


def adaptive_figure(run: Any) -> Figure:
    """Force, k_e~, x_e~ and V(t), adaptive against the non-adaptive baseline (Figs. 14-16)."""
    a, b = run.adaptive, run.baseline
    t = a.t_s
    fig = Figure(figsize=(10.0, 8.0), layout="constrained")
    (ax_f, ax_k), (ax_x, ax_v) = fig.subplots(2, 2, sharex=True)
    ax_f.plot(t, b["force_n"], "C7-", lw=1.0, label="baseline (fixed estimates)")
    ax_f.plot(t, a["force_n"], "C0-", lw=1.2, label="adaptive")
    ax_f.axhline(run.model.f_r, color="k", ls=":", lw=1.0, label="f_r")
    ax_f.set_ylabel("contact force f [N]")
    ax_f.legend(fontsize=8)
    ax_k.plot(t, a.k_e_n_per_m, "k:", lw=1.0, label="true k_e")
    ax_k.plot(t, a["k_e_estimate_n_per_m"], "C0-", label="estimate k_e~")
    ax_k.set_ylabel("stiffness [N/m]")
    ax_k.legend(fontsize=8)
    ax_x.plot(t, a.x_e_m * 1e3, "k:", lw=1.0, label="true x_e")
    ax_x.plot(t, a["x_e_estimate_m"] * 1e3, "C0-", label="estimate x_e~")
    ax_x.plot(t, a["x_m"] * 1e3, "C1-", lw=0.8, alpha=0.7, label="connector x")
    ax_x.set_ylabel("position [mm] (origin: start of the force loop)")
    ax_x.set_xlabel("time [s]")
    ax_x.legend(fontsize=8)
    v = np.maximum(a["lyapunov"], 1e-12)
    ax_v.semilogy(t, v, "C0-")
    ax_v.set_ylabel("Lyapunov function V (eq. 71) [N^2 s]")
    ax_v.set_xlabel("time [s]")
    for ax in (ax_f, ax_k, ax_x, ax_v):
        ax.grid(True, alpha=0.3)
    s = run.scenario
    fig.suptitle(f"Adaptive impedance, scenario '{s.name}', {run.model.servo_name} servo: "
                 f"gamma1 = {run.model.adaptive.gamma1:g}, gamma2 = {run.model.adaptive.gamma2:g}", fontsize=11)
    return fig
