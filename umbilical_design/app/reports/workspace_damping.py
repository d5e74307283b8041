"""The coupled platform's least damping at every workspace pose check-gains proves (eq. 14,
``verify.coupled``): the continuous loop's and the sampled one's (the runtime's 500 Hz loop with
its leg observer), the requirement, and the worst pose -- the pose and the number
``coupled.damping`` judges.

``workspace_damping_data`` returns the numbers (from the same cached proof the gate runs,
``dynamics.workspace.prove_workspace``); ``workspace_damping_plot`` draws them on one axes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["WorkspaceDampingData", "workspace_damping_data", "workspace_damping_plot"]


@dataclass(frozen=True)
class WorkspaceDampingData:
    """Per pose (grid order, shape (n,)): least damping ratio [1], continuous and sampled."""

    continuous: np.ndarray
    sampled: np.ndarray              # NaN where the sampled loop was not computed
    required: float
    worst_index: int
    worst_pose: str                  # the worst pose as an offset from home, in words

    @property
    def least(self) -> float:
        """The least of both over every pose: the number ``coupled.damping`` judges."""
        return float(np.nanmin(np.concatenate([self.continuous, self.sampled])))


def workspace_damping_data(gf: Any) -> WorkspaceDampingData:
    """The proof over ``[plant.workspace]`` of the file's [hydraulic] gains."""
    from ...design.coupled.workspace import describe_offset, prove_workspace

    h, plant = gf.hydraulic, gf.plant
    res = prove_workspace(plant, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=h.decoupling,
                          omega_h_rad_s=h.omega_h_rad_s, zeta_h=h.zeta_h, k_sh=h.k_sh,
                          observer_pole=h.observer_pole)
    cont = np.array([r.least_damping for r in res.records])
    samp = np.array([np.nan if r.sampled_least_damping is None else r.sampled_least_damping for r in res.records])
    home = res.records[0].pose
    return WorkspaceDampingData(continuous=cont, sampled=samp, required=res.required_min_damping,
                                worst_index=res.worst_index, worst_pose=describe_offset(res.worst.pose - home))


def workspace_damping_plot(data: WorkspaceDampingData, ax: Any) -> None:
    """Least damping ratio [1] against the pose number, both loops, the requirement, the worst."""
    k = np.arange(len(data.continuous))
    ax.plot(k, data.continuous, "o", ms=2.5, color="C0", label="continuous loop")
    ax.plot(k, data.sampled, "s", ms=2.5, color="C1", label="sampled loop (500 Hz, leg observer): judged")
    ax.axhline(data.required, color="C3", lw=1.0, label=f"required ≥ {data.required:g}")
    i = data.worst_index
    ax.plot([i], [data.least], "x", ms=10, mew=2, color="k",
            label=f"worst {data.least:.3f} at pose {i} ({data.worst_pose})")
    ax.set_xlabel("workspace pose number (grid order; 0 = home)")
    ax.set_ylabel("least damping ratio ζ [1]")
    ax.set_ylim(0.0, max(float(np.nanmax(data.continuous)), data.required) * 1.15)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(f"Coupled platform over {len(k)} workspace poses (eq. 14)", fontsize=9)
