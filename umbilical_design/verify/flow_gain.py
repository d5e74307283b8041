"""check-gains' ``coupled.flow_gain``: the coupled loop with the single-rod legs' own flow gain.

The coupled proof (``coupled.damping``) gives each leg the symmetric law's small-signal flow gain,
k_q sqrt((p_s -+ p_L) / rho) averaged over the two directions (eq. 20). A single-rod leg fed by a
four-way valve responds more strongly: a spool step feeds both chambers through their own lands,
and the rod side's smaller volume stiffens the force's response to flow as much as to motion --
1.27 times the symmetric law's at mid-stroke for a 0.54 area ratio -- and the gain differs by the
direction the leg moves (the land drops p_s - p1 and p1 - p_r at the holding pressures;
``dynamics.legs.LegModel.single_rod_gain_factor``, the law of ``sim.world``'s legs exactly).
The three-state loop loses damping as its flow gain grows: on the section 5 rig a design proven
at 0.218 as sampled had a 1.37x gain unstable at 68 rad/s, and its approach (every leg extending:
1.4-1.5x) limit-cycled at ~11 Hz into the valves' saturation (simulate-docking --scenario
following: valves saturated, a safe stop).

This check re-runs the sampled coupled loop (``dynamics.workspace.analyse_workspace``, the runtime's
observer and leg law) over the ``[workspace]`` grid three times: every leg extending, every leg
retracting, and the directions' mean (an oscillation through null); with flow compensation fitted
each leg's land factor is at least 1 (its regime beyond the deadband). The least damping over the
three must meet ``[workspace] min_coupled_damping``. Imports numpy only.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from ..design.coupled.workspace import describe_offset
from .coupled import CoupledCheck

__all__ = ["FLOW_CASES", "flow_gain_check", "flow_gain_cases", "section_flow_gain_check"]

FLOW_CASES = ("extend", "retract", "mean")
PROOF_FLOW_DIRECTION = "mean"
"""The flow direction of the coupled proof's single-rod legs (``legs.LegModel``'s default for the
asymmetric cylinder): that case is the proof itself."""


def flow_gain_check(gf: Any) -> CoupledCheck:
    """``coupled.flow_gain`` of a gain file with a [hydraulic] section."""
    return section_flow_gain_check(gf.plant, gf.hydraulic)


def section_flow_gain_check(plant: Any, h: Any) -> CoupledCheck:
    """``coupled.flow_gain`` of a ``[plant]`` copy and a ``[hydraulic]`` section (both frozen: the
    last few verdicts are kept by value)."""
    return _flow_gain_check(plant, h)


def flow_gain_cases(plant: Any, h: Any) -> dict:
    """{case: WorkspaceResult} of the sampled coupled loop with the single-rod flow gains.

    The cases differ from the coupled proof's loop (``dynamics.workspace.prove_workspace``) in
    the legs' flow gain only, and its 'mean' is the proof's own: the proof (kept by value) is
    reused for it, and its open loops (``PoseStack``) for the others, only the flow-gain block
    rewritten (``dynamics.workspace.with_flow_gain``)."""
    from ..design.coupled.coupled import CoupledModel
    from ..laws.platform.decoupling import LegSpaceDecoupling
    from ..design.coupled.sampled import runtime_sampling
    from ..design.coupled.workspace import analyse_workspace, prove_workspace, with_flow_gain

    base = prove_workspace(plant, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=h.decoupling,
                           omega_h_rad_s=h.omega_h_rad_s, zeta_h=h.zeta_h, k_sh=h.k_sh,
                           observer_pole=h.observer_pole)
    sampled = (*runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, plant, h.observer_pole),
               plant.workspace.compute_delay_ticks)
    dec = (LegSpaceDecoupling(plant, omega_nom_rad_s=h.omega_h_rad_s, k_sh=h.k_sh)
           if h.decoupling == "leg-space-mass" else None)
    out = {}
    for case in FLOW_CASES:
        model = CoupledModel(plant, (h.k_df, h.k_vf, h.k_af), cylinder_model="asymmetric", compensated=h.compensated,
                             valve_dynamics=True, decoupling=dec, flow_direction=case)
        if case == PROOF_FLOW_DIRECTION:
            out[case] = base
        else:
            out[case] = analyse_workspace(plant, (model.k_df, model.k_vf, model.k_af), model=model, sampled=sampled,
                                          stack=with_flow_gain(base.stack, model))
    return out


@functools.lru_cache(maxsize=8)
def _flow_gain_check(plant: Any, h: Any) -> CoupledCheck:
    res = flow_gain_cases(plant, h)
    need = plant.workspace.min_coupled_damping
    per = {}
    for case, r in res.items():
        i = int(np.argmin([min(x.least_damping, x.sampled_least_damping) for x in r.records]))
        rec = r.records[i]
        per[case] = (min(rec.least_damping, rec.sampled_least_damping), rec)
    case = min(per, key=lambda c: per[c][0])
    z, rec = per[case]
    home = res[case].records[0].pose
    pole = rec.sampled_worst_pole if rec.sampled_least_damping <= rec.least_damping else rec.worst_pole
    summary = ", ".join(f"{c} {per[c][0]:.3g}" for c in FLOW_CASES)
    ok = bool(z >= need)
    return CoupledCheck(
        "coupled.flow_gain", ok, z, need,
        f"with the single-rod legs' own flow gain (legs extending, retracting, through null: {summary}) the "
        f"sampled coupled loop over {len(res[case].records)} poses keeps least damping {z:.4g} "
        f"({case}, at {describe_offset(rec.pose - home)}, pole {pole.real:.4g}{pole.imag:+.4g}j rad/s); "
        f"required >= {need:g}" + ("" if ok else (": UNSTABLE (a limit cycle)" if z < 0 else ": under-damped")))
