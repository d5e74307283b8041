"""What the runtime does once, at activation: refuse a gain file that check-gains would fail,
then build the controller's parts from its :class:`~.config.RuntimeConfig` (every tolerance,
gain and limit from the file, read once there).

Each ``*_from`` function builds one part of :class:`~umbilical_design.runtime.controller.Controller`
from the configuration alone; :func:`build_parts` builds them all, wired together (the plate's
compensation into the screen, the estimator into the impedance), as a :class:`Parts`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..laws.platform.rigid_body import PlatformDynamics
from ..core.errors import GainFileError
from ..gainfile.file import GainFile
from ..laws.hydraulic.command import ThreeStateGains
from ..laws.hydraulic.jam import JamSettings, jam_settings
from ..laws.hydraulic.observer import ObserverCoefficients, SampledLoop, sampled_loop
from ..laws.hydraulic.valve import FlowCompensation
from ..laws.impedance.adaptive import AdaptiveEstimator
from ..laws.impedance.plate_inertia import PlateInertia
from ..laws.impedance.port_tracker import PortTracker
from ..laws.impedance.target import impedance_filter
from ..laws.platform.stewart import Stewart
from ..plant.sections.adaptive import AdaptiveParams
from ..laws.vision.chain import VisionChain
from ..plant.sections.vision import Vision
from .cartesian import CartesianImpedance
from .config import LVDT_PLAUSIBLE_M, RuntimeConfig
from .legs import ConfiguredDecoupling, LegServos, LegServoSettings
from .phases import PhaseMachine
from .plate import PlateCompensation
from .pose import PoseEstimator
from .reference import ReferenceGenerator, ReferenceLimits
from .screen import MeasurementScreen, ScreenLimits

__all__ = ["LVDT_PLAUSIBLE_M", "Parts", "activation_checks", "build_parts", "refuse_unverified"]


def activation_checks(gains: GainFile, *, plant_file: tuple[bytes, str] | None = None,
                      allow_unproven: bool = False) -> list:
    """Every check the activation makes of ``gains``, passed or not: check-gains' own
    (``verify.verify_gainfile`` with the gate's defaults: the coupled proof, the docking proof
    required and bound, its scenario and sensors included; ``plant_file`` = (bytes, path): also
    the rig's plant file against the provenance and the copy, as ``--plant``); the gates
    :func:`refuse_unverified` and ``runtime.trust`` apply, and the one the JSON export records it
    passed. ``allow_unproven``: a file without its docking proof is accepted (``check-gains
    --allow-unproven``; the docking simulation, which runs the runtime on the file to make the
    proof)."""
    from ..verify import verify_gainfile          # sympy-, click-free; loaded only at activation

    return verify_gainfile(gains, plant_file=plant_file, require_docking=not allow_unproven)


def refuse_unverified(gains: GainFile, *, allow_unproven: bool = False) -> None:
    """Raise :class:`GainFileError` naming every failing check-gains criterion of ``gains`` (a
    missing docking proof among them unless ``allow_unproven``), the first with its message."""
    failed = [c for c in activation_checks(gains, allow_unproven=allow_unproven) if not c.ok]
    if failed:
        names = ", ".join(c.name for c in failed)
        raise GainFileError("(file)", names, f"fails {len(failed)} check-gains criteria ({failed[0].name}: "
                            f"{failed[0].message}); the runtime runs only a verified gain file (run "
                            "`umbilical-design check-gains` for the details)", path=None)


class Parts(NamedTuple):
    """The controller's parts, built from one gain file (see :func:`build_parts`).

    Attributes
    ----------
    stewart
        The platform's kinematics (the config's joints and leg lengths).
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


def stewart_from(cfg: RuntimeConfig) -> Stewart:
    """The platform's kinematics from the config's joints and usable leg lengths."""
    return Stewart(np.array(cfg.base_joints_m).reshape(3, 6), np.array(cfg.platform_joints_m).reshape(3, 6),
                   length_min_m=cfg.leg_length_min_m, length_max_m=cfg.leg_length_max_m,
                   home_offset_m=cfg.home_offset_m)


def screen_from(cfg: RuntimeConfig) -> MeasurementScreen:
    """The measurement screen with the file's tolerances (``[runtime]``, ``[limits]``)."""
    return MeasurementScreen(ScreenLimits(
        servo_period_s=cfg.servo_period_s, clock_tolerance_s=cfg.clock_tolerance_s, stroke_low_m=cfg.stroke_low_m,
        stroke_high_m=cfg.stroke_high_m, force_limit_n=cfg.contact_force_limit_n, force_timeout_s=cfg.force_timeout_s,
        vision_timeout_s=cfg.vision_timeout_s, pressure_max_pa=cfg.pressure_max_pa))


def decoupling_from(cfg: RuntimeConfig) -> ConfiguredDecoupling | None:
    """The leg law's D(q) when ``[hydraulic] decoupling = "leg-space-mass"`` (at home until
    the first pose; ``dynamics.decoupling``), else None."""
    if not cfg.decoupled:
        return None
    dyn = PlatformDynamics(stewart_from(cfg), mass_kg=cfg.body_mass_kg, cog_m=cfg.body_cog_m,
                           inertia_kg_m2=np.array(cfg.body_inertia_kg_m2).reshape(3, 3),
                           gravity_m_s2=cfg.gravity_m_s2, leg_moving_mass_kg=cfg.leg_moving_mass_kg)
    dec = ConfiguredDecoupling(cfg, dyn)
    dec.refresh(dec.stewart.home)
    return dec


def loop_from(cfg: RuntimeConfig) -> SampledLoop:
    """The sampled leg loop check-gains verified (``hydraulic.observer.sampled_loop``)."""
    return sampled_loop(cfg.omega_h_rad_s, cfg.zeta_h, cfg.k_sh, cfg.k_df, cfg.k_vf, cfg.k_af, cfg.servo_period_s,
                        cfg.observer_pole)


def legs_from(cfg: RuntimeConfig) -> tuple[FlowCompensation | None, LegServos]:
    """The six leg servos on the sampled loop check-gains verified (the observer's coefficients),
    with the flow compensation of ``[hydraulic]`` (its guard and deadband) when it is on."""
    comp = (FlowCompensation.from_section(cfg.supply_pressure_pa, guard_fraction=cfg.compensation_guard_fraction,
                                          deadband_v=cfg.compensation_deadband_v, input_max_v=cfg.input_max_v)
            if cfg.compensated else None)
    legs = LegServos(ObserverCoefficients(*cfg.observer_coefficients),
                     ThreeStateGains(cfg.k_df, cfg.k_vf, cfg.k_af, cfg.input_max_v), comp,
                     LegServoSettings(
                         plausible_low_m=cfg.lvdt_plausible_low_m, plausible_high_m=cfg.lvdt_plausible_high_m,
                         glitch_m=cfg.lvdt_innovation_max_m, fault_ticks=cfg.sensor_fault_ticks,
                         watchdog_gain=cfg.watchdog_gain, watchdog_duty_max=cfg.watchdog_duty_max,
                         leg_error_max_m=cfg.leg_error_max_m,
                         jam=jam_from(cfg) if JAM_DETECTION else None), decoupling_from(cfg))
    return comp, legs


JAM_DETECTION = False
"""Whether the leg servos run the jam detector (``hydraulic.jam``). Off: its bound is not yet met
by a healthy rig. The observer's per-leg servo model mispredicts a healthy decoupled leg by
about half of its (virtual) command's effect on the Table-1 rig (seeds 39 and 44 of the
inserting proof crossed the bound by 0.2 % and 3 %) and by more than all of it on the §5 rig
(its averaged innovation reaches 1.5-2 times the bound through a healthy run). On the
stuck-valve scenario it stops the jams of 3.0, 3.5 and 4.0 s 0.25-0.5 s after the jam, 10-20 mm
inside the proven workspace, where the watchdog alone leaves it at 3.0 and 3.5 s."""

def jam_from(cfg: RuntimeConfig) -> JamSettings:
    """The jam detector's settings (``hydraulic.jam``): the observer's Phi, Gamma and L, the
    servo period, the LVDT noise, a load up to the contact-force limit on one leg (k_c F /
    A_cap^2) and the leg loop's settling (4 / its slowest pole's decay rate), at the stated
    false-alarm rate and flow tolerance."""
    c = cfg.observer_coefficients
    load_speed = cfg.flow_pressure_coefficient * cfg.contact_force_limit_n / cfg.cap_area_m2 ** 2
    settling = 4.0 / min(-re for re in cfg.loop_poles_re)
    return jam_settings(np.array(c[:9], dtype=float).reshape(3, 3), np.array(c[9:12], dtype=float),
                        np.array(c[12:15], dtype=float), cfg.servo_period_s, cfg.lvdt_noise_m, settling, load_speed)


def vision_from(cfg: RuntimeConfig) -> VisionChain:
    """Eqs. 1-10 with the config's camera, lasers and target."""
    return VisionChain(Vision(
        focal_length_px=cfg.vision_focal_length_px, image_half_width_px=cfg.vision_image_half_width_px,
        image_half_height_px=cfg.vision_image_half_height_px, camera_position_m=cfg.vision_camera_position_m,
        camera_rotation_rad=cfg.vision_camera_rotation_rad, laser_offsets_m=cfg.vision_laser_offsets_m,
        laser_range_min_m=cfg.vision_laser_range_min_m, laser_range_max_m=cfg.vision_laser_range_max_m,
        tilt_max_rad=cfg.vision_tilt_max_rad, port_in_target_m=cfg.vision_port_in_target_m))


def pose_estimator_from(cfg: RuntimeConfig, stewart: Stewart) -> PoseEstimator:
    """Forward kinematics, the port from vision (eqs. 1-10) and vision's speed screen."""
    return PoseEstimator(stewart, use_forward_kinematics=cfg.use_forward_kinematics,
                         fault_ticks=cfg.sensor_fault_ticks, port_speed_max_m_s=cfg.port_relative_speed_max_m_s,
                         off_axis_max_m=cfg.tracking_error_far_m, vision=vision_from(cfg),
                         approach_speed_max_m_s=cfg.port_speed_max_m_s, speed_window_s=cfg.port_speed_window_s)


def impedance_from(cfg: RuntimeConfig) -> tuple[AdaptiveEstimator, CartesianImpedance]:
    """Eq. 45 per axis at the force period, and the x axis's estimator: ``[adaptive]`` is the
    law's AdaptiveParams (plus the initial estimates, ``x_e_initial`` included); the engaged
    admittance and the insertion's search from the plant's ``[compliance]`` (off, and b_d X_d'
    off, for the previous design's comparison: see the Controller)."""
    dt_force = cfg.force_period_s
    params = AdaptiveParams(gamma1=cfg.adaptive_gamma1, gamma2=cfg.adaptive_gamma2,
                            stiffness_min=cfg.adaptive_stiffness_min_n_per_m,
                            stiffness_max=cfg.adaptive_stiffness_max_n_per_m,
                            contact_gate_n=cfg.adaptive_contact_gate_n,
                            freeze_out_of_contact=cfg.adaptive_freeze_out_of_contact)
    estimator = AdaptiveEstimator(params, k_e_initial=cfg.k_e_initial_n_per_m, x_e_initial=cfg.x_e_initial_m,
                                  f_r=cfg.desired_force_n)
    m, b, k = cfg.impedance_mass, cfg.impedance_damping, cfg.impedance_stiffness
    impedance = CartesianImpedance(
        [impedance_filter(m[i], b[i], k[i], dt_force) for i in range(6)],
        k, cfg.impedance_desired_force, estimator, cfg.k_e_initial_n_per_m, cfg.x_e_initial_m, dt_force,
        damping=b if cfg.feedforward else None,
        latched=((cfg.latched_mass_kg, cfg.latched_damping_n_s_per_m, cfg.latched_damping_hf_n_s_per_m,
                  cfg.latched_washout_rad_s) if cfg.engaged_admittance else None),
        force_limit_n=cfg.contact_force_limit_n, search_speed_m_s=cfg.search_speed_m_s,
        contact_gate_n=cfg.adaptive_contact_gate_n, bore_gap_m=cfg.bore_gap_m,
        insertion_force_n=cfg.insertion_force_n, set_point_speed_m_s=cfg.approach_speed_max_m_s)
    impedance.relax_corner(cfg.undock_relax_corner_rad_s)
    return estimator, impedance


def machine_from(cfg: RuntimeConfig) -> PhaseMachine:
    """The phase machine (§5.3) with the file's tracking windows and the approach's contact gate
    (``[runtime] contact_gate_n``, on the Fx of :class:`~..impedance.plate_inertia.ContactGateFilter`)."""
    return PhaseMachine(tracking_error_far_m=cfg.tracking_error_far_m, tracking_error_near_m=cfg.tracking_error_near_m,
                        near_distance_m=cfg.near_distance_m, contact_gate_n=cfg.contact_gate_n)


def reference_from(cfg: RuntimeConfig, home: tuple) -> ReferenceGenerator:
    """The reference generator with ``[limits]``' approach and ``[runtime]``'s rate limits; the
    approach's port following with ``[limits] tracking_accel_max_m_s2``, the loop's
    bandwidth and its ramp lag (``runtime.reference``); the pin-aware approach with
    ``[compliance]`` enabled (else the approach to the face at its speed)."""
    dt = cfg.servo_period_s
    v_step = cfg.reference_speed_max_m_s * dt, cfg.rotation_speed_max_rad_s * dt
    pins = {"pin_reach_m": cfg.pin_reach_m, "contact_window_m": cfg.contact_window_m,
            "insertion_speed_m_s": cfg.insertion_speed_m_s} if cfg.pin_aware else {}
    return ReferenceGenerator(ReferenceLimits(
        servo_period_s=dt,
        track_speed=(cfg.approach_speed_max_m_s,) * 3 + (cfg.rotation_speed_max_rad_s,) * 3,
        track_accel=(cfg.approach_accel_max_m_s2,) * 3 + (cfg.rotation_accel_max_rad_s2,) * 3,
        step_max=(v_step[0],) * 3 + (v_step[1],) * 3, approach_speed_m_s=cfg.approach_speed_max_m_s,
        approach_accel_m_s2=cfg.approach_accel_max_m_s2, contact_depth_m=cfg.contact_depth_m,
        replan_threshold_m=cfg.replan_threshold_m, lateral_speed_m_s=cfg.reference_speed_max_m_s,
        lateral_accel_m_s2=cfg.tracking_accel_max_m_s2, lead_s=cfg.lead_s,
        lateral_bandwidth_rad_s=cfg.lateral_bandwidth_rad_s, **pins), home)


def plate_from(cfg: RuntimeConfig, pose: list) -> PlateCompensation | None:
    """The plate's inertial wrench out of its reading (the plate sensor with a mass in front of
    it), on the pose estimate list ``pose``; else None."""
    if not cfg.plate_compensated:
        return None
    inertia = PlateInertia(cfg.front_mass_kg, cfg.front_cog_m, cfg.front_inertia_kg_m2, cfg.force_plate_m,
                           cfg.gravity_m_s2)
    return PlateCompensation(inertia, cfg.loop_poles_re, cfg.loop_poles_im, cfg.servo_period_s, pose,
                             anti_alias_hz=cfg.force_filter_hz, accelerometer=cfg.front_accelerometer,
                             face_m=cfg.connector_face_m)


def build_parts(cfg: RuntimeConfig | GainFile, *, use_forward_kinematics: bool = True, force_sensor: str = "plate",
                feedforward: bool = True, compliance: bool = True) -> Parts:
    """Every part of the controller from its configuration (not re-verified here:
    :func:`refuse_unverified`).

    Parameters
    ----------
    cfg
        The :class:`~.config.RuntimeConfig`; a gain file is made into one first (with the
        options below; they are the config's own otherwise).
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
    if not isinstance(cfg, RuntimeConfig):
        cfg = RuntimeConfig.from_gain_file(cfg, use_forward_kinematics=use_forward_kinematics,
                                           force_sensor=force_sensor, feedforward=feedforward, compliance=compliance)
    stewart = stewart_from(cfg)
    screen = screen_from(cfg)
    comp, legs = legs_from(cfg)
    pose_estimator = pose_estimator_from(cfg, stewart)
    plate = plate_from(cfg, pose_estimator.pose)
    screen.compensation = plate
    estimator, impedance = impedance_from(cfg)
    return Parts(stewart=stewart, screen=screen, loop=loop_from(cfg), comp=comp, legs=legs,
                 pose_estimator=pose_estimator, plate=plate, estimator=estimator, impedance=impedance,
                 port_tracker=PortTracker(cfg.tracker_discount, cfg.tracker_speed_max_m_s, cfg.free_tracker_discount),
                 machine=machine_from(cfg), reference=reference_from(cfg, tuple(stewart.home.tolist())))
