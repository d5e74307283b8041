"""Plant-file section ``[vision]``: the camera and laser geometry of eqs. 1-10, declared once
with unit, meaning and bounds (loaded strictly by ``plant``).

Frames: {P} the platform frame as the runtime's pose uses it (its origin is the point the
runtime docks: the vision offset is the port minus that origin, in {B}); {C} the camera,
z_C its optical axis towards the target, x_C, y_C the image's axes; {t} the planar target,
whose origin is the target centre the camera finds.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...core.schema import check_bounds, param
from ...core.errors import ParameterError


def _vec(unit: str, doc: str, n: int = 3, **bounds: float):
    return param(unit=unit, doc=doc, kind=list, length=n, **bounds)


@dataclass(frozen=True, kw_only=True)
class Vision:
    """The camera, its three lasers and the target (paper §2.1, eqs. 1-10)."""

    focal_length_px: float = param(unit="px", doc="focal length f of eqs. 4-6 in pixels (the paper does not give it)",
                                   gt=0, lt=1e6, default=1081.0,
                                   why="an 8 mm lens on section 5.1's 7.4 um-pixel CCD: 1081 px")
    image_half_width_px: float = param(unit="px", doc="|x_d| beyond this is no image offset: a fault", gt=0, lt=1e5, default=329.0,
                                       why="half of section 5.1's 658 px image width")
    image_half_height_px: float = param(unit="px", doc="|y_d| beyond this is no image offset: a fault", gt=0, lt=1e5, default=246.0,
                                        why="half of section 5.1's 492 px image height")
    camera_position_m: tuple[float, ...] = _vec("m", "optical centre in {P} (x, y, z)", default=(-0.4, 0.0, 0.15),
                                                why="the shipped rig's camera, 0.40 m behind and 0.15 m above the docking point")
    camera_rotation_rad: tuple[float, ...] = _vec("rad", "{C} in {P}: roll, pitch, yaw of R = Rz Ry Rx", default=(-1.5707963267948966, 0.0, -1.5707963267948966),
                                                  why='looking along +x: roll -90 deg, yaw -90 deg')
    laser_offsets_m: tuple[float, ...] = _vec("m", "the three lasers' offsets (u1, v1, u2, v2, u3, v3) from the "
                                              "optical axis in the image plane, parallel to it", 6, default=(0.05, 0.0, -0.025, 0.0433013, -0.025, -0.0433013),
                                              why='three lasers on a 50 mm circle, 120 deg apart')
    laser_range_min_m: float = param(unit="m", doc="a laser range below this is no reading: a fault", gt=0, lt=100, default=0.1,
                                     why="section 5.1's rangefinder span, 0.1-3 m")
    laser_range_max_m: float = param(unit="m", doc="a laser range above this is no reading: a fault", gt=0, lt=100, default=3.0,
                                     why="section 5.1's rangefinder span, 0.1-3 m")
    tilt_max_rad: float = param(unit="rad", doc="a target plane tilted further (alpha or beta, from the lasers) is "
                                "no target: a fault", gt=0, lt=1.5, default=0.35,
                                why='20 deg: a target tilted further is no target')
    port_in_target_m: tuple[float, ...] = _vec("m", "the fuel port in the target frame {t} (eq. 8's t_o T)", default=(0.0, 0.15, 0.0),
                                               why='the shipped target pattern 0.15 m above the port')

    def __post_init__(self) -> None:
        check_bounds(self, "vision.")
        if self.laser_range_min_m >= self.laser_range_max_m:
            raise ParameterError("vision.laser_range_min_m", self.laser_range_min_m,
                                 f"must be below vision.laser_range_max_m = {self.laser_range_max_m:g} m")
        u1, v1, u2, v2, u3, v3 = self.laser_offsets_m
        area2 = (u2 - u1) * (v3 - v1) - (u3 - u1) * (v2 - v1)
        span = max(abs(x) for x in self.laser_offsets_m)
        if not abs(area2) > 1e-6 * max(span * span, 1e-12):
            raise ParameterError("vision.laser_offsets_m", list(self.laser_offsets_m),
                                 "the three lasers must not be collinear (the target plane is undetermined)")
