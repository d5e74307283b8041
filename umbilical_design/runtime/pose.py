"""The runtime's pose estimation: the platform pose from the six leg lengths (forward
kinematics tracked tick by tick, eqs. 11-13), and the port in {B} from vision (eq. 10) with
its screen -- the port's speed (a jump between samples is a speed), and, once the connector is
at the port, the port off the connector's axis.

The port is the offset added to the pose AT THE FRAME'S CAPTURE (a ring of the last
``POSE_HISTORY`` ticks' poses): vision measures port minus connector when the frame was taken,
and the connector has moved since (its latency, 20 ms on the §5 rig: 2 mm at 100 mm/s). Adding
the offset to the pose of the tick it arrives on would put the connector's own motion over the
latency into the port -- a lead while tracking, 1.8 mm RMS of apparent port noise in §5.2's run
(0.27 mm with the capture pose), which the tracker then turns into speed.
"""

from __future__ import annotations

import math
from dataclasses import fields

from ..laws.platform.forward_tracker import ForwardTracker
from ..laws.platform.stewart import Stewart
from ..plant.sections.rig import PORT_SPEED_HISTORY as HISTORY   # vision samples kept for the speed's window
from ..laws.vision.chain import VisionChain
from ..core.statefields import delegate
from .phases import _APPROACH, _DOCKING, _FOLLOWING, Phase
from .state_parts import PoseEstimatorState

__all__ = ["PoseEstimator", "POSE_HISTORY"]

POSE_HISTORY = 128
"""Servo ticks of pose kept for the capture-time pose (0.256 s at 500 Hz: the vision latency and
more; a frame older than that is added to the oldest pose kept)."""


@delegate(*(f.name for f in fields(PoseEstimatorState) if f.name != "tracker"))
class PoseEstimator:
    """Pose and port estimates, and the faults they show.

    Parameters
    ----------
    stewart
        The platform's kinematics.
    use_forward_kinematics
        False: the pose estimate is the reference (no FK; for rigs with a pose sensor or tests).
    fault_ticks
        Consecutive FK failures that make a fault (``[runtime] sensor_fault_ticks``).
    port_speed_max_m_s
        ``[limits] relative_speed_max_m_s``: while following (latched, the connector moves with
        the port) the speed of the port relative to the connector, measured as the chord of
        vision's offset over ``speed_window_s`` (as the port's speed is).
    approach_speed_max_m_s, speed_window_s
        ``[runtime] port_speed_max_m_s`` and ``port_speed_window_s``: in the approach and
        docking the port's speed in {B}, measured over the vision samples of the last
        ``speed_window_s`` (the chord from the oldest sample inside the window to the newest),
        is at most this. The chord averages the laser and camera noise over the window (a
        single frame's difference over 40 ms multiplies it by 35 /s) and a compliant mount's
        reversal over its overshoot. A jump stops on the frame it arrives: the frame's step
        beyond what the chord's speed explains over the frame may be at most ``off_axis_max_m``
        (a step that large is a relative position too large to dock).
    off_axis_max_m
        ``[limits] tracking_error_far_m``: the port off the connector's axis while docking or
        following is a relative position too large to dock (§4.6).
    vision
        The rig's :class:`~umbilical_design.laws.vision.chain.VisionChain`: a measurement's raw
        camera and laser data become the offset through it (eqs. 1-10), with this tick's pose;
        their faults (non-finite, outside the image, ranges outside the lasers' span, a
        tilted target) are this part's. None: raw data are a fault.
    state
        The :class:`~.state_parts.PoseEstimatorState` it works in (default: its own; ``pose``,
        ``port``, ``vision_t``, ... read and write it).

    Examples
    --------
    >>> from umbilical_design.plant.file import default_plant
    >>> st = Stewart.from_plant(default_plant())
    >>> pe = PoseEstimator(st, use_forward_kinematics=True, fault_ticks=3, port_speed_max_m_s=0.1,
    ...                    off_axis_max_m=0.01)
    >>> pe.start(st.home.tolist())
    >>> pe.update(st.leg_lengths(st.home.tolist()), None, [0.1, 0.0, 0.0], 0.0, Phase.APPROACH)
    ''
    >>> round(pe.port[0] - pe.pose[0], 12)
    0.1
    """

    __slots__ = ("stewart", "use_fk", "fault_ticks", "speed_max", "off_axis_max", "tracker", "vision",
                 "approach_speed_max", "window", "state")

    def __init__(self, stewart: Stewart, *, use_forward_kinematics: bool, fault_ticks: int,
                 port_speed_max_m_s: float, off_axis_max_m: float, vision: VisionChain | None = None,
                 approach_speed_max_m_s: float | None = None, speed_window_s: float = 0.0,
                 state: PoseEstimatorState | None = None) -> None:
        self.stewart = stewart
        self.state = ws = PoseEstimatorState() if state is None else state
        self.approach_speed_max = port_speed_max_m_s if approach_speed_max_m_s is None else approach_speed_max_m_s
        self.window = speed_window_s
        # (t, x, y, z, offset x, y, z) of the last vision samples
        ws.vision_ring[:] = [[math.nan] * 7 for _ in range(HISTORY)]
        ws.pose_ring[:] = [[math.nan] * 7 for _ in range(POSE_HISTORY)]   # (t, pose) of the last ticks
        self.use_fk = use_forward_kinematics
        self.fault_ticks = fault_ticks
        self.speed_max = port_speed_max_m_s
        self.off_axis_max = off_axis_max_m
        self.vision = vision
        home = stewart.home.tolist()
        self.tracker = ForwardTracker(stewart, home, tol_m=1e-9, max_iter=6, state=ws.tracker)
        # with forward kinematics the estimate is the tracker's pose itself (one list in the state)
        ws.pose = ws.tracker.pose if self.use_fk else list(home)
        self.reset()

    def reset(self) -> None:
        """Forget the port (power-up)."""
        ws = self.state
        ws.failures = 0
        ws.port = [math.nan] * 3        # the port in {B}, as of the last vision sample
        ws.offset = [math.nan] * 3
        ws.vision_t = math.nan
        ws.port_speed = 0.0
        ws.port_jump = 0.0
        ws.relative_speed = 0.0
        ws.iterations = 0
        ws.vision_head = 0
        ws.vision_count = 0
        ws.pose_head = 0
        ws.pose_count = 0

    def start(self, pose: list) -> None:
        """Continue from ``pose`` (the full Newton solve at the start)."""
        ws = self.state
        self.tracker.reset(pose)
        if not self.use_fk:
            ws.pose[:] = pose
        ws.failures = 0

    def update(self, legs: list, reference: list, offset: list, vision_t_s: float, phase: Phase,
               raw: list | None = None, t_s: float = math.nan) -> str:
        """The pose from ``legs`` (or ``reference`` without FK), the port at a new vision
        sample -- from ``raw`` (x_d [px], y_d [px], gamma [rad], three ranges [m]) through
        eqs. 1-10 when given, else from ``offset`` [m] -- added to the pose at the frame's capture
        (``t_s``: this tick's time [s]; NaN: no history, this tick's pose); the fault this shows in
        ``phase``, or ''."""
        ws = self.state
        pose = ws.pose
        if self.use_fk:
            tracker = self.tracker
            if tracker.update(legs):
                ws.failures = 0
            else:
                ws.failures += 1
                if ws.failures >= self.fault_ticks:
                    return (f"forward kinematics failed {ws.failures} ticks running "
                            f"(leg-length residual {tracker.residual_m:.3g} m)")
            ws.iterations = ws.tracker.iterations
        else:
            pose[:] = reference
            ws.iterations = 0
        if t_s == t_s:
            h = ws.pose_ring[ws.pose_head]
            h[0] = t_s
            h[1:] = pose
            ws.pose_head = (ws.pose_head + 1) % POSE_HISTORY
            ws.pose_count = min(ws.pose_count + 1, POSE_HISTORY)
        # the port in {B} (connector pose + offset) at each new vision sample -- between samples
        # that is the estimate (pose + a stale offset would move with the connector)
        t_prev = ws.vision_t
        if vision_t_s != t_prev and math.isfinite(vision_t_s):
            seen = self._pose_at(vision_t_s)
            if raw is not None:
                chain = self.vision
                if chain is None:
                    return "raw camera and laser data, but no vision chain"
                fault = chain.port_offset(raw[0], raw[1], raw[2], raw[3], raw[4], raw[5], seen)
                if fault:
                    return "vision: " + fault
                offset = chain.offset
            port, last = ws.port, ws.offset
            px, py, pz = seen[0] + offset[0], seen[1] + offset[1], seen[2] + offset[2]
            if t_prev == t_prev and vision_t_s > t_prev:
                dt = vision_t_s - t_prev
                # (hypot: no overflow on garbage; a huge offset is an infinite speed)
                ws.port_speed = self._chord_speed(vision_t_s, px, py, pz, dt, port)
                v = ws.port_speed
                # the frame's step beyond what the port's speed explains: a jump of the estimate
                ws.port_jump = max(0.0, math.hypot(px - port[0], py - port[1], pz - port[2]) - v * dt)
                ws.relative_speed = self._relative_speed(vision_t_s, offset, dt, last)
            port[0], port[1], port[2] = px, py, pz
            self._remember(vision_t_s, px, py, pz, offset)
            last[0], last[1], last[2] = offset[0], offset[1], offset[2]
            ws.vision_t = vision_t_s
        if phase == _APPROACH or phase == _DOCKING:
            if ws.port_jump > self.off_axis_max:
                return (f"port estimate jumped {ws.port_jump * 1e3:.3g} mm in one vision frame "
                        f"(limit {self.off_axis_max * 1e3:g} mm)")
            if ws.port_speed > self.approach_speed_max:
                return f"port moving at {ws.port_speed:.3g} m/s (limit {self.approach_speed_max:g} m/s)"
        elif phase == _FOLLOWING:
            if ws.relative_speed > self.speed_max:
                return (f"port moving at {ws.relative_speed:.3g} m/s relative to the latched connector "
                        f"(limit {self.speed_max:g} m/s)")
        if phase == _DOCKING or phase == _FOLLOWING:
            # the relative position vision measured (at the frame's capture): the stored port
            # against a pose that has moved since would add the platform's own motion over up to
            # a frame (100 mm/s over 40 ms: 4 mm), which is no offset (latched at 5.2's speeds)
            last = ws.offset
            off = math.hypot(last[1], last[2])
            if off > self.off_axis_max:
                return (f"port {off * 1e3:.3g} mm off the connector's axis while "
                        f"{'docking' if phase == _DOCKING else 'following'} "
                        f"(limit {self.off_axis_max * 1e3:g} mm)")
        return ""

    def _pose_at(self, t: float) -> list:
        """The pose of the last tick at or before ``t`` [s] (the oldest kept if all are later;
        this tick's pose without history)."""
        ws = self.state
        poses, n, head = ws.pose_ring, ws.pose_count, ws.pose_head
        best = None
        for k in range(n):
            h = poses[(head - 1 - k) % POSE_HISTORY]
            best = h
            if h[0] <= t + 1e-9:
                break
        return ws.pose if best is None else best[1:]

    def _remember(self, t: float, x: float, y: float, z: float, offset: list) -> None:
        ws = self.state
        h = ws.vision_ring[ws.vision_head]
        h[0], h[1], h[2], h[3] = t, x, y, z
        h[4], h[5], h[6] = offset[0], offset[1], offset[2]
        ws.vision_head = (ws.vision_head + 1) % HISTORY
        ws.vision_count = min(ws.vision_count + 1, HISTORY)

    def _relative_speed(self, t: float, offset: list, dt: float, last: list) -> float:
        """The port's speed relative to the connector [m/s]: the chord of vision's offset (port
        minus connector, as each frame measured it) from the oldest remembered sample inside the
        window to this one, or the last frame's difference over ``dt`` if the window holds none.
        The frame-to-frame difference multiplies the offset's noise by sqrt(2) / T_v (0.83 mm
        along x on the shipped rig, the lasers' tilt through the target's lever: 29 mm/s per
        axis at 25 Hz, a 0.1 m/s limit crossed by noise alone on one frame in a few thousand); the
        chord over the window divides it by the window instead (check-gains
        ``runtime.relative_speed_screen`` holds the limit above the noise the rig's [sensors] and
        [vision] give)."""
        ws = self.state
        best_t, bx, by, bz = t - dt, last[0], last[1], last[2]
        hist, n = ws.vision_ring, ws.vision_count
        for k in range(n):
            h = hist[(ws.vision_head - 1 - k) % HISTORY]
            if not t - h[0] <= self.window:
                break
            if h[0] < best_t:
                best_t, bx, by, bz = h[0], h[4], h[5], h[6]
        return math.hypot(offset[0] - bx, offset[1] - by, offset[2] - bz) / (t - best_t)

    def _chord_speed(self, t: float, x: float, y: float, z: float, dt: float, port: list) -> float:
        """The port's speed [m/s]: the chord from the oldest remembered sample inside the window
        to this one (``x, y, z`` at ``t``), or the last frame's difference over ``dt`` if the
        window holds none (hypot: no overflow on garbage; a huge offset is an infinite speed)."""
        ws = self.state
        best_t, bx, by, bz = t - dt, port[0], port[1], port[2]
        hist, n = ws.vision_ring, ws.vision_count
        for k in range(n):
            h = hist[(ws.vision_head - 1 - k) % HISTORY]
            if not t - h[0] <= self.window:
                break
            if h[0] < best_t:
                best_t, bx, by, bz = h[0], h[1], h[2], h[3]
        return math.hypot(x - bx, y - by, z - bz) / (t - best_t)
