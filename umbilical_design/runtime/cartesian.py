"""The runtime's Cartesian impedance and estimator (paper §4.4-4.5, eqs. 45 and 78-82), at the
force rate: per axis the target-impedance step of ``impedance.target`` -- the very step the
design simulation (``sim.single_axis``) takes -- driven by the force error and,
by the port's motion (eq. 45's X_d', Erratum (docs/errata.md)): the drive is
w = k_d X_d + b_d X_d' + f_r - f with X_d' the port tracker's speed (``impedance.port_motion``,
from vision), so the impedance acts on the error relative to the moving port.

The set points per mode:

- ``DOCK`` (docking): x from the adaptive estimator (eq. 80), its origin advanced at the port's
  tracked speed along x (so x_e~ follows a moving port at no lag and the estimator's x stays
  bounded) and, while the force is at or below the contact gate (the pins in their bores touch
  nothing along x: the estimator is frozen) or at most ``insertion_force_n`` with the port's face
  still ahead (the bores' friction), also at ``search_speed_m_s`` -- the port's face is further
  on, and the connector goes on to it instead of stopping where contact was lost;
  y, z the engaged admittance: with the pins still short of the bores (the port's x less the
  connector's above ``bore_gap_m``) on the tracked port with its speed fed forward and k_d's
  spring, m_f x'' + b_f (x' - X_d') + k_d (x - X_d) = -f (the chamfers centre the pins; the port
  moves free of them), in the bores the admittance alone (they carry the connector along, and
  vision would see the port the pins move), without ``latched`` the tracked port;
  f_r on x;
- ``FOLLOW`` (latched, and the compliant safe stop): with ``latched`` (the plant's ``[latched]``) the translations are the latched admittance m_f x'' + b_f x' = -f at zero force
  target -- no set point from vision, which sees the port held in the connector, its own motion
  (as a set point, through the tracker's lag, a negative mass) -- and the rotations hold home's;
  without it, x where the filter was at the latch plus the port's x motion since, y, z the
  tracked port, zero force target on every axis;
- ``RELAX`` (the undock while latched, ``runtime.undock``): ``FOLLOW``'s latched admittance with
  its damper on the speed less its low pass, m_f x'' + b_f (x' - u_r) + b_h (x' - u) = -f:
  latched, the connector moves with the port, so u_r is the port's speed and the drag b_f v that
  held the port's mount deflected fades at u_r's corner (:meth:`CartesianImpedance.relax_corner`;
  without ``latched``: ``FOLLOW``);
- ``WITHDRAW`` (the return, or the retract, with the pin in the hole): x moves back along -x
  from where the filter was, its speed brought from the filter's to the set speed at a set
  acceleration (no step of the rate); y, z the latched admittance while the pins are in their
  bores (the pin in its bore couples the port to the connector sideways as the latch did: vision
  sees the connector's own motion), ``DOCK``'s chamfer law once their tips are back in the
  chamfers (the port free of them: on the tracked port, its speed fed forward -- with the plain
  drag the connector coasted to rest at b_f / m_f while the port, sprung off the bores or
  reversing, struck the chamfers: 163-251 N)
  -- after ``RELAX`` its feed-forward u_r fading over a few force samples (the drive never
  steps, :data:`HANDOVER_DECAY`) --,
  without ``latched`` the tracked port; zero force target. (``RELAX``'s law kept through the
  withdrawal leaves the pins loose in their clearance, and a reversal of the port then strikes
  them: 571 N, measured; the drag keeps them bearing.)

The estimator's x is measured from the connector's position when the force loop engages (the
gain file's ``[adaptive] origin``), moved since at the port's tracked speed; it starts from ``[adaptive] k_e_initial`` and
``x_e_initial``, as the proving simulation did.

The numeric part of a sample -- the force limit, ``DOCK``'s set point, the six axes with the
engaged admittance -- is :mod:`.cartesian_step`, written once over ``ops``: the generated C core
(``export --format c``) steps ``DOCK`` with the same functions.
"""

from __future__ import annotations

import math
from dataclasses import fields

from ..core.statefields import delegate
from ..laws.impedance.adaptive import AdaptiveEstimator
from ..laws.impedance.target import ImpedanceFilter, impedance_drive, impedance_filter, impedance_step
from .cartesian_step import admittance, dock_set_point, drive_force, impedance_axes, in_chamfers, other_set_points
from .state_parts import ImpedanceState

__all__ = ["CartesianImpedance", "DOCK", "FOLLOW", "RELAX", "WITHDRAW"]

DOCK, FOLLOW, WITHDRAW, RELAX = 0, 1, 2, 3

HANDOVER_DECAY = math.exp(-1.0)
"""``WITHDRAW`` after ``RELAX``: the part of RELAX's feed-forward left after each force sample (a
time constant of one force period). Spread over a few samples, the drive never steps (at once:
up to 340 N over eight undock timings of ``simulate-docking --scenario following``); short, the
pins bear on their bores again within ~30 ms (fading at the relax corner, 3 rad/s, they floated
150 ms in their clearance and a reversal of the port then struck them: 488 N); 267 N at worst."""


@delegate(*(f.name for f in fields(ImpedanceState)))
class CartesianImpedance:
    """Six target impedances and the estimator on x.

    Parameters
    ----------
    filters
        Six :class:`~umbilical_design.impedance.target.ImpedanceFilter` (x, y, z, roll, pitch,
        yaw) at the force period.
    stiffness
        k_d per axis [N/m | N m/rad].
    desired_force
        f_r per axis [N | N m] (applied while docking; zero otherwise).
    estimator
        The :class:`~umbilical_design.impedance.adaptive.AdaptiveEstimator` (f_r on x).
    k_e_initial, x_e_initial
        Its initial estimates [N/m], [m from the origin].
    force_period_s
        The estimator's step [s].
    damping
        b_d per axis [N s/m | N m s/rad], for the b_d X_d' term (None: zeros, the set point
        without its rate).
    force_limit_n
        A force sample whose translation part exceeds this [N] (the contact-force limit: it
        stops the docking) is no drive: the last one within it is used instead, so that a spike
        that stops the docking does not also kick the compliant stop that follows.
    bore_gap_m
        The port's x less the connector's [m] below which the pins are in their bores
        (``[docking]`` pin length less chamfer depth): docking, the lateral admittance moves
        at the port's tracked speed until then.
    set_point_speed_m_s
        With the search on, eq. 80's set point moves forward at most this much faster than the
        port [m/s] (the approach's speed: no step at engagement).
    search_speed_m_s, contact_gate_n, insertion_force_n
        ``DOCK`` out of contact (force at or below the gate [N]), or pushing at most the
        insertion force [N] while the port's face (vision) is still ahead: the face estimate
        advances at this speed [m/s] (0: it holds, the earlier runtime).
    latched
        (m_f, b_f, b_h, w_u) of the engaged admittance ``[compliance]``: per translation axis
        [kg], [N s/m], [N s/m], and the washout [rad/s]: m_f x'' + b_f x' + b_h (x' - u) = -f,
        u' = w_u (x' - u) (None: the docking impedance on the tracked port throughout, the
        runtime before it).
    state
        The :class:`~.state_parts.ImpedanceState` it works in (default: its own; ``xc``, ``vc``,
        ``origin``, ... read and write it).

    Examples
    --------
    >>> from umbilical_design.laws.impedance.adaptive import AdaptiveParams
    >>> from umbilical_design.laws.impedance.target import impedance_filter
    >>> est = AdaptiveEstimator(AdaptiveParams(gamma1=10.0, gamma2=10.0, stiffness_min=1e3, stiffness_max=1e5,
    ...                         contact_gate_n=1.0, freeze_out_of_contact=True), k_e_initial=1e4,
    ...                         x_e_initial=0.0, f_r=10.0)
    >>> ci = CartesianImpedance([impedance_filter(1.0, 80.0, 1600.0, 0.01)] * 6, [1600.0] * 6,
    ...                         [10.0, 0, 0, 0, 0, 0], est, 1e4, 0.0, 0.01, damping=[80.0] * 6)
    >>> ci.engage(1.0, [1.0, 0, 0, 0, 0, 0], [0.0] * 6)
    >>> ci.step([0.0] * 6, 1.0, 0.0, 0.0, (0.0, 0.0, 0.0), True)    # no contact yet: x_c moves forward
    >>> ci.xc[0] > 1.0
    True
    """

    __slots__ = ("filters", "k_d", "b_d", "f_r", "estimator", "k_e_initial", "x_e_initial", "dt", "state",
                 "latched_filters", "force_limit", "search_speed", "gate", "b_h", "b_f", "u_gain", "u_r_gain",
                 "bore_gap", "insert_force", "chamfer_filters", "set_point_speed")

    def __init__(self, filters, stiffness, desired_force, estimator: AdaptiveEstimator, k_e_initial: float,
                 x_e_initial: float, force_period_s: float, damping=None, latched=None,
                 force_limit_n: float = math.inf, search_speed_m_s: float = 0.0,
                 contact_gate_n: float = math.inf, bore_gap_m: float = -math.inf,
                 insertion_force_n: float = -math.inf, set_point_speed_m_s: float = math.inf,
                 state: ImpedanceState | None = None) -> None:
        self.state = ws = ImpedanceState() if state is None else state
        self.filters: tuple[ImpedanceFilter, ...] = tuple(filters)
        self.k_d = tuple(float(v) for v in stiffness)
        self.b_d = tuple(float(v) for v in damping) if damping is not None else (0.0,) * 6
        self.f_r = tuple(float(v) for v in desired_force)
        self.estimator = estimator
        self.k_e_initial, self.x_e_initial = k_e_initial, x_e_initial
        self.dt = force_period_s
        ws.xc[:] = [0.0] * 6                 # filter states (absolute)
        ws.vc[:] = [0.0] * 6
        ws.x_d[:] = [0.0] * 6
        ws.v_d[:] = [0.0] * 6
        ws.origin = 0.0
        ws.latch_x = 0.0
        ws.latch_port_x = 0.0
        ws.withdraw_speed = 0.0
        ws.withdraw_v = 0.0                  # the withdrawal's set speed now [m/s] (toward -withdraw_speed)
        ws.withdraw_accel = math.inf
        ws.relax_fade = 0.0                  # WITHDRAW: the part of RELAX's feed-forward left (1 -> 0)
        self.force_limit = force_limit_n
        self.search_speed, self.gate = search_speed_m_s, contact_gate_n
        self.bore_gap = bore_gap_m
        self.insert_force = insertion_force_n
        self.set_point_speed = set_point_speed_m_s
        ws.f_used[:] = [0.0] * 6
        self.latched_filters, self.b_h, self.b_f, self.u_gain = None, (0.0,) * 3, (0.0,) * 3, 0.0
        ws.u[:] = [0.0] * 3
        ws.u_r[:], self.u_r_gain = [0.0] * 3, 0.0      # RELAX's low pass of the speed (relax_corner)
        self.chamfer_filters = None
        if latched is not None:
            m_f, b_f, b_h, w_u = latched
            self.latched_filters = tuple(impedance_filter(float(m), float(b) + float(h), 0.0, force_period_s)
                                         for m, b, h in zip(m_f, b_f, b_h))
            self.chamfer_filters = tuple(impedance_filter(float(m), float(b) + float(h), self.k_d[i], force_period_s)
                                         for i, (m, b, h) in enumerate(zip(m_f, b_f, b_h)))
            self.b_h = tuple(float(h) for h in b_h)
            self.b_f = tuple(float(b) for b in b_f)
            self.u_gain = 1.0 - math.exp(-float(w_u) * force_period_s)
            self.u_r_gain = self.u_gain

    def relax_corner(self, corner_rad_s: float) -> None:
        """``RELAX``'s low pass u_r of the speed: its corner [rad/s] (default: the washout's)."""
        self.u_r_gain = 1.0 - math.exp(-float(corner_rad_s) * self.dt)

    def engage(self, origin_x_m: float, reference: list, velocity: list) -> None:
        """The force loop engages: the estimator's origin here, the filters at the reference."""
        ws = self.state
        ws.origin = origin_x_m
        self.estimator.reset(self.k_e_initial, self.x_e_initial)
        ws.f_used[:] = [0.0] * 6
        ws.xc[:] = reference
        ws.vc[:] = velocity
        ws.u[:] = velocity[:3]
        ws.u_r[:] = velocity[:3]
        ws.x_d[0] = reference[0] - self.f_r[0] / self.k_d[0]   # where the connector rests on eq. 80's set point

    def start_at(self, reference: list, velocity: list) -> None:
        """The filters at the reference (a compliant mode entered from a phase without them)."""
        ws = self.state
        ws.xc[:] = reference
        ws.vc[:] = velocity
        ws.u[:] = velocity[:3]
        ws.u_r[:] = velocity[:3]

    def latch(self, port_x_m: float) -> None:
        """Following from here: x holds where the filter is, plus the port's x motion from
        ``port_x_m`` (the tracked port now; NaN: unknown, x holds)."""
        ws = self.state
        ws.latch_x = ws.xc[0]
        ws.latch_port_x = port_x_m
        ws.u[0] = ws.vc[0]

    def withdraw(self, speed_m_s: float, accel_m_s2: float = math.inf, relaxed: bool = False) -> None:
        """Withdraw along -x at ``speed_m_s`` from where the filter is, the set point's speed
        brought there from the filter's at ``accel_m_s2`` (inf: at once). ``relaxed``: coming from
        ``RELAX`` (the undock): its feed-forward u_r is handed over to ``FOLLOW``'s drag over a
        few force samples (:data:`HANDOVER_DECAY`) -- at once, the drive would step by b_f v (80 N
        at 100 mm/s) and the connector slow across the pins' clearance onto the bores."""
        ws = self.state
        ws.relax_fade = 1.0 if relaxed else 0.0
        ws.latch_x = ws.xc[0]
        ws.withdraw_speed = speed_m_s
        ws.withdraw_accel = accel_m_s2
        ws.withdraw_v = ws.vc[0] if math.isfinite(accel_m_s2) else -speed_m_s

    def step(self, force: list, pose_x_m: float, port_y_m: float, port_z_m: float, orientation, docking,
             port_x_m: float = float("nan"), port_speed=(0.0, 0.0, 0.0)) -> None:
        """One force sample: the estimator (``DOCK``), the set points and their rates, the six
        filter steps. ``docking``: True/``DOCK``, False/``FOLLOW`` or ``WITHDRAW``;
        ``port_x_m``, ``port_speed``: the tracked port's x [m] and speed (x, y, z) [m/s]."""
        ws = self.state
        x_d, v_d = ws.x_d, ws.v_d
        mode = DOCK if docking is True else (FOLLOW if docking is False else docking)
        force = drive_force(self, ws, force)
        if mode == RELAX:
            if self.latched_filters is not None:
                self._follow_latched(force, orientation, relax=True)
                return
            mode = FOLLOW
        if mode == FOLLOW and self.latched_filters is not None:
            self._follow_latched(force, orientation)
            return
        vx, vy, vz = port_speed
        if mode == DOCK:
            dock_set_point(self, ws, force, pose_x_m, port_x_m, vx, self._estimate)
        elif mode == FOLLOW:
            shift = port_x_m - ws.latch_port_x
            x_d[0] = ws.latch_x + (shift if shift == shift else 0.0)
            v_d[0] = vx
        else:
            dv = ws.withdraw_accel * self.dt
            v = ws.withdraw_v
            v_to = -ws.withdraw_speed
            ws.withdraw_v = v = v_to if abs(v_to - v) <= dv else (v - dv if v > v_to else v + dv)
            ws.latch_x += v * self.dt
            x_d[0] = ws.latch_x
            v_d[0] = v
        other_set_points(ws, port_y_m, port_z_m, orientation, vy, vz)
        # y, z the latched admittance (module docstring): docking with the pins in the chamfers
        # (the port free of them) it moves on at the port's tracked speed; in the bores the pins
        # carry the connector along
        lateral = mode != FOLLOW and self.latched_filters is not None
        chamfer, fade = False, 0.0
        if lateral:
            chamfer = (mode == DOCK or mode == WITHDRAW) and in_chamfers(self, port_x_m, pose_x_m)
            if mode == WITHDRAW:         # RELAX's feed-forward handed over to FOLLOW's drag (see withdraw)
                ws.relax_fade = fade = ws.relax_fade * HANDOVER_DECAY
        impedance_axes(self, ws, force, lateral, chamfer, fade, mode == DOCK)

    def _estimate(self, x: float, f: float) -> float:
        """The estimator's step (eq. 80's set point [m from the origin])."""
        return self.estimator.update(x, f, self.dt)

    def _follow_latched(self, force: list, orientation, relax: bool = False) -> None:
        """``FOLLOW`` with the latched admittance: per translation axis m_f x'' + b_f x' = -f
        (the filter's drive is the force alone; ``relax``: ``RELAX``, the damper on x' - u), the
        rotations the docking impedance about ``orientation`` at zero force target."""
        ws = self.state
        xc, vc = ws.xc, ws.vc
        x_d, v_d = ws.x_d, ws.v_d
        u_r = ws.u_r
        for i in range(3):
            self._admittance(i, force[i], u_r[i] if relax else 0.0)
        k_d, b_d, filters = self.k_d, self.b_d, self.filters
        for i in range(3, 6):
            x_d[i], v_d[i] = orientation[i - 3], 0.0
            xc[i], vc[i] = impedance_step(filters[i], xc[i], vc[i], impedance_drive(k_d[i], x_d[i], 0.0, force[i]))

    def _admittance(self, i: int, f: float, v_ff: float = 0.0) -> None:
        """One force period of the engaged admittance alone on translation axis ``i`` (docstring
        of ``latched``): the filter (m_f, b_f + b_h, 0) driven by b_f v_ff + b_h u - f, then u's
        and u_r's low passes (``cartesian_step.admittance``)."""
        ws = self.state
        ws.x_d[i], ws.v_d[i], ws.xc[i], ws.vc[i], ws.u[i], ws.u_r[i] = admittance(
            self, ws, i, f, v_ff, self.latched_filters[i], 0.0, ws.xc[i])

    @property
    def x_e_estimate_m(self) -> float:
        """x_e~ [m], absolute."""
        return self.state.origin + self.estimator.position_estimate
