"""The paper's vision chain on plain floats, as the runtime runs it at each new camera frame:
three laser ranges -> the target plane's tilt (alpha, beta) and range z_d; eqs. 1-3 corrected
(Erratum (docs/errata.md)) and eqs. 4-6 with the focal length -> the target centre in {C}; eqs. 7-10
-> the port minus the platform origin in {B}.

Conventions (the paper leaves them open; :mod:`umbilical_design.laws.vision.synthetic` is their
forward model, exact where the paper's eqs. 1-6 are first-order):

- The lasers measure the target plane in {C}: z = z_d + u tan(alpha) + v tan(beta). Its unit
  normal n = (-tan alpha, -tan beta, 1) / |.| points away from the camera; {C'} is {C} turned
  onto the plane by the shortest rotation R(z_C -> n).
- Eqs. 1-6 give the target centre in {C'}: (x_c, y_c) of eqs. 1-2 is where the optical axis
  meets the plane, seen from the camera's foot on the plane, z_c the camera's distance from
  the plane. The paper's pitch has the opposite sign of the lasers' beta (its eq. 1-2 vector is
  (-sin alpha, +sin beta) rotated by gamma), so the chain passes -beta; and it passes
  gamma = 0 to eqs. 1-2, because the lasers measure the tilt in the camera's axes (the
  erratum's rotation by gamma maps a tilt given in the target's rolled axes). With these the
  chain is exact for an untilted target or one on the optical axis; eqs. 4-6 scale the image
  offset by the plane's distance on the axis, not at the target centre, so otherwise the error
  is about the target's lateral offset times the tilt (4.2 mm at 0.05 rad for a target
  0.3 m off the axis 1.5 m away: tests/test_vision_chain.py).
- The target frame {t} in {C}: R_Ct = R(z_C -> n) Rz(gamma), gamma the target's roll in the
  image; {t}'s origin is the target centre. The port is ``port_in_target_m`` in {t} (eq. 8).
- The runtime's pose is {P} in {B} (x, y, z, roll, pitch, yaw of R = Rz Ry Rx); the offset is
  the port minus {P}'s origin (eq. 10 with P_X_e = 0), so it adds to the pose's position.
"""

from __future__ import annotations

import math

from ..platform.stewart import _rotation_entries
from ...plant.sections.vision import Vision
from .pose import Tilt, laser_solver, relative_position, tilt_from_ranges

__all__ = ["VisionChain", "target_rotation"]


def target_rotation(tilt: Tilt, gamma_rad: float) -> tuple[float, ...]:
    """R_Ct [1], row-major: the target frame's axes in {C} (see the module's conventions).

    Parameters
    ----------
    tilt
        The target plane's tilt (:func:`~umbilical_design.laws.vision.pose.tilt_from_ranges`).
    gamma_rad
        The target's roll in the image [rad].

    Returns
    -------
    tuple of float
        Nine entries, row by row.

    Examples
    --------
    >>> [round(v, 12) + 0.0 for v in target_rotation(Tilt(0.0, 0.0, 1.0), math.pi / 2)]
    [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    """
    ta, tb = math.tan(tilt.alpha_rad), math.tan(tilt.beta_rad)
    s = 1.0 / math.sqrt(ta * ta + tb * tb + 1.0)
    a, b, c = -ta * s, -tb * s, s
    k = 1.0 / (1.0 + c)
    # Rodrigues from e_z to n, then the roll about z_C
    r = (1.0 - a * a * k, -a * b * k, a, -a * b * k, 1.0 - b * b * k, b, -a, -b, c)
    cg, sg = math.cos(gamma_rad), math.sin(gamma_rad)
    return (r[0] * cg + r[1] * sg, -r[0] * sg + r[1] * cg, r[2],
            r[3] * cg + r[4] * sg, -r[3] * sg + r[4] * cg, r[5],
            r[6] * cg + r[7] * sg, -r[6] * sg + r[7] * cg, r[8])


def _apply(r: tuple[float, ...], v) -> tuple[float, float, float]:
    return (r[0] * v[0] + r[1] * v[1] + r[2] * v[2], r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
            r[6] * v[0] + r[7] * v[1] + r[8] * v[2])


class VisionChain:
    """Eqs. 1-10 for one rig's ``[vision]``: built once, then :meth:`port_offset` per frame.

    Parameters
    ----------
    vision
        The plant file's :class:`~umbilical_design.plant.sections.vision.Vision`.

    Examples
    --------
    >>> from umbilical_design.plant.file import default_plant
    >>> chain = VisionChain(default_plant().vision)
    >>> chain.port_offset(0.0, 0.0, 0.0, 0.8, 0.8, 0.8, [1.4, 0, 0, 0, 0, 0])
    ''
    >>> [round(v, 6) for v in chain.offset]
    [0.4, 0.0, 0.0]
    """

    __slots__ = ("vision", "solver", "r_pc", "t_pc", "port_t", "offset", "tilt")
    SCRATCH = ("offset", "tilt")     # the last call's results, read right after it

    def __init__(self, vision: Vision) -> None:
        self.vision = vision
        u = vision.laser_offsets_m
        self.solver = laser_solver([[u[0], u[1]], [u[2], u[3]], [u[4], u[5]]])
        self.r_pc = _rotation_entries(*vision.camera_rotation_rad)
        self.t_pc = tuple(vision.camera_position_m)
        self.port_t = tuple(vision.port_in_target_m)
        self.offset = [math.nan] * 3
        self.tilt = Tilt(math.nan, math.nan, math.nan)

    def port_offset(self, x_d_px: float, y_d_px: float, gamma_rad: float, d1_m: float, d2_m: float,
                    d3_m: float, pose) -> str:
        """The port minus {P}'s origin in {B} [m] into ``self.offset`` from one camera frame and
        its laser ranges; '' or the fault the data show (nothing is written then).

        Parameters
        ----------
        x_d_px, y_d_px
            The target centre's offset from the optical axis in the image [px].
        gamma_rad
            The target's roll in the image [rad].
        d1_m, d2_m, d3_m
            The three laser ranges [m].
        pose
            {P} in {B}: x, y, z [m], roll, pitch, yaw [rad].

        Returns
        -------
        str
            '' or the fault (non-finite, an offset outside the image, a range outside the
            lasers' span, a tilt beyond ``tilt_max_rad``).
        """
        v = self.vision
        if not math.isfinite(x_d_px + y_d_px + gamma_rad + d1_m + d2_m + d3_m):
            return "non-finite camera or laser data"
        if abs(x_d_px) > v.image_half_width_px or abs(y_d_px) > v.image_half_height_px:
            return f"target at ({x_d_px:.4g}, {y_d_px:.4g}) px: outside the image"
        if abs(gamma_rad) > 2.0 * math.pi:
            return f"target roll {gamma_rad:.4g} rad outside +-2 pi"
        lo, hi = v.laser_range_min_m, v.laser_range_max_m
        for i, d in enumerate((d1_m, d2_m, d3_m)):
            if not lo <= d <= hi:
                return f"laser {i + 1} range {d:.4g} m outside [{lo:g}, {hi:g}] m"
        tilt = tilt_from_ranges(self.solver, d1_m, d2_m, d3_m)
        if abs(tilt.alpha_rad) > v.tilt_max_rad or abs(tilt.beta_rad) > v.tilt_max_rad:
            return (f"target tilted ({tilt.alpha_rad:.3g}, {tilt.beta_rad:.3g}) rad by the lasers "
                    f"(limit {v.tilt_max_rad:g} rad)")
        self.tilt = tilt
        # eqs. 1-6 in {C'} (the paper's pitch sign, the tilt in the camera's axes), then {C}
        p = relative_position(x_d_px, y_d_px, 0.0, Tilt(tilt.alpha_rad, -tilt.beta_rad, tilt.z_d_m),
                              v.focal_length_px)
        t_ct = _apply(target_rotation(tilt, 0.0), p)
        q = _apply(target_rotation(tilt, gamma_rad), self.port_t)
        port_c = (t_ct[0] + q[0], t_ct[1] + q[1], t_ct[2] + q[2])                             # eq. 8
        q = _apply(self.r_pc, port_c)
        t = self.t_pc
        port_p = (t[0] + q[0], t[1] + q[1], t[2] + q[2])                                      # eq. 7
        off = _apply(_rotation_entries(pose[3], pose[4], pose[5]), port_p)                   # eqs. 9-10
        o = self.offset
        o[0], o[1], o[2] = off
        return ""
