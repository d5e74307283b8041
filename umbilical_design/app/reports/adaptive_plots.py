"""The adaptive-impedance figure (paper Figs. 14-16)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import LogLocator, NullFormatter

from ._figure import new_figure, quiet


def _tidy_log_axis(ax, values: np.ndarray) -> None:
    """Whole decades from below the least to above the largest value, labelled only there."""
    lo = 10.0 ** math.floor(math.log10(float(np.min(values))))
    hi = 10.0 ** math.ceil(math.log10(float(np.max(values))))
    if hi <= lo * 10:
        hi = lo * 100
    ax.set_ylim(lo, hi)
    ax.yaxis.set_major_locator(LogLocator(base=10.0, numticks=12))
    ax.yaxis.set_minor_locator(LogLocator(base=10.0, subs=np.arange(2, 10), numticks=12))
    ax.yaxis.set_minor_formatter(NullFormatter())


def _legend_on_top(ax) -> None:
    """The legend in one row in a band added above the curves, so it covers none of them."""
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + 0.22 * (hi - lo))
    ax.legend(fontsize=7.5, loc="upper left", ncol=3, frameon=False)


@quiet
def adaptive_figure(run: Any) -> Figure:
    """Force, k_e~, x_e~ and V(t), adaptive against the non-adaptive baseline (Figs. 14-16).
    A stiffness step is marked on every panel, and the panels say what it does to the
    estimates and to V."""
    a, b = run.adaptive, run.baseline
    s, model = run.scenario, run.model
    t = a.t_s
    fig = new_figure(11.0, 8.6, left=0.075, right=0.98, top=0.905, bottom=0.07, hspace=0.18, wspace=0.2)
    (ax_f, ax_k), (ax_x, ax_v) = fig.subplots(2, 2, sharex=True)
    ax_f.plot(t, b["force_n"], "C7-", lw=1.0, label="baseline (fixed estimates)")
    ax_f.plot(t, a["force_n"], "C0-", lw=1.2, label="adaptive")
    ax_f.axhline(run.model.f_r, color="k", ls=":", lw=1.0, label="f_r")
    ax_f.set_ylabel("contact force f [N]")
    _legend_on_top(ax_f)
    ax_k.plot(t, a.k_e_n_per_m, "k:", lw=1.0, label="true k_e")
    ax_k.plot(t, a["k_e_estimate_n_per_m"], "C0-", label="estimate k_e~")
    ax_k.set_ylabel("stiffness [N/m]")
    stepped = s.stiffness_step_factor != 1.0 and s.stiffness_step_time_s < s.duration_s
    _legend_on_top(ax_k)
    ax_x.plot(t, a.x_e_m * 1e3, "k:", lw=1.0, label="true x_e")
    ax_x.plot(t, a["x_e_estimate_m"] * 1e3, "C0-", label="estimate x_e~")
    ax_x.plot(t, a["x_m"] * 1e3, "C1-", lw=0.8, alpha=0.7, label="connector x")
    ax_x.set_ylabel("position [mm] (origin: start of the force loop)")
    ax_x.set_xlabel("time [s]")
    _legend_on_top(ax_x)
    v = np.maximum(a["lyapunov"], 1e-12)
    ax_v.semilogy(t, v, "C0-")
    _tidy_log_axis(ax_v, v)
    ax_v.set_ylabel("Lyapunov function V (eq. 71) [N^2 s]")
    ax_v.set_xlabel("time [s]")
    for ax in (ax_f, ax_k, ax_x, ax_v):
        ax.grid(True, alpha=0.3)
    if stepped:
        ts = s.stiffness_step_time_s
        for ax in (ax_f, ax_k, ax_x, ax_v):
            ax.axvline(ts, color="C3", lw=0.8, ls="--")
        ax_k.text(0.2, 0.45, f"k_e x {s.stiffness_step_factor:g} at {ts:g} s. A steady contact force gives one\n"
                  "equation for two unknowns (no persistent excitation): the\n"
                  "estimator restores f = f_r by moving x_e~, not k_e~, so\n"
                  "k_e~ stays near its old value; f = k_e (x - x_e) still holds.",
                  transform=ax_k.transAxes, fontsize=8, va="center",
                  bbox={"boxstyle": "round", "fc": "white", "ec": "0.7", "alpha": 0.9})
        ax_v.text(0.02, 0.5, f"V jumps at {ts:g} s because the truth (k_e, k_e x_e) it is\n"
                  "measured against jumps, not the estimate; eq. 73 only\n"
                  "promises V does not rise in contact with a fixed environment.",
                  transform=ax_v.transAxes, fontsize=8, va="center",
                  bbox={"boxstyle": "round", "fc": "white", "ec": "0.7", "alpha": 0.9})
    dt_ms = model.dt_s * 1e3
    fig.suptitle(f"Adaptive impedance, scenario '{s.name}': {model.servo_name} position servo, force loop and "
                 f"estimator at dt = {dt_ms:g} ms ({1.0 / model.dt_s:g} Hz)\n"
                 f"gamma1 = {model.adaptive.gamma1:g}, gamma2 = {model.adaptive.gamma2:g}; m_d = {model.m_d:g} kg, "
                 f"b_d = {model.b_d:g} N s/m, k_d = {model.k_d:g} N/m", fontsize=10.5)
    return fig
