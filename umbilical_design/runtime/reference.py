"""The runtime's reference generator (paper §5.3): where the platform is told to be, tick by
tick, in each phase --

- preparation, returning: rate-limited second-order tracking of home;
- approach: y, z track the port; x follows a quintic (eq. 87) re-planned when the port moves
  along x, only while the y, z errors are within the §5.3 thresholds (else it stops smoothly);
- docking, following: the Cartesian impedance's filter state, met linearly between force
  samples;
- safe stop: decelerate to rest and hold, or (``[runtime] safe_stop = "retract"``, not latched)
  back off along -x.

In every phase the reference moves at most its rate limit in one tick: ``[runtime]
reference_speed_max_m_s`` on x, y, z and ``rotation_speed_max_rad_s`` on the angles (the
tracking limits, the approach's speed, are below it; check-gains verifies so).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from ..trajectory import Quintic

__all__ = ["ReferenceGenerator", "ReferenceLimits"]


class ReferenceLimits(NamedTuple):
    """Rate limits of the reference (SI; per axis x, y, z, roll, pitch, yaw).

    Attributes
    ----------
    servo_period_s
        The tick [s].
    track_speed, track_accel
        Tracking speed [m/s | rad/s] and acceleration [m/s^2 | rad/s^2] limits, six each.
    step_max
        The largest move in one tick, in any phase [m | rad], six.
    approach_speed_m_s, approach_accel_m_s2
        The approach quintic's peak speed [m/s] and acceleration [m/s^2] (eq. 87).
    contact_depth_m
        How far past the port the approach aims [m].
    replan_threshold_m
        Port movement along x that re-plans the quintic [m].
    pin_reach_m, contact_window_m, insertion_speed_m_s
        How far ahead of the connector's face the guide pins reach [m], the contact window
        [m] and the insertion speed [m/s] (``[compliance]``): the quintic stops where the pins'
        tips come within the window of the port's face, then goes on at the insertion speed
        (issue 14; the defaults: one quintic at the approach speed).

    Examples
    --------
    >>> lim = ReferenceLimits(0.002, (0.1,) * 6, (1.0,) * 6, (2e-4,) * 6, 0.05, 0.5, 0.005, 0.002)
    >>> lim.step_max[0] / lim.servo_period_s
    0.1
    """

    servo_period_s: float
    track_speed: tuple          # the tracking speed limits [m/s | rad/s]
    track_accel: tuple          # the tracking acceleration limits [m/s^2 | rad/s^2]
    step_max: tuple             # the largest move in one tick, any phase [m | rad]
    approach_speed_m_s: float   # the quintic's peak speed (eq. 87)
    approach_accel_m_s2: float
    contact_depth_m: float      # how far past the port the approach aims
    replan_threshold_m: float
    pin_reach_m: float = 0.0
    contact_window_m: float = 0.0
    insertion_speed_m_s: float = math.inf


class ReferenceGenerator:
    """The Cartesian reference ``ref`` and its rate ``vel`` (lists of 6).

    Parameters
    ----------
    limits
        :class:`ReferenceLimits`.
    home
        The home pose (x, y, z [m], roll, pitch, yaw [rad]).

    Examples
    --------
    >>> lim = ReferenceLimits(0.002, (0.1,) * 6, (0.5,) * 6, (0.0004,) * 6, 0.1, 0.5, 0.002, 0.002)
    >>> g = ReferenceGenerator(lim, (0.0,) * 6)
    >>> g.start([0.01, 0, 0, 0, 0, 0])
    >>> g.track(g.home); 0.0 < g.ref[0] < 0.01
    True
    """

    __slots__ = ("limits", "home", "ref", "vel", "target", "quintic", "quintic_target", "quintic_vision_t",
                 "quintic_holding", "slow", "safe_target", "_step_neg", "_track", "_dt")

    def __init__(self, limits: ReferenceLimits, home) -> None:
        self.limits = limits
        self.home = tuple(home)
        self._step_neg = tuple(-s for s in limits.step_max)
        # track()'s per-axis constants, once: (2 a, a dt, v_max) -- the same products it formed each tick
        self._dt = dt = limits.servo_period_s
        self._track = tuple((2.0 * a, a * dt, v) for a, v in zip(limits.track_accel, limits.track_speed))
        self.ref = list(self.home)
        self.vel = [0.0] * 6
        self.target = list(self.home)
        self.safe_target: list | None = None
        self.drop_plan()

    def start(self, pose: list) -> None:
        """At rest at ``pose``."""
        self.ref[:] = pose
        self.vel[:] = [0.0] * 6
        self.drop_plan()

    def drop_plan(self) -> None:
        self.quintic: Quintic | None = None
        self.quintic_target = math.nan
        self.quintic_vision_t = math.nan
        self.quintic_holding = False
        self.slow = False            # the approach's last part, at the insertion speed

    def track(self, target) -> None:
        """Rate-limited second-order tracking of ``target`` (speed and acceleration limited)."""
        dt, ref, vel, sqrt, copysign = self._dt, self.ref, self.vel, math.sqrt, math.copysign
        i = 0
        for a2, adt, vl in self._track:
            err = target[i] - ref[i]
            # the speed that still allows stopping at the target within the acceleration limit
            s = sqrt(a2 * abs(err))
            v_des = copysign(vl if s > vl else s, err)           # (= min(s, vl), NaN kept)
            dv = v_des - vel[i]
            v = vel[i] + (adt if dv > adt else (-adt if dv < -adt else dv))
            v = vl if v > vl else (-vl if v < -vl else v)      # a rate inherited from the impedance
            vel[i] = v
            ref[i] += v * dt
            i += 1

    def safe_stop(self, latched: bool) -> None:
        """Decelerate to rest where the reference is (hold), or back off (retract, unlatched)."""
        target = self.safe_target
        self.track(target if target is not None and not latched else self.ref)

    def follow(self, xc: list, vc: list, fraction: float) -> None:
        """Docking, following: toward the impedance's filter state by ``fraction`` of the way
        (servo ticks per force sample, inverted), at most ``step_max`` per tick."""
        ref, hi, lo = self.ref, self.limits.step_max, self._step_neg
        self.vel[:] = vc
        for i in range(6):
            d = (xc[i] - ref[i]) * fraction
            ref[i] += hi[i] if d > hi[i] else (lo[i] if d < lo[i] else d)

    def approach(self, t: float, pose: list, port: list, vision_t_s: float, forward_allowed) -> None:
        """The approach: y, z track the port, x the quintic toward the port."""
        lim, ref, vel, home = self.limits, self.ref, self.vel, self.home
        target = self.target
        target[0], target[1], target[2] = ref[0], port[1], port[2]
        target[3], target[4], target[5] = home[3], home[4], home[5]
        if not math.isfinite(port[0] + port[1] + port[2]):
            target[1], target[2] = ref[1], ref[2]            # no vision sample yet: hold
        lateral = math.hypot(port[1] - pose[1], port[2] - pose[2])
        allowed = forward_allowed(lateral, port[0] - pose[0])     # False while NaN
        if self.slow or (lim.insertion_speed_m_s < lim.approach_speed_m_s and allowed
                         and ref[0] >= port[0] - lim.pin_reach_m - lim.contact_window_m - lim.replan_threshold_m):
            self._creep(target, port[0] + lim.contact_depth_m, allowed)
            return
        if allowed:
            x_goal = port[0] + lim.contact_depth_m          # past the port: contact is reached
            if lim.insertion_speed_m_s < lim.approach_speed_m_s:
                x_goal = port[0] - lim.pin_reach_m - lim.contact_window_m   # at rest as the pins near the face
            # re-planned on a new vision sample when the goal has moved by more than the threshold
            if self.quintic is None or (vision_t_s != self.quintic_vision_t
                                        and abs(x_goal - self.quintic_target) > lim.replan_threshold_m):
                self.quintic_vision_t = vision_t_s
                if self.quintic is None:
                    self.quintic = Quintic.between(t, 1.0, ref[0], ref[0], vel[0])
                self.quintic = self.quintic.replan(t, x_goal, v_max_m_s=lim.approach_speed_m_s,
                                                   a_max_m_s2=lim.approach_accel_m_s2)
                self.quintic_target = x_goal
                self.quintic_holding = False
        elif self.quintic is not None and not self.quintic_holding:
            # errors too large: stop the forward motion smoothly, once, at the stopping point
            # the acceleration limit allows (no reversal)
            v0 = vel[0]
            stop = ref[0] + math.copysign(v0 * v0 / (2.0 * lim.approach_accel_m_s2), v0)
            self.quintic = self.quintic.replan(t, stop, v_max_m_s=lim.approach_speed_m_s,
                                               a_max_m_s2=lim.approach_accel_m_s2)
            self.quintic_target = stop
            self.quintic_holding = True
        x_ref, vx = ref[0], vel[0]
        self.track(target)
        if self.quintic is not None:
            x_next, vx, _ = self.quintic.state(t + lim.servo_period_s)
            d, s = x_next - x_ref, lim.step_max[0]
            x_ref += s if d > s else (-s if d < -s else d)
        ref[0], vel[0] = x_ref, vx

    def _creep(self, target: list, x_goal: float, allowed: bool) -> None:
        """The approach's last part (``insertion_speed_m_s``): x at the insertion speed toward
        ``x_goal`` (the speed changed at most by the approach's acceleration a tick: from the
        quintic's, down to it; to rest while ``allowed`` is False or at the goal); y, z track."""
        lim, ref, vel = self.limits, self.ref, self.vel
        self.slow = True
        self.quintic = None
        x_ref, vx = ref[0], vel[0]
        self.track(target)
        dt = lim.servo_period_s
        v_to = lim.insertion_speed_m_s if allowed and x_ref < x_goal else 0.0
        dv = lim.approach_accel_m_s2 * dt
        vx = min(vx + dv, v_to) if vx < v_to else max(vx - dv, v_to)
        step = vx * dt
        s = lim.step_max[0]
        ref[0], vel[0] = x_ref + (s if step > s else (-s if step < -s else step)), vx
