"""The docking run's figures, analogues of paper Figs. 19 and 20: position tracking per axis,
the relative motion error with the §5.3 thresholds (10 mm; 7 mm within 150 mm of the port),
and the interaction force with the criterion (Fig. 20c: 150 N) and the safe-stop limit. Every
curve is the simulation's truth but the force the runtime judged; the phases are shaded."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ._figure import new_figure, quiet

__all__ = ["docking_error_figure", "docking_force_figure", "docking_position_figure"]

_PHASE_COLOURS = {1: "#e8f0fb", 2: "#fdebd3", 3: "#e3f4e1", 4: "#f1e6f7", 5: "#fbdada"}
_PHASE_NAMES = {0: "preparation", 1: "approach", 2: "docking", 3: "following", 4: "returning", 5: "safe stop"}
_EVERY = 5   # plot one tick in five (the force rate at 500 Hz)


def _shade_phases(ax, t: np.ndarray, phase: np.ndarray, *, label: bool) -> None:
    """Shade each stretch of one phase (preparation left white)."""
    if t.size == 0:
        return
    edges = np.flatnonzero(np.diff(phase)) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [len(t) - 1]])
    seen = set()
    for a, b in zip(starts, ends):
        p = int(phase[a])
        if p in _PHASE_COLOURS:
            ax.axvspan(t[a], t[b], color=_PHASE_COLOURS[p], lw=0,
                       label=_PHASE_NAMES[p] if label and p not in seen else None)
            seen.add(p)


def _series(run: Any):
    d = run.data[::_EVERY]
    c = {name: d[:, i] for i, name in enumerate(run.columns)}
    return c["t_s"], c["phase"], c


@quiet
def docking_position_figure(run: Any) -> Figure:
    """The port (the target simulator) and the connector per axis, relative to home [mm]
    (Figs. 19a,b and 20a), and the runtime's port estimate."""
    t, phase, c = _series(run)
    fig = new_figure(8.0, 7.0, left=0.11, top=0.93, bottom=0.08, hspace=0.35)
    axes = fig.subplots(3, 1, sharex=True)
    for i, (ax, axis) in enumerate(zip(axes, "xyz")):
        _shade_phases(ax, t, phase, label=i == 0)
        h = run.home[i]
        ax.plot(t, (c[f"port_{axis}_m"] - h) * 1e3, color="tab:blue", lw=1.2, label="port (target)")
        ax.plot(t, (c[f"port_estimate_{axis}_m"] - h) * 1e3, color="tab:cyan", lw=0.6, alpha=0.8,
                label="port, runtime's estimate")
        ax.plot(t, (c[f"{axis}_m"] - h) * 1e3, color="tab:red", lw=1.0, label="connector")
        ax.plot(t, (c[f"ref_{axis}_m"] - h) * 1e3, color="0.3", lw=0.6, ls="--", label="reference")
        ax.set_ylabel(f"{axis} from home [mm]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=4, loc="upper left", frameon=False)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{run.scenario.name}: position tracking (Figs. 19a,b / 20a)", fontsize=10)
    return fig


@quiet
def docking_error_figure(run: Any) -> Figure:
    """The relative error (port minus connector) in y and z [mm] with the §5.3 thresholds, and
    the distance to the port along x [mm] (Fig. 20b)."""
    t, phase, c = _series(run)
    lim = run.limits
    fig = new_figure(8.0, 6.0, left=0.11, top=0.92, bottom=0.09, hspace=0.3)
    ax, ax_x = fig.subplots(2, 1, sharex=True)
    _shade_phases(ax, t, phase, label=True)
    ax.plot(t, (c["port_y_m"] - c["y_m"]) * 1e3, color="tab:green", lw=1.0, label="e_y")
    ax.plot(t, (c["port_z_m"] - c["z_m"]) * 1e3, color="tab:purple", lw=1.0, label="e_z")
    for v, style in ((lim.tracking_error_far_m, "-"), (lim.tracking_error_near_m, ":")):
        ax.axhline(v * 1e3, color="k", lw=0.8, ls=style, label=f"threshold {v * 1e3:g} mm")
        ax.axhline(-v * 1e3, color="k", lw=0.8, ls=style)
    if run.converged_index is not None:
        ax.axvline(run.col("t_s")[run.converged_index], color="tab:olive", lw=0.8, label="converged")
    ax.set_ylim(-4 * lim.tracking_error_far_m * 1e3, 4 * lim.tracking_error_far_m * 1e3)
    ax.set_ylabel("relative error [mm]")
    ax.legend(fontsize=7, ncol=4, loc="upper right", frameon=False)
    ax.grid(alpha=0.3)
    _shade_phases(ax_x, t, phase, label=False)
    ax_x.plot(t, (c["port_x_m"] - c["x_m"]) * 1e3, color="tab:blue", lw=1.0, label="port x - connector x")
    ax_x.axhline(lim.near_distance_m * 1e3, color="k", lw=0.8, ls=":", label=f"{lim.near_distance_m * 1e3:g} mm")
    ax_x.axhline(0.0, color="0.5", lw=0.6)
    ax_x.set_ylabel("distance along x [mm]")
    ax_x.set_xlabel("time [s]")
    ax_x.legend(fontsize=7, loc="upper right", frameon=False)
    ax_x.grid(alpha=0.3)
    fig.suptitle(f"{run.scenario.name}: relative motion error (Fig. 20b)", fontsize=10)
    return fig


@quiet
def docking_force_figure(run: Any) -> Figure:
    """The contact force on the connector (x, y, z), what the force plate measures along x
    (contact plus the inertial force of what is in front of it, Fig. 19c) and the contact force
    the runtime judged from it (|F|, the plate's inertial part taken out: the number its safe-stop
    limit holds) [N], with the run's criterion and the safe-stop limit (Fig. 20c)."""
    t, phase, c = _series(run)
    fig = new_figure(8.0, 4.5, left=0.11, top=0.9, bottom=0.12)
    ax = fig.subplots(1, 1)
    _shade_phases(ax, t, phase, label=True)
    ax.plot(t, c["plate_fx_n"], color="0.5", lw=0.8, label="force plate F_x, raw")
    for axis, colour in (("x", "tab:red"), ("y", "tab:green"), ("z", "tab:purple")):
        ax.plot(t, c[f"contact_f{axis}_n"], color=colour, lw=1.0, label=f"contact F_{axis}")
    if "judged_fx_n" in c:           # what the runtime's screen held to the safe-stop limit
        judged = np.sqrt(c["judged_fx_n"] ** 2 + c["judged_fy_n"] ** 2 + c["judged_fz_n"] ** 2)
        ax.plot(t, judged, color="k", lw=0.9, label="|F| judged by the runtime (compensated)")
    crit, limit = run.scenario.force_criterion_n, run.limits.contact_force_limit_n
    ax.axhline(crit, color="k", lw=0.8, ls="--", label=f"criterion +-{crit:g} N")
    ax.axhline(-crit, color="k", lw=0.8, ls="--")
    ax.axhline(limit, color="tab:red", lw=0.8, ls=":", label=f"safe-stop limit {limit:g} N")
    ax.axhline(-limit, color="tab:red", lw=0.8, ls=":")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force [N]")
    ax.legend(fontsize=7, ncol=4, loc="upper left", frameon=False)
    ax.grid(alpha=0.3)
    fig.suptitle(f"{run.scenario.name}: interaction force (Figs. 19c / 20c)", fontsize=10)
    return fig
