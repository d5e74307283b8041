"""The runtime's reference generator (paper §5.3): where the platform is told to be, tick by
tick, in each phase --

- preparation, returning: rate-limited second-order tracking of home;
- approach: y, z follow the tracked port (``impedance.port_motion``: its position extrapolated to
  the tick and its speed) through a critically damped third-order filter with the port's speed
  as feed-forward (:meth:`ReferenceGenerator.follow_port`): zero lag on a port at constant speed,
  a continuous acceleration (no 25 Hz steps however the tracker's estimate moves at each frame),
  bounded by ``[limits] tracking_accel_max_m_s2`` and the speed by ``[runtime]
  reference_speed_max_m_s``; x follows a quintic (eq. 87) re-planned when the port moves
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
from dataclasses import fields
from typing import NamedTuple

from ..core.statefields import delegate
from ..laws.platform.trajectory import Quintic
from .state_parts import ReferenceState

__all__ = ["ReferenceGenerator", "ReferenceLimits", "ramp_lag_s", "LATERAL_BANDWIDTH_FRACTION"]

LATERAL_BANDWIDTH_FRACTION = 1.0
"""The approach's port-following filter's triple pole as a fraction of the servo loop's
bandwidth (``[hydraulic] bandwidth_rad_s``): the whole of it. The lag the filter adds to a change
dv of the port's speed peaks at 0.84 dv / omega (1 mm for a reversal of §5.3's 50 mm/s that the
port's mount rings to 145 mm/s, at 124 rad/s); the loop's own lag is led by ``lead_s``. Measured
(simulate-docking --scenario inserting --fit-workspace, seed 0): the near error in y 9.5 mm at a
third of the bandwidth (3 mm of it this filter's), 6.6 mm at the whole; the reference it gives
stays within the acceleration limit, so the loop still passes it."""


TRACK_LINEAR_TICKS = 10
"""Near its target :meth:`ReferenceGenerator.track` closes the error in about this many ticks
(a speed of error / (10 dt)): a first-order approach, no chatter (the square-root law alone
limit-cycles at +-a dt / 2 about the target); far from it the square-root law less a dt x this."""


def ramp_lag_s(poles_re, poles_im) -> float:
    """The ramp lag [s] of a unity-gain all-pole loop with these poles [rad/s]: -G'(0) =
    sum over the poles of -Re(p) / |p|^2 (a reference moving at v is followed v times this
    behind).

    Examples
    --------
    >>> round(ramp_lag_s([-100.0], [0.0]), 9)
    0.01
    >>> round(ramp_lag_s([-50.0, -50.0], [-50.0, 50.0]), 9)        # 2 x 50 / 5000
    0.02
    """
    return sum(-re / (re * re + im * im) for re, im in zip(poles_re, poles_im))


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
        tips are two windows short of the port's face (a window before the contact gate arms),
        then goes on at the insertion speed
        (the defaults: one quintic at the approach speed).
    lateral_speed_m_s, lateral_accel_m_s2
        The approach's y, z port following: speed [m/s] and acceleration [m/s^2] limits.
    lateral_bandwidth_rad_s
        Its triple pole [rad/s] (:meth:`ReferenceGenerator.follow_port`).
    lead_s
        The servo loop's ramp lag [s] (:func:`ramp_lag_s`) less one tick (the reference a tick
        makes is the next tick's): the port's position is led by its speed times this, so that
        the platform, not its reference, meets the port.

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
    lateral_speed_m_s: float = math.nan       # NaN: y, z track the port sample with track() (no feed-forward)
    lateral_accel_m_s2: float = math.nan
    lateral_bandwidth_rad_s: float = math.nan
    lead_s: float = 0.0
    pin_reach_m: float = 0.0
    contact_window_m: float = 0.0
    insertion_speed_m_s: float = math.inf


@delegate(*(f.name for f in fields(ReferenceState)))
class ReferenceGenerator:
    """The Cartesian reference ``ref`` and its rate ``vel`` (lists of 6).

    Parameters
    ----------
    limits
        :class:`ReferenceLimits`.
    home
        The home pose (x, y, z [m], roll, pitch, yaw [rad]).
    state
        The :class:`~.state_parts.ReferenceState` it works in (default: its own; ``ref``,
        ``vel``, ... read and write it).

    Examples
    --------
    >>> lim = ReferenceLimits(0.002, (0.1,) * 6, (0.5,) * 6, (0.0004,) * 6, 0.1, 0.5, 0.002, 0.002)
    >>> g = ReferenceGenerator(lim, (0.0,) * 6)
    >>> g.start([0.01, 0, 0, 0, 0, 0])
    >>> g.track(g.home); 0.0 < g.ref[0] < 0.01
    True
    """

    __slots__ = ("limits", "home", "state", "_step_neg", "_track", "_dt", "_lateral", "_lin_ticks")

    def __init__(self, limits: ReferenceLimits, home, state: ReferenceState | None = None) -> None:
        self.limits = limits
        self.state = ws = ReferenceState() if state is None else state
        self.home = tuple(home)
        self._step_neg = tuple(-s for s in limits.step_max)
        # track()'s per-axis constants, once: (2 a, a dt, v_max, the per-tick move's rate) -- the same products it formed each tick
        self._dt = dt = limits.servo_period_s
        self._lin_ticks = float(TRACK_LINEAR_TICKS)   # c = a / k = a dt TRACK_LINEAR_TICKS
        self._track = tuple((2.0 * a, a * dt, v, max(v, s / dt))
                            for a, v, s in zip(limits.track_accel, limits.track_speed, limits.step_max))
        ws.ref[:] = self.home
        ws.vel[:] = [0.0] * 6
        ws.acc[:] = [0.0] * 6           # the port following's acceleration (y, z; else 0) [m/s^2]
        w = limits.lateral_bandwidth_rad_s
        # follow_port's constants: (w, a_max, v_max), None: not configured
        v_lat = min(limits.lateral_speed_m_s, limits.step_max[1] / self._dt, limits.step_max[2] / self._dt)
        self._lateral = ((w, limits.lateral_accel_m_s2, v_lat)
                         if math.isfinite(w + limits.lateral_accel_m_s2 + limits.lateral_speed_m_s) else None)
        ws.target[:] = self.home
        ws.safe_target = None
        self.drop_plan()

    def start(self, pose: list) -> None:
        """At rest at ``pose``."""
        ws = self.state
        ws.ref[:] = pose
        ws.vel[:] = [0.0] * 6
        ws.acc[:] = [0.0] * 6
        self.drop_plan()

    def drop_plan(self) -> None:
        ws = self.state
        ws.acc[1] = ws.acc[2] = 0.0     # a phase change: the following's acceleration state starts again
        ws.quintic = None
        ws.quintic_target = math.nan
        ws.quintic_vision_t = math.nan
        ws.quintic_holding = False
        ws.slow = False            # the approach's last part, at the insertion speed

    def track(self, target) -> None:
        """Rate-limited second-order tracking of ``target`` (speed and acceleration limited)."""
        ws = self.state
        dt, ref, vel, sqrt, copysign = self._dt, ws.ref, ws.vel, math.sqrt, math.copysign
        i = 0
        for a2, adt, vl, vs in self._track:
            err = target[i] - ref[i]
            # the speed that still allows stopping at the target within the acceleration limit,
            # sqrt(2 a |e| + c^2) - c with c = a / k: |e| k near the target (k = 1 / (TRACK_LINEAR_TICKS
            # dt)), the square root far from it, its deceleration v dv/de = a v / (v + c) below a
            # everywhere -- the plain square root's infinite slope at the target made a limit cycle
            # of +-a dt / 2 there (+-1 mrad/s on the angles, the home test's threshold: home was
            # found or not by chance)
            c = adt * self._lin_ticks
            s = sqrt(a2 * abs(err) + c * c) - c
            v_des = copysign(vl if s > vl else s, err)           # (= min(s, vl), NaN kept)
            dv = v_des - vel[i]
            v = vel[i] + (adt if dv > adt else (-adt if dv < -adt else dv))
            # a rate inherited from above the limit (the impedance, the port following) comes down
            # at the acceleration limit, never in one tick (a step of the rate is a kick of the
            # platform, read by the force plate); the rate limit itself bounds every tick's move
            cap = abs(vel[i]) - adt
            cap = vl if cap < vl else (vs if cap > vs else cap)
            v = cap if v > cap else (-cap if v < -cap else v)
            vel[i] = v
            ref[i] += v * dt
            i += 1

    def follow_port(self, i: int, port: float, speed: float) -> None:
        """Axis ``i``'s reference one tick toward a port at ``port`` [m] moving at ``speed`` [m/s]:
        a cascade -- position error to speed, speed error to acceleration, the acceleration
        reaching its demand through a first-order lag (so it is continuous) -- with the port's
        speed as feed-forward::

            e = p + v lead - r
            v* = v + sign(e) min(w/3 |e|, sqrt(a_max |e|)),  within +-v_max
            a* = w (v* - r'),  within +-a_max
            r'' += 3 w (a* - r'') dt,   r' within +-v_max (``lateral_speed_m_s``, hard)

        Small errors: the triple pole (s + w)^3 with the feed-forward numerator 3 w^2 s + w^3 --
        on a port at constant speed no steady error (led by the servo's lag ``lead_s``), a change
        of the port's speed by dv met with a lag peaking at 0.84 dv / w. Large errors: the speed
        toward the port is that from which half the acceleration limit stops at it, so a large
        offset is closed without overshoot. A NaN port holds: the reference decelerates to rest."""
        ws = self.state
        w, a_max, v_max = self._lateral
        dt, ref, vel, acc = self._dt, ws.ref, ws.vel, ws.acc
        r, v, a = ref[i], vel[i], acc[i]
        if port == port and speed == speed:
            e = port + speed * self.limits.lead_s - r
            mag = abs(e)
            s = math.sqrt(a_max * mag)
            k = w * mag / 3.0
            v_des = speed + math.copysign(k if k < s else s, e)
        else:
            v_des = 0.0
        v_des = v_max if v_des > v_max else (-v_max if v_des < -v_max else v_des)   # (the speed limit, smoothly)
        a_des = w * (v_des - v)
        a_des = a_max if a_des > a_max else (-a_max if a_des < -a_max else a_des)
        a += 3.0 * w * (a_des - a) * dt
        v_new = v + a * dt
        if v_new > v_max or v_new < -v_max:
            v_new = v_max if v_new > v_max else -v_max
            a = (v_new - v) / dt
        acc[i], vel[i] = a, v_new
        ref[i] = r + v_new * dt

    def safe_stop(self, latched: bool) -> None:
        """Decelerate to rest where the reference is (hold), or back off (retract, unlatched)."""
        ws = self.state
        target = ws.safe_target
        self.track(target if target is not None and not latched else ws.ref)

    def follow(self, xc: list, vc: list, fraction: float) -> None:
        """Docking, following: toward the impedance's filter state by ``fraction`` of the way
        (servo ticks per force sample, inverted), at most ``step_max`` per tick."""
        ws = self.state
        ref, hi, lo = ws.ref, self.limits.step_max, self._step_neg
        ws.vel[:] = vc
        for i in range(6):
            d = (xc[i] - ref[i]) * fraction
            ref[i] += hi[i] if d > hi[i] else (lo[i] if d < lo[i] else d)

    def track_lateral(self, target: list, port: list, port_speed) -> None:
        """The approach's y, z: :meth:`follow_port` of the tracked ``port`` with ``port_speed``
        (given and configured), else :meth:`track` of ``target``; x (the caller sets it) and the
        angles: :meth:`track` of ``target``."""
        ws = self.state
        ref, vel = ws.ref, ws.vel
        if port_speed is not None and self._lateral is not None:
            y_ref, vy, z_ref, vz = ref[1], vel[1], ref[2], vel[2]
            self.track(target)
            ref[1], vel[1], ref[2], vel[2] = y_ref, vy, z_ref, vz
            self.follow_port(1, port[1], port_speed[1])
            self.follow_port(2, port[2], port_speed[2])
        else:
            self.track(target)

    def approach(self, t: float, pose: list, port: list, vision_t_s: float, forward_allowed,
                 port_speed=None) -> bool:
        """The approach: y, z follow the port (``port_speed`` given and the following configured:
        :meth:`follow_port` on the tracked port; else :meth:`track` of the sample), x the quintic
        toward the port while ``forward_allowed(lateral error, distance)`` (the §5.3 gate) lets
        it advance; else x comes to rest at the approach's acceleration and holds there.

        Returns whether the gate let the advance go on this tick (False: held)."""
        ws = self.state
        lim, ref, vel, home = self.limits, ws.ref, ws.vel, self.home
        target = ws.target
        target[0], target[1], target[2] = ref[0], port[1], port[2]
        target[3], target[4], target[5] = home[3], home[4], home[5]
        if not math.isfinite(port[0] + port[1] + port[2]):
            target[1], target[2] = ref[1], ref[2]            # no vision sample yet: hold
        lateral = math.hypot(port[1] - pose[1], port[2] - pose[2])
        allowed = forward_allowed(lateral, port[0] - pose[0])     # False while NaN
        if ws.slow or (lim.insertion_speed_m_s < lim.approach_speed_m_s and allowed
                         and ref[0] >= port[0] - lim.pin_reach_m - 2.0 * lim.contact_window_m - lim.replan_threshold_m):
            self._creep(target, port[0] + lim.contact_depth_m, allowed, port, port_speed)
            return allowed
        if allowed:
            x_goal = port[0] + lim.contact_depth_m          # past the port: contact is reached
            if lim.insertion_speed_m_s < lim.approach_speed_m_s:
                # at rest a window short of where the contact gate arms (the pins' tips a window
                # short of the face): the quintic's deceleration, whose inertial force the plate
                # reads, is over before the gate is armed; then the insertion speed
                x_goal = port[0] - lim.pin_reach_m - 2.0 * lim.contact_window_m
            # re-planned on a new vision sample when the goal has moved by more than the threshold
            if ws.quintic is None or (vision_t_s != ws.quintic_vision_t
                                        and abs(x_goal - ws.quintic_target) > lim.replan_threshold_m):
                ws.quintic_vision_t = vision_t_s
                if ws.quintic is None:
                    ws.quintic = Quintic.between(t, 1.0, ref[0], ref[0], vel[0])
                ws.quintic = ws.quintic.replan(t, x_goal, v_max_m_s=lim.approach_speed_m_s,
                                                   a_max_m_s2=lim.approach_accel_m_s2)
                ws.quintic_target = x_goal
                ws.quintic_holding = False
        elif ws.quintic is not None and not ws.quintic_holding:
            # errors too large: stop the forward motion smoothly, once, at the stopping point
            # the acceleration limit allows (the quintic, its acceleration continuous from the
            # current one, may pass it by a little on the way: from the full approach speed,
            # less than that distance again)
            v0 = vel[0]
            stop = ref[0] + math.copysign(v0 * v0 / (2.0 * lim.approach_accel_m_s2), v0)
            ws.quintic = ws.quintic.replan(t, stop, v_max_m_s=lim.approach_speed_m_s,
                                               a_max_m_s2=lim.approach_accel_m_s2)
            ws.quintic_target = stop
            ws.quintic_holding = True
        x_ref, vx = ref[0], vel[0]
        self.track_lateral(target, port, port_speed)
        if ws.quintic is not None:
            x_next, vx, _ = ws.quintic.state(t + lim.servo_period_s)
            d, s = x_next - x_ref, lim.step_max[0]
            x_ref += s if d > s else (-s if d < -s else d)
        ref[0], vel[0] = x_ref, vx
        return allowed

    def _creep(self, target: list, x_goal: float, allowed: bool, port: list, port_speed) -> None:
        """The approach's last part (``insertion_speed_m_s``): x at the insertion speed toward
        ``x_goal`` (the speed changed at most by the approach's acceleration a tick: from the
        quintic's, down to it; to rest while ``allowed`` is False or at the goal); y, z follow
        the port as in the rest of the approach."""
        ws = self.state
        lim, ref, vel = self.limits, ws.ref, ws.vel
        ws.slow = True
        ws.quintic = None
        x_ref, vx = ref[0], vel[0]
        self.track_lateral(target, port, port_speed)
        dt = lim.servo_period_s
        v_to = lim.insertion_speed_m_s if allowed and x_ref < x_goal else 0.0
        dv = lim.approach_accel_m_s2 * dt
        vx = min(vx + dv, v_to) if vx < v_to else max(vx - dv, v_to)
        step = vx * dt
        s = lim.step_max[0]
        ref[0], vel[0] = x_ref + (s if step > s else (-s if step < -s else step)), vx
