"""The uncertain parameters a dispersion file may name: what each one perturbs, its unit and
the range its sampled values must lie in (declared once, here).

A ``*_factor`` parameter multiplies the nominal value (1 = the rig as its plant file states
it); every other parameter is an absolute SI value (its name carries the unit). The order of
:data:`PARAMETERS` is the order of the uniform variates drawn for each sample
(:mod:`.sampling`), so adding a parameter at the end never changes the others' draws.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class UncertainParameter:
    """One parameter a dispersion file may disperse.

    Attributes
    ----------
    name
        The key in the dispersion file's ``[parameters]`` table.
    unit
        ``"1"`` for a factor on the nominal value, else the SI unit of the absolute value.
    doc
        What it perturbs.
    low, high
        Accepted range of the sampled values (inclusive unless ``low_open`` / ``high_open``).
    nominal
        The value that leaves the rig as stated (1 for a factor, usually 0 for an absolute value).
    used_by
        The evaluations (:mod:`.criteria`) that read it.
    """

    name: str
    unit: str
    doc: str
    low: float
    high: float
    nominal: float
    used_by: tuple[str, ...]
    low_open: bool = False
    high_open: bool = False

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies in the accepted range."""
        if not math.isfinite(value):
            return False
        lo_ok = value > self.low if self.low_open else value >= self.low
        hi_ok = value < self.high if self.high_open else value <= self.high
        return lo_ok and hi_ok

    def range_text(self) -> str:
        """The accepted range as ``(0, 10]`` with the unit."""
        unit = "x nominal" if self.unit == "1" else self.unit
        return f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}{')' if self.high_open else ']'} {unit}"


_SERVO = ("coupled", "contact", "adaptive", "following", "docking")

PARAMETERS: tuple[UncertainParameter, ...] = (
    UncertainParameter("bulk_modulus_factor", "1", "effective bulk modulus beta_e (air, hoses, temperature)",
                       0.0, 10.0, 1.0, _SERVO, low_open=True),
    UncertainParameter("platform_mass_factor", "1", "the whole moving body: [body] mass, inertia and front mass "
                       "scaled together (uniform density)", 0.0, 10.0, 1.0, _SERVO, low_open=True),
    UncertainParameter("payload_mass_factor", "1", "the part in front of the force plate ([body] front mass and "
                       "inertia; the total mass, centre of gravity and inertia follow)", 0.0, 10.0, 1.0, _SERVO,
                       low_open=True),
    UncertainParameter("platform_inertia_factor", "1", "[body] inertia about the centre of gravity (and the "
                       "front part's), the masses unchanged", 0.0, 10.0, 1.0, ("coupled", "docking"), low_open=True),
    UncertainParameter("internal_leakage_factor", "1", "cross-piston leakage c_ic", 0.0, 1000.0, 1.0, _SERVO),
    UncertainParameter("external_leakage_m3_per_s_pa", "m^3/(s Pa)", "rod-seal leakage c_ec (absolute; the "
                       "shipped rig's is 0)", 0.0, 1e-9, 0.0, _SERVO),
    UncertainParameter("valve_frequency_factor", "1", "servo-valve natural frequency", 0.0, 10.0, 1.0,
                       ("coupled", "docking"), low_open=True),
    UncertainParameter("viscous_friction_factor", "1", "viscous friction B_p of piston and load", 0.0, 100.0, 1.0,
                       _SERVO),
    UncertainParameter("coulomb_friction_n", "N", "Coulomb (seal) friction per leg; only the docking simulation "
                       "models it", 0.0, 1e4, 0.0, ("docking",)),
    UncertainParameter("port_stiffness_factor", "1", "the port's stiffness: the whole environment range k_e "
                       "(every axis) and the adaptive run's true k_e", 0.0, 1000.0, 1.0,
                       ("contact", "adaptive", "following", "docking"), low_open=True),
    UncertainParameter("port_position_error_m", "m", "where the port really is along x, from where the "
                       "estimator's x_e~(0) assumes the proof put it", -0.05, 0.05, 0.0, ("adaptive", "docking")),
    UncertainParameter("force_noise_factor", "1", "force-sensor noise (x the gain file's proving run)", 0.0, 100.0,
                       1.0, ("adaptive", "docking")),
    UncertainParameter("position_noise_factor", "1", "LVDT position noise (x the gain file's proving run)", 0.0,
                       100.0, 1.0, ("adaptive", "docking")),
    UncertainParameter("vision_latency_s", "s", "vision latency (the following verdicts' port tracker and the "
                       "docking simulation)", 0.0, 1.0, 0.0, ("following", "docking")),
    UncertainParameter("sway_amplitude_m", "m", "the rocket's sway along the insertion axis, amplitude of the "
                       "triangle wave", 0.0, 0.1, 0.0, ("adaptive", "following", "docking")),
    UncertainParameter("sway_speed_m_s", "m/s", "the rocket's sway, peak speed of the triangle wave", 0.0, 1.0, 0.0,
                       ("adaptive", "following", "docking")),
)
"""Every parameter a dispersion file may name, in draw order."""

BY_NAME: dict[str, UncertainParameter] = {p.name: p for p in PARAMETERS}
""":data:`PARAMETERS` by name."""

__all__ = ["BY_NAME", "PARAMETERS", "UncertainParameter"]
