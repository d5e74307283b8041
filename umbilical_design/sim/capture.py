"""The guide pins' capture by the chamfers: where each pin's tip is relative to its hole, and
the lateral error with which it reaches the port's face.

A pin is captured when its tip crosses the port's face inside the chamfer's mouth: the pin's
rim on the side of its offset, rho + r_pin, within the mouth's radius r_bore + w_chamfer
(``plant.sections.docking``), i.e. rho < clearance + w_chamfer -- the *capture width*
(8.5 mm on the shipped rig: 0.5 mm clearance, 8 mm chamfer). Inside it the chamfer's slope
turns the pin's forward push into a centring force; beyond it the tip lands on the port's flat
face and no forward push brings it in (``laws.impedance.contact.PinHoleContact``'s geometry).

Frames as the docking device's (``sim.docking_device``): a pin stands at (0, y_i, z_i) of the
connector's face in {P}, its tip ``pin_length_m`` along {P}'s x; its hole sits at the same
(y_i, z_i) of the port frame {O}. A tip's depth is its distance past the port's face along the
hole's axis x_O, its lateral offset the distance of the pin's axis from the hole's axis there
(both in {O}).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..laws.platform.stewart import rotation

__all__ = ["PinGeometry", "chamfer_entry"]


@dataclass(frozen=True)
class PinGeometry:
    """The pins of one plant's ``[docking]``: the connector face's centre in {P} [m], each pin's
    root on it (2 x 3) [m], the pins' length [m] and the capture width [m]."""

    face_m: tuple[float, float, float]
    roots_m: tuple[tuple[float, float, float], tuple[float, float, float]]
    length_m: float
    capture_width_m: float

    @classmethod
    def from_docking(cls, d) -> "PinGeometry":
        """From a plant's ``[docking]`` section (``plant.sections.docking.Docking``)."""
        y1, z1, y2, z2 = d.pin_positions_m
        return cls(face_m=tuple(float(v) for v in d.connector_face_m), roots_m=((0.0, y1, z1), (0.0, y2, z2)),
                   length_m=float(d.pin_length_m), capture_width_m=float(d.hole_clearance_m + d.chamfer_width_m))

    def tips(self, pose, port_pose) -> tuple[tuple[float, float], tuple[float, float]]:
        """((depth_1, depth_2) [m], (lateral_1, lateral_2) [m]) of the two pins' tips at the
        platform's ``pose`` and the port frame's ``port_pose`` (6 each: x, y, z [m], roll,
        pitch, yaw [rad], {B}). Depth < 0: the tip short of the face."""
        face_m, roots = self._arrays()
        r_p = rotation(float(pose[3]), float(pose[4]), float(pose[5]))
        r_o = rotation(float(port_pose[3]), float(port_pose[4]), float(port_pose[5]))
        c = np.asarray(pose[:3], dtype=float)
        o = np.asarray(port_pose[:3], dtype=float)
        face = c + r_p @ face_m
        axis = r_p[:, 0]
        r_ot = r_o.T
        depth, lateral = [], []
        for p in roots:
            tip = face + r_p @ p + self.length_m * axis
            local = (r_ot @ (tip - (o + r_o @ p))).tolist()
            depth.append(local[0])
            lateral.append(math.hypot(local[1], local[2]))
        return (depth[0], depth[1]), (lateral[0], lateral[1])

    def _arrays(self) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray]]:
        """The face centre and the pins' roots as arrays, made once (a run asks every tick)."""
        a = self.__dict__.get("_as_arrays")
        if a is None:
            a = (np.asarray(self.face_m, dtype=float), tuple(np.asarray(p, dtype=float) for p in self.roots_m))
            object.__setattr__(self, "_as_arrays", a)
        return a


def chamfer_entry(t_s, depth_m, lateral_m) -> list[tuple[float, float] | None]:
    """Per pin, (the time [s], its lateral offset [m]) at which its tip first reaches the port's
    face, linearly interpolated between the last tick short of the face and the first at or past
    it; None for a pin whose tip never reaches it (or was past it from the first tick: no entry
    was seen).

    Parameters
    ----------
    t_s
        (n,) the ticks' times [s].
    depth_m, lateral_m
        (n, k) each pin's tip depth past the port's face [m] (NaN: unknown, not an entry) and its
        lateral offset from its hole's axis [m].

    Examples
    --------
    >>> import numpy as np
    >>> t = np.array([0.0, 1.0, 2.0])
    >>> d = np.array([[-0.002], [-0.001], [0.001]])        # the face crossed half-way through 1-2 s
    >>> lat = np.array([[0.004], [0.004], [0.006]])
    >>> [(round(a, 9), round(b, 9)) for a, b in chamfer_entry(t, d, lat)]
    [(1.5, 0.005)]
    """
    t = np.asarray(t_s, dtype=float)
    d = np.asarray(depth_m, dtype=float)
    lat = np.asarray(lateral_m, dtype=float)
    out: list[tuple[float, float] | None] = []
    for j in range(d.shape[1]):
        past = np.flatnonzero(d[:, j] >= 0.0)                 # (NaN: False)
        k = int(past[0]) if past.size else -1
        if k <= 0 or not d[k - 1, j] < 0.0:
            out.append(None)
            continue
        f = -d[k - 1, j] / (d[k, j] - d[k - 1, j])
        out.append((float(t[k - 1] + f * (t[k] - t[k - 1])), float(lat[k - 1, j] + f * (lat[k, j] - lat[k - 1, j]))))
    return out
