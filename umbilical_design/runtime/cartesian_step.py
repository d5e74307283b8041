"""The numeric part of the Cartesian impedance's force sample (``runtime.cartesian``), written
once over ``ops`` (``core.ops``): the runtime steps it on floats, the generated C core
(``app.export.c_core``) evaluates it on CasADi scalars.

- :func:`drive_force`: a sample over the contact-force limit is no drive (the last one within
  it is held);
- :func:`dock_set_point`: ``DOCK``'s x set point: the search on the face not yet met, the
  estimator's origin moved at the port's speed, eq. 80 from the estimator, rate-limited;
- :func:`other_set_points`, :func:`in_chamfers`: y, z and the rotations' set points; the pins
  short of their bores;
- :func:`impedance_axes`: the six axes: y, z the engaged admittance (on the tracked port in the
  chamfers, the admittance alone in the bores) or the target impedance, the others eq. 45's.

``c`` holds the coefficients (the :class:`~.cartesian.CartesianImpedance`'s attributes, or their
symbols), ``s`` the working state (an :class:`~.state_parts.ImpedanceState`, or lists of
symbols). On floats (``FLOAT_OPS``) a condition picks a branch and the other is not evaluated,
as the runtime always stepped; on symbols both are, and the condition selects.
"""

from __future__ import annotations

from ..core.ops import FLOAT_OPS
from ..laws.impedance.target import impedance_drive, impedance_step

__all__ = ["admittance", "dock_set_point", "drive_force", "impedance_axes", "in_chamfers", "other_set_points",
           "select"]


def select(cond, when_true, when_false, ops=FLOAT_OPS) -> tuple:
    """``when_true()`` or ``when_false()`` (each a tuple): by a bool, only the one chosen; by an
    expression, both, entry by entry ``ops.if_else``."""
    if ops is FLOAT_OPS:
        return when_true() if cond else when_false()
    return tuple(ops.if_else(cond, a, b) for a, b in zip(when_true(), when_false()))


def drive_force(c, s, force, ops=FLOAT_OPS):
    """The force sample the filters are driven by: ``force`` with its translation part at most
    ``c.force_limit`` [N] (and then kept in ``s.f_used``), else the last such sample."""
    over = force[0] * force[0] + force[1] * force[1] + force[2] * force[2] > c.force_limit * c.force_limit
    if ops is FLOAT_OPS:
        if over:
            return s.f_used             # over the limit: no drive (the stop's spike), the last one held
        s.f_used[:] = force
        return force
    s.f_used[:] = [ops.if_else(over, s.f_used[i], force[i]) for i in range(6)]
    return s.f_used


def dock_set_point(c, s, force, pose_x_m, port_x_m, port_speed_x, estimate, ops=FLOAT_OPS) -> None:
    """``DOCK``'s x set point and its rate into ``s.x_d[0]``, ``s.v_d[0]``; the origin moved.

    ``estimate(x, f)``: the adaptive estimator's step (x [m] from the origin, f [N]), returning
    eq. 80's set point [m from the origin]."""
    # the estimator's origin moves with the port's tracked x speed: the estimate follows a
    # moving port, and its x stays near the port (eq. 78's discrete step needs
    # dt <= 2 / (gamma1 x^2 + gamma2), which a fixed origin would break as the port recedes);
    # the insertion: on at the search speed while the faces have not met and the push stays
    # below the insertion force (the bores' friction is no face)
    f0 = force[0]
    searching = ops.either(f0 <= c.gate, ops.both(f0 <= c.insert_force, ops.negate(port_x_m - pose_x_m <= 0.0)))
    search = ops.if_else(searching, c.search_speed, 0.0)
    s.origin = o = s.origin + (port_speed_x + search) * c.dt
    xd = o + estimate(pose_x_m - o, f0)
    # eq. 80's set point moves forward at most at the port's speed plus the approach's (engaged
    # at the pins' reach it would step the 48 mm of x_e_initial at once: a 20 m/s^2 kick the
    # force plate reads as a contact force over the limit)
    lim = s.x_d[0] + (port_speed_x + c.set_point_speed) * c.dt
    s.x_d[0] = ops.if_else(ops.both(c.search_speed > 0.0, xd > lim), lim, xd)
    s.v_d[0] = port_speed_x + search


def other_set_points(s, port_y_m, port_z_m, orientation, port_speed_y, port_speed_z) -> None:
    """y, z on the tracked port and its speed, the rotations on ``orientation`` [rad]."""
    s.x_d[1], s.x_d[2] = port_y_m, port_z_m
    s.v_d[1], s.v_d[2] = port_speed_y, port_speed_z
    s.x_d[3], s.x_d[4], s.x_d[5] = orientation


def in_chamfers(c, port_x_m, pose_x_m, ops=FLOAT_OPS):
    """The pins short of their bores: the port's x less the connector's above ``c.bore_gap``
    [m] (unknown, NaN: not in the bores)."""
    return ops.negate(port_x_m - pose_x_m <= c.bore_gap)


def admittance(c, s, i: int, f, v_ff, flt, k, x_set) -> tuple:
    """One force period of the engaged admittance on translation axis ``i``: the filter ``flt``
    driven by k x_set + b_f v_ff + b_h u - f, then the washout u and RELAX's low pass u_r.
    Returns (x_d, v_d, x_c, x_c', u, u_r) of the axis after it."""
    u, u_r = s.u[i], s.u_r[i]
    x, v = impedance_step(flt, s.xc[i], s.vc[i], k * x_set + c.b_f[i] * v_ff + c.b_h[i] * u - f)
    return x_set, v_ff, x, v, u + c.u_gain * (v - u), u_r + c.u_r_gain * (v - u_r)


def impedance_axes(c, s, force, lateral, chamfer, fade, dock, ops=FLOAT_OPS) -> None:
    """The six filters' step on the set points ``s.x_d``, ``s.v_d`` (x_d[1], x_d[2]: the tracked
    port's y, z): with ``lateral`` y, z the engaged admittance -- ``chamfer``: on the set point,
    its speed fed forward, k_d's spring (:func:`admittance` with ``c.chamfer_filters``); else
    the admittance alone with ``fade`` times u_r fed forward --, the other axes eq. 45's target
    impedance at f_r (``dock``) or zero force, the set point taken at the middle of the force
    period it is held over (x_d + x_d' dt/2: a port at constant speed costs the hold no lag)."""
    xc, vc, x_d, v_d, k_d, b_d, f_r, filters = s.xc, s.vc, s.x_d, s.v_d, c.k_d, c.b_d, c.f_r, c.filters
    half = 0.5 * c.dt

    def target(i):
        w = impedance_drive(k_d[i], x_d[i] + v_d[i] * half, ops.if_else(dock, f_r[i], 0.0), force[i], b_d[i],
                            v_d[i])
        return impedance_step(filters[i], xc[i], vc[i], w)

    for i in range(6):
        if i == 1 or i == 2:
            p, v = x_d[i], v_d[i]
            lat = select(lateral, lambda: select(
                chamfer, lambda: admittance(c, s, i, force[i], v, c.chamfer_filters[i], k_d[i], p),
                lambda: admittance(c, s, i, force[i], fade * s.u_r[i], c.latched_filters[i], 0.0, xc[i]), ops),
                lambda: (p, v, *target(i), s.u[i], s.u_r[i]), ops)
            x_d[i], v_d[i], xc[i], vc[i], s.u[i], s.u_r[i] = lat
        else:
            xc[i], vc[i] = target(i)
