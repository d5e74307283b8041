"""The gain file's design sections ([hydraulic], [impedance], [adaptive]) and their
provenance: one frozen dataclass each, every field declared once (unit, meaning, bounds), and
no builder: each design result makes its own section (``design.servo.section``,
``design.impedance.section``, ``design.single_axis.section``).

:mod:`umbilical_design.gainfile.file` composes them into a :class:`~umbilical_design.gainfile.file.GainFile`
(with the plant file's [limits], [rates], [runtime]), reads and writes the file, and re-exports
every name here.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core.schema import check_bounds, param
from ..core.errors import GainFileError
from ..plant.sections.impedance import ImpedanceColumns, axes_param, axis_column, columns_of
from ..plant.sections.adaptive import AdaptiveParams


@dataclass(frozen=True, kw_only=True)
class SectionProvenance:
    """Who wrote a section, and when."""

    command: str = param(unit="", doc="the command line that wrote the section", kind=str)
    created_utc: str = param(unit="", doc="ISO-8601 UTC time of writing", kind=str)
    tool_version: str = param(unit="", doc="umbilical-design version", kind=str)


@dataclass(frozen=True, kw_only=True)
class HydraulicSection:
    """Three-state design of one actuator (all six legs share it) and its evidence."""

    cylinder_model: str = param(unit="", doc="omega_h model", kind=str, choices=("symmetric", "asymmetric"))
    compensated: bool = param(unit="", doc="h(p_L) applied; the model's k_ce then excludes k_c", kind=bool)
    omega_h_rad_s: float = param(unit="rad/s", doc="hydraulic natural frequency", gt=0)
    zeta_h: float = param(unit="1", doc="hydraulic damping ratio", ge=0)
    k_sh: float = param(unit="(m/s)/V", doc="open-loop velocity gain", gt=0)
    omega_nc_rad_s: float = param(unit="rad/s", doc="integrated frequency of eq. 41", gt=0)
    observer_pole: float = param(unit="1", doc="z-plane pole (x3) of the leg-state observer the runtime runs (design: the "
                                 "plant's [runtime] observer_pole; design --robust: the coupled choice with omega_nc)",
                                 ge=0, lt=1)
    k_df: float = param(unit="V/m", doc="position feedback gain", gt=0)
    k_vf: float = param(unit="V/(m/s)", doc="velocity feedback gain")
    k_af: float = param(unit="V/(m/s^2)", doc="acceleration feedback gain")
    poles_re: tuple[float, ...] = param(unit="rad/s", doc="real parts of eig(A - B K_f)", kind=list, length=3)
    poles_im: tuple[float, ...] = param(unit="rad/s", doc="imaginary parts of eig(A - B K_f)", kind=list, length=3)
    routh_stable: bool = param(unit="", doc="full Routh-Hurwitz verdict", kind=bool)
    bandwidth_rad_s: float = param(unit="rad/s", doc="-3 dB bandwidth predicted", gt=0)
    overshoot_pct: float = param(unit="%", doc="unit-step overshoot predicted", ge=0)
    rise_time_s: float = param(unit="s", doc="10-90 % rise time predicted", gt=0)
    settling_time_s: float = param(unit="s", doc="2 % settling time predicted", gt=0)
    reference_step_m: float = param(unit="m", doc="step for which the command was checked", gt=0)
    peak_command_v: float = param(unit="V", doc="largest |u| for that step", ge=0)
    input_max_v: float = param(unit="V", doc="valve command saturation", gt=0)
    compensation_guard_fraction: float = param(unit="1", doc="epsilon of the h(p_L) guard", gt=0, lt=1)
    compensation_deadband_v: float = param(unit="V", doc="|u| below which h = 1 (3 sigma of the LVDT noise's valve command: verify.compensation_deadband)", ge=0)
    decoupling: str = param(unit="", doc="'leg-space-mass': u = l'/k_sh + D(q)(v - l'/k_sh), D = omega_h^2 K_h(q)^-1 M_l(q) "
                            "(dynamics.decoupling; omega_h above normalises to the design mass); 'none': u = v",
                            kind=str, choices=("none", "leg-space-mass"))

    def __post_init__(self) -> None:
        check_bounds(self, "hydraulic.", _gain_error)


@dataclass(frozen=True, kw_only=True)
class ImpedanceSection(ImpedanceColumns):
    """Target impedance per Cartesian axis, the environment range it is proven for, and the
    evidence of the three verdicts (impedance-check --write; proven with the hydraulic servo).
    ``axes`` / ``axis(n)`` give the :class:`~umbilical_design.plant.sections.impedance.AxisImpedance`
    of each axis (stored column-wise, the file layout)."""

    servo_check: str = param(unit="", doc="servo model(s) the contact check used", kind=str, choices=("both",))
    servo_omega_nc_rad_s: float = param(unit="rad/s", doc="omega_nc of the three-state servo in the check", gt=0)
    mass: tuple[float, ...] = axis_column("m_d")
    damping: tuple[float, ...] = axis_column("b_d")
    stiffness: tuple[float, ...] = axis_column("k_d")
    stiffness_min: tuple[float, ...] = axes_param("N/m | N m/rad", "lowest k_e proven for", gt=0)
    stiffness_max: tuple[float, ...] = axes_param("N/m | N m/rad", "highest k_e proven for", gt=0)
    environment_damping: tuple[float, ...] = axes_param("N s/m | N m s/rad", "b_e proven for", ge=0)
    environment_mass: tuple[float, ...] = axes_param("kg | kg m^2", "m_e proven for", ge=0)
    desired_force: tuple[float, ...] = axes_param("N | N m", "f_r")
    zeta_d: tuple[float, ...] = axes_param("1", "b_d / (2 sqrt(m_d k_d))", ge=0)
    bound_min_zeta_d: tuple[float, ...] = axes_param("1", "eq. 54 bound at stiffness_max", ge=0)
    frequency_margin: tuple[float, ...] = axes_param("1", "exact eq. 53 margin, worst over the range (>= 0 passes)")
    contact_min_ideal: tuple[float, ...] = axes_param("1", "least penetration / step, ideal servo (>= 0 passes)")
    contact_min_hydraulic: tuple[float, ...] = axes_param("1", "least penetration / step, hydraulic servo (>= 0 passes)")
    suggested: bool = param(unit="", doc="b_d chosen by --suggest", kind=bool)
    suggest_margin: float = param(unit="1", doc="margin --suggest applied", ge=0)

    def __post_init__(self) -> None:
        check_bounds(self, "impedance.", _gain_error)


@dataclass(frozen=True, kw_only=True)
class AdaptiveSection(AdaptiveParams):
    """The estimator of eqs. 78-82 on the insertion axis x, and the simulation that proved it.
    Its gains, bounds and gating are the law's own :class:`~umbilical_design.plant.sections.adaptive.AdaptiveParams`
    fields (declared once, there); the section adds the initial estimates and the evidence."""

    k_e_initial: float = param(unit="N/m", doc="initial stiffness estimate", gt=0)
    x_e_initial: float = param(unit="m", doc="initial port-position estimate (from the origin below)")
    desired_force_n: float = param(unit="N", doc="f_r", gt=0)
    origin: str = param(unit="", doc="where x is measured from", kind=str)
    control_period_s: float = param(unit="s", doc="estimator period in the proving simulation", gt=0)
    scenario: str = param(unit="", doc="scenario simulated", kind=str)
    scenario_k_e_n_per_m: float = param(unit="N/m", doc="true k_e of the scenario", gt=0)
    scenario_x_e_m: float = param(unit="m", doc="true x_e of the scenario (from the origin)")
    x_start_m: float = param(unit="m", doc="connector position at the start of the simulation (from the origin)")
    duration_s: float = param(unit="s", doc="simulated time", gt=0)
    servo: str = param(unit="", doc="servo model simulated", kind=str, choices=("ideal", "hydraulic", "nonlinear"))
    impedance_m_d: float = param(unit="kg", doc="x-axis m_d of the simulated loop", gt=0)
    impedance_b_d: float = param(unit="N s/m", doc="x-axis b_d of the simulated loop", ge=0)
    impedance_k_d: float = param(unit="N/m", doc="x-axis k_d of the simulated loop", gt=0)
    force_noise_n: float = param(unit="N", doc="force-sensor noise simulated", ge=0)
    position_noise_m: float = param(unit="m", doc="position noise simulated", ge=0)
    seed: int = param(unit="", doc="noise seed", kind=int, ge=0)
    final_force_n: float = param(unit="N", doc="contact force at the end of the simulation")
    settling_time_s: float = param(unit="s", doc="time to within 1 % of f_r", ge=0)
    lyapunov_initial: float = param(unit="N^2 s", doc="V(0)", ge=0)
    lyapunov_final: float = param(unit="N^2 s", doc="V at the end", ge=0)

    def __post_init__(self) -> None:
        check_bounds(self, "adaptive.", _gain_error)
        AdaptiveParams.__post_init__(self)       # the law's cross-field rule (k_e~ bounds ordered)


def _gain_error(field: str, value: object, accepted: str) -> GainFileError:
    return GainFileError(field, value, accepted)


ADAPTIVE_EVIDENCE = ("final_force_n", "settling_time_s", "lyapunov_initial", "lyapunov_final")
"""The [adaptive] fields check-gains re-simulates (every other field is an input of that run)."""


__all__ = ["ADAPTIVE_EVIDENCE", "AdaptiveSection", "HydraulicSection", "ImpedanceSection", "SectionProvenance"]
