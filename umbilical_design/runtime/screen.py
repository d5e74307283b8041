"""The runtime's measurement screen: every input of every tick, in every phase, before any of
it reaches a law (paper §4.6: the safe stop on bad sensor data).

It turns the measurement's arrays into plain lists (``ndarray.tolist``: one call each) and
returns the first fault it finds, or ''. Checked, with the tolerances of the gain file:

- time: finite, advancing by one servo period within ``[runtime] clock_tolerance_s`` (a jump
  forward, a backward or stalled step is a fault -- never a step of a time-driven reference);
- leg lengths: six finite numbers inside the stroke less ``[limits] stroke_margin_m``;
- force: six finite numbers, not older than ``[runtime] force_timeout_s``, its stamp not ahead
  of the tick's by more than the clock tolerance and never going backward, |F| under
  ``[limits] contact_force_limit_n``; with the front part's accelerometer fitted
  (``[sensors] front_accelerometer``), its three readings of the same sample finite;
- vision: a finite offset; its stamp not from the future nor going backward; in the approach,
  docking and following, not older than ``[limits] vision_timeout_s``; at each new stamp the
  raw camera and laser arrays are read (``raw``: None when all six are NaN, i.e. not given);
  their content is screened where they are converted (``pose.PoseEstimator``);
- load pressures: per leg NaN (no sensor) or within +-(p_s + ``[runtime] pressure_tolerance_pa``);
  a leg that has given a number since power-up has a sensor: a NaN from it is a lost sensor
  (a fault), never a silent switch of h(p_L) off for that leg;
- the operator's request: one of ``io.REQUESTS``.

Vision's content (the port's speed, jumps, the port off the connector's axis) needs the pose:
``pose.PoseEstimator`` screens it.
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import NamedTuple

from ..core.statefields import delegate
from .io import REQUESTS, Measurement
from .phases import Phase
from .state_parts import ScreenState

__all__ = ["MeasurementScreen", "ScreenLimits"]

_VISION_PHASES = (Phase.APPROACH, Phase.DOCKING, Phase.FOLLOWING)


class ScreenLimits(NamedTuple):
    """What the screen holds the inputs to (SI); built from the gain file at activation.

    Attributes
    ----------
    servo_period_s, clock_tolerance_s
        The tick [s] and how far a tick's time may lie from one period after the last [s].
    stroke_low_m, stroke_high_m
        The leg lengths allowed, the stroke less its margin [m].
    force_limit_n, force_timeout_s
        The contact force that stops [N] and the force sample age that stops [s].
    vision_timeout_s
        The vision silence that stops in the approach, docking and following [s].
    pressure_max_pa
        |p_L| beyond which a load pressure is no reading [Pa].

    Examples
    --------
    >>> ScreenLimits(0.002, 0.001, 1.2, 1.6, 300.0, 0.03, 0.2, 15e6).vision_timeout_s
    0.2
    """

    servo_period_s: float
    clock_tolerance_s: float
    stroke_low_m: float
    stroke_high_m: float
    force_limit_n: float
    force_timeout_s: float
    vision_timeout_s: float
    pressure_max_pa: float


def _floats(a, n: int) -> list | None:
    """``a`` (an array) as a list of ``n`` numbers, or None if it is not one."""
    try:
        v = a.tolist()
    except AttributeError:
        return None
    return v if type(v) is list and len(v) == n else None


def _raw_vision(m: Measurement) -> list | None | bool:
    """The six raw vision numbers (x_d, y_d, gamma, d1, d2, d3), None when none is given (all
    NaN), False when the arrays are malformed."""
    c, r = _floats(getattr(m, "camera_target", None), 3), _floats(getattr(m, "laser_ranges_m", None), 3)
    if c is None or r is None:
        return False
    v = c + r
    for x in v:
        if x == x:
            return v
    return None


@delegate(*(f.name for f in fields(ScreenState)))
class MeasurementScreen:
    """Screens one :class:`~umbilical_design.runtime.io.Measurement` per tick.

    After :meth:`screen` the inputs are plain lists: ``legs`` (None when unusable), ``force``,
    ``offset`` and ``pressures`` (None on a faulted tick: no compensation then), ``t`` the
    tick's time and ``vision_t`` the vision stamp -- each a field of its
    :class:`~.state_parts.ScreenState` ``state``, read and written through it.

    Parameters
    ----------
    limits
        :class:`ScreenLimits`.
    compensation
        (stamp [s], plate reading) -> the contact wrench, or None (the reading is the contact wrench).
    state
        The :class:`~.state_parts.ScreenState` it works in (default: its own).

    Examples
    --------
    >>> s = MeasurementScreen(ScreenLimits(0.002, 0.001, 1.2, 1.6, 300.0, 0.03, 0.2, 15e6))
    >>> m = Measurement(); m.leg_lengths_m[:] = 1.4
    >>> s.screen(m, Phase.PREPARATION), s.legs[0]
    ('', 1.4)
    >>> m.t_s = 0.5          # not one servo period after 0.0
    >>> s.screen(m, Phase.PREPARATION)
    'clock jumped: +0.5 s in one tick (expected 0.002 s +- 0.001 s)'
    """

    __slots__ = ("limits", "state", "compensation")

    def __init__(self, limits: ScreenLimits, compensation=None, state: ScreenState | None = None) -> None:
        self.limits = limits
        self.state = ScreenState() if state is None else state
        # (stamp [s], plate reading) -> the contact wrench (the plate's inertial part taken out,
        # impedance.plate_inertia); None: the reading is the contact wrench
        self.compensation = compensation
        self.reset()

    def reset(self) -> None:
        """Forget the past stamps (power-up)."""
        ws = self.state
        ws.t = 0.0
        ws.vision_t = -math.inf
        ws.t_prev = math.nan
        ws.force_t_prev = -math.inf
        ws.vision_t_prev = -math.inf
        ws.legs = None
        ws.force = [0.0] * 6
        ws.offset = [0.0, 0.0, 0.0]
        ws.pressures = None
        ws.pressure_fitted = 0
        ws.raw = None

    def screen(self, m: Measurement, phase: Phase, clock: bool = True) -> str:
        """The first fault ``m`` shows in ``phase``, or ''. ``clock`` False (before the start,
        when nothing is commanded) skips the tick-to-tick clock check."""
        ws = self.state
        period, tol, lo, hi, force_limit, force_timeout, vision_timeout, pmax = self.limits
        ws.pressures = None
        try:                                    # (inline for the hot path: _floats() otherwise)
            legs = m.leg_lengths_m.tolist()
            if type(legs) is not list or len(legs) != 6:
                legs = None
        except AttributeError:
            legs = None
        ws.legs = legs
        t = float(m.t_s)
        if not math.isfinite(t):
            return "non-finite time stamp"
        ws.t = t
        t_prev = ws.t_prev
        ws.t_prev = t
        if clock and t_prev == t_prev:          # not NaN: there was a tick before
            step = t - t_prev
            if abs(step - period) > tol:
                what = "went backward" if step < 0.0 else ("stalled" if step < period else "jumped")
                return (f"clock {what}: {step:+.3g} s in one tick (expected {period:g} s "
                        f"+- {tol:g} s)")
        try:
            finite = legs is not None and math.isfinite(legs[0] + legs[1] + legs[2] + legs[3] + legs[4] + legs[5])
        except TypeError:
            finite = False
        if not finite:
            return "non-finite or malformed leg lengths"
        if min(legs) < lo or max(legs) > hi:
            i = max(range(6), key=lambda k: max(lo - legs[k], legs[k] - hi))
            return f"leg {i + 1} at its stroke limit: {legs[i]:.4f} m"
        # force (inline for the hot path)
        try:
            f = m.force_n.tolist()
            tf = float(m.force_t_s)
            finite = type(f) is list and len(f) == 6 and math.isfinite(f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + tf)
        except (AttributeError, TypeError, ValueError):
            finite = False
        if not finite:
            return "non-finite or malformed force"
        comp = self.compensation
        if comp is not None:
            if comp.accelerometer:
                try:
                    a = m.front_accel_m_s2.tolist()
                    finite = type(a) is list and len(a) == 3 and math.isfinite(a[0] + a[1] + a[2])
                except (AttributeError, TypeError, ValueError):
                    finite = False
                if not finite:
                    return "non-finite or malformed accelerometer"
                f = comp(tf, f, a)
            else:
                f = comp(tf, f)
        ws.force = f
        if t - tf > force_timeout:
            return f"stale force: {t - tf:.3g} s old"
        if tf - t > tol:
            return f"force stamp {tf - t:.3g} s in the future"
        if tf < ws.force_t_prev:
            return f"force stamp went backward by {ws.force_t_prev - tf:.3g} s"
        ws.force_t_prev = tf
        fn = math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2])
        if fn > force_limit:
            return f"contact force {fn:.4g} N over the limit {force_limit:g} N"
        # vision stamps and offset
        try:
            po = m.port_offset_m.tolist()
            tv = float(m.vision_t_s)
            finite = (type(po) is list and len(po) == 3 and math.isfinite(po[0] + po[1] + po[2])
                      and (math.isfinite(tv) or tv == -math.inf))
        except (AttributeError, TypeError, ValueError):
            finite = False
        if not finite:
            return "non-finite vision data"
        ws.offset = po
        ws.vision_t = tv
        if t - tv > vision_timeout and phase in _VISION_PHASES:
            return f"vision lost for {t - tv:.3g} s (limit {vision_timeout:g} s)"
        if tv - t > tol:
            return f"vision stamp {tv - t:.3g} s in the future"
        if tv < ws.vision_t_prev:
            return f"vision stamp went backward by {ws.vision_t_prev - tv:.3g} s"
        if tv != ws.vision_t_prev:
            raw = _raw_vision(m)
            if raw is False:
                return "malformed camera or laser data"
            ws.raw = raw
        ws.vision_t_prev = tv
        try:
            p = m.load_pressures_pa.tolist()
            if type(p) is not list or len(p) != 6:
                return "malformed load pressures"
            total = p[0] + p[1] + p[2] + p[3] + p[4] + p[5]
        except (AttributeError, TypeError):
            return "malformed load pressures"
        if total != total or max(p) > pmax or min(p) < -pmax:    # some NaN (no sensor), or out of range
            fitted = ws.pressure_fitted
            for i in range(6):
                pi = p[i]
                if pi != pi:                              # NaN: no sensor -- unless it has read before
                    if fitted >> i & 1:
                        return f"leg {i + 1} load pressure sensor lost: NaN after numbers"
                elif pi > pmax or pi < -pmax:
                    return f"leg {i + 1} load pressure {pi:.4g} Pa outside +-{pmax:.4g} Pa"
                else:
                    fitted |= 1 << i
            ws.pressure_fitted = fitted
        else:
            ws.pressure_fitted = 63                       # all six fitted
        ws.pressures = p
        if m.request not in REQUESTS:
            return f"unknown request {m.request!r}"
        return ""
