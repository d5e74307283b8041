"""check-gains on the coupled platform: the stored gains re-run on eq. 14's platform over the
stored plant's ``[workspace]`` grid (``dynamics.workspace``), as check records.

The loop is the rig as built: single-rod leg stiffness at each leg's extension, gravity's
operating point, the valve's dynamics, the flow compensation and the leg law (``decoupling``)
as ``[hydraulic]`` states. A file
whose gains are stable per leg but not on the platform fails ``coupled.damping``, naming the
pose and the pole. Imports numpy only.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..design.coupled.decay import DECAY_REQUIREMENT
from ..design.coupled.workspace import describe_offset


def _time_constant_text(sigma: float) -> str:
    return "none: the pole grows" if sigma <= 0 else ("0 s" if sigma == float("inf") else f"{1e3 / sigma:.4g} ms")


@dataclass(frozen=True)
class CoupledCheck:
    """One criterion (the fields of ``verify.Check``)."""

    name: str
    ok: bool
    value: Any
    limit: Any
    message: str


def coupled_model(gf: Any):
    """The coupled loop the runtime runs for a gain file: single-rod legs, the valve's dynamics,
    ``[hydraulic]``'s compensation and its ``decoupling`` law."""
    return _model(gf.plant, gf.hydraulic)


def _model(plant: Any, h: Any):
    from ..design.coupled.coupled import section_model

    return section_model(plant, h)


def coupled_checks(gf: Any) -> list[CoupledCheck]:
    """The coupled-platform criteria of a gain file with a [hydraulic] section.

    They depend on the file's ``[plant]`` copy and ``[hydraulic]`` section only (both frozen,
    compared by value), so the last few verdicts are kept: a second check of an equal design in
    the same process -- design's own verification after place-poles, the runtime's activation
    after check-gains, a test's variants of the other sections -- costs nothing. The workspace
    proof itself is shared with place-poles (``dynamics.workspace.prove_workspace``)."""
    return list(_coupled_checks(gf.plant, gf.hydraulic))


@functools.lru_cache(maxsize=8)
def _coupled_checks(plant: Any, h: Any) -> tuple[CoupledCheck, ...]:
    from ..design.coupled.sampled import command_noise_gain, runtime_sampling
    from ..design.coupled.workspace import prove_workspace

    res = prove_workspace(plant, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=h.decoupling,
                          omega_h_rad_s=h.omega_h_rad_s, zeta_h=h.zeta_h, k_sh=h.k_sh,
                          observer_pole=h.observer_pole)
    sampling = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, plant, h.observer_pole)
    home = res.records[0].pose
    out = []
    margins = [r.stroke_margin_m for r in res.records]
    i = int(np.argmin(margins))
    out.append(CoupledCheck(
        "coupled.reach", margins[i] >= 0.0, margins[i], 0.0,
        f"every one of the {len(res.records)} workspace poses keeps its legs in the stroke (least margin "
        f"{margins[i] * 1e3:.1f} mm at {describe_offset(res.records[i].pose - home)})" if margins[i] >= 0 else
        f"the workspace pose {describe_offset(res.records[i].pose - home)} puts a leg "
        f"{-margins[i] * 1e3:.1f} mm beyond its stroke"))
    w = res.worst
    z, need = res.min_least_damping, res.required_min_damping
    lo, hi = res.modal_mass_range_kg()
    pole = f"{w.damping_pole.real:.4g}{w.damping_pole.imag:+.4g}j rad/s"
    which = "sampled with the leg observer" if (w.sampled_least_damping is not None
                                                 and w.sampled_least_damping < w.least_damping) else "continuous"
    cont = min(r.least_damping for r in res.records)
    samp = min(r.sampled_least_damping for r in res.records)
    out.append(CoupledCheck(
        "coupled.damping", bool(z >= need), z, need,
        f"coupled loop over {len(res.records)} workspace poses (modal masses {lo:.0f}-{hi:.0f} kg; least damping "
        f"{cont:.3g} continuous, {samp:.3g} as the runtime samples it with its leg observer): least "
        f"{z:.4g} at {describe_offset(w.pose - home)}, pole {pole} ({which}); required >= {need:g}"
        + ("" if z >= need else (": UNSTABLE" if z < 0 else ": under-damped"))))
    if h.decoupling == "leg-space-mass" and z >= 0:
        from ..design.coupled.held_decoupling import held_decoupling_loss

        held = held_decoupling_loss(plant, h)
        out.append(CoupledCheck(
            "coupled.held_decoupling", bool(held.held_least_damping >= need), held.held_least_damping, need,
            f"the runtime's {held.text()}; required >= {need:g}"))
    # every pole decays at sigma_min at least (design.coupled.decay): a slow real pole has
    # damping 1 and passes the line above however close to instability it sits
    sigma, sigma_min = res.min_decay_rate_rad_s, res.required_min_decay_rate_rad_s
    slow = res.records[res.slowest_index]
    out.append(CoupledCheck(
        "coupled.decay_rate", bool(sigma >= sigma_min), sigma, sigma_min,
        f"slowest pole of the coupled loop over {len(res.records)} workspace poses (continuous and sampled, "
        f"-ln|z|/T) decays at {sigma:.4g} rad/s (time constant {_time_constant_text(sigma)}) at "
        f"{describe_offset(slow.pose - home)}; required >= {sigma_min:.4g} rad/s ({DECAY_REQUIREMENT})"
        + ("" if sigma >= sigma_min else (": UNSTABLE" if sigma < 0 else ": too slow"))))
    # the command budget through D: at a reference step on one leg the legs are at rest and
    # u = D v, so the per-leg peak command (hydraulic.peak_command_v, re-derived above) reaches
    # the valves scaled by at most max |D_ij| over the grid
    peak_d = res.decoupling_peak_entry
    peak_u = h.peak_command_v * peak_d
    out.append(CoupledCheck(
        "coupled.command_range", peak_u <= h.input_max_v, peak_u, h.input_max_v,
        f"a {h.reference_step_m * 1e3:g} mm step on one leg commands up to {peak_u:.4g} V on the platform "
        f"(per-leg peak {h.peak_command_v:.4g} V x largest decoupling entry {peak_d:.3g}), range +-{h.input_max_v:g} V"))
    if z >= 0:                     # the noise a stable loop passes on (an unstable one failed above)
        noise = command_noise_gain(_model(plant, h), w.pose, *sampling)
        out.append(CoupledCheck(
            "coupled.command_noise", bool(np.isfinite(noise)), noise, float("inf"),
            f"at the worst pose, 1 um RMS of LVDT noise on every leg gives {noise * 1e3 * 1e-6:.3g} mV RMS on the "
            f"valves (the coupled sampled loop with its observers and the leg law '{h.decoupling}')"))
    ratio = max(float(np.max(np.abs(r.load_pressure_ratio))) for r in res.records)
    limit = 1.0 - plant.compensation.guard_fraction
    out.append(CoupledCheck(
        "coupled.gravity_load", ratio < limit, ratio, limit,
        f"gravity's load pressure |p_L|/p_s reaches {ratio:.3g} over the workspace; the valve and the guarded "
        f"compensation hold it below {limit:g}"))
    return tuple(out)
