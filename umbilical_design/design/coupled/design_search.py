"""Designing the shared per-leg three-state gains for the coupled platform ("the worst modal
mass" strategy): the runtime's law u = k_df (l_ref - l) - k_vf l' - k_af l'' is kept, one gain
set for all six legs, placed by eq. 43 (corrected) for a per-leg design mass m_l and an
omega_nc; the pair is chosen to give the widest omega_nc whose coupled loop keeps
``workspace.min_coupled_damping`` at every workspace pose -- in the continuous loop and in the
runtime's 500 Hz loop with its leg-state observer (``dynamics.sampled``) -- and whose per-leg
design meets place-poles' own limits. On the shipped rig: m_l = 800 kg, omega_nc = 0.3 omega_h
= 22.4 rad/s for 0.15 (the continuous loop alone would allow 37 rad/s, but the observer, built
on the per-leg model, mis-estimates l'' on the platform).

Why this and not the alternatives: the legs' modal masses span more than a decade (about
90-1 900 kg on the shipped rig), so the gains placed for 100 kg put the heavy modes beyond the
Routh limit (the per-leg loop stays stable only up to about 4 m_l). Gain scheduling with the
pose does not help -- the spread is between the modes at one pose, not between poses.
Decoupling through M_l(q) (``decoupling``; ``[design] decoupling = "leg-space-mass"``) makes
every mode the design mode: the shipped rig (examples/plant.toml) holds 0.15 at 124 rad/s with
m_l = 500 kg. This search is for the undecoupled law, at the price of a much lower omega_nc
(22 rad/s on the shipped rig: too slow for the impedance chain, whose contact verdict then
asks b_d ~ 15 kN s/m).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..servo.flow_gain import placed_servo_model
from ..servo.three_state import RigLimits, place_three_state
from ...plant.file import Plant
from .sampled import runtime_sampling
from .workspace import analyse_workspace


@dataclass(frozen=True)
class CoupledDesign:
    """The chosen (m_l, omega_nc / omega_h) and what it gives."""

    load_mass_kg: float
    omega_nc_ratio: float
    omega_nc_rad_s: float
    gains: tuple[float, float, float]
    min_least_damping: float
    worst_pose: list[float]
    modal_mass_range_kg: tuple[float, float]
    evaluated: int


def _screen_offsets(plant: Plant) -> np.ndarray:
    """Home and every corner of the workspace box (translations and rotations at their ends)."""
    w = plant.workspace
    lo = list(w.translation_min_m) + list(w.rotation_min_rad)
    hi = list(w.translation_max_m) + list(w.rotation_max_rad)
    corners = np.array(np.meshgrid(*[[a, b] for a, b in zip(lo, hi)], indexing="ij")).reshape(6, -1).T
    return np.vstack([np.zeros((1, 6)), corners])


def search_coupled_design(plant: Plant, *, masses_kg=None, ratios=None, margin: float = 0.01) -> CoupledDesign | None:
    """The widest omega_nc (m_l, ratio) pair whose coupled loop keeps the workspace's minimum
    damping (+ ``margin`` on the corner screen), proven on the full grid. None if none does."""
    masses = np.geomspace(100.0, 4000.0, 17) if masses_kg is None else np.asarray(masses_kg)
    ratios = np.linspace(0.3, 1.2, 19) if ratios is None else np.asarray(ratios)
    screen = _screen_offsets(plant)
    need = plant.workspace.min_coupled_damping
    limits = RigLimits.from_plant(plant)
    model = plant.design.cylinder_model
    candidates = []
    n = 0
    for m in masses:
        p_m = plant.replace(cylinder=dataclasses.replace(plant.cylinder, load_mass_kg=float(m)))
        servo = placed_servo_model(p_m, cylinder_model=model)
        for r in ratios:
            d = place_three_state(servo, omega_nc_rad_s=float(r) * servo.omega_h_rad_s, limits=limits)
            if d.violations:
                continue
            n += 1
            samp = (*runtime_sampling(servo.omega_h_rad_s, servo.zeta_h, servo.k_sh, plant, plant.runtime.observer_pole),
                    plant.workspace.compute_delay_ticks)
            res = analyse_workspace(p_m, d.gains, offsets=screen, sampled=samp)
            if res.min_least_damping >= need + margin:
                candidates.append((d.omega_nc_rad_s, float(m), float(r), d, samp))
    for w, m, r, d, samp in sorted(candidates, key=lambda c: c[:3], reverse=True):
        p_m = plant.replace(cylinder=dataclasses.replace(plant.cylinder, load_mass_kg=m))
        full = analyse_workspace(p_m, d.gains, sampled=samp)
        n += 1
        if full.ok:
            return CoupledDesign(load_mass_kg=m, omega_nc_ratio=r, omega_nc_rad_s=w, gains=d.gains,
                                 min_least_damping=full.min_least_damping, worst_pose=full.worst.pose.tolist(),
                                 modal_mass_range_kg=full.modal_mass_range_kg(), evaluated=n)
    return None


__all__ = ["CoupledDesign", "search_coupled_design"]
