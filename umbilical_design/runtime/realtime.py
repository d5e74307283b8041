"""The controller's real-time preparation: the garbage collector kept out of the tick
(:meth:`Realtime.prepare_realtime`), a mixin of :class:`~.controller.Controller`."""

from __future__ import annotations

import gc

from .io import Command, Measurement

__all__ = ["Realtime"]

_gc_isenabled, _gc_disable, _gc_enable = gc.isenabled, gc.disable, gc.enable


class Realtime:
    """:meth:`prepare_realtime`, for a controller about to run its real-time loop."""

    def prepare_realtime(self) -> int:
        """Ready the process for the real-time loop; call once, after activation (every
        controller the process runs built) and before the first tick.

        Collects what activation left behind, then freezes every object still alive -- the
        activation's parts, numpy's and the interpreter's own -- out of the garbage collector's
        reach (``gc.freeze``): a collection triggered later (by the rig's own code: the tick
        leaves no container behind) then scans only what was allocated since, not the tens of
        thousands of objects activation made, so its pause stays short. A frozen object is still
        freed when its last reference goes; only reference cycles among them are never
        collected. From then on each tick also holds off the automatic collection while it runs
        (``gc.disable`` / ``gc.enable`` around it, when the collector is enabled): its transient
        objects could otherwise be the allocation that crosses the collector's threshold, and
        the pause would land inside the tick. This is a method the caller invokes, not part of
        activation, because the freeze is process-wide: a process that builds controllers
        repeatedly (a test session, a design sweep) would otherwise keep every cycle of every
        activation.

        Returns
        -------
        int
            The objects frozen (``gc.get_freeze_count()``).

        Examples
        --------
        >>> c = Controller.from_gain_file("examples/gains.toml")     # doctest: +SKIP
        >>> c.prepare_realtime()                                     # doctest: +SKIP
        """
        gc.collect()
        gc.freeze()
        self._plain_tick = self.tick                 # (the class's tick, bound)
        self.tick = self._tick_deferring_gc          # (an instance attribute: the method shadowed)
        return gc.get_freeze_count()

    def _tick_deferring_gc(self, m: Measurement) -> Command:
        """:meth:`tick` with the automatic collection held off while it runs: a collection the
        process's allocations make due lands on the next allocation after the tick, not inside
        it (the tick's own objects are freed within it, so it makes none due by itself)."""
        if _gc_isenabled():
            _gc_disable()
            try:
                return self._plain_tick(m)
            finally:
                _gc_enable()
        return self._plain_tick(m)
