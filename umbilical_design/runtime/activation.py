"""What the runtime does once, at activation: refuse a gain file that check-gains would fail,
then build the controller's parts from it (every tolerance, gain and limit from the file).

Each ``*_from`` function builds one part of :class:`~umbilical_design.runtime.controller.Controller`
from the gain file alone; :func:`build_parts` builds them all, wired together (the plate's
compensation into the screen, the estimator into the impedance), as a :class:`Parts`.
"""

from __future__ import annotations

from typing import NamedTuple

from ..laws.platform.decoupling import LegSpaceDecoupling
from ..core.errors import GainFileError
from ..gainfile.file import GainFile
from ..laws.hydraulic.command import ThreeStateGains
from ..laws.hydraulic.observer import SampledLoop, observer_coefficients, sampled_loop
from ..laws.hydraulic.valve import FlowCompensation
from ..laws.impedance.adaptive import AdaptiveEstimator
from ..laws.impedance.port_tracker import PortTracker
from ..laws.impedance.target import impedance_filter
from ..laws.platform.stewart import Stewart
from ..laws.vision.chain import VisionChain
from .cartesian import CartesianImpedance
from .legs import LegServos, LegServoSettings
from .phases import PhaseMachine
from .plate import PlateCompensation
from .pose import PoseEstimator
from .reference import LATERAL_BANDWIDTH_FRACTION, ReferenceGenerator, ReferenceLimits, ramp_lag_s
from .screen import MeasurementScreen, ScreenLimits

__all__ = ["LVDT_PLAUSIBLE_M", "Parts", "build_parts", "refuse_unverified"]

LVDT_PLAUSIBLE_M = 0.05   # a leg reading further than this beyond a stroke end is no length: predict only


def refuse_unverified(gains: GainFile) -> None:
    """Raise :class:`GainFileError` naming every failing check-gains criterion of ``gains``."""
    from ..verify import verify_gainfile          # sympy-, click-free; loaded only at activation

    failed = [c for c in verify_gainfile(gains) if not c.ok]
    if failed:
        names = ", ".join(c.name for c in failed)
        raise GainFileError("(file)", names, f"fails {len(failed)} check-gains criteria; the runtime runs only a "
                            "verified gain file (run `umbilical-design check-gains` for the details)", path=None)


class Parts(NamedTuple):
    """The controller's parts, built from one gain file (see :func:`build_parts`).

    Attributes
    ----------
    stewart
        The platform's kinematics (``[plant]``).
    screen
        :class:`~.screen.MeasurementScreen`.
    loop
        The sampled leg loop check-gains verified (``hydraulic.observer.sampled_loop``).
    comp
        The flow compensation h(p_L), or None (``[hydraulic] compensated`` false).
    legs
        :class:`~.legs.LegServos`.
    pose_estimator
        :class:`~.pose.PoseEstimator`.
    plate
        :class:`~.plate.PlateCompensation` (the plate's inertial wrench out of its reading), or
        None (the contact sensor, or nothing in front of the plate).
    estimator
        The x axis's :class:`~umbilical_design.impedance.adaptive.AdaptiveEstimator`.
    impedance
        :class:`~.cartesian.CartesianImpedance`.
    port_tracker
        :class:`~umbilical_design.impedance.port_motion.PortTracker` (eq. 45's X_d').
    machine
        :class:`~.phases.PhaseMachine`.
    reference
        :class:`~.reference.ReferenceGenerator`.
    """

    stewart: Stewart
    screen: MeasurementScreen
    loop: SampledLoop
    comp: FlowCompensation | None
    legs: LegServos
    pose_estimator: PoseEstimator
    plate: PlateCompensation | None
    estimator: AdaptiveEstimator
    impedance: CartesianImpedance
    port_tracker: PortTracker
    machine: PhaseMachine
    reference: ReferenceGenerator


def stroke_window(gains: GainFile, stewart: Stewart) -> tuple[float, float]:
    """The leg lengths the runtime allows [m]: the stroke less ``[limits] stroke_margin_m``."""
    m = gains.limits.stroke_margin_m
    return stewart.length_min_m + m, stewart.length_max_m - m


def screen_from(gains: GainFile, stewart: Stewart) -> MeasurementScreen:
    """The measurement screen with the file's tolerances (``[runtime]``, ``[limits]``)."""
    lim, rt = gains.limits, gains.runtime
    low, high = stroke_window(gains, stewart)
    return MeasurementScreen(ScreenLimits(
        servo_period_s=1.0 / gains.rates.servo_hz, clock_tolerance_s=rt.clock_tolerance_s, stroke_low_m=low,
        stroke_high_m=high, force_limit_n=lim.contact_force_limit_n, force_timeout_s=rt.force_timeout_s,
        vision_timeout_s=lim.vision_timeout_s,
        pressure_max_pa=gains.plant.supply.supply_pressure_pa + rt.pressure_tolerance_pa))


def decoupling_from(gains: GainFile) -> LegSpaceDecoupling | None:
    """The leg law's D(q) when ``[hydraulic] decoupling = "leg-space-mass"`` (at home until
    the first pose; ``dynamics.decoupling``), else None."""
    h = gains.hydraulic
    if h.decoupling != "leg-space-mass":
        return None
    dec = LegSpaceDecoupling(gains.plant, omega_nom_rad_s=h.omega_h_rad_s, k_sh=h.k_sh)
    dec.refresh(dec.stewart.home)
    return dec


def legs_from(gains: GainFile, stewart: Stewart) -> tuple[SampledLoop, FlowCompensation | None, LegServos]:
    """The six leg servos on the sampled loop check-gains verified (radius, noise gain), with the
    flow compensation of ``[hydraulic]`` (its guard and deadband) when it is on."""
    h, rt, plant = gains.hydraulic, gains.runtime, gains.plant
    dt = 1.0 / gains.rates.servo_hz
    loop = sampled_loop(h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af, dt, rt.observer_pole)
    comp = (FlowCompensation.from_section(plant.supply.supply_pressure_pa, guard_fraction=h.compensation_guard_fraction,
                                          deadband_v=h.compensation_deadband_v, input_max_v=h.input_max_v)
            if h.compensated else None)
    legs = LegServos(observer_coefficients(loop), ThreeStateGains(h.k_df, h.k_vf, h.k_af, h.input_max_v), comp,
                     LegServoSettings(
                         plausible_low_m=stewart.length_min_m - LVDT_PLAUSIBLE_M,
                         plausible_high_m=stewart.length_max_m + LVDT_PLAUSIBLE_M,
                         glitch_m=rt.lvdt_innovation_max_m, fault_ticks=rt.sensor_fault_ticks,
                         watchdog_gain=min(1.0, dt / rt.watchdog_s), watchdog_duty_max=rt.watchdog_duty_max,
                         leg_error_max_m=rt.leg_error_max_m), decoupling_from(gains))
    return loop, comp, legs


def pose_estimator_from(gains: GainFile, stewart: Stewart, use_forward_kinematics: bool) -> PoseEstimator:
    """Forward kinematics, the port from vision (eqs. 1-10) and vision's speed screen."""
    lim, rt = gains.limits, gains.runtime
    return PoseEstimator(stewart, use_forward_kinematics=use_forward_kinematics, fault_ticks=rt.sensor_fault_ticks,
                         port_speed_max_m_s=lim.relative_speed_max_m_s, off_axis_max_m=lim.tracking_error_far_m,
                         vision=VisionChain(gains.plant.vision), approach_speed_max_m_s=rt.port_speed_max_m_s,
                         speed_window_s=rt.port_speed_window_s)


def impedance_from(gains: GainFile, *, feedforward: bool = True,
                   compliance: bool = True) -> tuple[AdaptiveEstimator, CartesianImpedance]:
    """Eq. 45 per axis at the force period, and the x axis's estimator: ``[adaptive]`` is the
    law's AdaptiveParams (plus the initial estimates, ``x_e_initial`` included); the engaged
    admittance and the insertion's search from the plant's ``[compliance]`` (issue 14; off, and
    b_d X_d' off, for the previous design's comparison: see the Controller)."""
    imp, ad, plant = gains.impedance, gains.adaptive, gains.plant
    dt_force = 1.0 / gains.rates.force_hz
    estimator = AdaptiveEstimator(ad, k_e_initial=ad.k_e_initial, x_e_initial=ad.x_e_initial, f_r=ad.desired_force_n)
    c, d = plant.compliance, plant.docking
    compliance = compliance and c.enabled
    impedance = CartesianImpedance(
        [impedance_filter(imp.mass[i], imp.damping[i], imp.stiffness[i], dt_force) for i in range(6)],
        imp.stiffness, imp.desired_force, estimator, ad.k_e_initial, ad.x_e_initial, dt_force,
        damping=imp.damping if feedforward else None,
        latched=(c.latched_mass, c.latched_damping, c.latched_damping_hf, c.latched_washout_rad_s) if compliance else None,
        force_limit_n=gains.limits.contact_force_limit_n, search_speed_m_s=c.insertion_speed_m_s if compliance else 0.0,
        contact_gate_n=ad.contact_gate_n, bore_gap_m=d.pin_length_m - d.chamfer_depth_m,
        insertion_force_n=c.insertion_force_n, set_point_speed_m_s=gains.limits.approach_speed_max_m_s)
    return estimator, impedance


def machine_from(gains: GainFile) -> PhaseMachine:
    """The phase machine (§5.3) with the file's tracking windows and the approach's contact gate
    (``[runtime] contact_gate_n``, on the Fx of :class:`~..impedance.plate_inertia.ContactGateFilter`)."""
    lim = gains.limits
    return PhaseMachine(tracking_error_far_m=lim.tracking_error_far_m, tracking_error_near_m=lim.tracking_error_near_m,
                        near_distance_m=lim.near_distance_m, contact_gate_n=gains.runtime.contact_gate_n)


def reference_from(gains: GainFile, home: tuple) -> ReferenceGenerator:
    """The reference generator with ``[limits]``' approach and ``[runtime]``'s rate limits; the
    approach's port following with ``[limits] tracking_accel_max_m_s2``, the loop's
    bandwidth and its ramp lag (``runtime.reference``)."""
    lim, rt, h = gains.limits, gains.runtime, gains.hydraulic
    dt = 1.0 / gains.rates.servo_hz
    v_step = rt.reference_speed_max_m_s * dt, rt.rotation_speed_max_rad_s * dt
    return ReferenceGenerator(ReferenceLimits(
        servo_period_s=dt,
        track_speed=(lim.approach_speed_max_m_s,) * 3 + (rt.rotation_speed_max_rad_s,) * 3,
        track_accel=(lim.approach_accel_max_m_s2,) * 3 + (rt.rotation_accel_max_rad_s2,) * 3,
        step_max=(v_step[0],) * 3 + (v_step[1],) * 3, approach_speed_m_s=lim.approach_speed_max_m_s,
        approach_accel_m_s2=lim.approach_accel_max_m_s2, contact_depth_m=rt.contact_depth_m,
        replan_threshold_m=rt.replan_threshold_m, lateral_speed_m_s=rt.reference_speed_max_m_s,
        lateral_accel_m_s2=lim.tracking_accel_max_m_s2, lead_s=ramp_lag_s(h.poles_re, h.poles_im) - dt,
        lateral_bandwidth_rad_s=h.bandwidth_rad_s * LATERAL_BANDWIDTH_FRACTION, **pin_aware_limits(gains)), home)


def pin_aware_limits(gains: GainFile) -> dict:
    """The approach's pin-aware part (``[compliance]`` enabled): the pins' reach, the contact
    window and the insertion speed for :class:`~.reference.ReferenceLimits` (none: the approach
    to the face at its speed)."""
    c = gains.plant.compliance
    if not c.enabled:
        return {}
    return {"pin_reach_m": gains.plant.docking.pin_length_m, "contact_window_m": gains.runtime.contact_window_m,
            "insertion_speed_m_s": c.insertion_speed_m_s}


def build_parts(gains: GainFile, *, use_forward_kinematics: bool = True, force_sensor: str = "plate",
                feedforward: bool = True, compliance: bool = True) -> Parts:
    """Every part of the controller from ``gains`` (not re-verified here: :func:`refuse_unverified`).

    Parameters
    ----------
    gains
        A parsed, complete gain file.
    use_forward_kinematics, force_sensor, feedforward, compliance
        As for :class:`~umbilical_design.runtime.controller.Controller` ('plate': a
        :class:`~.plate.PlateCompensation` goes into the screen when there is a mass in front of
        the plate).

    Returns
    -------
    Parts

    Examples
    --------
    >>> from umbilical_design.gainfile.file import load_gainfile                 # doctest: +SKIP
    >>> build_parts(load_gainfile("examples/gains.toml")).machine.phase     # doctest: +SKIP
    <Phase.PREPARATION: 0>
    """
    plant = gains.plant
    stewart = Stewart.from_plant(plant)
    screen = screen_from(gains, stewart)
    loop, comp, legs = legs_from(gains, stewart)
    pose_estimator = pose_estimator_from(gains, stewart, use_forward_kinematics)
    plate = None
    if force_sensor == "plate" and plant.body.front_mass_kg > 0:
        h = gains.hydraulic
        plate = PlateCompensation(plant.body, h.poles_re, h.poles_im, 1.0 / gains.rates.servo_hz, pose_estimator.pose,
                                  anti_alias_hz=plant.sensors.force_filter_hz,
                                  accelerometer=plant.sensors.front_accelerometer,
                                  face_m=plant.docking.connector_face_m)
        screen.compensation = plate
    estimator, impedance = impedance_from(gains, feedforward=feedforward, compliance=compliance)
    fol = plant.following
    return Parts(stewart=stewart, screen=screen, loop=loop, comp=comp, legs=legs, pose_estimator=pose_estimator,
                 plate=plate, estimator=estimator, impedance=impedance,
                 port_tracker=PortTracker(fol.tracker_discount, max(gains.runtime.port_speed_max_m_s,
                                                                    gains.limits.relative_speed_max_m_s),
                                          fol.free_tracker_discount),
                 machine=machine_from(gains), reference=reference_from(gains, tuple(stewart.home.tolist())))
