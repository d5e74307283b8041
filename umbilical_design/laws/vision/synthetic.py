"""A synthetic camera and three lasers: what the rig's sensors report for a known target
(the forward model of :mod:`umbilical_design.laws.vision.chain`), for tests and simulations.

The image offset is the exact pinhole projection of the target centre, the ranges the exact
intersections of the three laser rays with the target plane -- not the paper's eqs. 1-6, which
the chain inverts and which are exact only for an untilted target.
"""

from __future__ import annotations

import math

from .chain import target_rotation
from ...plant.sections.vision import Vision
from ..platform.stewart import rotation
from .pose import Tilt

__all__ = ["camera_frame", "frame_for_port", "port_in_camera"]


def camera_frame(vision: Vision, target_in_camera_m, alpha_rad: float, beta_rad: float,
                 gamma_rad: float) -> tuple[float, float, float, float, float, float]:
    """(x_d [px], y_d [px], gamma [rad], d1, d2, d3 [m]) for a target centred at
    ``target_in_camera_m`` in {C} whose plane has the tilt (alpha, beta) and the roll gamma.

    Parameters
    ----------
    vision
        The rig's ``[vision]`` (focal length, laser offsets).
    target_in_camera_m
        The target centre in {C} (x, y, z) [m], z > 0.
    alpha_rad, beta_rad
        The plane's tilt: in {C} it is z = z_d + u tan(alpha) + v tan(beta) [rad].
    gamma_rad
        The target's roll about the optical axis [rad].

    Returns
    -------
    tuple of float
        What the camera and the lasers report.

    Examples
    --------
    >>> from umbilical_design.plant.file import default_plant
    >>> [round(v, 9) for v in camera_frame(default_plant().vision, (0.0, 0.0, 0.8), 0.0, 0.0, 0.1)]
    [0.0, 0.0, 0.1, 0.8, 0.8, 0.8]
    """
    x, y, z = (float(v) for v in target_in_camera_m)
    f = vision.focal_length_px
    ta, tb = math.tan(alpha_rad), math.tan(beta_rad)
    u = vision.laser_offsets_m
    # the plane through the centre: z = z + tan(alpha) (u - x) + tan(beta) (v - y)
    d = [z + ta * (u[2 * i] - x) + tb * (u[2 * i + 1] - y) for i in range(3)]
    return (f * x / z, f * y / z, gamma_rad, d[0], d[1], d[2])


def port_in_camera(vision: Vision, target_in_camera_m, alpha_rad: float, beta_rad: float,
                   gamma_rad: float) -> tuple[float, float, float]:
    """The fuel port in {C} [m] for the target of :func:`camera_frame` (eq. 8's T_to).

    Parameters
    ----------
    vision
        The rig's ``[vision]`` (the port in the target frame).
    target_in_camera_m
        The target centre in {C} [m].
    alpha_rad, beta_rad, gamma_rad
        As :func:`camera_frame` [rad].

    Returns
    -------
    tuple of float
        (x, y, z) [m].

    Examples
    --------
    >>> from umbilical_design.plant.file import default_plant
    >>> port_in_camera(default_plant().vision, (0.0, 0.0, 0.8), 0.0, 0.0, 0.0)
    (0.0, 0.15, 0.8)
    """
    r = target_rotation(Tilt(alpha_rad, beta_rad, math.nan), gamma_rad)
    p = vision.port_in_target_m
    t = [float(v) for v in target_in_camera_m]
    return tuple(t[i] + r[3 * i] * p[0] + r[3 * i + 1] * p[1] + r[3 * i + 2] * p[2] for i in range(3))


def frame_for_port(vision: Vision, pose, port_b_m, alpha_rad: float = 0.0, beta_rad: float = 0.0,
                   gamma_rad: float = 0.0) -> tuple[float, float, float, float, float, float]:
    """What the camera and lasers report (as :func:`camera_frame`) for the port at
    ``port_b_m`` in {B}, the platform at ``pose``, and the target's plane tilted by
    (alpha, beta) and rolled by gamma in {C}.

    Parameters
    ----------
    vision
        The rig's ``[vision]``.
    pose
        {P} in {B}: x, y, z [m], roll, pitch, yaw [rad] (R = Rz Ry Rx).
    port_b_m
        The port in {B} [m].
    alpha_rad, beta_rad, gamma_rad
        The target's tilt and roll in {C} [rad].

    Returns
    -------
    tuple of float
        (x_d [px], y_d [px], gamma [rad], d1, d2, d3 [m]).

    Examples
    --------
    >>> from umbilical_design.plant.file import default_plant
    >>> raw = frame_for_port(default_plant().vision, [1.4, 0, 0, 0, 0, 0], [1.8, 0.0, 0.0])
    >>> [round(v, 9) for v in raw]
    [0.0, 0.0, 0.0, 0.8, 0.8, 0.8]
    """
    import numpy as np

    q = [float(v) for v in pose]
    r_bp = rotation(q[3], q[4], q[5])
    r_pc = rotation(*vision.camera_rotation_rad)
    port_c = r_pc.T @ (r_bp.T @ (np.asarray(port_b_m, dtype=float) - q[:3]) - np.asarray(vision.camera_position_m))
    r_ct = np.array(target_rotation(Tilt(alpha_rad, beta_rad, math.nan), gamma_rad)).reshape(3, 3)
    centre = port_c - r_ct @ np.asarray(vision.port_in_target_m)
    return camera_frame(vision, centre.tolist(), alpha_rad, beta_rad, gamma_rad)
