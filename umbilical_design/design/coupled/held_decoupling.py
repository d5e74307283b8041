"""The coupled sampled loop with D(q) held between the runtime's refreshes.

The runtime checks the pose for a refresh of D every ``REFRESH_TICKS`` servo ticks and
recomputes D only when the pose has moved more than ``REFRESH_MOVE`` (1 mm, 2 mrad per axis)
since D was computed (``laws.platform.decoupling``). The worst staleness per axis is therefore
the threshold (just not crossed at one check) plus the motion over the ``REFRESH_TICKS``
periods to the next, at the reference's speed limits ([runtime] reference_speed_max_m_s,
rotation_speed_max_rad_s):

    delta_lin = REFRESH_MOVE[0] + v_max N T,    delta_ang = REFRESH_MOVE[1] + w_max N T.

The pose moves by at most that much over N T (20 ms), against the loop's slowest
time constant of tens of ms, so the loop is judged frozen at the pose (the proof's model) with
the valves' D computed at the pose offset by delta along each axis in either sense and along
the two full diagonals (14 offsets; the observers' input v = -K x^ does not depend on D).
:func:`held_decoupling_loss` gives the least damping of that loop on the proof's worst poses
against the proof's own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...laws.platform.decoupling import REFRESH_MOVE, REFRESH_TICKS

WORST_POSES = 5
"""The proof's grid poses (least sampled damping first) the held D is tried on."""


@dataclass(frozen=True)
class HeldDecoupling:
    """The sampled loop's least damping with D held, against the proof's (D at the pose)."""

    offset_m: float                 # delta_lin per axis [m]
    offset_rad: float               # delta_ang per axis [rad]
    proof_least_damping: float      # min over the poses tried, D at the pose
    held_least_damping: float       # min over the poses and offsets, D at the offset pose
    delay_ticks: int

    @property
    def loss(self) -> float:
        return self.proof_least_damping - self.held_least_damping

    def text(self) -> str:
        return (f"D(q) held between refreshes (up to {self.offset_m * 1e3:.3g} mm, {self.offset_rad * 1e3:.3g} mrad "
                f"per axis): least damping {self.held_least_damping:.4g} against {self.proof_least_damping:.4g} "
                f"with D at the pose (loss {self.loss:.2g}; compute delay {self.delay_ticks} tick(s))")


def held_offsets(plant) -> tuple[float, float]:
    """(delta_lin [m], delta_ang [rad]) per axis (module docstring)."""
    dt = 1.0 / plant.rates.servo_hz
    rt = plant.runtime
    return (REFRESH_MOVE[0] + rt.reference_speed_max_m_s * REFRESH_TICKS * dt,
            REFRESH_MOVE[1] + rt.rotation_speed_max_rad_s * REFRESH_TICKS * dt)


def held_decoupling_loss(plant, h, *, delay_ticks: int | None = None, poses: int = WORST_POSES) -> HeldDecoupling:
    """The least sampled damping with D held (module docstring) for the gain file's
    [hydraulic] ``h`` on ``plant``, on the ``poses`` worst of the proof's grid; ``delay_ticks``:
    the compute delay (default ``[workspace] compute_delay_ticks``)."""
    from .coupled import least_damping, section_model
    from .sampled import runtime_sampling, sampled_matrices
    from .workspace import analyse_workspace, prove_workspace

    delay = plant.workspace.compute_delay_ticks if delay_ticks is None else int(delay_ticks)
    cm = section_model(plant, h)
    observer, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, plant, h.observer_pole)
    if delay == plant.workspace.compute_delay_ticks:            # the proof itself (kept by value)
        res = prove_workspace(plant, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=h.decoupling,
                              omega_h_rad_s=h.omega_h_rad_s, zeta_h=h.zeta_h, k_sh=h.k_sh,
                              observer_pole=h.observer_pole)
    else:
        res = analyse_workspace(plant, (h.k_df, h.k_vf, h.k_af), model=cm, sampled=(observer, dt, delay))
    order = np.argsort([r.sampled_least_damping for r in res.records])[:poses]
    lin, ang = held_offsets(plant)
    steps = np.concatenate([np.eye(6), -np.eye(6), np.ones((1, 6)), -np.ones((1, 6))]) * np.array([lin] * 3 + [ang] * 3)
    proof, held = np.inf, np.inf
    for i in order:
        pose = res.records[i].pose
        a, bp, _, _, j, _, d = cm.pose_matrices(pose)
        proof = min(proof, float(res.records[i].sampled_least_damping))
        if d is None:                   # no decoupling: nothing held
            continue
        ds = np.array([cm.decoupling.matrix(pose + s) for s in steps])
        n = len(ds)
        big = sampled_matrices(cm, np.repeat(a[None], n, 0), np.repeat(bp[None], n, 0), np.repeat(j[None], n, 0),
                               ds, observer, dt, delay_ticks=delay)
        for m in big:
            held = min(held, least_damping(np.log(np.linalg.eigvals(m).astype(complex)) / dt))
    return HeldDecoupling(offset_m=lin, offset_rad=ang, proof_least_damping=proof,
                          held_least_damping=proof if held == np.inf else held, delay_ticks=delay)
