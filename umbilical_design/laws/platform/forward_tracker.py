"""Forward kinematics at the servo rate: Newton warm-started from the last pose, a bounded number
of chord steps per tick (:class:`ForwardTracker`), on :class:`~.stewart.Stewart`'s kinematics."""

from __future__ import annotations

import math

import numpy as np

from ...core.statefields import delegate
from .stewart import Stewart
from .tracker_state import ForwardTrackerState

__all__ = ["ForwardTracker"]


@delegate("pose", "iterations", "refreshes", "residual_m")
class ForwardTracker:
    """Forward kinematics tick by tick, for the runtime: from the previous tick's pose
    (extrapolated linearly from the last two, which removes the first-order part of the
    motion between ticks), the chord form of eq. 13's Newton iteration, q <- q + J0^-1 (l - l(q)), with J0^-1 the
    inverse Jacobian kept from an earlier pose. Between ticks the pose moves by well under a
    millimetre, so J0 ~ J(q) and each iteration shrinks the error by ||I - J0^-1 J(q)|| << 1
    at the cost of one inverse kinematics and a 6 x 6 product -- no factorisation. When an
    iteration shrinks the error by less than ``refresh_ratio`` (or the inverse is missing),
    J0^-1 is recomputed at the current iterate, which makes that step a full Newton step.

    ``update(lengths)`` returns True when every leg matches to ``tol_m`` within ``max_iter``
    iterations; the pose (a list of six floats) is then the solution, otherwise it is left at
    the previous tick's value. Floats only, apart from the (rare) refresh.

    Parameters
    ----------
    stewart
        The platform.
    pose
        The starting pose: x, y, z [m], roll, pitch, yaw [rad].
    tol_m
        The leg-length match that counts as solved [m].
    max_iter
        Iterations per tick.
    refresh_ratio
        An iteration shrinking the error by less than this refreshes J0^-1 [1].
    state
        The :class:`ForwardTrackerState` it works in (default: its own; ``pose``,
        ``iterations``, ``residual_m`` read and write it).

    Examples
    --------
    >>> from umbilical_design.plant.file import default_plant
    >>> st = Stewart.from_plant(default_plant())
    >>> tr = ForwardTracker(st, st.home)
    >>> q = (st.home + [0.001, 0.0005, 0.0, 0.0, 0.001, 0.0]).tolist()
    >>> tr.update(st.leg_lengths(q)), bool(np.allclose(tr.pose, q, atol=1e-8))
    (True, True)
    """

    __slots__ = ("stewart", "tol_m", "max_iter", "refresh_ratio", "state", "_q", "_l")
    SCRATCH = ("_q", "_l")          # each update's iterate and its leg lengths, rewritten first

    def __init__(self, stewart: Stewart, pose, *, tol_m: float = 1e-9, max_iter: int = 6,
                 refresh_ratio: float = 0.05, state: ForwardTrackerState | None = None) -> None:
        self.stewart = stewart
        self.state = s = ForwardTrackerState() if state is None else state
        s.pose[:] = [float(v) for v in pose]
        self.tol_m, self.max_iter, self.refresh_ratio = tol_m, max_iter, refresh_ratio
        s.iterations = 0
        s.refreshes = 0             # J0^-1 recomputations so far
        s.residual_m = math.inf
        s.jinv = None
        self._q = [0.0] * 6
        self._l = [0.0] * 6
        s.prev[:] = s.pose

    def reset(self, pose) -> None:
        s = self.state
        s.pose[:] = [float(v) for v in pose]
        s.prev[:] = s.pose
        s.jinv = None

    def _refresh(self, q) -> bool:
        s = self.state
        try:
            s.jinv = np.linalg.inv(np.array(self.stewart.jacobian_rows(q))).tolist()
        except (np.linalg.LinAlgError, ZeroDivisionError, ValueError):
            s.jinv = None
            return False
        s.refreshes += 1
        return True

    def update(self, lengths) -> bool:
        """Solve for the pose with the leg ``lengths`` (six floats) [m]. Never raises for
        numbers: an iterate that leaves the reals (a diverging step) is a failure."""
        try:
            return self._solve(lengths)
        except (ValueError, ZeroDivisionError, OverflowError):
            s = self.state
            s.prev[:] = s.pose
            s.jinv = None
            return False

    def _solve(self, lengths) -> bool:
        s = self.state
        q, lq, p, pp = self._q, self._l, s.pose, s.prev
        p0, p1, p2, p3, p4, p5 = p
        o0, o1, o2, o3, o4, o5 = pp
        q[0], q[1], q[2], q[3], q[4], q[5] = (2.0 * p0 - o0, 2.0 * p1 - o1, 2.0 * p2 - o2, 2.0 * p3 - o3,
                                              2.0 * p4 - o4, 2.0 * p5 - o5)
        prev = math.inf
        leg_lengths, max_iter, tol, ratio = self.stewart.leg_lengths, self.max_iter, self.tol_m, self.refresh_ratio
        l0, l1, l2, l3, l4, l5 = lengths
        for it in range(max_iter + 1):
            leg_lengths(q, lq)
            e0, e1, e2, e3, e4, e5 = l0 - lq[0], l1 - lq[1], l2 - lq[2], l3 - lq[3], l4 - lq[4], l5 - lq[5]
            res = max(abs(e0), abs(e1), abs(e2), abs(e3), abs(e4), abs(e5))
            s.iterations, s.residual_m = it, res
            if not res <= prev * 10.0 + 1e-3:            # diverging or not finite
                break
            if res <= tol:
                pp[:] = p
                p[:] = q
                return True
            if it == max_iter:
                break
            if (s.jinv is None or res > ratio * prev) and not self._refresh(q):
                break
            # q += J0^-1 e, row by row (unrolled: no iterator per step)
            r0, r1, r2, r3, r4, r5 = s.jinv
            q[0] += r0[0] * e0 + r0[1] * e1 + r0[2] * e2 + r0[3] * e3 + r0[4] * e4 + r0[5] * e5
            q[1] += r1[0] * e0 + r1[1] * e1 + r1[2] * e2 + r1[3] * e3 + r1[4] * e4 + r1[5] * e5
            q[2] += r2[0] * e0 + r2[1] * e1 + r2[2] * e2 + r2[3] * e3 + r2[4] * e4 + r2[5] * e5
            q[3] += r3[0] * e0 + r3[1] * e1 + r3[2] * e2 + r3[3] * e3 + r3[4] * e4 + r3[5] * e5
            q[4] += r4[0] * e0 + r4[1] * e1 + r4[2] * e2 + r4[3] * e3 + r4[4] * e4 + r4[5] * e5
            q[5] += r5[0] * e0 + r5[1] * e1 + r5[2] * e2 + r5[3] * e3 + r5[4] * e4 + r5[5] * e5
            prev = res
        pp[:] = p                        # no extrapolation from a failed tick
        return False
