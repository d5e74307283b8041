"""Relative pose of the fuel port from the camera and three laser ranges (paper eqs. 1-10).

Camera frame {C}: optical axis z_C towards the target, x_C, y_C the image axes. Three laser
rangefinders, parallel to the optical axis at offsets (u_i, v_i) [m] in the image plane,
measure distances d_i [m] to the target plane z = z_d + u tan(alpha) + v tan(beta) (in {C}):
alpha is the azimuth and beta the pitch of the target plane against the line of sight, z_d
the distance along the optical axis. The camera gives the target centre's offset from the
optical axis (x_d, y_d) [pixels] and the target's roll gamma in the image [rad].

Corrected eqs. 1-3 (erratum, docs/errata.md: the printed eqs. 1-2 are not a rotation and are
singular at gamma = 45 deg; the tilt vector is rotated by gamma):

    x_c = -z_d sin(alpha) cos(gamma) - z_d sin(beta) sin(gamma)
    y_c = -z_d sin(alpha) sin(gamma) + z_d sin(beta) cos(gamma)
    z_c =  z_d cos(alpha) cos(beta)

and eqs. 4-6 with the image offsets (x_d, y_d) and the focal length f [pixels] (a parameter
the paper does not give): x = x_d z_c / f - x_c, y = y_d z_c / f - y_c, z = z_c.

Eqs. 7-10 chain the homogeneous transforms base <- platform <- camera <- target <- port.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Tilt:
    """Target-plane inclination and range from the lasers.

    Attributes
    ----------
    alpha_rad, beta_rad
        Azimuth and pitch of the target plane against the line of sight [rad].
    z_d_m
        Distance along the optical axis [m].

    Examples
    --------
    >>> Tilt(0.0, 0.0, 1.0).z_d_m
    1.0
    """

    alpha_rad: float
    beta_rad: float
    z_d_m: float


def laser_solver(offsets_m: Array) -> tuple[float, ...]:
    """The inverse of the laser geometry: nine numbers, row by row, that map the three ranges
    to (z_d, tan alpha, tan beta). Computed once per rig (:func:`tilt_from_ranges` uses it).

    Parameters
    ----------
    offsets_m
        3 x 2: each laser's offset (u_i, v_i) from the optical axis [m].

    Returns
    -------
    tuple of float
        The 3 x 3 inverse of [1, u_i, v_i], row-major [1, 1/m, 1/m].

    Raises
    ------
    ValueError
        The lasers are collinear.

    Examples
    --------
    >>> inv = laser_solver(np.array([[0.05, 0.0], [-0.025, 0.0433], [-0.025, -0.0433]]))
    >>> len(inv), round(sum(inv[0:3]), 12)
    (9, 1.0)
    """
    a = np.column_stack([np.ones(3), np.asarray(offsets_m, dtype=float).reshape(3, 2)])
    if abs(np.linalg.det(a)) < 1e-12:
        raise ValueError("the three lasers are collinear: the plane is undetermined")
    return tuple(np.linalg.inv(a).ravel().tolist())


def tilt_from_ranges(solver: tuple[float, ...], d1_m: float, d2_m: float, d3_m: float) -> Tilt:
    """alpha, beta, z_d from three parallel laser ranges (the plane through the three hits),
    on plain floats.

    Parameters
    ----------
    solver
        :func:`laser_solver` of the rig's laser offsets.
    d1_m, d2_m, d3_m
        The three ranges d_i [m].

    Returns
    -------
    Tilt

    Examples
    --------
    >>> s = laser_solver(np.array([[0.05, 0.0], [-0.025, 0.0433], [-0.025, -0.0433]]))
    >>> round(tilt_from_ranges(s, 1.0, 1.0, 1.0).z_d_m, 12)
    1.0
    """
    a = solver
    z_d = a[0] * d1_m + a[1] * d2_m + a[2] * d3_m
    tan_a = a[3] * d1_m + a[4] * d2_m + a[5] * d3_m
    tan_b = a[6] * d1_m + a[7] * d2_m + a[8] * d3_m
    return Tilt(math.atan(tan_a), math.atan(tan_b), z_d)


def tilt_from_lasers(offsets_m: Array, distances_m: Array) -> Tilt:
    """alpha, beta, z_d from three parallel laser ranges (the plane through the three hits).

    Parameters
    ----------
    offsets_m
        3 x 2: each laser's offset (u_i, v_i) from the optical axis [m].
    distances_m
        The three ranges d_i [m].

    Returns
    -------
    Tilt

    Raises
    ------
    ValueError
        The lasers are collinear.

    Examples
    --------
    >>> t = tilt_from_lasers(np.array([[0.05, 0.0], [-0.025, 0.0433], [-0.025, -0.0433]]), [1.0, 1.0, 1.0])
    >>> abs(t.alpha_rad) < 1e-12, abs(t.beta_rad) < 1e-12, round(t.z_d_m, 12)
    (True, True, 1.0)
    """
    d1, d2, d3 = (float(v) for v in np.asarray(distances_m, dtype=float))
    return tilt_from_ranges(laser_solver(offsets_m), d1, d2, d3)


def camera_in_target(tilt: Tilt, gamma_rad: float) -> tuple[float, float, float]:
    """(x_c, y_c, z_c) [m]: the optical centre in target coordinates, eqs. 1-3 corrected.

    Parameters
    ----------
    tilt
        From :func:`tilt_from_lasers`.
    gamma_rad
        The target's roll in the image [rad].

    Returns
    -------
    tuple of float
        (x_c, y_c, z_c) [m].

    Notes
    -----
    erratum to eqs. 1-2 (docs/errata.md): the printed form is no rotation (singular at 45 deg); here
    the tilt vector is rotated by gamma.

    Examples
    --------
    >>> camera_in_target(Tilt(0.0, 0.0, 1.2), 0.3)
    (-0.0, 0.0, 1.2)
    """
    sa, sb = math.sin(tilt.alpha_rad), math.sin(tilt.beta_rad)
    cg, sg = math.cos(gamma_rad), math.sin(gamma_rad)
    z = tilt.z_d_m
    return (-z * sa * cg - z * sb * sg, -z * sa * sg + z * sb * cg,
            z * math.cos(tilt.alpha_rad) * math.cos(tilt.beta_rad))


def relative_position(x_d_px: float, y_d_px: float, gamma_rad: float, tilt: Tilt,
                      focal_length_px: float) -> tuple[float, float, float]:
    """(x, y, z) [m] of eqs. 4-6: the camera in the target frame, corrected by the image offsets.

    (The runtime's chain reads it as the target centre seen from the camera in the target
    plane's axes, with the paper's pitch sign: see :mod:`umbilical_design.laws.vision.chain`.)

    Parameters
    ----------
    x_d_px, y_d_px
        The target centre's offset from the optical axis in the image [px].
    gamma_rad
        The target's roll in the image [rad].
    tilt
        From :func:`tilt_from_lasers`.
    focal_length_px
        f [px] (the paper does not give it: a parameter).

    Returns
    -------
    tuple of float
        (x, y, z) [m].

    Examples
    --------
    >>> relative_position(80.0, 0.0, 0.0, Tilt(0.0, 0.0, 1.0), 800.0)
    (0.1, 0.0, 1.0)
    """
    x_c, y_c, z_c = camera_in_target(tilt, gamma_rad)
    return (x_d_px * z_c / focal_length_px - x_c, y_d_px * z_c / focal_length_px - y_c, z_c)


def transform(rotation_m: Array, translation_m: Array) -> Array:
    """4 x 4 homogeneous transform.

    Parameters
    ----------
    rotation_m
        3 x 3 rotation [1].
    translation_m
        Translation (3,) [m].

    Returns
    -------
    numpy.ndarray
        4 x 4.

    Examples
    --------
    >>> transform(np.eye(3), [1.0, 2.0, 3.0])[:3, 3].tolist()
    [1.0, 2.0, 3.0]
    """
    t = np.eye(4)
    t[:3, :3] = rotation_m
    t[:3, 3] = translation_m
    return t


def port_offset_in_base(t_bp: Array, t_pc: Array, t_ct: Array, t_to: Array, port_in_port_m: Array,
                        effector_in_platform_m: Array) -> Array:
    """Delta X of eq. 10 [m]: the port's position minus the end-effector's, in {B}.

    B_X_o = T_BP T_PC T_Ct T_to o_X_o (eqs. 7-8); B_X_e = T_BP P_X_e (eq. 9).

    Parameters
    ----------
    t_bp, t_pc, t_ct, t_to
        4 x 4 transforms base <- platform <- camera <- target <- port (:func:`transform`).
    port_in_port_m
        The port's point in its own frame [m].
    effector_in_platform_m
        The end-effector's point in {P} [m].

    Returns
    -------
    numpy.ndarray
        Delta X (3,) [m].

    Examples
    --------
    >>> i = np.eye(4)
    >>> port_offset_in_base(i, i, i, transform(np.eye(3), [0.5, 0, 0]), [0, 0, 0], [0.1, 0, 0]).tolist()
    [0.4, 0.0, 0.0]
    """
    xo = np.append(np.asarray(port_in_port_m, dtype=float), 1.0)
    xe = np.append(np.asarray(effector_in_platform_m, dtype=float), 1.0)
    return (t_bp @ t_pc @ t_ct @ t_to @ xo - t_bp @ xe)[:3]
