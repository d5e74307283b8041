"""Whether a docking run's safe stop holds: how far the reference moved after the stop, in all
and over the run's last ``REST_WINDOW_S``, and whether the port carried the connector then
(latched, or the guide pins' tips in the bores), for ``DockingRun``'s ``reference_held``."""

from __future__ import annotations

import numpy as np

from ..runtime.transitions import AT_HOME

__all__ = ["AT_HOME", "REST_WINDOW_S", "reference_after_stop"]

REST_WINDOW_S = 1.0
"""A safe stop's reference is held when it moves less than ``runtime.transitions.AT_HOME`` (1 mm:
the rest the runtime itself counts as home, a speed under 1 mm/s) over the run's last this long
[s]: the stop's deceleration (and, with the pin engaged and unlatched, its withdrawal) is over
within the first half of the ``sim.docking_job.SAFE_STOP_HOLD_S`` = 2 s hold."""


def reference_after_stop(data: np.ndarray, columns: tuple, stop_t_s: float,
                         chamfer_depth_m: float | None) -> dict | None:
    """The reference's travel after a safe stop at ``stop_t_s`` [s] (x, y, z path length [m]):
    ``travel_m`` in all, ``last_s_m`` over the run's last :data:`REST_WINDOW_S`; ``latched`` at
    the stop, and ``pins_in_bores`` (the pins' depth past the port's face beyond
    ``chamfer_depth_m``). ``data`` is a run's time series with these ``columns``
    (``docking_result.COLUMNS``). None for a run that ends before the window has passed.

    Examples
    --------
    >>> cols = ("t_s", "ref_x_m", "ref_y_m", "ref_z_m", "latched", "pin_depth_m")
    >>> t = np.arange(0.0, 3.0, 0.5)
    >>> d = np.c_[t, np.minimum(t, 1.0) * 0.01, 0 * t, 0 * t, 0 * t, 0 * t - 0.01]
    >>> r = reference_after_stop(d, cols, 0.5, 0.005)
    >>> round(r["travel_m"], 6), r["last_s_m"], r["latched"], r["pins_in_bores"]
    (0.005, 0.0, False, False)
    """
    col = columns.index
    t = data[:, col("t_s")]
    k0 = int(np.searchsorted(t, stop_t_s - 1e-9))
    k1 = int(np.searchsorted(t, t[-1] - REST_WINDOW_S - 1e-9))
    if k1 < k0 or k0 >= len(t):
        return None
    i = col("ref_x_m")
    step = np.linalg.norm(np.diff(data[k0:, i:i + 3], axis=0), axis=1)
    return {"t_s": float(stop_t_s), "travel_m": float(np.sum(step)), "last_s_m": float(np.sum(step[k1 - k0:])),
            "latched": bool(data[k0, col("latched")] > 0.5),
            "pins_in_bores": bool(chamfer_depth_m is not None and data[k0, col("pin_depth_m")] > chamfer_depth_m)}
