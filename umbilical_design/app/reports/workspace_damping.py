"""The coupled platform's least damping and slowest decay at every workspace pose check-gains
proves (eq. 14, ``verify.coupled``): the continuous loop's and the sampled one's (the runtime's
500 Hz loop with its leg observer), the requirement, and the worst pose -- the pose and the number
``coupled.damping`` and ``coupled.decay_rate`` judge.

``workspace_damping_data`` / ``workspace_decay_data`` return the numbers (from the same cached
proof the gate runs, ``design.coupled.workspace.prove_workspace``); the ``*_plot`` functions draw
them on one axes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["WorkspaceDampingData", "WorkspaceDecayData", "workspace_damping_data", "workspace_damping_plot",
           "workspace_decay_data", "workspace_decay_plot"]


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


@dataclass(frozen=True)
class WorkspaceDecayData:
    """Per pose (grid order, shape (n,)): the slowest pole's decay rate -Re(s) [rad/s], continuous
    and sampled (-ln|z|/T)."""

    continuous: np.ndarray
    sampled: np.ndarray              # NaN where the sampled loop was not computed
    required: float                  # sigma_min [rad/s]
    worst_index: int
    worst_pose: str

    @property
    def least(self) -> float:
        """The least of both over every pose: the number ``coupled.decay_rate`` judges."""
        return float(np.nanmin(np.concatenate([self.continuous, self.sampled])))


def _proof(gf: Any):
    from ...design.coupled.workspace import prove_workspace

    h, plant = gf.hydraulic, gf.plant
    return prove_workspace(plant, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=h.decoupling,
                           omega_h_rad_s=h.omega_h_rad_s, zeta_h=h.zeta_h, k_sh=h.k_sh,
                           observer_pole=h.observer_pole)


def workspace_decay_data(gf: Any) -> WorkspaceDecayData:
    """The slowest pole's decay rate per pose of the proof of the file's [hydraulic] gains."""
    from ...design.coupled.workspace import describe_offset

    res = _proof(gf)
    cont = np.array([-r.max_real_part_rad_s for r in res.records])
    samp = np.array([np.nan if r.sampled_decay_rate_rad_s is None else r.sampled_decay_rate_rad_s
                     for r in res.records])
    home = res.records[0].pose
    i = res.slowest_index
    return WorkspaceDecayData(continuous=cont, sampled=samp, required=res.required_min_decay_rate_rad_s,
                              worst_index=i, worst_pose=describe_offset(res.records[i].pose - home))


def workspace_decay_plot(data: WorkspaceDecayData, ax: Any) -> None:
    """Slowest decay rate [rad/s] against the pose number, both loops, sigma_min, the worst (log axis)."""
    k = np.arange(len(data.continuous))
    ax.semilogy(k, data.continuous, "o", ms=2.5, color="C0", label="continuous loop")
    ax.semilogy(k, data.sampled, "s", ms=2.5, color="C1", label="sampled loop (500 Hz, leg observer)")
    ax.axhline(data.required, color="C3", lw=1.0, label=f"required ≥ {data.required:.3g} rad/s (1 / watchdog_s)")
    i = data.worst_index
    ax.semilogy([i], [data.least], "x", ms=10, mew=2, color="k",
                label=f"slowest {data.least:.3g} rad/s at pose {i} ({data.worst_pose})")
    ax.set_xlabel("workspace pose number (grid order; 0 = home)")
    ax.set_ylabel("slowest pole's decay rate −Re(s) [rad/s]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(f"Coupled platform over {len(k)} workspace poses: decay rate (eq. 14)", fontsize=9)


def workspace_damping_data(gf: Any) -> WorkspaceDampingData:
    """The proof over ``[plant.workspace]`` of the file's [hydraulic] gains."""
    from ...design.coupled.workspace import describe_offset

    res = _proof(gf)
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
