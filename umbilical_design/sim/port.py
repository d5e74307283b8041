"""The rocket's fuel port on its compliant mount, and how the rocket moves the mount.

``PortMotion``: a callable t [s] -> (pose6, twist6) of the mount's rocket-side base in {B}
(x, y, z [m], roll, pitch, yaw [rad] of R = Rz Ry Rx; velocities [m/s] and roll, pitch, yaw
rates [rad/s]). The target simulator of ``simulate-docking`` writes its triangle waves as one;
:class:`StaticPort` and :class:`SinusoidalPort` are the simple ones the tests use.

:class:`PortMount`: the port as six independent mass-spring-dampers about that base, in the
coordinates P = (position, roll, pitch, yaw) of the port frame {O} (its origin at the port face's
centre, x_O into the port):

    m_i P_i'' = -k_i (P_i - B_i) - b_i (P_i' - B_i') + Q_i

with Q the generalised contact force. The rotations are taken as independent axes with constant
inertia (exact for small rotations of the port, which is what a rocket's port does); the port's
weight is taken as carried by the mount at its rest pose (the base pose is where the port hangs).
Energy: the port's kinetic sum m P'^2 / 2, the mount's springs, its dampers' loss, and the work the
moving base does on the mount, -(k (P - B) + b (P' - B')) . B' (the mount's force on the base,
reversed, times the base's velocity).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import numpy.typing as npt

from ..core.ops import NUMPY_OPS
from ..plant.file import Plant

Array = npt.NDArray[np.float64]
PortMotion = Callable[[float], tuple[Array, Array]]


@dataclass(frozen=True)
class StaticPort:
    """A mount base at rest at ``pose`` (6)."""

    pose: tuple[float, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "_arrays", (np.asarray(self.pose, dtype=float), np.zeros(6)))

    def __call__(self, t_s: float) -> tuple[Array, Array]:
        return self._arrays          # type: ignore[attr-defined]


@dataclass(frozen=True)
class SinusoidalPort:
    """A mount base swaying as centre + amplitude sin(2 pi f t + phase), per axis (6 each)."""

    centre: tuple[float, ...]
    amplitude: tuple[float, ...]
    frequency_hz: tuple[float, ...]
    phase_rad: tuple[float, ...] = (0.0,) * 6

    def __call__(self, t_s: float) -> tuple[Array, Array]:
        c, a = np.asarray(self.centre, dtype=float), np.asarray(self.amplitude, dtype=float)
        w = 2.0 * math.pi * np.asarray(self.frequency_hz, dtype=float)
        arg = w * t_s + np.asarray(self.phase_rad, dtype=float)
        return c + a * np.sin(arg), a * w * np.cos(arg)


class PortMount:
    """The port's mount law (see the module notes) for one plant's ``[docking]``."""

    def __init__(self, plant: Plant) -> None:
        d = plant.docking
        self.mass = np.asarray(d.port_mass, dtype=float)
        self.stiffness = np.asarray(d.mount_stiffness, dtype=float)
        self.damping = np.asarray(d.mount_damping, dtype=float)

    def force(self, pose, rate, base, base_rate, ops=NUMPY_OPS):
        """(generalised force of the mount on the port (6), its dampers' loss [W], the work rate
        of the moving base [W]); numpy arrays, or CasADi columns with ``ops`` = CASADI_OPS."""
        rel, rel_rate = pose - base, rate - base_rate
        damp = ops.const(self.damping) * rel_rate
        spring = ops.const(self.stiffness) * rel
        return -(spring + damp), ops.sum(rel_rate * damp), -ops.sum((spring + damp) * base_rate)

    def stored_energy_j(self, pose, rate, base, ops=NUMPY_OPS):
        """(the port's kinetic energy, the mount springs' store) [J]."""
        rel = pose - base
        return 0.5 * ops.sum(ops.const(self.mass) * rate * rate), 0.5 * ops.sum(ops.const(self.stiffness) * rel * rel)
