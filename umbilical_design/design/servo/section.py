"""The gain file's [hydraulic] section of a three-state design: its gains and evidence, with the
flow compensation's deadband derived from the declared noise (``design.coupled.deadband``)."""

from __future__ import annotations

from ...gainfile.sections import HydraulicSection
from ...plant.file import Plant
from ..coupled.deadband import with_derived_deadband
from .three_state import ThreeStateDesign

__all__ = ["hydraulic_section_from_design"]


def hydraulic_section_from_design(design: ThreeStateDesign, plant: Plant, *, decoupling: str | None = None,
                                  observer_pole: float | None = None) -> HydraulicSection:
    """The [hydraulic] section of a :class:`~umbilical_design.design.servo.three_state.ThreeStateDesign`
    (``decoupling``: the runtime's leg law, ``laws.platform.decoupling``; default the plant's ``[design]``;
    ``observer_pole``: the leg observer's z-plane pole, default the plant's ``[runtime]`` starting value)."""
    s = design.servo
    return with_derived_deadband(plant, HydraulicSection(
        cylinder_model=s.cylinder_model, compensated=s.compensated,
        omega_h_rad_s=float(s.omega_h_rad_s), zeta_h=float(s.zeta_h), k_sh=float(s.k_sh),
        omega_nc_rad_s=float(design.omega_nc_rad_s),
        observer_pole=float(plant.runtime.observer_pole if observer_pole is None else observer_pole),
        k_df=float(design.k_df),
        k_vf=float(design.k_vf), k_af=float(design.k_af),
        poles_re=tuple(float(p.real) for p in design.poles),
        poles_im=tuple(float(p.imag) for p in design.poles),
        routh_stable=bool(design.routh_stable), bandwidth_rad_s=float(design.bandwidth_rad_s),
        overshoot_pct=float(design.overshoot_pct), rise_time_s=float(design.rise_time_s),
        settling_time_s=float(design.settling_time_s),
        reference_step_m=float(design.reference_step_m),
        peak_command_v=float(design.peak_command_v), input_max_v=plant.valve.input_max_v,
        compensation_guard_fraction=plant.compensation.guard_fraction,
        compensation_deadband_v=plant.compensation.deadband_fraction * plant.valve.input_max_v,
        decoupling=plant.design.decoupling if decoupling is None else decoupling))
