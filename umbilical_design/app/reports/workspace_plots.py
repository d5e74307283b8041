"""Maps of the coupled platform over the workspace (``dynamics.study``): one figure per slice,
six panels -- least coupled damping, per-leg omega_h (lowest and highest leg), lowest platform
natural frequency, stroke margin, gravity load. ``matplotlib.figure.Figure`` only (no pyplot)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from matplotlib.figure import Figure

_AXIS = (("x", "mm", 1e3), ("y", "mm", 1e3), ("z", "mm", 1e3),
         ("roll", "deg", 180 / math.pi), ("pitch", "deg", 180 / math.pi), ("yaw", "deg", 180 / math.pi))
_PANELS = (("least_damping", "least coupled damping ratio [1]", 1.0),
           ("omega_h_min_rad_s", "lowest leg omega_h [Hz]", 1 / (2 * math.pi)),
           ("omega_h_max_rad_s", "highest leg omega_h [Hz]", 1 / (2 * math.pi)),
           ("lowest_platform_frequency_rad_s", "lowest platform natural frequency [Hz]", 1 / (2 * math.pi)),
           ("stroke_margin_m", "least stroke margin [mm]", 1e3),
           ("load_pressure_ratio_max", "gravity load max |p_L|/p_s [1]", 1.0))


def workspace_slice_figure(study: Any, sl: Any) -> Figure:
    """One slice's six maps; the declared minimum damping is drawn as a contour."""
    fig = Figure(figsize=(13, 7.5), layout="constrained")
    (nu, uu, su), (nv, uv, sv) = _AXIS[sl.axes[0]], _AXIS[sl.axes[1]]
    need = study.grid.required_min_damping
    for k, (key, label, scale) in enumerate(_PANELS):
        ax = fig.add_subplot(2, 3, k + 1)
        z = sl.maps[key] * scale
        mesh = ax.pcolormesh(sl.u * su, sl.v * sv, z.T, shading="auto", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=label)
        if key == "least_damping" and np.min(sl.maps[key]) < need < np.max(sl.maps[key]):
            ax.contour(sl.u * su, sl.v * sv, sl.maps[key].T, levels=[need], colors="red", linewidths=1.5)
        ax.set_xlabel(f"{nu} offset from home [{uu}]")
        ax.set_ylabel(f"{nv} offset from home [{uv}]")
        ax.set_title(label.split(" [")[0], fontsize=9)
    fig.suptitle(f"coupled platform, {sl.name} slice (other coordinates at home); red: required damping {need:g}")
    return fig
