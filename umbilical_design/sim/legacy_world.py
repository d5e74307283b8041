"""A thin adapter giving :class:`~umbilical_design.sim.docking.CoupledDockingPlant` (eq. 14 on
six nonlinear legs, a contact spring along x only) the ``DockingWorld`` interface, with the port
moved by a ``PortMotion``. Simplified: no pin or holes (the spring acts along x whatever the
lateral offset), the latch closes once the connector is ``latch_depth_m`` past the port, the
plate measures the contact force only. Kept as the plant-only baseline of the docking benchmark.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..gainfile.file import GainFile
from .docking import CoupledDockingPlant

__all__ = ["LegacyTruth", "LegacyWorld"]


@dataclass(frozen=True)
class LegacyTruth:
    """A snapshot in the ``WorldTruth`` shape (SI, {B})."""

    t_s: float
    pose: np.ndarray
    twist: np.ndarray
    leg_lengths_m: np.ndarray
    load_pressures_pa: np.ndarray
    port_pose: tuple
    port_twist: tuple
    contact_wrench: np.ndarray
    plate_wrench: np.ndarray
    pin_depth_m: float
    latched: bool
    front_specific_force: None = None   # no accelerometer: the legacy world reads as the contact sensor


class LegacyWorld:
    """``DockingWorld``-shaped wrapper over :class:`CoupledDockingPlant`.

    Parameters
    ----------
    plant, gains
        The rig (``gains.plant`` is used) and the gain file.
    port
        A ``PortMotion``: ``t_s -> (pose6, twist6)``.
    seed
        Unused (the sensors carry the noise).
    port_stiffness_n_per_m, latch_depth_m
        The contact spring [N/m] and the penetration that latches [m].
    """

    def __init__(self, plant, gains: GainFile, *, port, seed: int = 0, settings=None,
                 port_stiffness_n_per_m: float = 2.0e4, latch_depth_m: float = 0.004) -> None:
        self.port = port
        self.rig = CoupledDockingPlant(gains=gains, port_m=np.array(port(0.0)[0][:3]),
                                       port_stiffness_n_per_m=port_stiffness_n_per_m)
        self.dt_s = self.rig.dt
        self.latch_depth_m = latch_depth_m
        self._latched = False

    def release_latch(self) -> None:
        """Open the latch (the docking device's undock)."""
        self._latched = False
        self._released = True

    _released = False

    def step(self, valve_v) -> None:
        """Advance one tick holding the six valve commands [V]."""
        self.rig.port_m = np.array(self.port(self.rig.t_s)[0][:3])
        self.rig.step(valve_v)
        if not self._released and self.rig.x[0] - self.rig.port_m[0] >= self.latch_depth_m:
            self._latched = True

    def truth(self) -> LegacyTruth:
        r = self.rig
        port_pose, port_twist = self.port(r.t_s)
        f = r.contact_force()
        wrench = np.zeros(6)
        wrench[0] = -f                           # on the connector, from the port
        q = r.x[:6].copy()
        return LegacyTruth(t_s=r.t_s, pose=q, twist=r.x[6:12].copy(), leg_lengths_m=r.stewart.inverse(q),
                           load_pressures_pa=r.x[12:18].copy(), port_pose=port_pose, port_twist=port_twist,
                           contact_wrench=wrench, plate_wrench=-wrench,
                           pin_depth_m=float(q[0] - port_pose[0]), latched=self._latched)
