"""The runtime's Cartesian impedance and estimator (paper §4.4-4.5, eqs. 45 and 78-82), at the
force rate: per axis the target-impedance step of ``impedance.target`` -- the very step the
design simulation (``sim.single_axis``) takes -- driven by the force error and, since issue 14,
by the port's motion (eq. 45's X_d', DESIGN.md erratum): the drive is
w = k_d X_d + b_d X_d' + f_r - f with X_d' the port tracker's speed (``impedance.port_motion``,
from vision), so the impedance acts on the error relative to the moving port.

The set points per mode:

- ``DOCK`` (docking): x from the adaptive estimator (eq. 80), its origin advanced at the port's
  tracked speed along x (so x_e~ follows a moving port at no lag and the estimator's x stays
  bounded); y, z the tracked port; f_r on x;
- ``FOLLOW`` (latched, and the compliant safe stop): x where the filter was at the latch plus
  the port's x motion since; y, z the tracked port; zero force target on every axis;
- ``WITHDRAW`` (the return, or the retract, with the pin in the hole): x moves back along -x
  at a set speed from where the filter was; y, z the tracked port (no motion relative to it);
  zero force target.

The estimator's x is measured from the connector's position when the force loop engages (the
gain file's ``[adaptive] origin``), moved since at the port's tracked speed; it starts from ``[adaptive] k_e_initial`` and
``x_e_initial``, as the proving simulation did.
"""

from __future__ import annotations

from ..impedance.adaptive import AdaptiveEstimator
from ..impedance.target import ImpedanceFilter, impedance_drive, impedance_step

__all__ = ["CartesianImpedance", "DOCK", "FOLLOW", "WITHDRAW"]

DOCK, FOLLOW, WITHDRAW = 0, 1, 2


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

    Examples
    --------
    >>> from umbilical_design.impedance.adaptive import AdaptiveParams
    >>> from umbilical_design.impedance.target import impedance_filter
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

    __slots__ = ("filters", "k_d", "b_d", "f_r", "estimator", "k_e_initial", "x_e_initial", "dt", "xc", "vc",
                 "origin", "latch_x", "latch_port_x", "x_d", "v_d", "withdraw_speed")

    def __init__(self, filters, stiffness, desired_force, estimator: AdaptiveEstimator, k_e_initial: float,
                 x_e_initial: float, force_period_s: float, damping=None) -> None:
        self.filters: tuple[ImpedanceFilter, ...] = tuple(filters)
        self.k_d = tuple(float(v) for v in stiffness)
        self.b_d = tuple(float(v) for v in damping) if damping is not None else (0.0,) * 6
        self.f_r = tuple(float(v) for v in desired_force)
        self.estimator = estimator
        self.k_e_initial, self.x_e_initial = k_e_initial, x_e_initial
        self.dt = force_period_s
        self.xc = [0.0] * 6                  # filter states (absolute)
        self.vc = [0.0] * 6
        self.x_d = [0.0] * 6
        self.v_d = [0.0] * 6
        self.origin = 0.0
        self.latch_x = 0.0
        self.latch_port_x = 0.0
        self.withdraw_speed = 0.0

    def engage(self, origin_x_m: float, reference: list, velocity: list) -> None:
        """The force loop engages: the estimator's origin here, the filters at the reference."""
        self.origin = origin_x_m
        self.estimator.reset(self.k_e_initial, self.x_e_initial)
        self.xc[:] = reference
        self.vc[:] = velocity

    def start_at(self, reference: list, velocity: list) -> None:
        """The filters at the reference (a compliant mode entered from a phase without them)."""
        self.xc[:] = reference
        self.vc[:] = velocity

    def latch(self, port_x_m: float) -> None:
        """Following from here: x holds where the filter is, plus the port's x motion from
        ``port_x_m`` (the tracked port now; NaN: unknown, x holds)."""
        self.latch_x = self.xc[0]
        self.latch_port_x = port_x_m

    def withdraw(self, speed_m_s: float) -> None:
        """Withdraw along -x at ``speed_m_s`` from where the filter is."""
        self.latch_x = self.xc[0]
        self.withdraw_speed = speed_m_s

    def step(self, force: list, pose_x_m: float, port_y_m: float, port_z_m: float, orientation, docking,
             port_x_m: float = float("nan"), port_speed=(0.0, 0.0, 0.0)) -> None:
        """One force sample: the estimator (``DOCK``), the set points and their rates, the six
        filter steps. ``docking``: True/``DOCK``, False/``FOLLOW`` or ``WITHDRAW``;
        ``port_x_m``, ``port_speed``: the tracked port's x [m] and speed (x, y, z) [m/s]."""
        x_d, v_d = self.x_d, self.v_d
        mode = DOCK if docking is True else (FOLLOW if docking is False else docking)
        vx, vy, vz = port_speed
        if mode == DOCK:
            # the estimator's origin moves with the port's tracked x speed: the estimate follows
            # a moving port, and its x stays near the port (eq. 78's discrete step needs
            # dt <= 2 / (gamma1 x^2 + gamma2), which a fixed origin would break as the port recedes)
            self.origin += vx * self.dt
            o = self.origin
            x_d[0] = o + self.estimator.update(pose_x_m - o, force[0], self.dt)
            v_d[0] = vx
        elif mode == FOLLOW:
            shift = port_x_m - self.latch_port_x
            x_d[0] = self.latch_x + (shift if shift == shift else 0.0)
            v_d[0] = vx
        else:
            self.latch_x -= self.withdraw_speed * self.dt
            x_d[0] = self.latch_x
            v_d[0] = -self.withdraw_speed
        x_d[1], x_d[2] = port_y_m, port_z_m
        v_d[1], v_d[2] = vy, vz
        x_d[3], x_d[4], x_d[5] = orientation
        xc, vc, k_d, b_d, f_r, filters = self.xc, self.vc, self.k_d, self.b_d, self.f_r, self.filters
        dock = mode == DOCK
        half = 0.5 * self.dt
        for i in range(6):
            # desired force f_r while docking; zero otherwise (follow with no force); the set
            # point taken at the middle of the force period it is held over (x_d + x_d' dt/2),
            # so a port at constant speed costs the zero-order hold no lag
            w = impedance_drive(k_d[i], x_d[i] + v_d[i] * half, f_r[i] if dock else 0.0, force[i], b_d[i], v_d[i])
            xc[i], vc[i] = impedance_step(filters[i], xc[i], vc[i], w)

    @property
    def x_e_estimate_m(self) -> float:
        """x_e~ [m], absolute."""
        return self.origin + self.estimator.position_estimate
