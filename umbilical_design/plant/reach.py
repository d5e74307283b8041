"""The plant file's geometry bounded by the rig's own size, checked at load (``Plant``):
the camera, the force plate, the centres of gravity and the connector face ({P} points), each
laser's offset from the optical axis and the port's offset from its target lie within the
platform's reach (:func:`reach_m`: one extended leg beyond the platform's joint circle, the
span of the whole mechanism; a part further out is a slip of unit or sign, not a rig, and the
runtime would steer by it); the part in front of the force plate stands in front of it.
docs/files.md states the bounds."""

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
