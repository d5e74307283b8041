"""The controller's snapshot and restore: its whole state (``ControllerState``) copied out and
bound back into its parts, so a rig's supervisor can checkpoint the controller and continue
from a checkpoint bit for bit. Not for the tick: both allocate."""

from __future__ import annotations

import copy

from .state import ControllerState


class Snapshots:
    """The :class:`~umbilical_design.runtime.controller.Controller`'s state binding, snapshot
    and restore (a mixin: the controller's parts are its attributes)."""

    def _bind(self, st: ControllerState) -> None:
        """Each part works in its member of ``st`` from now on (the controller's ``state``)."""
        self.state = st
        self.cmd = st.command
        self.screen.state, self.legs.state = st.screen, st.legs
        if self.legs.decoupling is not None:
            self.legs.decoupling.state = st.legs.decoupling
        pe = self.pose_estimator
        pe.state = st.pose
        pe.tracker.state = st.pose.tracker
        self.reference.state, self.impedance.state, self.estimator.state = st.reference, st.impedance, st.estimator
        self.port_tracker.state, self.machine.state, self.undock.state = st.tracker, st.machine, st.undock
        self.gate_filter.state = st.gate
        if self.plate is not None:
            plate = self.plate
            plate.state = st.plate
            plate.model.state, plate.inertia.state = st.plate.model, st.plate.tare
            plate.pose = st.pose.pose           # (the plate reads the pose estimate)

    def snapshot(self) -> ControllerState:
        """A deep copy of the state: everything the tick changes, as of the last tick (not
        for the tick itself: it allocates)."""
        return copy.deepcopy(self.state)

    def restore(self, snapshot: ControllerState) -> None:
        """Continue from ``snapshot`` (a :meth:`snapshot` of a controller built from the same
        gain file with the same options): the next ticks give what that controller's would have
        given, bit for bit. The snapshot itself is copied, so it can be restored again. Not for
        the tick (it allocates).

        Raises
        ------
        ValueError
            ``snapshot`` is no state of a controller of this shape (its plate compensation, its
            decoupling, or forward kinematics differ).
        """
        st = copy.deepcopy(snapshot)
        mine = self.state
        if (type(st) is not ControllerState or (st.plate is None) != (mine.plate is None)
                or (st.legs.decoupling is None) != (mine.legs.decoupling is None)
                or (st.pose.pose is st.pose.tracker.pose) != (mine.pose.pose is mine.pose.tracker.pose)):
            raise ValueError("the snapshot is the state of a controller of another shape (plate compensation, "
                             "decoupling or forward kinematics differ)")
        self._bind(st)
