"""``coupled.compensation_deadband``: the stored flow-compensation deadband against the one the
noise derives (``design.coupled.deadband``: d = NOISE_DEADBAND_SIGMA sigma_u of the declared LVDT
noise's valve command over the proven workspace, never below the plant's floor)."""

from __future__ import annotations

from typing import Any

from ..design.coupled.deadband import NOISE_DEADBAND_SIGMA, derived_deadband_v


def deadband_checks(gf: Any) -> list:
    """``coupled.compensation_deadband``: the stored ``[hydraulic] compensation_deadband_v``
    against :func:`derived_deadband_v` (1e-6 relative), with the coupled proof (the noise path
    costs what it does)."""
    from .coupled import CoupledCheck

    h = gf.hydraulic
    if h is None:
        return []
    d = derived_deadband_v(gf.plant, h)
    ok = abs(h.compensation_deadband_v - d) <= 1e-6 * max(abs(d), 1e-12)
    return [CoupledCheck("coupled.compensation_deadband", ok, h.compensation_deadband_v, d,
                         f"the flow compensation's deadband {h.compensation_deadband_v:.4g} V against "
                         f"{NOISE_DEADBAND_SIGMA:g} sigma of the declared LVDT noise's valve command "
                         f"(floor: the plant's [compensation] deadband_fraction): {d:.4g} V")]
