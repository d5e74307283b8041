"""The plant file's sections: one frozen dataclass per TOML table, each field declared once
(unit, meaning, bounds) with :func:`~umbilical_design.core.schema.param`.

:class:`~umbilical_design.plant.file.Plant` composes them (with the law-owned sections
``dynamics.params.Body``/``Workspace``, ``vision.params.Vision``, ``parameters.AdaptiveParams``);
:mod:`umbilical_design.plant.file` loads them strictly and re-exports every name here. All values
are SI; names carry the unit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...core.schema import check_bounds, derived, param
from ...core.errors import ParameterError
from .impedance import AXES, ImpedanceColumns, axes_param, axis_column

@dataclass(frozen=True, kw_only=True)
class Cylinder:
    """Single-rod hydraulic cylinder and its load (paper Table 1, eqs. 17-19)."""

    piston_diameter_m: float = param(unit="m", doc="piston (bore) diameter D1", gt=0, lt=2)
    rod_diameter_m: float = param(unit="m", doc="piston rod diameter D2", gt=0, lt=2)
    stroke_m: float = param(unit="m", doc="full usable stroke (2 x 196 mm in Table 1)", gt=0, lt=10)
    cushion_length_m: float = param(unit="m", doc="end-of-stroke buffer length", ge=0, lt=1)
    retracted_length_m: float = param(unit="m", doc="leg length fully retracted, l0", gt=0, lt=20)
    extended_length_m: float = param(unit="m", doc="leg length fully extended, l_max", gt=0, lt=20,
                                     default=derived("cylinder.retracted_length_m + cylinder.stroke_m + "
                                                     "cylinder.cushion_length_m (the leg's travel is its stroke "
                                                     "plus its buffer)",
                                                     'cylinder.retracted_length_m', 'cylinder.stroke_m', 'cylinder.cushion_length_m',
                                                     compute=lambda l0, stroke, cushion: l0 + stroke + cushion))
    max_speed_m_s: float = param(unit="m/s", doc="piston rod maximum speed v_max", gt=0, lt=10)
    dead_volume_cap_m3: float = param(unit="m^3", doc="cap-side volume at zero stroke (hose, manifold)", gt=0, lt=1)
    dead_volume_rod_m3: float = param(unit="m^3", doc="rod-side volume at full stroke (hose, manifold)", gt=0, lt=1)
    design_position_m: float = param(unit="m", doc="piston position from the retracted end where the linear model is taken", ge=0, lt=10,
                                     default=derived("cylinder.stroke_m / 2 (mid-stroke, where eq. 21's V1 = V2 "
                                                     "holds)",
                                                     'cylinder.stroke_m',
                                                     compute=lambda stroke: stroke / 2))
    load_mass_kg: float = param(unit="kg", doc="per-leg design mass m_l the three-state gains are placed for (eq. 26); "
                                "the coupled platform ([body]) is what they are proven on", gt=0, lt=1e6)
    viscous_friction_n_s_per_m: float = param(unit="N s/m", doc="viscous friction of piston and load, B_p", ge=0, lt=1e8)
    internal_leakage_m3_per_s_pa: float = param(unit="m^3/(s Pa)", doc="internal (cross-piston) leakage c_ic", ge=0, lt=1e-6)
    external_leakage_m3_per_s_pa: float = param(unit="m^3/(s Pa)", doc="external leakage c_ec", ge=0, lt=1e-6)

    def __post_init__(self) -> None:
        check_bounds(self, "cylinder.")
        if self.rod_diameter_m >= self.piston_diameter_m:
            raise ParameterError("cylinder.rod_diameter_m", self.rod_diameter_m,
                                 f"must be below cylinder.piston_diameter_m = {self.piston_diameter_m:g} m")
        if self.extended_length_m <= self.retracted_length_m:
            raise ParameterError("cylinder.extended_length_m", self.extended_length_m,
                                 f"must exceed cylinder.retracted_length_m = {self.retracted_length_m:g} m")
        travel = self.extended_length_m - self.retracted_length_m
        expected = self.stroke_m + self.cushion_length_m
        if abs(travel - expected) > 1e-3:
            raise ParameterError(
                "cylinder.extended_length_m", self.extended_length_m,
                f"must equal retracted_length_m + stroke_m + cushion_length_m = {self.retracted_length_m + expected:g} m (within 1 mm)")
        if self.design_position_m > self.stroke_m:
            raise ParameterError("cylinder.design_position_m", self.design_position_m,
                                 f"must be in [0, stroke_m = {self.stroke_m:g}] m")

    @property
    def cap_area_m2(self) -> float:
        """Piston (cap-side) area A1 [m^2]."""
        return math.pi / 4.0 * self.piston_diameter_m**2

    @property
    def rod_side_area_m2(self) -> float:
        """Annulus (rod-side) area A2 [m^2]."""
        return math.pi / 4.0 * (self.piston_diameter_m**2 - self.rod_diameter_m**2)

    @property
    def total_leakage_m3_per_s_pa(self) -> float:
        """Total leakage coefficient c_tc = c_ic + c_ec / 2 of the load flow (eq. 21) [m^3/(s Pa)]."""
        return self.internal_leakage_m3_per_s_pa + 0.5 * self.external_leakage_m3_per_s_pa


@dataclass(frozen=True, kw_only=True)
class Fluid:
    """Hydraulic oil."""

    bulk_modulus_pa: float = param(unit="Pa", doc="effective bulk modulus beta_e", gt=1e6, lt=1e11, default=700000000.0,
                                   why='mineral oil with hose compliance and some entrained air (the shipped rig)')
    density_kg_per_m3: float = param(unit="kg/m^3", doc="oil density rho", gt=100, lt=5000, default=850.0,
                                     why='ISO VG 32/46 mineral oil at 40 C')

    def __post_init__(self) -> None:
        check_bounds(self, "fluid.")


@dataclass(frozen=True, kw_only=True)
class Supply:
    """Hydraulic power unit."""

    supply_pressure_pa: float = param(unit="Pa", doc="supply pressure p_s", gt=0, lt=1e9)
    return_pressure_pa: float = param(unit="Pa", doc="return line pressure p_r", ge=0, lt=1e9)

    def __post_init__(self) -> None:
        check_bounds(self, "supply.")
        if self.return_pressure_pa >= self.supply_pressure_pa:
            raise ParameterError("supply.return_pressure_pa", self.return_pressure_pa,
                                 f"must be below supply.supply_pressure_pa = {self.supply_pressure_pa:g} Pa")


@dataclass(frozen=True, kw_only=True)
class Valve:
    """Four-way critically-centred servo valve and its amplifier (eqs. 15-16, 20, 25)."""

    discharge_coefficient: float = param(unit="1", doc="orifice discharge coefficient C_d", gt=0, le=1)
    spool_stroke_m: float = param(unit="m", doc="spool displacement at full input, x_v,max", gt=0, lt=0.1)
    rated_flow_m3_per_s: float = param(unit="m^3/s", doc="rated load flow at full input and the rated valve pressure drop", gt=0, lt=1)
    rated_pressure_drop_pa: float = param(unit="Pa", doc="valve pressure drop (both lands) at which the rated flow is given", gt=0, lt=1e9)
    input_max_v: float = param(unit="V", doc="servo-amplifier input range +-u_max", gt=0, lt=1e3)
    flow_pressure_coefficient_m3_per_s_pa: float = param(unit="m^3/(s Pa)", doc="flow-pressure coefficient k_c at the design operating point", ge=0, lt=1e-6)
    natural_frequency_hz: float = param(unit="Hz", doc="servo-valve natural frequency (its own bandwidth)", gt=0, lt=1e5)
    damping_ratio: float = param(unit="1", doc="servo-valve damping ratio", gt=0, lt=10)

    def __post_init__(self) -> None:
        check_bounds(self, "valve.")


@dataclass(frozen=True, kw_only=True)
class Compensation:
    """Flow compensation h(p_L) of eqs. 22-24 and its guards (docs/errata.md)."""

    enabled: bool = param(unit="", doc="apply h(p_L) before the valve", kind=bool, default=True,
                          why='the paper applies h(p_L) (eqs. 22-24)')
    guard_fraction: float = param(unit="1", doc="epsilon: p_s - sign(x_v) p_L is kept >= epsilon p_s", gt=0, lt=1, default=0.05,
                                  why='epsilon = 0.05 caps h at sqrt(1/0.05) = 4.5')
    deadband_fraction: float = param(unit="1", doc="|u| below this fraction of u_max takes sign(x_v) = 0 (h = 1)", ge=0, lt=0.5, default=0.002,
                                     why='a floor only: design sets the deadband to 3 sigma of the LVDT noise on the command')

    def __post_init__(self) -> None:
        check_bounds(self, "compensation.")


@dataclass(frozen=True, kw_only=True)
class DesignTargets:
    """What the designer asks of the hydraulic loop by default (overridable on the CLI)."""

    omega_nc_ratio: float = param(unit="1", doc="omega_nc of eq. 42 as a multiple of omega_h", gt=0, lt=100, default=1.0,
                                  why='omega_nc = omega_h: k_vf, k_af > 0, twice the open-loop damping band')
    max_valve_bandwidth_fraction: float = param(unit="1", doc="omega_nc may not exceed this fraction of the valve's natural frequency", gt=0, le=1, default=0.5,
                                                why="keep omega_nc below half the valve's natural frequency")
    reference_step_m: float = param(unit="m", doc="reference step for which the valve command must stay within +-u_max", gt=0, lt=1, default=0.001,
                                    why='a 1 mm small-signal step must not saturate the valve')
    min_valve_loop_damping: float = param(unit="1", doc="least damping ratio of any closed-loop pole with the valve's dynamics included", ge=0, lt=1, default=0.3,
                                          why="0.3: a well-damped loop with the valve's own dynamics included")
    cylinder_model: str = param(unit="", doc="'symmetric' (eq. 26) or 'asymmetric' (single-rod) omega_h", kind=str,
                                choices=("symmetric", "asymmetric"), default="symmetric",
                                why='eq. 26 at mid-stroke, as the paper designs')
    decoupling: str = param(unit="", doc="the runtime's leg law: 'leg-space-mass' decouples the legs through M_l(q) "
                            "so each sees the design mass (dynamics.decoupling), 'none' sends the three-state command as it is",
                            kind=str, choices=("none", "leg-space-mass"), default="leg-space-mass",
                            why="the legs decoupled through M_l(q), so each sees the design mass (the shipped rig's law)")

    def __post_init__(self) -> None:
        check_bounds(self, "design.")


@dataclass(frozen=True, kw_only=True)
class Environment:
    """The fuel port as the connector meets it (eq. 48 corrected: f = m_e p'' + b_e p' + k_e p),
    per Cartesian axis."""

    stiffness_min: tuple[float, ...] = axes_param("N/m | N m/rad", "lowest environment stiffness k_e to prove for", gt=0, default=(1000.0, 1000.0, 1000.0, 100.0, 100.0, 100.0),
                                                  why="two decades around the paper's k_e = 1e4 N/m (section 4.5): a compliant pin contact")
    stiffness_max: tuple[float, ...] = axes_param("N/m | N m/rad", "highest environment stiffness k_e to prove for", gt=0, default=(100000.0, 100000.0, 100000.0, 10000.0, 10000.0, 10000.0),
                                                  why="two decades around the paper's k_e: the port's hard seat")
    stiffness_nominal: tuple[float, ...] = axes_param("N/m | N m/rad", "expected stiffness, for the force-error figures", gt=0, default=(10000.0, 10000.0, 10000.0, 1000.0, 1000.0, 1000.0),
                                                      why="the paper's simulated k_e = 1e4 N/m (section 4.5)")
    damping: tuple[float, ...] = axes_param("N s/m | N m s/rad", "environment damping b_e", ge=0, default=(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
                                            why='0: the pure spring of eq. 55, where eq. 54 is exact')
    mass: tuple[float, ...] = axes_param("kg | kg m^2", "environment mass m_e moving with the contact", ge=0, default=(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
                                         why='0: the pure spring of eq. 55, where eq. 54 is exact')

    def __post_init__(self) -> None:
        check_bounds(self, "environment.")
        for i, axis in enumerate(AXES):
            lo, hi, nom = self.stiffness_min[i], self.stiffness_max[i], self.stiffness_nominal[i]
            if lo > hi:
                raise ParameterError(f"environment.stiffness_min[{i}]", lo,
                                     f"must not exceed environment.stiffness_max[{i}] = {hi:g} ({axis})")
            if not lo <= nom <= hi:
                raise ParameterError(f"environment.stiffness_nominal[{i}]", nom,
                                     f"must be in [{lo:g}, {hi:g}] ({axis})")


@dataclass(frozen=True, kw_only=True)
class ImpedanceTargets(ImpedanceColumns):
    """Target impedance per Cartesian axis (eq. 45) and the force task, as a design starts.
    ``axes`` / ``axis(n)`` give the :class:`~umbilical_design.plant.sections.impedance.AxisImpedance`
    of each axis (stored column-wise, the file layout)."""

    mass: tuple[float, ...] = axis_column("m_d", default=(5.0, 5.0, 5.0, 20.0, 20.0, 20.0),
                                          why="the shipped rig's m_d (20 rad/s free-space impedance with k_d; rotations held above the front part's inertia)")
    damping: tuple[float, ...] = axis_column("b_d", default=(4639.6, 4462.6, 4639.6, 1066.3, 1066.3, 1066.3),
                                             why="impedance-check --suggest's b_d for the shipped rig; rerun --suggest for yours")
    stiffness: tuple[float, ...] = axis_column("k_d", default=(2000.0, 4000.0, 2000.0, 200.0, 200.0, 200.0),
                                               why="the shipped rig's k_d (y stiffened to 4000 N/m by --suggest for section 5.3's sway)")
    desired_force: tuple[float, ...] = axes_param("N | N m", "desired contact force f_r", default=(10.0, 0.0, 0.0, 0.0, 0.0, 0.0),
                                                  why='10 N along the insertion axis (paper section 4.5)')
    position_estimate_error: tuple[float, ...] = axes_param("m | rad", "expected error of the estimated x_e, dx_e = x_e - x_e~ (eq. 62)", default=(0.002, 0.0, 0.0, 0.0, 0.0, 0.0),
                                                            why="the paper's 2 mm estimate error along x (0.048 m against 0.05 m)")
    stiffness_estimate_error: tuple[float, ...] = axes_param("N/m | N m/rad", "expected error of the estimated k_e, dk_e = k_e - k_e~ (eq. 62)", default=(1000.0, 0.0, 0.0, 0.0, 0.0, 0.0),
                                                             why='10 % of the nominal stiffness along x')
    suggest_margin: float = param(unit="1", doc="--suggest returns (1 + margin) x the smallest passing b_d", ge=0, le=10, default=0.2,
                                  why='--suggest returns 1.2 x the least passing b_d')

    def __post_init__(self) -> None:
        check_bounds(self, "impedance.")


@dataclass(frozen=True, kw_only=True)
class SimulationDefaults:
    """Sampling of the closed-loop simulations (the paper gives none); their sensor noise is
    ``[sensors]``' (``sensor_params``: one declaration of each sensor's noise)."""

    control_period_s: float = param(unit="s", doc="period of the simulated force loop and estimator", gt=0, le=0.1, default=0.001,
                                    why="a 1 kHz simulated force loop, ten times the force plate's rate")

    def __post_init__(self) -> None:
        check_bounds(self, "simulation.")


@dataclass(frozen=True, kw_only=True)
class Limits:
    """Operating limits of the docking (paper §4.6, §5.3): what the runtime's phases enforce."""

    contact_force_limit_n: float = param(unit="N", doc="contact force magnitude that triggers the safe stop", gt=0, default=300.0,
                                         why='the paper keeps the interaction force within 300 N (conclusions)')
    approach_speed_max_m_s: float = param(unit="m/s", doc="peak speed of the quintic approach (eq. 87)", gt=0, default=0.1,
                                          why="the simulator's 100 mm/s (paper section 5)")
    approach_accel_max_m_s2: float = param(unit="m/s^2", doc="peak acceleration of the quintic approach", gt=0, default=0.5,
                                           why="the shipped rig's quintic approach")
    tracking_accel_max_m_s2: float = param(unit="m/s^2", doc="cap on the acceleration of the approach's y, z reference "
                                           "following the port (its reversals); the runtime uses the smaller of it and "
                                           "the legs' lateral capacity (check-gains limits.lateral_capacity)",
                                           gt=0, default=8.0,
                                           why="0.8 g on the shipped 600 kg platform; the plate's residual checked by check-gains")
    tracking_error_far_m: float = param(unit="m", doc="y, z error below which the approach moves forward (10 mm)", gt=0, default=0.01,
                                        why="paper section 5.3's 10 mm")
    tracking_error_near_m: float = param(unit="m", doc="allowed y, z error within near_distance_m (7 mm)", gt=0, default=0.007,
                                         why="paper section 5.3's 7 mm within 150 mm of the port")
    near_distance_m: float = param(unit="m", doc="distance to the port below which the near threshold applies (150 mm)", gt=0, default=0.15,
                                   why="paper section 5.3's 150 mm")
    relative_speed_max_m_s: float = param(unit="m/s", doc="port speed relative to the connector above which docking stops", gt=0, default=0.1,
                                          why="the simulator's 100 mm/s (paper section 5)")
    vision_timeout_s: float = param(unit="s", doc="vision silence that triggers the safe stop", gt=0,
                                    default=derived('5 / rates.vision_hz (five vision frames)',
                                                    'rates.vision_hz',
                                                    compute=lambda f: 5.0 / f))
    stroke_margin_m: float = param(unit="m", doc="distance from either stroke end that triggers the safe stop", ge=0, default=0.005,
                                   why='5 mm from either stroke end')

    def __post_init__(self) -> None:
        check_bounds(self, "limits.")
        if self.tracking_error_near_m > self.tracking_error_far_m:
            raise ParameterError("limits.tracking_error_near_m", self.tracking_error_near_m,
                                 f"must not exceed limits.tracking_error_far_m = {self.tracking_error_far_m:g} m")


@dataclass(frozen=True, kw_only=True)
class Rates:
    """Loop rates of the overall control scheme (paper §4.6, Fig. 17)."""

    servo_hz: float = param(unit="Hz", doc="position loop per actuator (LVDT)", gt=0, le=1e5)
    force_hz: float = param(unit="Hz", doc="force loop (6-axis force sensor)", gt=0, le=1e5)
    vision_hz: float = param(unit="Hz", doc="vision and laser ranging", gt=0, le=1e5)

    def __post_init__(self) -> None:
        check_bounds(self, "rates.")
        if not self.servo_hz >= self.force_hz >= self.vision_hz:
            raise ParameterError("rates.force_hz", self.force_hz,
                                 f"must lie between rates.vision_hz = {self.vision_hz:g} and rates.servo_hz = {self.servo_hz:g}")


PORT_SPEED_HISTORY = 32
"""Vision samples the runtime keeps for the port's speed (``port_speed_window_s`` spans at most
this many vision periods: 1.28 s at 25 Hz)."""


@dataclass(frozen=True, kw_only=True)
class RuntimeSettings:
    """How the runtime controller runs (paper §4.6, §5.3) beyond the docking's limits: its
    leg-state observer, the age at which a force sample is stale, the orientation reference's
    rate limits, how the approach meets the port, and what the safe stop does."""

    observer_pole: float = param(unit="1", doc="z-plane pole (x3) of the leg-state observer the design starts from (0 is "
                                 "deadbeat): design writes it into the gain file's [hydraulic] observer_pole, design "
                                 "--robust its coupled choice; the runtime runs the gain file's", ge=0, lt=1, default=0.65,
                                 why="the shipped rig's leg-state observer (check-gains proves it on the coupled loop)")
    force_timeout_s: float = param(unit="s", doc="force sample age that triggers the safe stop (>= one force period)", gt=0, le=10,
                                   default=derived('3 / rates.force_hz (three force periods)',
                                                   'rates.force_hz',
                                                   compute=lambda f: 3.0 / f))
    rotation_speed_max_rad_s: float = param(unit="rad/s", doc="rate limit of the orientation reference", gt=0, default=0.2,
                                            why="the shipped rig's orientation rate limit")
    rotation_accel_max_rad_s2: float = param(unit="rad/s^2", doc="acceleration limit of the orientation reference", gt=0, default=1.0,
                                             why="the shipped rig's orientation acceleration limit")
    contact_depth_m: float = param(unit="m", doc="how far past the measured port the approach aims, so that contact is made", gt=0, lt=0.05, default=0.002,
                                   why='2 mm past the measured port, so that contact is made')
    replan_threshold_m: float = param(unit="m", doc="port movement along x that re-plans the approach quintic", gt=0, lt=0.05, default=0.002,
                                      why='2 mm of port movement re-plans the approach')
    safe_stop: str = param(unit="", doc="'hold' (decelerate and hold) or 'retract' (then back off along -x unless latched)",
                           kind=str, choices=("hold", "retract"), default="hold",
                           why='decelerate and hold')
    retract_distance_m: float = param(unit="m", doc="how far the retracting safe stop backs off along -x", ge=0, lt=0.5, default=0.12,
                                      why="the shipped rig's back-off, beyond the 97 mm guide pin")
    lvdt_innovation_max_m: float = param(unit="m", doc="a leg reading further than this from the observer's one-tick "
                                         "prediction is a glitch: the prediction stands in for it", gt=0, lt=0.1, default=0.002,
                                         why="2 mm: far beyond the LVDT noise, within a tick's motion at the legs' top speed")
    sensor_fault_ticks: int = param(unit="", doc="consecutive glitches of one leg, or failed forward-kinematics "
                                    "solves, that make a fault", kind=int, ge=1, le=100, default=3,
                                    why='three consecutive glitches make a fault')
    clock_tolerance_s: float = param(unit="s", doc="how far a tick's time may lie from the last tick's plus one servo "
                                     "period, and a sensor's stamp ahead of the tick's, before it is a fault "
                                     "(below one servo period, so a stalled or backward clock is one)", gt=0, lt=1, default=0.001,
                                     why='half the shipped 500 Hz servo period')
    reference_speed_max_m_s: float = param(unit="m/s", doc="the translational reference moves at most this fast in "
                                           "any phase (>= the approach's speed; rotations: rotation_speed_max_rad_s)",
                                           gt=0, le=10, default=0.2,
                                           why="twice the approach's 100 mm/s")
    pressure_tolerance_pa: float = param(unit="Pa", doc="a load pressure beyond +-(supply pressure + this) is no "
                                         "reading: a fault", gt=0, le=1e8, default=1000000.0,
                                         why='1 MPa beyond the supply pressure is no reading')
    watchdog_s: float = param(unit="s", doc="averaging time (first order) of the watchdog's fractions of ticks with a "
                              "valve saturated and with a leg further than leg_error_max_m from its reference", gt=0, le=10, default=0.25,
                              why="the shipped rig's watchdog averaging time")
    watchdog_duty_max: float = param(unit="1", doc="either watchdog fraction above this is a fault (sustained "
                                     "saturation or divergence)", gt=0, lt=1, default=0.5,
                                     why='half the ticks saturated or diverging is a fault')
    leg_error_max_m: float = param(unit="m", doc="leg tracking error the watchdog counts as divergence", gt=0, lt=0.5, default=0.02,
                                   why='20 mm of leg tracking error counts as divergence')
    port_speed_max_m_s: float = param(unit="m/s", doc="the port's speed in {B} (vision, over port_speed_window_s) above "
                                      "which the approach and docking stop; >= the 128 mm/s of section 5.2's tracking "
                                      "(100 mm/s in y with 80 mm/s in z)", gt=0, le=10, default=0.2,
                                      why="above section 5.2's 128 mm/s of tracking (100 mm/s in y with 80 mm/s in z)")
    port_speed_window_s: float = param(unit="s", doc="the port's speed is the chord over the vision samples of this "
                                       "window (averages the laser and camera noise and a mount's reversal; a frame's "
                                       "step beyond that speed by more than [limits] tracking_error_far_m is a jump "
                                       "and stops)", gt=0, le=1, default=0.2,
                                       why='five 25 Hz vision samples')
    contact_window_m: float = param(unit="m", doc="the contact gate is armed once vision puts the port closer than "
                                    "this to where contact is made (further out the force plate reads no contact)",
                                    gt=0, lt=0.5, default=0.02,
                                    why='20 mm short of where contact is made')
    contact_filter_s: float = param(unit="s", doc="time constant of the first-order low-pass on the contact Fx that "
                                    "the contact gate compares (0: each sample as it is); check-gains' "
                                    "coupled.plate_noise holds the noise it leaves under the gate", ge=0, lt=1, default=0.05,
                                    why="the shipped rig's contact low-pass (check-gains' coupled.plate_noise holds what it leaves)")
    contact_gate_n: float = param(unit="N", doc="the approach becomes the docking when the filtered contact Fx "
                                  "passes this (above what the force plate leaves of the platform's inertial force: "
                                  "check-gains' coupled.plate_noise)", gt=0, le=1e4, default=3.0,
                                  why="above what the shipped force plate leaves of the platform's inertial force (check-gains' coupled.plate_noise)")

    def __post_init__(self) -> None:
        check_bounds(self, "runtime.")


@dataclass(frozen=True, kw_only=True)
class StewartGeometry:
    """6-6 Stewart platform (paper §2.3): joints in pairs on a base and a platform circle.

    Frames: base {B} at the base circle's centre, x along the platform normal (the insertion
    axis, towards the rocket), y horizontal, z up; platform {P} at the platform circle's
    centre, parallel to {B} at the home pose. Home stands on the base's axis, level, at
    ``home_offset_m`` along x from the pose with every leg at mid-stroke (a rig that docks
    forward of home puts home back, so that the docked poses lie within the legs' stroke).
    Base joint pairs sit at 120 k deg, platform pairs at 60 + 120 k deg, each joint
    +-half_angle from its pair's centre; leg i joins the i-th base joint to the i-th platform
    joint counting by angle from the first base joint at +half_angle, so neighbouring legs lean
    opposite ways (the usual 6-6 layout).
    """

    base_radius_m: float = param(unit="m", doc="radius of the base joint circle", gt=0, lt=20)
    platform_radius_m: float = param(unit="m", doc="radius of the platform joint circle", gt=0, lt=20)
    base_half_angle_deg: float = param(unit="deg", doc="half the angle between the two joints of a base pair", gt=0, lt=30)
    platform_half_angle_deg: float = param(unit="deg", doc="half the angle between the two joints of a platform pair", gt=0, lt=30)
    home_offset_m: float = param(unit="m", doc="x of the home pose relative to the pose with every leg at mid-stroke "
                                 "(negative: home stands back, towards the base)", gt=-1, lt=1)

    def __post_init__(self) -> None:
        check_bounds(self, "stewart.")


__all__ = ["AXES", "Compensation", "Cylinder", "DesignTargets", "Environment", "Fluid", "ImpedanceTargets", "Limits",
           "Rates", "RuntimeSettings", "SimulationDefaults", "StewartGeometry", "Supply", "Valve"]
