"""Contact-force models of the environment (paper eq. 55 and the corrected eq. 48): one module,
one function per model, written over an ``ops`` back-end so the design simulation compiles the
same law with CasADi: the spring and the spring-damper of a port that the connector pushes
(eq. 55), and the guide pin in its chamfered hole (:class:`PinHoleContact`, numpy arrays of
contact points; its normal force is the spring-damper law).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ...core.ops import FLOAT_OPS

__all__ = ["spring_damper_force", "PinHoleContact", "PinContactResult", "FACE", "TIP", "BORE"]


def spring_damper_force(penetration_m, velocity_m_s, k_e, b_e=0.0, ops=FLOAT_OPS):
    """f = max(k_e p + b_e p', 0) while p > 0, else 0 [N] (eq. 55 with damping; a contact only
    pushes).

    Parameters
    ----------
    penetration_m
        p = x - x_e [m]: how far the connector is past the port's surface.
    velocity_m_s
        p' [m/s].
    k_e
        Environment stiffness [N/m].
    b_e
        Environment damping [N s/m] (0: a pure spring).
    ops
        Arithmetic back-end (``_ops.FLOAT_OPS`` or ``sim.casadi_ops.CASADI_OPS``).

    Returns
    -------
    float
        The contact force [N] (>= 0).

    Examples
    --------
    >>> spring_damper_force(0.002, 0.0, 1.0e4)
    20.0
    >>> spring_damper_force(-0.001, 0.5, 1.0e4, 100.0)
    0.0
    """
    return ops.if_else(penetration_m > 0.0, ops.fmax(k_e * penetration_m + b_e * velocity_m_s, 0.0), 0.0)


FACE, TIP, BORE = 0, 1, 2
"""Kinds of contact point of :meth:`PinHoleContact.point`: a point of the connector's face
(meets the port's face only), a pin's tip (the port's face, the chamfer or the bore), a point of
the pin's side at the bore's mouth (the bore's wall; its ``depth`` is how far the tip is past the
mouth, a plane like the face's, so the edge's push builds up over the first penetration-depth of
travel past the mouth -- a rounded nose -- instead of appearing at full strength)."""


@dataclass(frozen=True)
class PinContactResult:
    """The contact at n points, in the port's frame {O} (x along the hole into the port)."""

    force_n: Any          # n x 3: the force on the pin (or connector) at each point [N]
    penetration_m: Any    # n: how far each point is into the port's material (<= 0: free)
    stored_j: float       # sum k delta^2 / 2 over the points in contact
    loss_w: float         # power the contacts dissipate (damping and friction), >= 0


@dataclass(frozen=True, kw_only=True)
class PinHoleContact:
    """A guide pin against its chamfered hole and the port's face: a penetration-based normal
    force with damping (:func:`spring_damper_force`: it never pulls), regularised Coulomb
    friction and the clearance between pin and bore.

    Geometry in the hole's frame (depth d along its axis from the port face, radial offset
    rho of the pin's axis): the port's material near a hole is the intersection of three half
    planes in (d, r), with r = rho + r_pin the pin's rim on the side of the offset,

        face     d > 0
        chamfer  d sin(a) + (r - R_mouth) cos(a) > 0      R_mouth = r_bore + chamfer width
        bore     r > r_bore                               r_bore = r_pin + clearance

    so a point's penetration is the least of the three (when all are positive) and its normal
    that plane's: on the chamfer (angle a to the axis) the normal is -(sin a, cos a), which
    turns a lateral offset into a centring lateral force cot(a) times the axial one.

    Energy: the springs store k delta^2 / 2; the rest of the power the points take from the
    relative motion, F_n delta' - k delta delta' (>= 0, also while the normal force is clipped
    at zero) plus mu F_n |v_t|^2 / sqrt(|v_t|^2 + v_s^2), is dissipated.

    Examples
    --------
    A pin tip 5 mm into a 30 deg chamfer, 6 mm off the axis towards +y: the force pushes it
    back out (-x) and towards the axis (-y), the lateral part cot(30 deg) = 1.73 times the axial:

    >>> import numpy as np
    >>> c = PinHoleContact(pin_radius_m=0.01, bore_radius_m=0.0105, chamfer_width_m=0.008,
    ...                    chamfer_angle_rad=np.radians(30), stiffness_n_per_m=1e6,
    ...                    damping_n_s_per_m=0.0, friction_coefficient=0.0, slip_velocity_m_s=1e-3)
    >>> r = c.evaluate(np.array([0.005]), np.array([[0.006, 0.0]]), np.zeros((1, 3)), np.array([TIP]))
    >>> fx, fy, fz = r.force_n[0]
    >>> bool(fx < 0 and fy < 0), round(float(fy / fx), 3)
    (True, 1.732)
    """

    pin_radius_m: float
    bore_radius_m: float
    chamfer_width_m: float
    chamfer_angle_rad: float
    stiffness_n_per_m: float
    damping_n_s_per_m: float
    friction_coefficient: float
    slip_velocity_m_s: float

    @classmethod
    def from_docking(cls, docking: Any) -> "PinHoleContact":
        """From a plant's ``[docking]`` section."""
        return cls(pin_radius_m=docking.pin_radius_m, bore_radius_m=docking.bore_radius_m,
                   chamfer_width_m=docking.chamfer_width_m, chamfer_angle_rad=math.radians(docking.chamfer_angle_deg),
                   stiffness_n_per_m=docking.contact_stiffness_n_per_m,
                   damping_n_s_per_m=docking.contact_damping_n_s_per_m,
                   friction_coefficient=docking.friction_coefficient, slip_velocity_m_s=docking.slip_velocity_m_s)

    def point(self, depth, lat_y, lat_z, v_x, v_y, v_z, kind: int, ops=FLOAT_OPS):
        """The contact at one point (any back-end: floats, or CasADi with ``sim.casadi_ops``).

        Parameters
        ----------
        depth, lat_y, lat_z
            The point's depth past the port's face (BORE: the tip's depth past the mouth) and its
            offset from the hole's axis, in {O} [m].
        v_x, v_y, v_z
            Its velocity relative to the port's material there, in {O} [m/s].
        kind
            :data:`FACE`, :data:`TIP` or :data:`BORE`.
        ops
            Arithmetic back-end.

        Returns
        -------
        tuple
            (f_x, f_y, f_z: the force on the pin [N]; the penetration [m] (<= 0: free); the
            springs' store [J]; the dissipated power [W]).
        """
        rho = ops.sqrt(lat_y * lat_y + lat_z * lat_z + 1e-18)      # 1 nm floor: the axis has no direction
        e_y, e_z = lat_y / rho, lat_z / rho
        r = rho + self.pin_radius_m
        sa, ca = math.sin(self.chamfer_angle_rad), math.cos(self.chamfer_angle_rad)
        planes = []                                                 # (penetration, gradient along x, along r)
        planes.append((depth, 1.0, 0.0))
        if kind == TIP:
            planes.append((depth * sa + (r - self.bore_radius_m - self.chamfer_width_m) * ca, sa, ca))
        if kind != FACE:
            planes.append((r - self.bore_radius_m, 0.0, 1.0))
        delta, g_x, g_r = planes[0]
        for d2, gx2, gr2 in planes[1:]:
            take = d2 < delta
            delta, g_x, g_r = ops.if_else(take, d2, delta), ops.if_else(take, gx2, g_x), ops.if_else(take, gr2, g_r)
        n_x, n_y, n_z = -g_x, -g_r * e_y, -g_r * e_z                # pushes the pin out of the material
        rate = -(n_x * v_x + n_y * v_y + n_z * v_z)                  # delta'
        k, b = self.stiffness_n_per_m, self.damping_n_s_per_m
        pen = ops.fmax(delta, 0.0)
        f_n = spring_damper_force(delta, rate, k, b, ops=ops)
        v_n = n_x * v_x + n_y * v_y + n_z * v_z
        t_x, t_y, t_z = v_x - v_n * n_x, v_y - v_n * n_y, v_z - v_n * n_z
        speed2 = t_x * t_x + t_y * t_y + t_z * t_z
        scale = self.friction_coefficient * f_n / ops.sqrt(speed2 + self.slip_velocity_m_s ** 2)
        loss = f_n * rate - k * pen * rate + scale * speed2
        return (f_n * n_x - scale * t_x, f_n * n_y - scale * t_y, f_n * n_z - scale * t_z,
                delta, 0.5 * k * pen * pen, loss)

    def evaluate(self, depth_m, lateral_m, velocity_m_s, kind) -> PinContactResult:
        """:meth:`point` at n points (numpy arrays).

        Parameters
        ----------
        depth_m
            n: each point's depth past the port's face along the hole's axis [m].
        lateral_m
            n x 2: each point's offset from its hole's axis (y, z of {O}) [m].
        velocity_m_s
            n x 3: each point's velocity relative to the port's material there, in {O} [m/s].
        kind
            n: :data:`FACE`, :data:`TIP` or :data:`BORE` per point.

        Returns
        -------
        PinContactResult
        """
        import numpy as np

        rows = [self.point(float(d), float(la[0]), float(la[1]), float(v[0]), float(v[1]), float(v[2]), int(kd))
                for d, la, v, kd in zip(np.asarray(depth_m, dtype=float), np.asarray(lateral_m, dtype=float),
                                        np.asarray(velocity_m_s, dtype=float), np.asarray(kind))]
        a = np.array(rows, dtype=float).reshape(-1, 6)
        return PinContactResult(force_n=a[:, :3], penetration_m=a[:, 3], stored_j=float(a[:, 4].sum()),
                                loss_w=float(a[:, 5].sum()))
