"""Bounds a plant file's geometry must meet relative to the rig's own size (checked at load,
``Plant``): the parts the platform carries, the camera's lasers and the port on its target lie
within the platform's reach, and the part in front of the force plate is a part of the body,
in front of the plate.

The reach (:func:`reach_m`) is one fully extended leg plus the platform joint circle's radius,
``cylinder.extended_length_m + stewart.platform_radius_m``: no point of the platform's joint
circle is further than that from the platform's centre measured through a leg to the base, and
every pose the legs take the platform to keeps its centre within one extended leg of the base
joints. A part mounted further from the platform's centre than the whole mechanism's span
(2.12 m on the shipped rig, whose camera stands 0.43 m away) is a slip of unit or sign, not a
rig: the runtime would steer by it. The same bound holds each laser's offset from the optical
axis and the port's offset from its target pattern: both are mounted within the span the
camera and the connector work over.

Checked (SI, each named with its value and the accepted range on failure):

- ``vision.camera_position_m``, ``body.force_plate_m``, ``body.front_cog_m``, ``body.cog_m``,
  ``docking.connector_face_m`` (points in {P}): length <= reach;
- ``vision.laser_offsets_m`` (each (u, v) pair) and ``vision.port_in_target_m``: length <= reach;
- ``body.front_mass_kg`` < ``body.mass_kg`` (``Body``), and, with a front mass, its centre of
  gravity ahead of the force plate's frame along x (``body.front_cog_m[0] >= body.force_plate_m[0]``:
  the plate measures what is in front of it, Fig. 19c).
"""

from __future__ import annotations

import math

from ..core.errors import ParameterError

__all__ = ["check_reach", "reach_m"]


def reach_m(plant) -> float:
    """The platform's reach [m]: ``cylinder.extended_length_m + stewart.platform_radius_m``."""
    return plant.cylinder.extended_length_m + plant.stewart.platform_radius_m


def check_reach(plant) -> None:
    """Raise :class:`ParameterError` naming the first field of ``plant`` outside the bounds above."""
    reach = reach_m(plant)
    accepted = (f"a point within {reach:.4g} m of the origin (the platform's reach: cylinder.extended_length_m + "
                "stewart.platform_radius_m)")
    points = {"vision.camera_position_m": plant.vision.camera_position_m,
              "body.force_plate_m": plant.body.force_plate_m, "body.front_cog_m": plant.body.front_cog_m,
              "body.cog_m": plant.body.cog_m, "docking.connector_face_m": plant.docking.connector_face_m,
              "vision.port_in_target_m": plant.vision.port_in_target_m}
    for name, p in points.items():
        if not math.hypot(*p) <= reach:
            raise ParameterError(name, list(p), f"{accepted}; length {math.hypot(*p):.4g} m")
    lasers = plant.vision.laser_offsets_m
    for i in range(0, len(lasers), 2):
        if not math.hypot(lasers[i], lasers[i + 1]) <= reach:
            raise ParameterError("vision.laser_offsets_m", list(lasers),
                                 f"each laser within {reach:.4g} m of the optical axis (the platform's reach); "
                                 f"laser {i // 2 + 1} at {math.hypot(lasers[i], lasers[i + 1]):.4g} m")
    body = plant.body
    if body.front_mass_kg > 0 and not body.front_cog_m[0] >= body.force_plate_m[0]:
        raise ParameterError("body.front_cog_m", list(body.front_cog_m),
                             f"x >= body.force_plate_m[0] = {body.force_plate_m[0]:g} m (the mass in front of the "
                             "force plate)")
