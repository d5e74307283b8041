"""The flow compensation's deadband, derived from the declared sensor noise.

The compensation h(p_L) of eqs. 22-23 takes the branch sqrt(p_s/(p_s - p_L)) or
sqrt(p_s/(p_s + p_L)) with the sign of the valve command. Held still, that command is the LVDT
noise through the leg observers and the three-state law (``noise_path``): zero-mean,
RMS sigma_u. A branch switch on every sign change rectifies it into a mean command
(h+ - h-) sigma_u / sqrt(2 pi) that grows with p_L -- a negative flow-pressure coefficient that
undamps the legs (the section 5 rig, at rest with 2.2 um of LVDT noise, oscillated at ~20 Hz and
stopped on 402 N of plate force in 0.47 s).

``laws.hydraulic.valve.FlowCompensation`` therefore acts only on the part of the command beyond a
deadband d (its docstring), and d = NOISE_DEADBAND_SIGMA sigma_u, sigma_u the largest RMS valve
command over the proven workspace at the declared LVDT noise, but never below the plant's
``[compensation] deadband_fraction`` u_max (the pressure transducers' own guard). At 3 sigma the
rectified bias is phi(3) - 3 Q(3) = 3.8e-4 of sigma_u times (h+ - h-), 1/1000 of the sign switch's
(``FlowCompensation.noise_flow_v``); 0.27 % of the noise samples reach the correction at all.
The section 5 rig at rest holds with 3 sigma_u (0.59 V) and not with 1.5 sigma_u (0.3 V).
check-gains re-derives d from the stored plant and gains with the coupled proof
(``coupled.compensation_deadband``; without it only its bounds, ``hydraulic.compensation_deadband``).
"""

from __future__ import annotations

import functools
from dataclasses import replace
from typing import Any

import numpy as np

from .coupled import section_model
from .noise_path import noise_paths, path_options
from .sampled import runtime_sampling
from .workspace import prove_workspace

NOISE_DEADBAND_SIGMA = 3.0
"""k of d = k sigma_u [1]."""


def command_rms_v(plant: Any, h: Any) -> float:
    """The largest RMS valve command over the proven workspace at ``[sensors] lvdt_noise_m`` [V]
    (NaN when the sampled loop is unstable somewhere: coupled.damping fails that file)."""
    return _command_rms(plant, replace(h, compensation_deadband_v=0.0))


@functools.lru_cache(maxsize=8)
def _command_rms(plant: Any, h: Any) -> float:
    res = prove_workspace(plant, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=h.decoupling,
                          omega_h_rad_s=h.omega_h_rad_s, zeta_h=h.zeta_h, k_sh=h.k_sh,
                          observer_pole=h.observer_pole)
    observer, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, plant, h.observer_pole)
    poses = np.array([r.pose for r in res.records])
    # the valve command's covariance is the loop's alone; asked with the plate filter and the
    # accelerometer as check-gains' noise path asks it (verify.noise), the two share one solve
    s = plant.sensors
    opts = path_options(dt, anti_alias_hz=s.force_filter_hz,
                        accel_noise_m_s2=s.accel_noise_m_s2 if s.front_accelerometer else None,
                        accel_scale_error=s.accel_scale_error)
    paths = noise_paths(section_model(plant, h), poses, observer, dt, stack=res.stack, **opts)
    worst = max(float(np.max(p.command_v_per_m)) for p in paths)
    return worst * plant.sensors.lvdt_noise_m if np.isfinite(worst) else float("nan")


def derived_deadband_v(plant: Any, h: Any) -> float:
    """d = max(NOISE_DEADBAND_SIGMA sigma_u, deadband_fraction u_max) [V] for a gain file's
    [hydraulic] section ``h`` on ``plant`` (the floor alone for an uncompensated design, or when
    sigma_u is not finite)."""
    floor = plant.compensation.deadband_fraction * plant.valve.input_max_v
    if not h.compensated:
        return floor
    s = command_rms_v(plant, h)
    return max(floor, NOISE_DEADBAND_SIGMA * s) if np.isfinite(s) else floor


def with_derived_deadband(plant: Any, h: Any) -> Any:
    """``h`` with ``compensation_deadband_v`` = :func:`derived_deadband_v`."""
    return replace(h, compensation_deadband_v=float(derived_deadband_v(plant, h)))


__all__ = ["NOISE_DEADBAND_SIGMA", "command_rms_v", "derived_deadband_v", "with_derived_deadband"]
