"""Eq. 14 as CasADi expressions, for a compiled simulation step, by algorithmic differentiation
(exact to rounding) of the body's kinematics -- the same body, legs and conventions as
:class:`~.rigid_body.PlatformDynamics` (Kane's method by hand, numpy), but none of its arithmetic
(no E matrix, no analytic Jacobian), so they check each other:

- :func:`platform_sx` (the plant's): Kane's equations with the partial velocities by AD: with
  v_c = J_c q', omega = J_w q' and l' = J q' (J_c = d(c + R r_c)/dq, J_w = d omega / dq', omega
  the skew part of R' R^T, J = dl/dq of eq. 11's lengths),

      M = m J_c^T J_c + J_w^T I_B J_w + m_leg J^T J
      C q' + G = m J_c^T (J_c' q') + J_w^T (I_B J_w' q' + omega x I_B omega) + m_leg J^T (J' q') - m J_c^T g

  (J' q' by directional derivatives); a few thousand operations;
- :func:`lagrangian_sx`: M and C q' + G from L = T - V, T = m |v_c|^2/2 + omega^T I_B omega/2 +
  m_leg |l'|^2/2, V = -m g . (c + R r_c), by second derivatives (slower; the tests' oracle).

CasADi is imported on first use.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .stewart import _rotation_entries
from .rigid_body import PlatformDynamics


@dataclass(frozen=True)
class SymbolicPlatform:
    """Eq. 14's terms at symbolic (q, q') (CasADi SX)."""

    rotation: Any       # R (3 x 3)
    omega: Any          # angular velocity in {B} (3)
    lengths: Any        # leg lengths l (6)
    jacobian: Any       # dl/dq (6 x 6)
    mass: Any           # M(q) (6 x 6)
    rest: Any           # C(q, q') q' + G(q) (6)
    kinetic: Any        # T
    potential: Any      # V (gravity; 0 with the centre of gravity at the {B} origin)


def rotation_sx(angles: Any) -> Any:
    """R = Rz Ry Rx (3 x 3 SX) of symbolic roll, pitch, yaw (``kinematics.stewart``'s entries)."""
    import casadi as ca

    e = _rotation_entries(angles[0], angles[1], angles[2], cos=ca.cos, sin=ca.sin)
    return ca.vertcat(ca.horzcat(e[0], e[1], e[2]), ca.horzcat(e[3], e[4], e[5]), ca.horzcat(e[6], e[7], e[8]))


def angular_velocity_sx(r: Any, q: Any, qd: Any) -> Any:
    """omega (3) from the skew part of R' R^T, R' by algorithmic differentiation."""
    import casadi as ca

    rdot = ca.reshape(ca.jtimes(ca.vec(r), q, qd), 3, 3)
    w = rdot @ r.T
    return ca.vertcat(w[2, 1], w[0, 2], w[1, 0])


def _kinematics_sx(dyn: PlatformDynamics, q: Any, qd: Any):
    import casadi as ca

    r = rotation_sx(q[3:6])
    omega = angular_velocity_sx(r, q, qd)
    c = q[:3]
    pos = c + r @ ca.DM(dyn.cog_m)
    st = dyn.stewart
    lengths = ca.vertcat(*[ca.norm_2(r @ ca.DM(st.platform[:, i]) + c - ca.DM(st.base[:, i])) for i in range(6)])
    return r, omega, pos, lengths


def platform_sx(dyn: PlatformDynamics, q: Any, qd: Any) -> SymbolicPlatform:
    """Eq. 14's terms for ``dyn``'s body and legs at the SX symbols q, q' (6 each): Kane's
    equations with the partial velocities by algorithmic differentiation (module notes)."""
    import casadi as ca

    r, omega, pos, lengths = _kinematics_sx(dyn, q, qd)
    j_c = ca.jacobian(pos, q)
    j_w = ca.jacobian(omega, qd)
    jac = ca.jacobian(lengths, q)
    ib = r @ ca.DM(dyn.inertia) @ r.T
    v_c, ld = j_c @ qd, jac @ qd
    m, ml = dyn.mass_kg, dyn.leg_mass_kg
    mass = m * (j_c.T @ j_c) + j_w.T @ ib @ j_w + ml * (jac.T @ jac)
    acc_c = ca.jtimes(v_c, q, qd)                      # J_c' q'
    acc_w = ca.jtimes(omega, q, qd)                    # J_w' q' (omega is linear in q')
    acc_l = ca.jtimes(ld, q, qd)
    g = ca.DM(dyn.gravity)
    rest = (m * (j_c.T @ (acc_c - g)) + j_w.T @ (ib @ acc_w + ca.cross(omega, ib @ omega)) + ml * (jac.T @ acc_l))
    t = m * ca.dot(v_c, v_c) / 2 + ca.dot(omega, ib @ omega) / 2 + ml * ca.dot(ld, ld) / 2
    return SymbolicPlatform(rotation=r, omega=omega, lengths=lengths, jacobian=jac, mass=mass, rest=rest,
                            kinetic=t, potential=-m * ca.dot(g, pos))


def lagrangian_sx(dyn: PlatformDynamics, q: Any, qd: Any) -> SymbolicPlatform:
    """Eq. 14's terms from the Lagrangian by second derivatives (module notes)."""
    import casadi as ca

    r, omega, pos, lengths = _kinematics_sx(dyn, q, qd)
    vel = ca.jtimes(pos, q, qd)
    ib = r @ ca.DM(dyn.inertia) @ r.T
    jac = ca.jacobian(lengths, q)
    ld = jac @ qd
    t = dyn.mass_kg * ca.dot(vel, vel) / 2 + ca.dot(omega, ib @ omega) / 2 + dyn.leg_mass_kg * ca.dot(ld, ld) / 2
    v = -dyn.mass_kg * ca.dot(ca.DM(dyn.gravity), pos)
    dt_dqd = ca.gradient(t, qd)
    mass = ca.jacobian(dt_dqd, qd)
    # d/dt dT/dq' - dT/dq + dV/dq at q'' = 0
    rest = ca.jacobian(dt_dqd, q) @ qd - ca.gradient(t, q) + ca.gradient(v, q)
    return SymbolicPlatform(rotation=r, omega=omega, lengths=lengths, jacobian=jac, mass=mass, rest=rest,
                            kinetic=t, potential=v)
