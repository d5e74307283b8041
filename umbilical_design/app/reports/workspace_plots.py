"""Maps of the coupled platform over the workspace (``dynamics.study``): one figure per slice,
each through the grid's worst pose (marked), seven panels -- the least damping of the sampled
loop (the runtime's 500 Hz loop with its leg observer: the one the proof judges, with the
required damping as a contour) and of the continuous loop, each leg's hydraulic natural
frequency f_h = omega_h / 2 pi (lowest and highest leg), the lowest platform natural frequency,
the stroke margin and the gravity load. ``matplotlib.figure.Figure`` only (no pyplot)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ...design.coupled.workspace import describe_offset

_AXIS = (("x", "mm", 1e3), ("y", "mm", 1e3), ("z", "mm", 1e3),
         ("roll", "deg", 180 / math.pi), ("pitch", "deg", 180 / math.pi), ("yaw", "deg", 180 / math.pi))
_PANELS = (("sampled_least_damping", "least damping, sampled loop (judged) [1]", 1.0),
           ("least_damping", "least damping, continuous loop [1]", 1.0),
           ("omega_h_min_rad_s", "lowest leg f_h = omega_h/2pi [Hz]", 1 / (2 * math.pi)),
           ("omega_h_max_rad_s", "highest leg f_h = omega_h/2pi [Hz]", 1 / (2 * math.pi)),
           ("lowest_platform_frequency_rad_s", "lowest platform natural frequency [Hz]", 1 / (2 * math.pi)),
           ("stroke_margin_m", "least stroke margin [mm]", 1e3),
           ("load_pressure_ratio_max", "gravity load max |p_L|/p_s [1]", 1.0))
_DAMPING = ("sampled_least_damping", "least_damping")


def workspace_slice_figure(study: Any, sl: Any) -> Figure:
    """One slice's maps through the worst pose (x marker); the required damping as a red contour
    on both damping maps where it crosses them. A panel with no data (the sampled loop not
    computed) says so."""
    fig = Figure(figsize=(16, 7.5), layout="constrained")
    (nu, uu, su), (nv, uv, sv) = _AXIS[sl.axes[0]], _AXIS[sl.axes[1]]
    need = study.grid.required_min_damping
    wu, wv = sl.through[sl.axes[0]] * su, sl.through[sl.axes[1]] * sv
    for k, (key, label, scale) in enumerate(_PANELS):
        ax = fig.add_subplot(2, 4, k + 1)
        z = sl.maps[key] * scale
        ax.set_xlabel(f"{nu} offset from home [{uu}]")
        ax.set_ylabel(f"{nv} offset from home [{uv}]")
        ax.set_title(label.split(" [")[0], fontsize=9)
        if not np.any(np.isfinite(z)):
            ax.text(0.5, 0.5, "not computed", ha="center", va="center", transform=ax.transAxes)
            continue
        mesh = ax.pcolormesh(sl.u * su, sl.v * sv, z.T, shading="auto", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=label)
        if key in _DAMPING and np.nanmin(z) < need < np.nanmax(z):
            ax.contour(sl.u * su, sl.v * sv, z.T, levels=[need], colors="red", linewidths=1.5)
        ax.plot([wu], [wv], "x", color="red", ms=9, mew=2)
    fig.suptitle(f"coupled platform, {sl.name} slice through the grid's worst pose ({describe_offset(sl.through)}, "
                 f"marked x)\nleast damping there {study.grid.min_least_damping:.3g}, the proof's verdict (required >= "
                 f"{need:g}: red contour where a map crosses it)", fontsize=11)
    return fig
