"""Plant-file section ``[docking]``: what the docking plant's physics needs beyond the linear
design model -- the legs' Coulomb friction and end cushions, the guide pins and the chamfered
guide holes, the contact law's stiffness, damping and friction, the latch, and the rocket port
on its compliant mount. Declared once with unit, meaning and bounds, loaded strictly by ``plant``
(a plant file without it is refused by name, as for ``[body]``).

Frames as in :class:`~umbilical_design.plant.file.StewartGeometry` and ``[vision]``: {P} the platform
frame, its origin the point the runtime docks; the connector's face is the plane x_P =
``connector_face_m[0]`` and the guide pins stand on it along +x_P. The port frame {O} has its
origin at the centre of the port's face and x_O into the port; at rest, latched, {P}'s connector
face frame and {O} coincide, so the holes sit at the pins' (y, z).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...core.schema import check_bounds, derived, param
from ...core.errors import ParameterError


def _vec(unit: str, doc: str, n: int, **bounds: float):
    return param(unit=unit, doc=doc, kind=list, length=n, **bounds)


@dataclass(frozen=True, kw_only=True)
class Docking:
    """The docking plant's physics parameters (the paper gives the pin's length only, §5.1)."""

    # -- the legs, beyond [cylinder] ----------------------------------------------------------
    coulomb_friction_n: float = param(unit="N", doc="Coulomb (seal) friction force of one leg", ge=0, lt=1e6, default=100.0,
                                      why="about 0.6 % of a leg's stall force: low-friction servo seals")
    friction_velocity_m_s: float = param(unit="m/s", doc="speed over which the legs' Coulomb friction reaches 76 % "
                                         "of its value (F_c tanh(l'/v_s): smooth for the integrator)", gt=0, lt=1, default=0.002,
                                         why='smoothed over 2 mm/s so the integrator sees no jump')
    cushion_stiffness_n_per_m: float = param(unit="N/m", doc="spring of an end cushion per metre into it "
                                             "(the cushion is cylinder.cushion_length_m / 2 at each end)", ge=0, lt=1e10, default=1000000.0,
                                             why="stops the shipped rig's heaviest leg-space mass from v_max within half its buffer")
    cushion_damping_n_s_per_m: float = param(unit="N s/m", doc="damping of an end cushion when fully entered "
                                             "(it grows linearly from 0 at its start: the throttle closing)", ge=0, lt=1e10, default=50000.0,
                                             why="the shipped cushion's throttle")
    valve_laminar_drop_pa: float = param(unit="Pa", doc="below this drop across a valve land its flow is laminar "
                                         "(linear in the drop, matched to the orifice law at it)", ge=0, lt=1e8, default=500000.0,
                                         why="3.6 % of the shipped supply: keeps the orifice law's slope finite for the 0.5 ms step")
    # -- the guide pins and holes --------------------------------------------------------------
    connector_face_m: tuple[float, ...] = _vec("m", "centre of the connector's face in {P} (x, y, z); the pins "
                                               "stand on it along +x_P", 3, default=(0.0, 0.0, 0.0),
                                               why="the connector's face at {P}'s origin, the point the runtime docks")
    pin_positions_m: tuple[float, ...] = _vec("m", "the two guide pins' (y, z) on the connector face, from its "
                                              "centre (y1, z1, y2, z2); the holes sit at the same (y, z) of the port face", 4, default=(0.1, 0.0, -0.1, 0.0),
                                              why='two guide pins at y = +-100 mm')
    pin_length_m: float = param(unit="m", doc="guide pin length from the connector face to its tip", gt=0, lt=1, default=0.097,
                                why="paper section 5.1's 97 mm guide pin")
    pin_diameter_m: float = param(unit="m", doc="guide pin diameter", gt=0, lt=0.5, default=0.02,
                                  why="the shipped rig's 20 mm pins")
    hole_clearance_m: float = param(unit="m", doc="radial clearance of a pin in its hole's bore", ge=0, lt=0.05, default=0.0005,
                                    why='0.5 mm radial clearance in the bore')
    chamfer_width_m: float = param(unit="m", doc="radial width of a hole's entry chamfer at the port face", gt=0, lt=0.1, default=0.008,
                                   why='an 8 mm wide entry chamfer')
    chamfer_angle_deg: float = param(unit="deg", doc="angle between the chamfer's surface and the hole's axis", gt=5, lt=85, default=30.0,
                                     why="30 deg to the hole's axis (13.9 mm deep with the 8 mm width)")
    # -- the contact law -------------------------------------------------------------------------
    contact_stiffness_n_per_m: float = param(unit="N/m", doc="normal stiffness per penetration of a pin on a "
                                             "chamfer, a bore or the port face, and of the connector face", gt=0, lt=1e10, default=1000000.0,
                                             why="a penalty two decades stiffer than the port's mount, slow enough for the plant's 0.5 ms step")
    contact_damping_n_s_per_m: float = param(unit="N s/m", doc="normal damping per penetration rate (the normal "
                                             "force never pulls)", ge=0, lt=1e8, default=2000.0,
                                             why='a damping ratio of 0.22 on the 20 kg port')
    friction_coefficient: float = param(unit="1", doc="Coulomb friction coefficient of the contacts", ge=0, lt=2, default=0.15,
                                        why='lubricated steel on steel')
    slip_velocity_m_s: float = param(unit="m/s", doc="sliding speed at which contact friction reaches 71 % of "
                                     "mu F_n (mu F_n v / sqrt(v^2 + v_s^2))", gt=0, lt=1, default=0.001,
                                     why='friction regularised over 1 mm/s')
    # -- the latch ---------------------------------------------------------------------------------
    latch_tolerance_m: float = param(unit="m", doc="the latch engages with the pins this close to full insertion",
                                     gt=0, lt=0.05, default=0.002,
                                     why='the latch engages within 2 mm of full insertion')
    latch_stiffness: tuple[float, ...] = _vec("N/m | N m/rad", "stiffness of the latched link between connector "
                                              "and port (x, y, z, roll, pitch, yaw)", 6, gt=0, default=(1000000.0, 1000000.0, 1000000.0, 100000.0, 100000.0, 100000.0),
                                              why='a stiff latched link, two decades above the mount')
    latch_damping: tuple[float, ...] = _vec("N s/m | N m s/rad", "damping of the latched link (x, y, z, roll, "
                                            "pitch, yaw)", 6, ge=0, default=(4000.0, 4000.0, 4000.0, 400.0, 400.0, 400.0),
                                            why="the shipped rig's latched link")
    # -- the port on the rocket ----------------------------------------------------------------------
    port_mass: tuple[float, ...] = _vec("kg | kg m^2", "the port's moving mass and inertia on its mount "
                                        "(x, y, z, roll, pitch, yaw)", 6, gt=0, default=(20.0, 20.0, 20.0, 0.5, 0.5, 0.5),
                                        why='a 20 kg port (0.5 kg m^2) on its mount')
    mount_stiffness: tuple[float, ...] = _vec("N/m | N m/rad", "the port mount's stiffness to the rocket "
                                              "(x, y, z, roll, pitch, yaw)", 6, gt=0,
                                              default=derived("environment.stiffness_nominal (the port's mount is "
                                                              "the stiffness the connector meets)",
                                                              'environment.stiffness_nominal',
                                                              compute=lambda k: list(k)))
    mount_damping: tuple[float, ...] = _vec("N s/m | N m s/rad", "the port mount's damping (x, y, z, roll, pitch, yaw)",
                                            6, ge=0, default=(180.0, 180.0, 180.0, 9.0, 9.0, 9.0),
                                            why="a damping ratio of about 0.2 on the shipped port's mount")

    def __post_init__(self) -> None:
        check_bounds(self, "docking.")
        y1, z1, y2, z2 = self.pin_positions_m
        gap = math.hypot(y2 - y1, z2 - z1)
        outer = self.pin_diameter_m + 2.0 * (self.hole_clearance_m + self.chamfer_width_m)
        if gap <= outer:
            raise ParameterError("docking.pin_positions_m", list(self.pin_positions_m),
                                 f"the two pins must stand more than a hole's mouth apart ({outer:g} m; found {gap:g} m)")
        if self.latch_tolerance_m >= self.pin_length_m:
            raise ParameterError("docking.latch_tolerance_m", self.latch_tolerance_m,
                                 f"must be below docking.pin_length_m = {self.pin_length_m:g} m")
        if self.chamfer_depth_m >= self.pin_length_m:
            raise ParameterError("docking.chamfer_width_m", self.chamfer_width_m,
                                 f"the chamfer's depth ({self.chamfer_depth_m:g} m at {self.chamfer_angle_deg:g} deg) "
                                 f"must be below docking.pin_length_m = {self.pin_length_m:g} m")

    @property
    def chamfer_depth_m(self) -> float:
        """Axial depth of the chamfer [m]: width / tan(angle)."""
        return self.chamfer_width_m / math.tan(math.radians(self.chamfer_angle_deg))

    @property
    def pin_radius_m(self) -> float:
        return 0.5 * self.pin_diameter_m

    @property
    def bore_radius_m(self) -> float:
        """Radius of a hole's bore [m]: the pin's radius plus the clearance."""
        return 0.5 * self.pin_diameter_m + self.hole_clearance_m
