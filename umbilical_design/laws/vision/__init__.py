"""Vision and laser pose fusion (paper §2.1, eqs. 1-10): the equations (``pose``), the chain
the runtime runs on each camera frame (``chain``) and its forward model (``synthetic``)."""

from .chain import VisionChain, target_rotation
from .pose import (Tilt, camera_in_target, laser_solver, port_offset_in_base, relative_position, tilt_from_lasers,
                   tilt_from_ranges, transform)
from .synthetic import camera_frame, frame_for_port

__all__ = ["Tilt", "VisionChain", "camera_frame", "camera_in_target", "frame_for_port", "laser_solver",
           "port_offset_in_base", "relative_position", "target_rotation", "tilt_from_lasers", "tilt_from_ranges",
           "transform"]
