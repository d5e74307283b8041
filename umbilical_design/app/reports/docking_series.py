"""The docking proof's time series (paper Figs. 19-20 analogues): the force the runtime judged
against its safe-stop limit beside the raw force-plate reading and the true contact force
against the proof's criterion, and the y, z tracking errors against §5.3's thresholds.

``docking_force_data`` / ``docking_error_data`` take a ``sim.docking_result.DockingRun`` and
return the numbers, with the peak and maximum the run's criteria judge;
``docking_force_plot`` / ``docking_error_plot`` draw them on one axes each.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["DockingErrorData", "DockingForceData", "docking_error_data", "docking_error_plot",
           "docking_force_data", "docking_force_plot"]

EVERY = 5
"""Draw one servo tick in five (the 100 Hz force rate at 500 Hz); the peaks are taken over every tick."""


@dataclass(frozen=True)
class DockingForceData:
    """Forces [N] against time [s] (every :data:`EVERY`-th tick)."""

    t_s: np.ndarray
    judged_norm_n: np.ndarray        # |F| the runtime's screen held to the limit (plate less its inertia)
    plate_fx_n: np.ndarray           # the plate's raw x reading (contact + inertia + weight)
    contact_norm_n: np.ndarray       # |F| of the true contact
    judged_peak_n: float             # over every tick
    contact_peak_n: float            # the run's peak_contact_force (its criterion)
    safe_stop_limit_n: float         # [limits] contact_force_limit_n
    criterion_n: float               # the scenario's force criterion (Fig. 20c)


def docking_force_data(run: Any) -> DockingForceData:
    c = {n: i for i, n in enumerate(run.columns)}
    d = run.data
    judged = np.linalg.norm(d[:, c["judged_fx_n"]:c["judged_fz_n"] + 1], axis=1)
    contact = np.linalg.norm(d[:, c["contact_fx_n"]:c["contact_fz_n"] + 1], axis=1)
    return DockingForceData(t_s=d[::EVERY, c["t_s"]], judged_norm_n=judged[::EVERY],
                            plate_fx_n=d[::EVERY, c["plate_fx_n"]], contact_norm_n=contact[::EVERY],
                            judged_peak_n=float(np.nanmax(judged)), contact_peak_n=float(run.contact["peak_n"]),
                            safe_stop_limit_n=float(run.limits.contact_force_limit_n),
                            criterion_n=float(run.scenario.force_criterion_n))


def docking_force_plot(data: DockingForceData, ax: Any) -> None:
    """The three forces and the two limit lines; force [N] against time [s]."""
    ax.plot(data.t_s, data.plate_fx_n, color="0.6", lw=0.7, label="force plate F_x, raw (with inertia)")
    ax.plot(data.t_s, data.contact_norm_n, color="C0", lw=2.0, alpha=0.6,
            label=f"|F| true contact: peak {data.contact_peak_n:.1f} N")
    ax.plot(data.t_s, data.judged_norm_n, color="C3", lw=0.9,
            label=f"|F| the runtime judged (compensated): peak {data.judged_peak_n:.1f} N")
    ax.axhline(data.safe_stop_limit_n, color="C3", ls=":", lw=1.0,
               label=f"safe-stop limit on the judged |F|: {data.safe_stop_limit_n:g} N")
    ax.axhline(data.criterion_n, color="k", ls="--", lw=0.8, label=f"proof criterion on the contact: {data.criterion_n:g} N")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force [N]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower left", ncol=2)
    ax.set_title("Docking: interaction force (Figs. 19c / 20c analogues)", fontsize=9)


@dataclass(frozen=True)
class DockingErrorData:
    """True relative errors e = port − connector in y, z [m] against time [s], over the run;
    the judged window (convergence to the pins' touch) and its maxima per threshold."""

    t_s: np.ndarray
    e_y_m: np.ndarray
    e_z_m: np.ndarray
    window_s: tuple[float, float] | None   # (convergence, end of the tracking), None: never converged
    far_m: float
    near_m: float
    maxima_m: dict                         # run.threshold_excess(): {axis: {"far", "near"}}


def docking_error_data(run: Any) -> DockingErrorData:
    t = run.col("t_s")
    _, ey, ez = run.errors
    i = run.converged_index
    _, b = run.tracking_window
    window = None if i is None or b <= i else (float(t[i]), float(t[b - 1]))
    return DockingErrorData(t_s=t[::EVERY], e_y_m=ey[::EVERY], e_z_m=ez[::EVERY], window_s=window,
                            far_m=float(run.limits.tracking_error_far_m), near_m=float(run.limits.tracking_error_near_m),
                            maxima_m=run.threshold_excess())


def docking_error_plot(data: DockingErrorData, ax: Any) -> None:
    """e_y, e_z [mm] against time [s], the judged window shaded, ±10 mm and ±7 mm thresholds."""
    if data.window_s is not None:
        ax.axvspan(*data.window_s, color="C2", alpha=0.12, lw=0, label="judged: convergence to the pins' touch")
    ax.plot(data.t_s, data.e_y_m * 1e3, color="C2", lw=1.0, label="e_y")
    ax.plot(data.t_s, data.e_z_m * 1e3, color="C4", lw=1.0, label="e_z")
    for v, ls, what in ((data.far_m, "-", "far"), (data.near_m, ":", "within 150 mm")):
        ax.axhline(v * 1e3, color="k", lw=0.8, ls=ls, label=f"±{v * 1e3:g} mm ({what})")
        ax.axhline(-v * 1e3, color="k", lw=0.8, ls=ls)
    worst = max((m for a in data.maxima_m.values() for m in a.values() if m is not None), default=None)
    if worst is not None:
        ax.plot([], [], " ", label=f"largest judged |e|: {worst * 1e3:.2f} mm")
    ax.set_ylim(-3.0 * data.far_m * 1e3, 3.0 * data.far_m * 1e3)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("relative error, port − connector [mm]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower right", ncol=2)
    ax.set_title("Docking: tracking error in y and z (Fig. 20b analogue)", fontsize=9)
