"""The working state of each part of the runtime controller, one slotted dataclass per part:
what the part's methods change tick to tick. The part keeps its coefficients and limits (from the
:class:`~.config.RuntimeConfig`, at activation) on itself and reads and writes these values
through ``part.state``; :class:`~.state.ControllerState` holds them all as named members, so the
controller owns every value its tick changes (a snapshot is one deep copy of it).

A part built alone (a test on plain floats) creates its own default state; the part's
constructor or ``reset`` gives the fields their starting values (the defaults here are only
their shapes). The parts in ``laws`` (the port tracker, the estimator, the contact gate's
filter, the forward-kinematics tracker, the plate model's rates and tare) declare theirs beside
them (the layers point down); they are re-exported here. Each field's metadata gives its unit
and meaning (the tables of ``docs/runtime.md``).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from ..core.statefields import state_field as _f
from ..laws.hydraulic.observer import LegStates
from ..laws.impedance.adaptive import EstimatorState
from ..laws.impedance.plate_inertia import GateState, ModelRatesState, TareState
from ..laws.impedance.port_tracker import TrackerState
from ..laws.platform.tracker_state import ForwardTrackerState

__all__ = ["DecouplingState", "EstimatorState", "ForwardTrackerState", "GateState", "ImpedanceState", "LegServoState",
           "ModelRatesState", "PhaseMachineState", "PlateState", "PoseEstimatorState", "ReferenceState", "ScreenState",
           "TareState", "TrackerState", "UndockState"]

_SIX = "m | rad"


def _zeros(n: int):
    return lambda: [0.0] * n


def _nans(n: int):
    return lambda: [math.nan] * n


@dataclass(slots=True, kw_only=True)
class ScreenState:
    """:class:`~.screen.MeasurementScreen`: the last stamps and this tick's screened inputs."""

    t: float = _f("s", "this tick's time", 0.0)
    vision_t: float = _f("s", "this tick's vision stamp (-inf: none)", -math.inf)
    t_prev: float = _f("s", "the last tick's time (NaN: no tick yet)", math.nan)
    force_t_prev: float = _f("s", "the stamp of the last force sample that passed (-inf: none)", -math.inf)
    vision_t_prev: float = _f("s", "the last vision stamp that passed (-inf: none)", -math.inf)
    legs: list | None = _f("m", "this tick's six leg lengths (None: unusable)", None)
    force: list = _f("N | N m", "the last contact wrench screened (the plate's inertial part taken out)",
                     factory=_zeros(6))
    offset: list = _f("m", "the last port offset screened (x, y, z)", factory=_zeros(3))
    pressures: list | None = _f("Pa", "this tick's six load pressures (None: a faulted tick, no compensation)", None)
    pressure_fitted: int = _f("-", "the legs whose load pressure has been a number since power-up (bit i: leg i + 1)", 0)
    raw: list | None = _f("px | rad | m", "the last new frame's raw camera and laser data (x_d, y_d, gamma, d1, "
                          "d2, d3; None: not given)", None)


@dataclass(slots=True, kw_only=True)
class DecouplingState:
    """D(q) of the leg law (``[hydraulic] decoupling = "leg-space-mass"``), refreshed in the tick."""

    rows: list | None = _f("1", "D, 6 x 6 row by row (None: not computed)", None)
    inv_rows: list | None = _f("1", "D^-1, 6 x 6 row by row", None)
    pose_at: list | None = _f(_SIX, "the pose D was computed at (None: none)", None)


@dataclass(slots=True, kw_only=True)
class LegServoState:
    """:class:`~.legs.LegServos`: the observer, the commands, the glitch counts, the watchdog."""

    x: LegStates = _f("m, m/s, m/s^2", "the observer's corrected estimates l, l', l'' per leg",
                      factory=lambda: LegStates.zeros(6))
    pred: LegStates = _f("m, m/s, m/s^2", "this tick's prediction l, l', l'' per leg",
                         factory=lambda: LegStates.zeros(6))
    u: list = _f("V", "the three-state (virtual) commands v: what the observer saw", factory=_zeros(6))
    drive: list = _f("V", "the linearised valves' commands (v itself without decoupling)", factory=_zeros(6))
    valve: list = _f("V", "the valve commands after h(p_L)", factory=_zeros(6))
    glitches: list = _f("ticks", "per leg, consecutive LVDT readings off their prediction", factory=lambda: [0] * 6)
    saturated_duty: float = _f("1", "the watchdog's average of ticks with a valve saturated", 0.0)
    error_duty: float = _f("1", "the watchdog's average of samples with a leg off its reference", 0.0)
    divergence_tick: int = _f("ticks", "ticks since the legs' errors were last sampled (0 .. DIVERGENCE_EVERY - 1)", 0)
    innovation_avg: list = _f("m", "per leg, the jam detector's average of the LVDT's innovation", factory=_zeros(6))
    allowance_avg: list = _f("m", "per leg, the jam detector's average of its model-error allowance", factory=_zeros(6))
    decoupling: DecouplingState | None = _f("-", "D(q)'s state (None: no decoupling)", None)


@dataclass(slots=True, kw_only=True)
class PoseEstimatorState:
    """:class:`~.pose.PoseEstimator`: the pose, the port and the rings of past samples."""

    tracker: ForwardTrackerState = _f("-", "the forward-kinematics tracker's state", factory=ForwardTrackerState)
    pose: list = _f(_SIX, "the pose estimate (the tracker's pose itself with forward kinematics)", factory=_zeros(6))
    failures: int = _f("ticks", "consecutive forward-kinematics failures", 0)
    port: list = _f("m", "the port in {B} as of the last vision sample (NaN: none)", factory=_nans(3))
    offset: list = _f("m", "the last vision sample's offset, port minus connector (NaN: none)", factory=_nans(3))
    vision_t: float = _f("s", "the stamp of the last vision sample used (NaN: none)", math.nan)
    port_speed: float = _f("m/s", "the port's speed in {B} over the speed window", 0.0)
    port_jump: float = _f("m", "the last frame's step beyond what the port's speed explains", 0.0)
    relative_speed: float = _f("m/s", "the offset's rate of change over the speed window", 0.0)
    iterations: int = _f("-", "forward-kinematics iterations this tick", 0)
    vision_ring: list = _f("s, m", "(t, port x, y, z, offset x, y, z) of the last vision samples, a ring",
                           factory=list)
    vision_head: int = _f("-", "the vision ring's next slot", 0)
    vision_count: int = _f("-", "samples in the vision ring", 0)
    pose_ring: list = _f("s, m | rad", "(t, pose) of the last ticks, a ring (the pose at a frame's capture)",
                         factory=list)
    pose_head: int = _f("-", "the pose ring's next slot", 0)
    pose_count: int = _f("-", "poses in the pose ring", 0)


@dataclass(slots=True, kw_only=True)
class ReferenceState:
    """:class:`~.reference.ReferenceGenerator`: the reference, its rates and the approach's plan."""

    ref: list = _f(_SIX, "the Cartesian reference", factory=_zeros(6))
    vel: list = _f("m/s | rad/s", "its rate", factory=_zeros(6))
    acc: list = _f("m/s^2", "the port following's acceleration (y, z; else 0)", factory=_zeros(6))
    target: list = _f(_SIX, "the approach's tracking target of this tick", factory=_zeros(6))
    quintic: object = _f("-", "the approach's x quintic (eq. 87), or None", None)
    quintic_target: float = _f("m", "the x the quintic goes to (NaN: none)", math.nan)
    quintic_vision_t: float = _f("s", "the vision stamp the quintic was planned on (NaN: none)", math.nan)
    quintic_holding: bool = _f("-", "the quintic re-planned to stop (the y, z errors too large)", False)
    slow: bool = _f("-", "the approach's last part, at the insertion speed", False)
    safe_target: list | None = _f(_SIX, "where a retracting safe stop goes (None: hold)", None)


@dataclass(slots=True, kw_only=True)
class ImpedanceState:
    """:class:`~.cartesian.CartesianImpedance`: the filters, the set points and the low passes."""

    xc: list = _f(_SIX, "the six filters' positions (absolute)", factory=_zeros(6))
    vc: list = _f("m/s | rad/s", "the six filters' rates", factory=_zeros(6))
    x_d: list = _f(_SIX, "the set points of the last force sample", factory=_zeros(6))
    v_d: list = _f("m/s | rad/s", "their rates", factory=_zeros(6))
    origin: float = _f("m", "the estimator's origin along x (moved at the port's speed)", 0.0)
    latch_x: float = _f("m", "x where the filter was at the latch or the withdrawal's start, moved since", 0.0)
    latch_port_x: float = _f("m", "the tracked port's x at the latch (NaN: unknown)", 0.0)
    withdraw_speed: float = _f("m/s", "the withdrawal's set speed along -x", 0.0)
    withdraw_v: float = _f("m/s", "the withdrawal's set speed now (toward -withdraw_speed)", 0.0)
    withdraw_accel: float = _f("m/s^2", "the withdrawal's acceleration to its set speed (inf: at once)", math.inf)
    relax_fade: float = _f("1", "WITHDRAW after RELAX: the part of RELAX's feed-forward left (1 -> 0)", 0.0)
    f_used: list = _f("N | N m", "the last force sample within the limit (the drive)", factory=_zeros(6))
    u: list = _f("m/s", "the engaged admittance's washout u per translation axis", factory=_zeros(3))
    u_r: list = _f("m/s", "RELAX's low pass u_r of the speed per translation axis", factory=_zeros(3))


@dataclass(slots=True, kw_only=True)
class PhaseMachineState:
    """:class:`~.phases.PhaseMachine`: the phase, the fault and the log."""

    phase: int = _f("-", "the phase (a Phase; the machine sets PREPARATION)", 0)
    fault: str = _f("-", "the fault that stopped it, or ''", "")
    track_only: bool = _f("-", "'track' requested: the approach never moves forward", False)
    log: deque = _f("-", "the last transitions (Transition), with their reasons", factory=deque)


@dataclass(slots=True, kw_only=True)
class UndockState:
    """:class:`~.undock.UndockSequence`: its step and times."""

    stage: int = _f("-", "the undock's stage (UndockStep: IDLE, RELAXING, RELEASING)", 0)
    t0: float = _f("s", "when the undock was requested (NaN: not)", math.nan)
    under_since: float = _f("s", "the force stamp since which the lateral force is under the threshold (NaN: not)",
                            math.nan)
    t_release: float = _f("s", "when the latch was commanded open (NaN: not)", math.nan)
    release: bool = _f("-", "Command.release_latch", False)
    last_force_n: float = _f("N", "the last lateral contact force seen while relaxing (NaN: none)", math.nan)


@dataclass(slots=True, kw_only=True)
class PlateState:
    """:class:`~.plate.PlateCompensation`: the model's rates, the tare and the last sample's result."""

    model: ModelRatesState = _f("-", "the loop model's rates and its sections' memory", factory=ModelRatesState)
    tare: TareState = _f("-", "the plate's tare (the front part's weight at the start pose)", factory=TareState)
    prev: list = _f(_SIX, "the reference of the last tick (the model's rate is its difference)", factory=_zeros(6))
    stamp: float = _f("s", "the stamp of the last force sample compensated (NaN: none)", math.nan)
    contact: list = _f("N | N m", "the contact wrench of that sample", factory=_zeros(6))
