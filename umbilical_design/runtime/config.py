"""The runtime's configuration: every number the controller's tick reads, in one flat, frozen
struct built once at activation from the verified gain file (:meth:`RuntimeConfig.from_gain_file`).

After activation nothing in the tick reads the gain file: the parts are built from this struct
(``runtime.activation``) and the controller's own steps read it (``Controller.config``). Derived
terms (the stroke window, the watchdog's step, the loop's ramp lead, the pins' reach, ...) are
computed here, once. Each field's metadata gives its unit, its meaning and where it comes from
in the gain file; ``docs/runtime.md`` lists them (:func:`field_table`).

It maps one to one onto a C struct of scalars and fixed-size arrays (tuples here).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from ..gainfile.file import GainFile
from ..laws.hydraulic.observer import observer_coefficients, sampled_loop
from ..laws.platform.stewart import Stewart
from ..laws.platform.leg_capacity import runtime_lateral_limits
from .reference import LATERAL_BANDWIDTH_FRACTION, ramp_lag_s

__all__ = ["FORCE_SENSORS", "LVDT_PLAUSIBLE_M", "RuntimeConfig", "field_table"]

LVDT_PLAUSIBLE_M = 0.05   # a leg reading further than this beyond a stroke end is no length: predict only
FORCE_SENSORS = ("plate", "contact")


def _f(unit: str, source: str, doc: str):
    """A config field: its unit ('-': a flag, a count, a name), where it comes from, what it is."""
    return field(metadata={"unit": unit, "source": source, "doc": doc})


@dataclass(frozen=True, slots=True, kw_only=True)
class RuntimeConfig:
    """Every number the runtime's tick reads (SI; units in the names; tuples are fixed-size arrays).

    Build it with :meth:`from_gain_file`.

    Attributes
    ----------
    (every field)
        Its unit, where it comes from in the gain file and what it is are the field's metadata
        (:func:`field_table`; the table in ``docs/runtime.md``). In order: the activation
        options, the rates, the platform, the screen, the leg servos, D(q), the pose and the
        port, the phase machine and the pins, the undock, the reference, the impedance and the
        estimator, the force plate.

    Examples
    --------
    >>> from umbilical_design.gainfile.file import load_gainfile                   # doctest: +SKIP
    >>> cfg = RuntimeConfig.from_gain_file(load_gainfile("examples/gains.toml"))   # doctest: +SKIP
    >>> cfg.servo_period_s                                                      # doctest: +SKIP
    0.002
    """

    # -- activation options (the Controller's arguments) ------------------------------------------
    use_forward_kinematics: bool = _f("-", "Controller option", "the pose from the legs by forward kinematics "
                                      "(false: the reference is the pose estimate)")
    force_sensor: str = _f("-", "Controller option", "'plate': the force plate's tared reading (its front part's "
                           "inertial wrench taken out); 'contact': the contact wrench itself")
    feedforward: bool = _f("-", "Controller option", "eq. 45's b_d X_d' (the port's tracked speed) on")
    engaged_admittance: bool = _f("-", "Controller option and [plant.compliance] enabled", "the engaged admittance "
                                  "and the insertion's search on")
    # -- rates ------------------------------------------------------------------------------------
    servo_period_s: float = _f("s", "1 / [rates] servo_hz", "the tick")
    force_period_s: float = _f("s", "1 / [rates] force_hz", "the force loop's period")
    follow_fraction: float = _f("1", "min(1, servo_period_s / force_period_s)", "the part of the way to the "
                                "impedance's state the reference moves each tick")
    # -- the platform ---------------------------------------------------------------------------
    base_joints_m: tuple = _f("m", "[plant.stewart], [plant.cylinder] (kinematics.Stewart.from_plant)",
                              "the base joints in {B}, 3 x 6 row by row (x row, y row, z row)")
    platform_joints_m: tuple = _f("m", "[plant.stewart], [plant.cylinder]", "the platform joints in {P}, 3 x 6 row "
                                  "by row")
    leg_length_min_m: float = _f("m", "[plant.cylinder] retracted_length_m + cushion_length_m / 2",
                                 "the shortest usable leg")
    leg_length_max_m: float = _f("m", "[plant.cylinder] extended_length_m - cushion_length_m / 2",
                                 "the longest usable leg")
    home_offset_m: float = _f("m", "[plant.stewart] home_offset_m", "home's x from the mid-stroke height")
    stroke_margin_m: float = _f("m", "[limits] stroke_margin_m", "the margin kept from each stroke end")
    stroke_low_m: float = _f("m", "leg_length_min_m + stroke_margin_m", "the shortest leg the runtime allows")
    stroke_high_m: float = _f("m", "leg_length_max_m - stroke_margin_m", "the longest leg the runtime allows")
    # -- the measurement screen -----------------------------------------------------------------
    clock_tolerance_s: float = _f("s", "[runtime] clock_tolerance_s", "how far a tick's time may lie from one "
                                  "period after the last")
    contact_force_limit_n: float = _f("N", "[limits] contact_force_limit_n", "the contact force that stops")
    force_timeout_s: float = _f("s", "[runtime] force_timeout_s", "the force sample age that stops")
    vision_timeout_s: float = _f("s", "[limits] vision_timeout_s", "the vision silence that stops (approach, "
                                 "docking, following); the port tracker's longest extrapolation")
    pressure_max_pa: float = _f("Pa", "[plant.supply] supply_pressure_pa + [runtime] pressure_tolerance_pa",
                                "|p_L| beyond which a load pressure is no reading")
    # -- the leg servos ---------------------------------------------------------------------------
    omega_h_rad_s: float = _f("rad/s", "[hydraulic] omega_h_rad_s", "the per-leg design's hydraulic frequency "
                              "(the observer's model; D(q)'s nominal w_nom)")
    zeta_h: float = _f("1", "[hydraulic] zeta_h", "the per-leg design's hydraulic damping ratio")
    k_sh: float = _f("(m/s)/V", "[hydraulic] k_sh", "the per-leg design's velocity gain")
    k_df: float = _f("V/m", "[hydraulic] k_df", "the three-state law's position gain (eq. 36)")
    k_vf: float = _f("V s/m", "[hydraulic] k_vf", "its velocity gain")
    k_af: float = _f("V s^2/m", "[hydraulic] k_af", "its acceleration gain")
    input_max_v: float = _f("V", "[hydraulic] input_max_v", "the valve command's range +-")
    observer_pole: float = _f("1", "[hydraulic] observer_pole", "the leg-state observer's discrete pole")
    observer_coefficients: tuple = _f("-", "hydraulic.observer.observer_coefficients of the sampled loop above",
                                      "the observer's predict and correct coefficients (15)")
    compensated: bool = _f("-", "[hydraulic] compensated", "the flow compensation h(p_L) on")
    supply_pressure_pa: float = _f("Pa", "[plant.supply] supply_pressure_pa", "p_s, h(p_L)'s reference")
    compensation_guard_fraction: float = _f("1", "[hydraulic] compensation_guard_fraction", "h(p_L)'s guard epsilon")
    compensation_deadband_v: float = _f("V", "[hydraulic] compensation_deadband_v", "|u| below which h = 1")
    lvdt_plausible_low_m: float = _f("m", "leg_length_min_m - LVDT_PLAUSIBLE_M", "an LVDT reading below is no "
                                     "length (the leg runs on its prediction)")
    lvdt_plausible_high_m: float = _f("m", "leg_length_max_m + LVDT_PLAUSIBLE_M", "... above")
    lvdt_innovation_max_m: float = _f("m", "[runtime] lvdt_innovation_max_m", "a reading further from its "
                                      "prediction is a glitch")
    sensor_fault_ticks: int = _f("ticks", "[runtime] sensor_fault_ticks", "consecutive glitches (or forward "
                                 "kinematics failures) that make a fault")
    watchdog_gain: float = _f("1", "min(1, servo_period_s / [runtime] watchdog_s)", "the watchdog averages' step")
    watchdog_duty_max: float = _f("1", "[runtime] watchdog_duty_max", "the saturated / diverged fraction of "
                                  "ticks that faults")
    leg_error_max_m: float = _f("m", "[runtime] leg_error_max_m", "the leg error the watchdog counts as divergence")
    lvdt_noise_m: float = _f("m", "[plant.sensors] lvdt_noise_m", "the LVDT's noise: the jam detector's noise "
                             "part (``hydraulic.jam``)")
    flow_pressure_coefficient: float = _f("m^3/(s Pa)", "[plant.valve] flow_pressure_coefficient_m3_per_s_pa",
                                          "k_c: the jam detector's load allowance (``hydraulic.jam``)")
    # -- D(q), the leg-space decoupling -----------------------------------------------------------
    decoupled: bool = _f("-", "[hydraulic] decoupling == 'leg-space-mass'", "the valves get u = l'/k_sh + "
                         "D(q) (v - l'/k_sh)")
    body_mass_kg: float = _f("kg", "[plant.body] mass_kg", "everything the legs carry (M(q))")
    body_cog_m: tuple = _f("m", "[plant.body] cog_m", "its centre of gravity in {P} (3)")
    body_inertia_kg_m2: tuple = _f("kg m^2", "[plant.body] inertia_kg_m2 as a matrix", "its inertia about the "
                                   "centre of gravity in {P} axes, 3 x 3 row by row (9)")
    gravity_m_s2: tuple = _f("m/s^2", "[plant.body] gravity_m_s2", "gravity in {B} (3)")
    leg_moving_mass_kg: float = _f("kg", "[plant.body] leg_moving_mass_kg", "the mass moving along each leg")
    bulk_modulus_pa: float = _f("Pa", "[plant.fluid] bulk_modulus_pa", "beta_e in each leg's stiffness K_i(q) "
                                "(D(q)'s only use of it)")
    cap_area_m2: float = _f("m^2", "[plant.cylinder] cap_area_m2", "A1")
    rod_side_area_m2: float = _f("m^2", "[plant.cylinder] rod_side_area_m2", "A2")
    dead_volume_cap_m3: float = _f("m^3", "[plant.cylinder] dead_volume_cap_m3", "V1 at the retracted end")
    dead_volume_rod_m3: float = _f("m^3", "[plant.cylinder] dead_volume_rod_m3", "V2 at the extended end")
    stroke_m: float = _f("m", "[plant.cylinder] stroke_m", "the piston's stroke (V1, V2 at a position)")
    # -- the pose and the port --------------------------------------------------------------------
    port_relative_speed_max_m_s: float = _f("m/s", "[limits] relative_speed_max_m_s", "following: the port's "
                                            "speed relative to the latched connector that stops")
    port_speed_max_m_s: float = _f("m/s", "[runtime] port_speed_max_m_s", "approach, docking: the port's speed "
                                   "in {B} that stops")
    port_speed_window_s: float = _f("s", "[runtime] port_speed_window_s", "the port's speed: the chord over "
                                    "this window")
    tracking_error_far_m: float = _f("m", "[limits] tracking_error_far_m", "y, z error below which the approach "
                                     "moves forward; the port off the connector's axis and its jump that stop")
    tracking_error_near_m: float = _f("m", "[limits] tracking_error_near_m", "the same within near_distance_m")
    near_distance_m: float = _f("m", "[limits] near_distance_m", "the distance to the port below which the near "
                                "threshold applies")
    vision_focal_length_px: float = _f("px", "[plant.vision] focal_length_px", "focal length f (eqs. 4-6)")
    vision_image_half_width_px: float = _f("px", "[plant.vision] image_half_width_px", "|x_d| beyond is a fault")
    vision_image_half_height_px: float = _f("px", "[plant.vision] image_half_height_px", "|y_d| beyond is a fault")
    vision_camera_position_m: tuple = _f("m", "[plant.vision] camera_position_m", "the optical centre in {P} (3)")
    vision_camera_rotation_rad: tuple = _f("rad", "[plant.vision] camera_rotation_rad", "{C} in {P}: roll, "
                                           "pitch, yaw (3)")
    vision_laser_offsets_m: tuple = _f("m", "[plant.vision] laser_offsets_m", "the lasers' offsets u1, v1, u2, "
                                       "v2, u3, v3 (6)")
    vision_laser_range_min_m: float = _f("m", "[plant.vision] laser_range_min_m", "a range below is a fault")
    vision_laser_range_max_m: float = _f("m", "[plant.vision] laser_range_max_m", "a range above is a fault")
    vision_tilt_max_rad: float = _f("rad", "[plant.vision] tilt_max_rad", "a target tilted further is a fault")
    vision_port_in_target_m: tuple = _f("m", "[plant.vision] port_in_target_m", "the port in the target frame (3)")
    tracker_discount: float = _f("1", "[plant.following] tracker_discount", "the port tracker's discount (held "
                                 "by the pins or the latch)")
    free_tracker_discount: float = _f("1", "[plant.following] free_tracker_discount", "... with the port free")
    tracker_speed_max_m_s: float = _f("m/s", "max([runtime] port_speed_max_m_s, [limits] relative_speed_max_m_s)",
                                      "the tracker's speed bound")
    # -- the phase machine and the pins ---------------------------------------------------------
    contact_gate_n: float = _f("N", "[runtime] contact_gate_n", "the gated Fx above which the approach becomes "
                               "the docking")
    contact_filter_s: float = _f("s", "[runtime] contact_filter_s", "the contact gate's low-pass time constant")
    contact_window_m: float = _f("m", "[runtime] contact_window_m", "the gate is armed within this of contact")
    pin_aware: bool = _f("-", "[plant.compliance] enabled", "the guide pins' tips meet the port first")
    pin_reach_m: float = _f("m", "[plant.docking] pin_length_m if pin_aware else 0", "how far ahead of the "
                            "connector's face the pins reach")
    pin_out_m: float = _f("m", "[plant.docking] pin_length_m + [plant.following] pin_clear_margin_m",
                          "the connector's x behind the port at which the pin is out")
    bore_gap_m: float = _f("m", "[plant.docking] pin_length_m - chamfer_depth_m", "the port's x less the "
                           "connector's below which the pins are in their bores")
    withdraw_speed_m_s: float = _f("m/s", "[plant.compliance] withdraw_speed_m_s (disabled: [limits] "
                                   "approach_speed_max_m_s)", "the withdrawal's speed along -x")
    safe_stop_retract: bool = _f("-", "[runtime] safe_stop == 'retract'", "the safe stop backs off along -x "
                                 "(false: it holds)")
    retract_distance_m: float = _f("m", "[runtime] retract_distance_m", "how far the retract backs off")
    # -- the undock ------------------------------------------------------------------------------
    undock_relaxed_force_n: float = _f("N", "[plant.compliance] undock_relaxed_force_n", "the lateral force under "
                                       "which the latched connector counts as relaxed")
    undock_relaxed_hold_s: float = _f("s", "[plant.compliance] undock_relaxed_hold_s", "... for this long")
    undock_relax_timeout_s: float = _f("s", "[plant.compliance] undock_relax_timeout_s", "not relaxed in this "
                                       "long: a fault")
    latch_open_timeout_s: float = _f("s", "[plant.compliance] latch_open_timeout_s", "the latch still closed "
                                     "this long after its release: a fault")
    undock_relax_corner_rad_s: float = _f("rad/s", "[plant.compliance] undock_relax_corner_rad_s", "RELAX's "
                                          "low pass of the speed")
    # -- the reference --------------------------------------------------------------------------
    approach_speed_max_m_s: float = _f("m/s", "[limits] approach_speed_max_m_s", "the approach's and the "
                                       "tracking's speed (x, y, z)")
    approach_accel_max_m_s2: float = _f("m/s^2", "[limits] approach_accel_max_m_s2", "their acceleration; the "
                                        "withdrawal's")
    rotation_speed_max_rad_s: float = _f("rad/s", "[runtime] rotation_speed_max_rad_s", "the angles' tracking "
                                         "speed and rate limit")
    rotation_accel_max_rad_s2: float = _f("rad/s^2", "[runtime] rotation_accel_max_rad_s2", "their acceleration")
    reference_speed_max_m_s: float = _f("m/s", "[runtime] reference_speed_max_m_s", "the reference's rate limit "
                                        "(x, y, z); the port following's speed")
    tracking_accel_max_m_s2: float = _f("m/s^2", "min([limits] tracking_accel_max_m_s2, the legs' lateral "
                                        "acceleration (laws.platform.leg_capacity))", "the port following's "
                                        "acceleration")
    contact_depth_m: float = _f("m", "[runtime] contact_depth_m", "how far past the port the approach aims")
    replan_threshold_m: float = _f("m", "[runtime] replan_threshold_m", "the port's x motion that re-plans the "
                                   "quintic")
    lead_s: float = _f("s", "ramp_lag([hydraulic] poles_re, poles_im) - servo_period_s", "the port led by its "
                       "speed times this")
    lateral_bandwidth_rad_s: float = _f("rad/s", "[hydraulic] bandwidth_rad_s x LATERAL_BANDWIDTH_FRACTION",
                                        "the port following's triple pole")
    insertion_speed_m_s: float = _f("m/s", "[plant.compliance] insertion_speed_m_s (disabled: inf)", "the "
                                    "approach's last part's speed")
    # -- the Cartesian impedance and the estimator -------------------------------------------------
    impedance_mass: tuple = _f("kg | kg m^2", "[impedance] mass", "m_d per axis (6)")
    impedance_damping: tuple = _f("N s/m | N m s/rad", "[impedance] damping", "b_d per axis (6)")
    impedance_stiffness: tuple = _f("N/m | N m/rad", "[impedance] stiffness", "k_d per axis (6)")
    impedance_desired_force: tuple = _f("N | N m", "[impedance] desired_force", "f_r per axis (6)")
    adaptive_gamma1: float = _f("1/(m^2 s)", "[adaptive] gamma1", "eq. 78's gain")
    adaptive_gamma2: float = _f("1/s", "[adaptive] gamma2", "eq. 79's gain")
    adaptive_stiffness_min_n_per_m: float = _f("N/m", "[adaptive] stiffness_min", "k_e~'s lower bound")
    adaptive_stiffness_max_n_per_m: float = _f("N/m", "[adaptive] stiffness_max", "k_e~'s upper bound")
    adaptive_contact_gate_n: float = _f("N", "[adaptive] contact_gate_n", "the force at or below which the "
                                        "estimator is frozen (and the insertion searches)")
    adaptive_freeze_out_of_contact: bool = _f("-", "[adaptive] freeze_out_of_contact", "freeze it out of contact")
    k_e_initial_n_per_m: float = _f("N/m", "[adaptive] k_e_initial", "k_e~ at engagement")
    x_e_initial_m: float = _f("m", "[adaptive] x_e_initial", "x_e~ at engagement, from the origin")
    desired_force_n: float = _f("N", "[adaptive] desired_force_n", "the estimator's f_r")
    latched_mass_kg: tuple = _f("kg", "[plant.compliance] latched_mass", "the engaged admittance's m_f (3)")
    latched_damping_n_s_per_m: tuple = _f("N s/m", "[plant.compliance] latched_damping", "its b_f (3)")
    latched_damping_hf_n_s_per_m: tuple = _f("N s/m", "[plant.compliance] latched_damping_hf", "its b_h (3)")
    latched_washout_rad_s: float = _f("rad/s", "[plant.compliance] latched_washout_rad_s", "its washout w_u")
    search_speed_m_s: float = _f("m/s", "[plant.compliance] insertion_speed_m_s if engaged_admittance else 0",
                                 "docking out of contact: the face estimate's advance")
    insertion_force_n: float = _f("N", "[plant.compliance] insertion_force_n", "the push below which the "
                                  "insertion still searches (the bores' friction)")
    # -- the force plate ----------------------------------------------------------------------
    plate_compensated: bool = _f("-", "force_sensor == 'plate' and [plant.body] front_mass_kg > 0", "the plate's "
                                 "inertial wrench taken out of its reading")
    front_mass_kg: float = _f("kg", "[plant.body] front_mass_kg", "the part in front of the plate")
    front_cog_m: tuple = _f("m", "[plant.body] front_cog_m", "its centre of gravity in {P} (3)")
    front_inertia_kg_m2: tuple = _f("kg m^2", "[plant.body] front_inertia_kg_m2", "its inertia (Ixx, Iyy, Izz, "
                                    "Ixy, Ixz, Iyz)")
    force_plate_m: tuple = _f("m", "[plant.body] force_plate_m", "the plate's origin in {P} (3)")
    connector_face_m: tuple = _f("m", "[plant.docking] connector_face_m", "the point in {P} the contact moment "
                                 "is reported about (3)")
    loop_poles_re: tuple = _f("rad/s", "[hydraulic] poles_re", "the designed leg loop's poles, real parts")
    loop_poles_im: tuple = _f("rad/s", "[hydraulic] poles_im", "... imaginary parts")
    force_filter_hz: float = _f("Hz", "[plant.sensors] force_filter_hz", "the plate's anti-aliasing low-pass")
    front_accelerometer: bool = _f("-", "[plant.sensors] front_accelerometer", "the front part's accelerometer "
                                   "is read")

    @classmethod
    def from_gain_file(cls, gains: GainFile, *, use_forward_kinematics: bool = True, force_sensor: str = "plate",
                       feedforward: bool = True, compliance: bool = True) -> "RuntimeConfig":
        """The configuration of a complete, verified gain file (not re-verified here).

        Parameters
        ----------
        gains
            The gain file (``verify`` has passed it).
        use_forward_kinematics, force_sensor, feedforward, compliance
            As for :class:`~umbilical_design.runtime.controller.Controller`.

        Returns
        -------
        RuntimeConfig
        """
        if force_sensor not in FORCE_SENSORS:
            raise ValueError(f"force_sensor {force_sensor!r}: 'plate' or 'contact'")
        plant, lim, rt, h = gains.plant, gains.limits, gains.runtime, gains.hydraulic
        imp, ad = gains.impedance, gains.adaptive
        body, cyl, dock, fol, comp = plant.body, plant.cylinder, plant.docking, plant.following, plant.compliance
        vis = plant.vision
        st = Stewart.from_plant(plant)
        # the legs' lateral capacity, capped by [limits]
        lateral_accel, _ = runtime_lateral_limits(plant, lim.tracking_accel_max_m_s2, rt.reference_speed_max_m_s)
        dt = 1.0 / gains.rates.servo_hz
        dt_force = 1.0 / gains.rates.force_hz
        loop = sampled_loop(h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af, dt, h.observer_pole)
        engaged = compliance and comp.enabled
        flt = lambda v: tuple(float(x) for x in v)     # noqa: E731
        return cls(
            use_forward_kinematics=bool(use_forward_kinematics), force_sensor=force_sensor,
            feedforward=bool(feedforward), engaged_admittance=bool(engaged),
            servo_period_s=dt, force_period_s=dt_force, follow_fraction=min(1.0, dt / dt_force),
            base_joints_m=flt(st.base.ravel()), platform_joints_m=flt(st.platform.ravel()),
            leg_length_min_m=st.length_min_m, leg_length_max_m=st.length_max_m, home_offset_m=st.home_offset_m,
            stroke_margin_m=lim.stroke_margin_m, stroke_low_m=st.length_min_m + lim.stroke_margin_m,
            stroke_high_m=st.length_max_m - lim.stroke_margin_m,
            clock_tolerance_s=rt.clock_tolerance_s, contact_force_limit_n=lim.contact_force_limit_n,
            force_timeout_s=rt.force_timeout_s, vision_timeout_s=lim.vision_timeout_s,
            pressure_max_pa=plant.supply.supply_pressure_pa + rt.pressure_tolerance_pa,
            omega_h_rad_s=h.omega_h_rad_s, zeta_h=h.zeta_h, k_sh=h.k_sh, k_df=h.k_df, k_vf=h.k_vf, k_af=h.k_af,
            input_max_v=h.input_max_v, observer_pole=h.observer_pole,
            observer_coefficients=tuple(observer_coefficients(loop)), compensated=bool(h.compensated),
            supply_pressure_pa=plant.supply.supply_pressure_pa,
            compensation_guard_fraction=h.compensation_guard_fraction,
            compensation_deadband_v=h.compensation_deadband_v,
            lvdt_plausible_low_m=st.length_min_m - LVDT_PLAUSIBLE_M,
            lvdt_plausible_high_m=st.length_max_m + LVDT_PLAUSIBLE_M,
            lvdt_innovation_max_m=rt.lvdt_innovation_max_m, sensor_fault_ticks=rt.sensor_fault_ticks,
            watchdog_gain=min(1.0, dt / rt.watchdog_s), watchdog_duty_max=rt.watchdog_duty_max,
            leg_error_max_m=rt.leg_error_max_m, lvdt_noise_m=plant.sensors.lvdt_noise_m,
            flow_pressure_coefficient=plant.valve.flow_pressure_coefficient_m3_per_s_pa,
            decoupled=h.decoupling == "leg-space-mass", body_mass_kg=body.mass_kg, body_cog_m=flt(body.cog_m),
            body_inertia_kg_m2=flt(body.inertia.ravel()), gravity_m_s2=flt(body.gravity_m_s2),
            leg_moving_mass_kg=body.leg_moving_mass_kg, bulk_modulus_pa=plant.fluid.bulk_modulus_pa,
            cap_area_m2=cyl.cap_area_m2, rod_side_area_m2=cyl.rod_side_area_m2,
            dead_volume_cap_m3=cyl.dead_volume_cap_m3, dead_volume_rod_m3=cyl.dead_volume_rod_m3,
            stroke_m=cyl.stroke_m,
            port_relative_speed_max_m_s=lim.relative_speed_max_m_s, port_speed_max_m_s=rt.port_speed_max_m_s,
            port_speed_window_s=rt.port_speed_window_s, tracking_error_far_m=lim.tracking_error_far_m,
            tracking_error_near_m=lim.tracking_error_near_m, near_distance_m=lim.near_distance_m,
            vision_focal_length_px=vis.focal_length_px, vision_image_half_width_px=vis.image_half_width_px,
            vision_image_half_height_px=vis.image_half_height_px,
            vision_camera_position_m=tuple(vis.camera_position_m),
            vision_camera_rotation_rad=tuple(vis.camera_rotation_rad),
            vision_laser_offsets_m=tuple(vis.laser_offsets_m), vision_laser_range_min_m=vis.laser_range_min_m,
            vision_laser_range_max_m=vis.laser_range_max_m, vision_tilt_max_rad=vis.tilt_max_rad,
            vision_port_in_target_m=tuple(vis.port_in_target_m),
            tracker_discount=fol.tracker_discount, free_tracker_discount=fol.free_tracker_discount,
            tracker_speed_max_m_s=max(rt.port_speed_max_m_s, lim.relative_speed_max_m_s),
            contact_gate_n=rt.contact_gate_n, contact_filter_s=rt.contact_filter_s,
            contact_window_m=rt.contact_window_m, pin_aware=bool(comp.enabled),
            pin_reach_m=dock.pin_length_m if comp.enabled else 0.0,
            pin_out_m=dock.pin_length_m + fol.pin_clear_margin_m, bore_gap_m=dock.pin_length_m - dock.chamfer_depth_m,
            withdraw_speed_m_s=comp.withdraw_speed_m_s if comp.enabled else lim.approach_speed_max_m_s,
            safe_stop_retract=rt.safe_stop == "retract", retract_distance_m=rt.retract_distance_m,
            undock_relaxed_force_n=comp.undock_relaxed_force_n, undock_relaxed_hold_s=comp.undock_relaxed_hold_s,
            undock_relax_timeout_s=comp.undock_relax_timeout_s, latch_open_timeout_s=comp.latch_open_timeout_s,
            undock_relax_corner_rad_s=comp.undock_relax_corner_rad_s,
            approach_speed_max_m_s=lim.approach_speed_max_m_s, approach_accel_max_m_s2=lim.approach_accel_max_m_s2,
            rotation_speed_max_rad_s=rt.rotation_speed_max_rad_s,
            rotation_accel_max_rad_s2=rt.rotation_accel_max_rad_s2,
            reference_speed_max_m_s=rt.reference_speed_max_m_s,
            tracking_accel_max_m_s2=lateral_accel,
            contact_depth_m=rt.contact_depth_m, replan_threshold_m=rt.replan_threshold_m,
            lead_s=ramp_lag_s(h.poles_re, h.poles_im) - dt,
            lateral_bandwidth_rad_s=h.bandwidth_rad_s * LATERAL_BANDWIDTH_FRACTION,
            insertion_speed_m_s=comp.insertion_speed_m_s if comp.enabled else math.inf,
            impedance_mass=flt(imp.mass), impedance_damping=flt(imp.damping), impedance_stiffness=flt(imp.stiffness),
            impedance_desired_force=flt(imp.desired_force),
            adaptive_gamma1=ad.gamma1, adaptive_gamma2=ad.gamma2, adaptive_stiffness_min_n_per_m=ad.stiffness_min,
            adaptive_stiffness_max_n_per_m=ad.stiffness_max, adaptive_contact_gate_n=ad.contact_gate_n,
            adaptive_freeze_out_of_contact=bool(ad.freeze_out_of_contact), k_e_initial_n_per_m=ad.k_e_initial,
            x_e_initial_m=ad.x_e_initial, desired_force_n=ad.desired_force_n,
            latched_mass_kg=flt(comp.latched_mass), latched_damping_n_s_per_m=flt(comp.latched_damping),
            latched_damping_hf_n_s_per_m=flt(comp.latched_damping_hf),
            latched_washout_rad_s=comp.latched_washout_rad_s,
            search_speed_m_s=comp.insertion_speed_m_s if engaged else 0.0, insertion_force_n=comp.insertion_force_n,
            plate_compensated=force_sensor == "plate" and body.front_mass_kg > 0, front_mass_kg=body.front_mass_kg,
            front_cog_m=flt(body.front_cog_m), front_inertia_kg_m2=flt(body.front_inertia_kg_m2),
            force_plate_m=flt(body.force_plate_m), connector_face_m=flt(dock.connector_face_m),
            loop_poles_re=flt(h.poles_re), loop_poles_im=flt(h.poles_im),
            force_filter_hz=plant.sensors.force_filter_hz, front_accelerometer=bool(plant.sensors.front_accelerometer))


def field_table() -> list[tuple[str, str, str, str]]:
    """(name, unit, source in the gain file, meaning) of every :class:`RuntimeConfig` field, in order."""
    return [(f.name, f.metadata["unit"], f.metadata["source"], f.metadata["doc"]) for f in fields(RuntimeConfig)]


DOCS_BEGIN = "<!-- the tables below: umbilical_design.runtime.config.docs_tables() -->"
DOCS_END = "<!-- end of the generated tables -->"


def docs_tables() -> str:
    """The field tables of ``docs/runtime.md`` (:class:`RuntimeConfig`, then
    :class:`~.state.ControllerState` and each part's state struct in it), markdown, between
    :data:`DOCS_BEGIN` and :data:`DOCS_END`."""
    from .state import field_table as state_fields
    from .state import part_tables

    def cell(text: str) -> str:
        return text.replace("|", "\\|")

    out = [DOCS_BEGIN, "", "`RuntimeConfig` (frozen; built once at activation):", "",
           "| field | unit | from the gain file | meaning |", "|---|---|---|---|"]
    out += [f"| `{n}` | {cell(u)} | {cell(s)} | {cell(d)} |" for n, u, s, d in field_table()]
    out += ["", "`ControllerState` (changed by the tick):", "", "| field | unit | meaning |", "|---|---|---|"]
    out += [f"| `{n}` | {cell(u)} | {cell(d)} |" for n, u, d in state_fields()]
    for path, name, rows in part_tables():
        out += ["", f"`state.{path}`, a `{name}`:", "", "| field | unit | meaning |", "|---|---|---|"]
        out += [f"| `{n}` | {cell(u)} | {cell(d)} |" for n, u, d in rows]
    out += ["", DOCS_END]
    return "\n".join(out)
