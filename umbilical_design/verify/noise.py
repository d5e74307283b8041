"""check-gains' noise path: the declared LVDT noise (``[sensors]``) through the runtime's sampled
coupled loop -- leg observers, three-state law, leg law D(q), valves, platform -- to the force
plate's residual (``dynamics.noise_path``), held against the contact gate and the force limit.

``coupled.plate_noise``: NOISE_SIGMA_MARGIN times the RMS magnitude of the inertial force
residual the noise leaves on the plate (what the runtime's force screen compares with
``[limits] contact_force_limit_n`` in every phase) must stay under that limit, and the same
multiple of the Fx residual as the contact gate sees it (through ``[runtime] contact_filter_s``)
under ``[runtime] contact_gate_n``; the largest tolerable LVDT noise is reported.
``runtime.contact_gate``: that gate below the force task f_r (``[adaptive] desired_force_n``: a
gate above it would never see the docking's contact). Imports numpy only (no SciPy: check-gains'
start-up).
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from ..design.coupled.workspace import describe_offset
from .coupled import CoupledCheck, _model

__all__ = ["noise_checks", "noise_verdict_for"]


def noise_verdict_for(gf: Any):
    """The :class:`~umbilical_design.design.coupled.noise_verdict.NoiseVerdict` of a gain file with
    [hydraulic], [adaptive], [limits] and [runtime] (the rig's [sensors] from its [plant] copy)."""
    rt = gf.runtime if gf.runtime is not None else gf.plant.runtime
    return _verdict(gf.plant, gf.hydraulic, float(rt.contact_gate_n), float(gf.limits.contact_force_limit_n),
                    float(rt.contact_filter_s))


@functools.lru_cache(maxsize=8)
def _verdict(plant: Any, h: Any, gate_n: float, limit_n: float, filter_s: float):
    from ..design.coupled.noise_verdict import noise_verdict
    from ..design.coupled.sampled import runtime_sampling
    from ..design.coupled.workspace import prove_workspace

    res = prove_workspace(plant, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=h.decoupling,
                          omega_h_rad_s=h.omega_h_rad_s, zeta_h=h.zeta_h, k_sh=h.k_sh,
                          observer_pole=h.observer_pole)
    observer, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, plant, h.observer_pole)
    poses = np.array([r.pose for r in res.records])
    s = plant.sensors
    return noise_verdict(_model(plant, h), poses, observer, dt, stack=res.stack, lvdt_noise_m=s.lvdt_noise_m,
                         plate_noise_n=s.force_noise_n,
                         gate_n=gate_n, force_limit_n=limit_n,
                         force_period=max(1, int(round(plant.rates.servo_hz / plant.rates.force_hz))),
                         contact_filter_s=filter_s, anti_alias_hz=s.force_filter_hz,
                         accel_noise_m_s2=s.accel_noise_m_s2 if s.front_accelerometer else None,
                         accel_scale_error=s.accel_scale_error)


def noise_checks(gf: Any) -> list[CoupledCheck]:
    """``runtime.contact_gate`` and ``coupled.plate_noise`` of a gain file (empty without
    [hydraulic], [adaptive] or [limits])."""
    if gf.hydraulic is None or gf.adaptive is None or gf.limits is None:
        return []
    rt = gf.runtime if gf.runtime is not None else gf.plant.runtime
    f_r = float(gf.adaptive.desired_force_n)
    out = [CoupledCheck("runtime.contact_gate", rt.contact_gate_n < f_r, rt.contact_gate_n, f_r,
                        f"the approach's contact gate {rt.contact_gate_n:g} N (on Fx through {rt.contact_filter_s * 1e3:g} ms) "
                        f"must lie below the force task f_r = {f_r:g} N")]
    v = noise_verdict_for(gf)
    if not np.isfinite(v.residual_norm_n):
        return out          # an unstable sampled loop: coupled.damping fails it (as coupled.command_noise)
    k = v.sigma_margin
    ok = v.gate_ok and v.limit_ok
    where = describe_offset(v.worst_offset)
    verdict = "holds" if ok else ("FAILS: " + " and ".join(
        w for w, bad in (("the contact gate", not v.gate_ok), ("the force limit", not v.limit_ok)) if bad))
    return [*out, CoupledCheck(
        "coupled.plate_noise", ok, [k * v.gate_residual_n, k * v.residual_norm_n], [v.gate_n, v.force_limit_n],
        f"{v.summary()} (worst at {where}; {k:g} sigma; the residual the model leaves while moving, and the "
        f"force loop closed around it, are coupled.plate_loop's): {verdict}")]
