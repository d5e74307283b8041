"""The admittance_controller's discrete integration of the target impedance, one Cartesian axis
at a time: its transition matrix in free space and against a port, stability, the contact
verdict of a step into the port, and the lowest update rate that passes.

What the consumer does each tick (``AdmittanceRule::calculate_admittance_rule`` and
``process_wrench_measurements`` in ``admittance_controller/include/admittance_controller/
admittance_rule_impl.hpp`` of ros-controls/ros2_controllers, commit
708df748dd89044588595a451263d0e4653a805e), reduced to one axis of the control frame (the
kinematics plugin's Jacobians cancel between the Cartesian and the joint step when the axis is
decoupled, which is what a diagonal M, D, K in the control frame states):

    F_k   = a F_raw,k + (1 - a) F_k-1                   exponential smoothing, a = ft_sensor.filter_coefficient
    X_k   = q_k - r_k                                   the measured pose relative to the reference
    acc_k = (F_k - D v_k - K X_k) / M - c v_k           D = damping_ratio 2 sqrt(M K), c = joint_damping
    v_k+1 = v_k + acc_k dt                              semi-implicit (symplectic) Euler:
    x_k+1 = x_k + v_k+1 dt                              the new velocity moves the position
    command_k = r_k + x_k+1

with dt = 1 / update rate. The rig's position servo is taken as ideal within a tick (the
project's ideal-servo contact verdict): the pose measured at tick k is the command of tick k-1,
q_k = r_k-1 + x_k. The port is the spring-damper-mass of the gain file's environment, sampled:
F_raw,k = -(k_e p_k + b_e p'_k + m_e p''_k) with p = q - x_e and its backward differences (the
wrench on the tool, negative when the port pushes back against +x).

State (6): x_k, v_k, F_k-1, q_k-1, q_k-2, r_k-1; input r_k. Free space is k_e = b_e = m_e = 0.
With a = 1, c = 0 and a pure-spring port the (x, v) block's characteristic polynomial is
z^2 - (2 - h beta - h^2 w^2) z + (1 - h beta), beta = D/M, w^2 = (K + k_e)/M, and Jury's test
gives the stability boundary in closed form: stable iff the rate exceeds
(beta + sqrt(beta^2 + 4 w^2)) / 4 (:func:`closed_form_stable_rate_hz`).

Contact verdict (the project's, :mod:`umbilical_design.design.impedance.stability` verdict 3): the
connector rests on the port, at rest, when the reference steps dx into it; contact holds if the
penetration p_k / dx stays >= -CONTACT_TOLERANCE at every tick after the step. The lowest
passing rate is found by bisection over integer rates (the controller manager's update_rate is
an integer in Hz), then checked on a grid above it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...design.impedance.servo_contact import CONTACT_TOLERANCE
from ...design.impedance.stability import contact_min_ideal

SETTLE_DECAY = 1e-13
"""The step response is followed until the slowest mode has decayed to this fraction (below
double-precision round-off of the penetration), so the minimum found is the response's."""

MAX_TICKS = 20_000_000
"""Longest step response followed [ticks] (a spectral radius this close to 1 is reported as
settling too slowly rather than followed forever)."""

MAX_RATE_HZ = 10_000_000
"""Highest update rate searched for a passing one [Hz] (beyond any controller manager)."""


@dataclass(frozen=True, kw_only=True)
class ConsumerAxis:
    """One axis as the admittance_controller holds it (SI units of the axis)."""

    mass: float              # admittance.mass [kg | kg m^2]
    damping_ratio: float     # admittance.damping_ratio [1]
    stiffness: float         # admittance.stiffness [N/m | N m/rad]
    joint_damping: float = 0.0        # admittance.joint_damping [1/s]
    filter_coefficient: float = 1.0   # ft_sensor.filter_coefficient [1]

    @property
    def damping(self) -> float:
        """D = damping_ratio 2 sqrt(M K), as the consumer rebuilds it [N s/m | N m s/rad]."""
        return self.damping_ratio * 2.0 * math.sqrt(self.mass * self.stiffness)


@dataclass(frozen=True, kw_only=True)
class Port:
    """The environment the connector pushes (SI units of the axis)."""

    stiffness: float = 0.0
    damping: float = 0.0
    mass: float = 0.0


FREE = Port()


def transition(axis: ConsumerAxis, period_s: float, port: Port = FREE) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of one tick, s_k+1 = A s_k + B r_k, state (x, v, F_k-1, q_k-1, q_k-2, r_k-1)
    (module docstring).

    Examples
    --------
    >>> A, B = transition(ConsumerAxis(mass=1.0, damping_ratio=0.5, stiffness=1.0), 0.01)
    >>> A.shape, B.shape
    ((6, 6), (6,))
    """
    h = float(period_s)
    m, d, k = axis.mass, axis.damping, axis.stiffness
    c, a = axis.joint_damping, axis.filter_coefficient
    ke, be, me = port.stiffness, port.damping, port.mass
    n = 6
    A = np.zeros((n, n))
    B = np.zeros(n)
    X, V, F, Q1, Q2, R1 = range(n)
    # q_k = x_k + r_k-1 (ideal servo), as a row over the state
    q = np.zeros(n)
    q[X] = 1.0
    q[R1] = 1.0
    q1 = np.eye(n)[Q1]
    q2 = np.eye(n)[Q2]
    raw = -(ke * q + be * (q - q1) / h + me * (q - 2.0 * q1 + q2) / (h * h))
    f_new = a * raw + (1.0 - a) * np.eye(n)[F]          # F_k; no r_k term (the force sees q only)
    # X_k = q_k - r_k
    acc = (f_new - d * np.eye(n)[V] - k * q) / m - c * np.eye(n)[V]
    acc_b = k / m                                         # from -K (-r_k) / M
    v_new = np.eye(n)[V] + h * acc
    A[V] = v_new
    B[V] = h * acc_b
    A[X] = np.eye(n)[X] + h * v_new
    B[X] = h * h * acc_b
    A[F] = f_new
    A[Q1] = q
    A[Q2] = q1
    B[R1] = 1.0
    return A, B


def spectral_radius(A: np.ndarray) -> float:
    """max |eig(A)|."""
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def step_penetration(axis: ConsumerAxis, period_s: float, port: Port) -> tuple[float, int]:
    """(least p_k / dx over the ticks after the reference steps dx into the port, the ticks
    followed); -inf when the coupled loop is not stable. Contact is assumed held (the linear
    response), as in the project's ideal-servo verdict: a negative least value is the loss."""
    A, B = transition(axis, period_s, port)
    rho = spectral_radius(A)
    if not rho < 1.0:
        return -math.inf, 0
    n = A.shape[0]
    s_inf = np.linalg.solve(np.eye(n) - A, B)             # dx = 1
    cq = np.zeros(n)
    cq[0] = cq[5] = 1.0                                   # q = x + r_k-1
    if rho >= 1.0 - 1e-15:
        ticks = MAX_TICKS
    else:                                                 # (a dead-beat loop, rho = 0, settles at once)
        ticks = int(min(MAX_TICKS, max(16, math.ceil(math.log(SETTLE_DECAY) / math.log(max(rho, 1e-300))))))
    block = 1024
    e = B - s_inf                                         # deviation at tick 1: s_1 = A s_0 + B r_0, s_0 = 0
    P = np.empty((n, block))
    P[:, 0] = e
    for j in range(1, block):
        P[:, j] = A @ P[:, j - 1]
    Ab = np.linalg.matrix_power(A, block)
    q_inf = float(cq @ s_inf)
    least = q_inf
    done = 0
    while done < ticks:
        least = min(least, float(np.min(q_inf + cq @ P)))
        done += block
        P = Ab @ P
    return least, done


def closed_form_stable_rate_hz(axis: ConsumerAxis, port_stiffness: float = 0.0) -> float:
    """The rate above which the tick is stable, for a = 1, c = 0 and a pure-spring port of
    stiffness ``port_stiffness`` (0: free space): (beta + sqrt(beta^2 + 4 w^2)) / 4 [Hz]."""
    beta = axis.damping / axis.mass
    w2 = (axis.stiffness + port_stiffness) / axis.mass
    return (beta + math.sqrt(beta * beta + 4.0 * w2)) / 4.0


@dataclass(frozen=True, kw_only=True)
class AxisRate:
    """One axis at one update rate: the spectral radii and the contact verdict at the stiffest
    port, beside the continuous-time verdict the gain file was proven with."""

    axis: str
    rate_hz: float
    rho_free: float
    rho_contact: float
    port: Port
    contact_min: float            # least p_k / dx after the step (-inf: unstable)
    contact_min_continuous: float  # the same, continuous time (impedance.stability.contact_min_ideal)

    @property
    def free_stable(self) -> bool:
        return self.rho_free < 1.0

    @property
    def contact_stable(self) -> bool:
        return self.rho_contact < 1.0

    @property
    def contact_ok(self) -> bool:
        return self.contact_stable and self.contact_min >= -CONTACT_TOLERANCE

    @property
    def ok(self) -> bool:
        return self.free_stable and self.contact_ok

    def failures(self) -> list[str]:
        out = []
        if not self.free_stable:
            out.append(f"{self.axis}: free-space tick unstable at {self.rate_hz:g} Hz, spectral radius {self.rho_free:.6f} >= 1")
        if not self.contact_stable:
            out.append(f"{self.axis}: tick against the stiffest port (k_e = {self.port.stiffness:g}) unstable at "
                       f"{self.rate_hz:g} Hz, spectral radius {self.rho_contact:.6f} >= 1")
        elif not self.contact_ok:
            out.append(f"{self.axis}: contact lost after a step into the stiffest port (k_e = {self.port.stiffness:g}) at "
                       f"{self.rate_hz:g} Hz: least penetration / step {self.contact_min:.4g} < 0 "
                       f"(continuous time {self.contact_min_continuous:.4g})")
        return out


def check_axis_rate(name: str, axis: ConsumerAxis, port: Port, rate_hz: float) -> AxisRate:
    """:class:`AxisRate` of one axis at ``rate_hz``."""
    h = 1.0 / rate_hz
    A_free, _ = transition(axis, h, FREE)
    A_contact, _ = transition(axis, h, port)
    least, _ = step_penetration(axis, h, port)
    cont = float(contact_min_ideal(axis.mass, axis.damping, axis.stiffness, port.stiffness, port.damping, port.mass))
    return AxisRate(axis=name, rate_hz=float(rate_hz), rho_free=spectral_radius(A_free),
                    rho_contact=spectral_radius(A_contact), port=port, contact_min=least,
                    contact_min_continuous=cont)


def passes(axes: dict[str, tuple[ConsumerAxis, Port]], rate_hz: float) -> bool:
    """Every axis passes at ``rate_hz``."""
    return all(check_axis_rate(n, a, p, rate_hz).ok for n, (a, p) in axes.items())


def lowest_passing_rate(axes: dict[str, tuple[ConsumerAxis, Port]]) -> int | None:
    """The lowest integer update rate [Hz] at which every axis passes, by bisection between a
    failing and a passing rate (None: none up to :data:`MAX_RATE_HZ`). The rates above it are
    then checked on a 64-point log grid up to the bracketing passing rate; a failing point there
    (a non-monotone verdict) restarts the search above it."""
    lo = 1
    if passes(axes, lo):
        return lo
    hi = 2
    while not passes(axes, hi):
        lo = hi
        hi *= 2
        if hi > MAX_RATE_HZ:
            return None
    while True:
        a, b = lo, hi                         # a fails, b passes
        while b - a > 1:
            mid = (a + b) // 2
            if passes(axes, mid):
                b = mid
            else:
                a = mid
        grid = sorted({int(round(v)) for v in np.geomspace(b, hi, 64)} - {b})
        bad = [g for g in grid if not passes(axes, g)]
        if not bad:
            return b
        lo = max(bad)


__all__ = ["AxisRate", "CONTACT_TOLERANCE", "ConsumerAxis", "FREE", "Port", "check_axis_rate",
           "closed_form_stable_rate_hz", "lowest_passing_rate", "passes", "spectral_radius", "step_penetration",
           "transition"]
