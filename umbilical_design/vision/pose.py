"""Relative pose of the fuel port from the camera and three laser ranges (paper eqs. 1-10).

Camera frame {C}: optical axis z_C towards the target, x_C, y_C the image axes. Three laser
rangefinders, parallel to the optical axis at offsets (u_i, v_i) [m] in the image plane,
measure distances d_i [m] to the target plane z = z_d + u tan(alpha) + v tan(beta) (in {C}):
alpha is the azimuth and beta the pitch of the target plane against the line of sight, z_d
the distance along the optical axis. The camera gives the target centre's offset from the
optical axis (x_d, y_d) [pixels] and the target's roll gamma in the image [rad].

Corrected eqs. 1-3 (DESIGN.md erratum: the printed eqs. 1-2 are not a rotation and are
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
    """Target-plane inclination and range from the lasers."""

    alpha_rad: float
    beta_rad: float
    z_d_m: float


def tilt_from_lasers(offsets_m: Array, distances_m: Array) -> Tilt:
    """alpha, beta, z_d from three parallel laser ranges (the plane through the three hits).

    ``offsets_m`` is 3 x 2 (u_i, v_i), ``distances_m`` the three ranges. Raises ValueError if
    the lasers are collinear.
    """
    a = np.column_stack([np.ones(3), np.asarray(offsets_m, dtype=float)])
    if abs(np.linalg.det(a)) < 1e-12:
        raise ValueError("the three lasers are collinear: the plane is undetermined")
    z_d, tan_a, tan_b = np.linalg.solve(a, np.asarray(distances_m, dtype=float))
    return Tilt(math.atan(tan_a), math.atan(tan_b), float(z_d))


def camera_in_target(tilt: Tilt, gamma_rad: float) -> tuple[float, float, float]:
    """(x_c, y_c, z_c) [m]: the optical centre in target coordinates, eqs. 1-3 corrected."""
    sa, sb = math.sin(tilt.alpha_rad), math.sin(tilt.beta_rad)
    cg, sg = math.cos(gamma_rad), math.sin(gamma_rad)
    z = tilt.z_d_m
    return (-z * sa * cg - z * sb * sg, -z * sa * sg + z * sb * cg,
            z * math.cos(tilt.alpha_rad) * math.cos(tilt.beta_rad))


def relative_position(x_d_px: float, y_d_px: float, gamma_rad: float, tilt: Tilt,
                      focal_length_px: float) -> tuple[float, float, float]:
    """(x, y, z) [m] of eqs. 4-6: the camera in the target frame, corrected by the image offsets."""
    x_c, y_c, z_c = camera_in_target(tilt, gamma_rad)
    return (x_d_px * z_c / focal_length_px - x_c, y_d_px * z_c / focal_length_px - y_c, z_c)


def transform(rotation_m: Array, translation_m: Array) -> Array:
    """4 x 4 homogeneous transform."""
    t = np.eye(4)
    t[:3, :3] = rotation_m
    t[:3, 3] = translation_m
    return t


def port_offset_in_base(t_bp: Array, t_pc: Array, t_ct: Array, t_to: Array, port_in_port_m: Array,
                        effector_in_platform_m: Array) -> Array:
    """Delta X of eq. 10 [m]: the port's position minus the end-effector's, in {B}.

    B_X_o = T_BP T_PC T_Ct T_to o_X_o (eqs. 7-8); B_X_e = T_BP P_X_e (eq. 9)."""
    xo = np.append(np.asarray(port_in_port_m, dtype=float), 1.0)
    xe = np.append(np.asarray(effector_in_platform_m, dtype=float), 1.0)
    return (t_bp @ t_pc @ t_ct @ t_to @ xo - t_bp @ xe)[:3]
