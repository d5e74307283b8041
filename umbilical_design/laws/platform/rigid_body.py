"""Eq. 14, the platform's rigid-body dynamics driven by the six leg forces:

    M(q) q'' + C(q, q') q' + G(q) = J(q)^T f + F_e

with q = [x, y, z, roll, pitch, yaw] (the pose convention of ``kinematics.stewart``:
R = Rz(yaw) Ry(pitch) Rx(roll)), J = dl/dq, f the six leg forces [N] (positive pushing the
platform away from the base) and F_e an external generalised force.

Derived by Kane's method (as the paper's §2.3): with rho = R r_c the centre of gravity from the
platform origin, omega = E(q) [roll', pitch', yaw'] the angular velocity in {B},
J_c = [I, -[rho]x E] and J_w = [0, E] the partial velocities of the centre of gravity and of
the angular velocity, I_B = R I_c R^T,

    M = m J_c^T J_c + J_w^T I_B J_w + m_leg J^T J
    C q' = J_c^T m ((E' phi') x rho + omega x (omega x rho)) + J_w^T (I_B E' phi' + omega x I_B omega)
           + m_leg J^T (J' q')
    G = -J_c^T m g

The last terms of M and C q' are the legs' pistons and rods (``body.leg_moving_mass_kg``)
moving along the leg axes (kinetic energy m_leg l'^2 / 2 per leg); their weight and their
swing about the base joints are left out (a few kg against the platform's 600).

Errata (docs/errata.md, eqs. 11-14): R is 3 x 3; J must be dl/dq for the chosen orientation
parameters (here the roll-pitch-yaw rates, not the angular velocity); C is 6 x 6 and G a
6-vector. C itself is not unique -- only the product C(q, q') q' enters eq. 14, and that is
what :meth:`PlatformDynamics.bias` returns. Tested against a Lagrangian differentiated by CasADi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .stewart import Stewart, rotation
from ...plant.file import Plant

Array = npt.NDArray[np.float64]


def skew(v: Array) -> Array:
    """[v]x, the cross-product matrix: skew(a) @ b = a x b."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def euler_rate_matrix(roll: float, pitch: float, yaw: float) -> Array:
    """E with omega = E [roll', pitch', yaw'] for R = Rz Ry Rx: E = [Rz Ry e_x, Rz e_y, e_z]."""
    cp, sp, cy, sy = math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    return np.array([[cy * cp, -sy, 0.0], [sy * cp, cy, 0.0], [-sp, 0.0, 1.0]])


def euler_rate_matrix_dot(pitch: float, yaw: float, pitch_rate: float, yaw_rate: float) -> Array:
    """dE/dt (3 x 3) [1/s]."""
    cp, sp, cy, sy = math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    return np.array([[-sy * cp * yaw_rate - cy * sp * pitch_rate, -cy * yaw_rate, 0.0],
                     [cy * cp * yaw_rate - sy * sp * pitch_rate, -sy * yaw_rate, 0.0],
                     [-cp * pitch_rate, 0.0, 0.0]])


@dataclass(frozen=True)
class PlatformState:
    """Kinematic quantities of one state (q, q'), computed once and shared by M, C q', G."""

    rotation: Array          # R (3 x 3)
    euler: Array             # E (3 x 3)
    omega: Array             # angular velocity in {B} [rad/s]
    rho: Array               # R r_c [m]
    jc: Array                # partial velocities of the centre of gravity (3 x 6)
    jacobian: Array          # dl/dq (6 x 6)


class PlatformDynamics:
    """Eq. 14 for one rig: the body of ``[body]`` on the legs of ``[stewart]``.

    Parameters
    ----------
    stewart
        The kinematics (joints, J = dl/dq).
    mass_kg, cog_m, inertia_kg_m2
        The body: mass, centre of gravity in {P} [m], 3 x 3 inertia about it in {P} axes.
    gravity_m_s2
        Gravity in {B} [m/s^2].
    leg_moving_mass_kg
        Mass moving along each leg's axis.
    """

    def __init__(self, stewart: Stewart, *, mass_kg: float, cog_m, inertia_kg_m2, gravity_m_s2,
                 leg_moving_mass_kg: float = 0.0) -> None:
        self.stewart = stewart
        self.mass_kg = float(mass_kg)
        self.cog_m = np.asarray(cog_m, dtype=float)
        self.inertia = np.asarray(inertia_kg_m2, dtype=float)
        self.gravity = np.asarray(gravity_m_s2, dtype=float)
        self.leg_mass_kg = float(leg_moving_mass_kg)

    @classmethod
    def from_plant(cls, plant: Plant, stewart: Stewart | None = None) -> "PlatformDynamics":
        b = plant.body
        return cls(stewart or Stewart.from_plant(plant), mass_kg=b.mass_kg, cog_m=b.cog_m,
                   inertia_kg_m2=b.inertia, gravity_m_s2=b.gravity_m_s2,
                   leg_moving_mass_kg=b.leg_moving_mass_kg)

    # -- kinematics of a state ---------------------------------------------------------------
    def state(self, q: Array, qd: Array | None = None) -> PlatformState:
        r = rotation(q[3], q[4], q[5])
        e = euler_rate_matrix(q[3], q[4], q[5])
        rho = r @ self.cog_m
        jc = np.hstack([np.eye(3), -skew(rho) @ e])
        omega = e @ qd[3:] if qd is not None else np.zeros(3)
        return PlatformState(r, e, omega, rho, jc, self.stewart.jacobian(np.asarray(q, dtype=float)))

    # -- eq. 14 --------------------------------------------------------------------------------
    def mass_matrix(self, q: Array, s: PlatformState | None = None) -> Array:
        """M(q) (6 x 6, symmetric positive definite) [kg, kg m, kg m^2]."""
        s = s or self.state(q)
        ib = s.rotation @ self.inertia @ s.rotation.T
        m = self.mass_kg * s.jc.T @ s.jc
        m[3:, 3:] += s.euler.T @ ib @ s.euler
        if self.leg_mass_kg:
            m += self.leg_mass_kg * s.jacobian.T @ s.jacobian
        return m

    def leg_acceleration_bias(self, q: Array, qd: Array, s: PlatformState | None = None) -> Array:
        """J'(q, q') q' (6,) [m/s^2]: the leg accelerations at q'' = 0, so l'' = J q'' + J' q'.

        l_i'' = n_i . v_i'' + (|v_i'|^2 - l_i'^2) / l_i with v_i = R a_i + c - b_i."""
        s = s or self.state(q, qd)
        st = self.stewart
        ra = s.rotation @ st.platform                      # 3 x 6
        v = ra + np.asarray(q[:3], dtype=float)[:, None] - st.base
        length = np.linalg.norm(v, axis=0)
        n = v / length
        w = s.omega
        ed = euler_rate_matrix_dot(q[4], q[5], qd[4], qd[5]) @ qd[3:]
        wx = skew(w)                                        # w x (.) as a matrix: np.cross is slow on small arrays
        wra = wx @ ra
        vd = np.asarray(qd[:3], dtype=float)[:, None] + wra
        acc = skew(ed) @ ra + wx @ wra
        ld = np.sum(n * vd, axis=0)
        return np.sum(n * acc, axis=0) + (np.sum(vd * vd, axis=0) - ld * ld) / length

    def bias(self, q: Array, qd: Array, s: PlatformState | None = None) -> Array:
        """C(q, q') q' (6,): centrifugal and Coriolis generalised forces [N, N m]."""
        s = s or self.state(q, qd)
        w, rho = s.omega, s.rho
        ed = euler_rate_matrix_dot(q[4], q[5], qd[4], qd[5]) @ qd[3:]
        ib = s.rotation @ self.inertia @ s.rotation.T
        wx = skew(w)
        lin = self.mass_kg * (skew(ed) @ rho + wx @ (wx @ rho))
        out = s.jc.T @ lin
        out[3:] += s.euler.T @ (ib @ ed + wx @ (ib @ w))
        if self.leg_mass_kg:
            out += self.leg_mass_kg * s.jacobian.T @ self.leg_acceleration_bias(q, qd, s)
        return out

    def gravity_force(self, q: Array, s: PlatformState | None = None) -> Array:
        """G(q) (6,) [N, N m]: the generalised weight, on the left of eq. 14."""
        s = s or self.state(q)
        return -s.jc.T @ (self.mass_kg * self.gravity)

    def accelerations(self, q: Array, qd: Array, leg_forces_n: Array,
                      external: Array | None = None) -> Array:
        """q'' of eq. 14 for leg forces f [N] (and an external generalised force F_e)."""
        s = self.state(q, qd)
        rhs = s.jacobian.T @ leg_forces_n - self.bias(q, qd, s) - self.gravity_force(q, s)
        if external is not None:
            rhs = rhs + external
        return np.linalg.solve(self.mass_matrix(q, s), rhs)

    # -- derived quantities --------------------------------------------------------------------
    def static_leg_forces(self, q: Array, external: Array | None = None) -> Array:
        """Leg forces f = J^-T (G - F_e) [N] that hold the platform at rest at q."""
        s = self.state(q)
        w = self.gravity_force(q, s) - (external if external is not None else 0.0)
        return np.linalg.solve(s.jacobian.T, w)

    def leg_space_mass(self, q: Array) -> Array:
        """M_l = J^-T M J^-1 (6 x 6) [kg]: the mass matrix the legs feel (docs/architecture.md, eq. 14)."""
        s = self.state(q)
        ji = np.linalg.inv(s.jacobian)
        return ji.T @ self.mass_matrix(q, s) @ ji

    def modal_masses(self, q: Array) -> Array:
        """Eigenvalues of M_l, ascending [kg]."""
        ml = self.leg_space_mass(q)
        return np.linalg.eigvalsh(0.5 * (ml + ml.T))

    def energy(self, q: Array, qd: Array) -> tuple[float, float]:
        """Kinetic and gravitational potential energy (T, V) [J]; V = 0 with the centre of
        gravity at the {B} origin."""
        s = self.state(q, qd)
        t = 0.5 * float(qd @ self.mass_matrix(q, s) @ qd)
        v = -self.mass_kg * float(self.gravity @ (np.asarray(q[:3]) + s.rho))
        return t, v
