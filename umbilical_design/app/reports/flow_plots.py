"""The flow-compensation study's figures (paper Figs. 8-9)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ._figure import new_figure, quiet


@quiet
def flow_tracking_figure(study: Any) -> Figure:
    """Acceleration tracking with and without h(p_L), one column pair per frequency: the
    acceleration against the reference, and below it the tracking error a - r''. One legend
    for the whole figure, below the panels, so no curve is covered."""
    n = len(study.tones)
    cols = 2 if n > 1 else 1
    rows = math.ceil(n / cols)
    height = 4.6 * rows + 1.2
    fig = new_figure(10.5, height, left=0.08, right=0.98, top=1 - 0.75 / height, bottom=0.75 / height)
    outer = fig.add_gridspec(rows, cols, hspace=0.3, wspace=0.22)
    for i, tone in enumerate(study.tones):
        r, c = divmod(i, cols)
        inner = outer[r, c].subgridspec(2, 1, height_ratios=[1.6, 1.0], hspace=0.08)
        ax = fig.add_subplot(inner[0])
        ax_e = fig.add_subplot(inner[1], sharex=ax)
        t_ms = tone.t_s * 1e3
        ref = tone.reference_accel_m_s2
        ax.plot(t_ms, ref, "k:", lw=1.0)
        ax.plot(t_ms, tone.accel_uncompensated_m_s2, "C3-", lw=1.0)
        ax.plot(t_ms, tone.accel_compensated_m_s2, "C0-", lw=1.0)
        ax.set_title(f"{tone.frequency_hz:g} Hz, amplitude {tone.amplitude_m * 1e3:.2f} mm: THD "
                     f"{tone.thd_uncompensated_pct:.2f} % without, {tone.thd_compensated_pct:.2f} % with h(p_L)",
                     fontsize=9)
        ax.set_ylabel("acceleration [m/s^2]")
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelbottom=False)
        ax_e.plot(t_ms, tone.accel_uncompensated_m_s2 - ref, "C3-", lw=1.0)
        ax_e.plot(t_ms, tone.accel_compensated_m_s2 - ref, "C0-", lw=1.0)
        ax_e.axhline(0.0, color="k", lw=0.5)
        ax_e.set_ylabel("error a - r'' [m/s^2]")
        ax_e.set_xlabel("time [ms]")
        ax_e.grid(True, alpha=0.3)
    handles = [Line2D([], [], color="k", ls=":", label="reference r''"),
               Line2D([], [], color="C3", label="without h(p_L)"),
               Line2D([], [], color="C0", label="with h(p_L)")]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=9, frameon=False)
    fig.suptitle(f"Acceleration tracking under a load holding p_L at {study.load_pressure_ratio:g} p_s "
                 f"({study.load_force_n / 1e3:.2f} kN)\nthe tracking error at 20-30 Hz is mostly the closed loop's phase "
                 "lag, which h(p_L) does not remove; the distortion it removes dominates at 5-10 Hz", fontsize=10)
    return fig


@quiet
def flow_distortion_figure(study: Any) -> Figure:
    """Acceleration THD per frequency with and without compensation (Fig. 9), on a log scale
    with every bar labelled, so the compensated bars (tens of times smaller) stay readable."""
    f = np.array([t.frequency_hz for t in study.tones])
    x = np.arange(len(f))
    without = np.array([t.thd_uncompensated_pct for t in study.tones])
    with_ = np.array([t.thd_compensated_pct for t in study.tones])
    fig = new_figure(7.5, 4.6, left=0.11, right=0.97, top=0.9, bottom=0.12)
    ax = fig.subplots()
    floor = 10 ** math.floor(math.log10(max(min(np.min(with_), np.min(without)), 1e-6)) - 0.5)
    for off, vals, color, label in ((-0.2, without, "C3", "without h(p_L)"), (0.2, with_, "C0", "with h(p_L)")):
        bars = ax.bar(x + off, vals - floor, 0.4, bottom=floor, color=color, label=label)
        ax.bar_label(bars, labels=[f"{v:.2g} %" for v in vals], fontsize=8, padding=2)
    ax.set_yscale("log")
    ax.set_ylim(floor, 10 ** math.ceil(math.log10(max(np.max(without), np.max(with_))) + 0.3))
    ax.set_xticks(x, [f"{v:g}" for v in f])
    ax.set_xlabel("reference frequency [Hz]")
    ax.set_ylabel("acceleration THD [%] (log scale)")
    ax.set_title("Acceleration distortion, harmonics 2-10", fontsize=10)
    ax.grid(True, axis="y", which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    return fig
