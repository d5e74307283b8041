"""What crosses the runtime's boundary each tick: the :class:`Measurement` the machine fills
and the :class:`Command` the controller returns. Both are allocated once and refilled."""

from __future__ import annotations

import math

import numpy as np

from .phases import Phase

__all__ = ["REQUESTS", "Command", "Measurement"]

REQUESTS = frozenset(("", "dock", "track", "undock", "stop", "reset"))
"""The operator requests a measurement may carry."""


class Measurement:
    """What the machine measures, with timestamps [s]. Allocate once and refill every tick.

    Attributes
    ----------
    t_s
        This tick's time [s]; must advance by one servo period per tick.
    leg_lengths_m
        The six LVDT lengths [m].
    load_pressures_pa
        p_L = p1 - p2 per leg [Pa]; NaN where no pressure sensor is fitted.
    force_n, force_t_s
        The contact force and moment the connector exerts on the port, in {B}
        (Fx, Fy, Fz [N], Mx, My, Mz [N m]), and the time of that sample [s].
    front_accel_m_s2
        The front part's accelerometer (``[sensors] front_accelerometer``), sampled with the
        force plate (stamp ``force_t_s``): the specific force a - g at the front part's centre of
        gravity in {B} [m/s^2], through the plate's anti-aliasing low-pass, not tared; NaN (the
        default): not given (the runtime then models the inertia in front of the plate).
    port_offset_m, vision_t_s
        The port minus the end-effector in {B} [m] (eq. 10) and the time of that vision sample
        [s] (-inf: none yet); a stamp must not go backward nor lie ahead of ``t_s``.
    camera_target, laser_ranges_m
        The raw vision sample of the same stamp: the target centre's image offset x_d, y_d
        [px] and its roll gamma [rad], and the three laser ranges [m]. NaN (the default): not
        given, ``port_offset_m`` is the offset. Any of the six a number: the raw data win --
        the runtime turns them into the offset through eqs. 1-10 (``vision.chain``) at each new
        ``vision_t_s``, with the pose of that tick, and ``port_offset_m`` is only screened.
    latched
        The docking device reports a latch.
    request
        '', 'dock', 'track' (approach without moving forward: §5.2's tracking), 'undock', 'stop'
        or 'reset'.

    Examples
    --------
    >>> m = Measurement()
    >>> m.leg_lengths_m.shape, m.request
    ((6,), '')
    """

    __slots__ = ("t_s", "leg_lengths_m", "load_pressures_pa", "force_n", "force_t_s", "front_accel_m_s2", "port_offset_m",
                 "vision_t_s", "camera_target", "laser_ranges_m", "latched", "request")

    def __init__(self) -> None:
        self.t_s = 0.0
        self.leg_lengths_m = np.zeros(6)
        self.load_pressures_pa = np.full(6, np.nan)
        self.force_n = np.zeros(6)
        self.force_t_s = 0.0
        self.front_accel_m_s2 = np.full(3, np.nan)
        self.port_offset_m = np.zeros(3)
        self.vision_t_s = -math.inf
        self.camera_target = np.full(3, np.nan)
        self.laser_ranges_m = np.full(3, np.nan)
        self.latched = False
        self.request = ""


class Command:
    """What the controller commands; the same object is refilled every tick.

    Attributes
    ----------
    valve_v
        The six valve commands [V], within +-input_max_v.
    phase, fault
        The phase (§5.3) and, in the safe stop, why.
    leg_reference_m, pose_reference, pose_estimate
        Leg-length references [m]; the Cartesian reference and estimate
        (x, y, z [m], roll, pitch, yaw [rad]).
    fk_iterations
        Forward-kinematics iterations this tick.
    force_error_n, k_e_estimate_n_per_m, x_e_estimate_m
        f_r - f_x [N] and the estimator's k_e~ [N/m] and x_e~ [m] (absolute), while docking.
    release_latch
        Open the docking device's latch (the undock, once relaxed: ``runtime.undock``); the
        device opens it on this and reports ``Measurement.latched`` false; False otherwise.
    advance_held
        The approach's forward motion is held on this tick by the §5.3 gate: the tracked y, z
        error is not below ``[limits] tracking_error_far_m`` (``tracking_error_near_m`` within
        ``near_distance_m`` of the port), or vision has given no port yet; False in every other
        phase and in a 'track' approach (which never advances).

    Examples
    --------
    >>> Command().phase
    <Phase.PREPARATION: 0>
    """

    __slots__ = ("valve_v", "phase", "leg_reference_m", "pose_reference", "pose_estimate", "fault",
                 "fk_iterations", "force_error_n", "k_e_estimate_n_per_m", "x_e_estimate_m", "release_latch",
                 "advance_held")

    def __init__(self) -> None:
        self.valve_v = np.zeros(6)
        self.phase = Phase.PREPARATION
        self.leg_reference_m = np.zeros(6)
        self.pose_reference = np.zeros(6)
        self.pose_estimate = np.zeros(6)
        self.fault = ""
        self.fk_iterations = 0
        self.force_error_n = 0.0
        self.k_e_estimate_n_per_m = 0.0
        self.x_e_estimate_m = 0.0
        self.release_latch = False
        self.advance_held = False
