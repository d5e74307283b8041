"""Vision and laser pose fusion (paper §2.1, eqs. 1-10): the equations (``pose``), the chain
the runtime runs on each camera frame (``chain``) and its forward model (``synthetic``)."""

from .pose import (Tilt, camera_in_target, laser_solver, port_offset_in_base, relative_position, tilt_from_lasers,
                   tilt_from_ranges, transform)

__all__ = ["Tilt", "VisionChain", "camera_frame", "camera_in_target", "frame_for_port", "laser_solver",
           "port_offset_in_base", "relative_position", "target_rotation", "tilt_from_lasers", "tilt_from_ranges",
           "transform"]

_LATE = {"VisionChain": "chain", "target_rotation": "chain", "camera_frame": "synthetic",
         "frame_for_port": "synthetic"}


def __getattr__(name: str):
    # chain and synthetic import kinematics, which imports the plant, which imports
    # vision.params: loaded on first use, so that loading the plant does not cycle back here
    if name in _LATE:
        import importlib

        return getattr(importlib.import_module(f".{_LATE[name]}", __name__), name)
    raise AttributeError(name)
