"""The perturbed truth of one sample: the rig as its plant file states it, with the sampled
parameters applied (:mod:`.parameters` says what each one perturbs).

The gain file is never touched: a sample evaluates the STORED gains, the runtime's stored
models (its observer, its decoupling matrix built from the nominal plant) and its stored
limits on this truth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..plant.file import Plant
from .parameters import BY_NAME


@dataclass(frozen=True)
class Truth:
    """One sample's truth.

    Attributes
    ----------
    index
        The sample's index in the sweep.
    values
        Every parameter of :data:`~.parameters.PARAMETERS` (the nominal value where the
        dispersion file leaves it out).
    plant
        The perturbed rig.
    servo_mass_factor
        True moving mass over the nominal one: the single-axis servo inside the impedance loop
        and the adaptive run carries the design mass times this (the legs share the body).
    noise_seed
        Seed of the sample's sensor noise.
    """

    index: int
    values: dict[str, float]
    plant: Plant
    servo_mass_factor: float
    noise_seed: int

    def __getitem__(self, name: str) -> float:
        return self.values[name]


def _six(m: np.ndarray) -> tuple[float, ...]:
    return (float(m[0, 0]), float(m[1, 1]), float(m[2, 2]), float(m[0, 1]), float(m[0, 2]), float(m[1, 2]))


def _shift(mass: float, d: np.ndarray) -> np.ndarray:
    """Parallel-axis term m (|d|^2 I - d d^T) [kg m^2]."""
    return mass * (float(d @ d) * np.eye(3) - np.outer(d, d))


def perturbed_body(body: Any, *, platform_mass: float, payload_mass: float, inertia: float) -> Any:
    """``[body]`` with the whole body's mass and inertia scaled by ``platform_mass`` (uniform
    density), then the front part's mass and inertia by ``payload_mass`` (the total mass, centre
    of gravity and inertia about it following by the parallel-axis theorem), then the inertias
    by ``inertia``."""
    from ..plant.sections.body import inertia_matrix

    m, c = body.mass_kg * platform_mass, np.array(body.cog_m)
    i_body = inertia_matrix(body.inertia_kg_m2) * platform_mass
    mf, cf = body.front_mass_kg * platform_mass, np.array(body.front_cog_m)
    i_front = inertia_matrix(body.front_inertia_kg_m2) * platform_mass
    dm = (payload_mass - 1.0) * mf
    m_new = m + dm
    c_new = (m * c + dm * cf) / m_new
    i_new = i_body + _shift(m, c - c_new) + (payload_mass - 1.0) * i_front + _shift(dm, cf - c_new)
    return replace(body, mass_kg=m_new, cog_m=tuple(float(v) for v in c_new),
                   inertia_kg_m2=_six(i_new * inertia), front_mass_kg=mf * payload_mass,
                   front_inertia_kg_m2=_six(i_front * payload_mass * inertia))


def perturbed_plant(nominal: Plant, values: dict[str, float]) -> Plant:
    """The rig with every plant-side parameter of ``values`` applied (the others -- port,
    noise, sway, latency -- the evaluations read from the :class:`Truth` directly).

    Raises
    ------
    ParameterError
        When the perturbed rig is not a physical one (named by the plant's own checks).
    """
    v = {name: values.get(name, p.nominal) for name, p in BY_NAME.items()}
    cyl = replace(nominal.cylinder,
                  internal_leakage_m3_per_s_pa=nominal.cylinder.internal_leakage_m3_per_s_pa * v["internal_leakage_factor"],
                  external_leakage_m3_per_s_pa=v["external_leakage_m3_per_s_pa"],
                  viscous_friction_n_s_per_m=nominal.cylinder.viscous_friction_n_s_per_m * v["viscous_friction_factor"])
    fluid = replace(nominal.fluid, bulk_modulus_pa=nominal.fluid.bulk_modulus_pa * v["bulk_modulus_factor"])
    valve = replace(nominal.valve, natural_frequency_hz=nominal.valve.natural_frequency_hz * v["valve_frequency_factor"])
    body = perturbed_body(nominal.body, platform_mass=v["platform_mass_factor"], payload_mass=v["payload_mass_factor"],
                          inertia=v["platform_inertia_factor"])
    k = v["port_stiffness_factor"]
    e = nominal.environment
    env = replace(e, stiffness_min=tuple(x * k for x in e.stiffness_min),
                  stiffness_max=tuple(x * k for x in e.stiffness_max),
                  stiffness_nominal=tuple(x * k for x in e.stiffness_nominal))
    return nominal.replace(cylinder=cyl, fluid=fluid, valve=valve, body=body, environment=env)


def make_truth(nominal: Plant, index: int, values: dict[str, float], noise_seed: int) -> Truth:
    """The :class:`Truth` of sample ``index`` with the sampled ``values``."""
    full = {name: float(values.get(name, p.nominal)) for name, p in BY_NAME.items()}
    plant = perturbed_plant(nominal, full)
    factor = plant.body.mass_kg / nominal.body.mass_kg
    if not (math.isfinite(factor) and factor > 0):      # pragma: no cover - guarded by the parameter ranges
        factor = 1.0
    return Truth(index=int(index), values=full, plant=plant, servo_mass_factor=factor, noise_seed=int(noise_seed))


__all__ = ["Truth", "make_truth", "perturbed_body", "perturbed_plant"]
