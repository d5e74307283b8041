"""Contact-force models of the environment (paper eq. 55 and DESIGN.md's eq. 48): one module,
one function per model, written over an ``ops`` back-end so the design simulation compiles the
same law with CasADi: the spring and the spring-damper of a port that the connector pushes
(eq. 55), and the guide pin in its chamfered hole (:class:`PinHoleContact`, numpy arrays of
contact points; its normal force is the spring-damper law).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .._ops import FLOAT_OPS, NUMPY_OPS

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
"""Kinds of contact point of :meth:`PinHoleContact.evaluate`: a point of the connector's face
(meets the port's face only), a pin's tip (the port's face, the chamfer or the bore), a point of
the pin's side at the bore's mouth (the bore only)."""


@dataclass(frozen=True)
class PinContactResult:
    """The contact at n points, in the port's frame {O} (x along the hole into the port)."""

    force_n: Any          # n x 3: the force on the pin (or connector) at each point [N]
    penetration_m: Any    # n: how far each point is into the port's material (<= 0: free)
    normal: Any           # n x 3: the unit normal pushing the pin out of the material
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
        import math

        return cls(pin_radius_m=docking.pin_radius_m, bore_radius_m=docking.bore_radius_m,
                   chamfer_width_m=docking.chamfer_width_m, chamfer_angle_rad=math.radians(docking.chamfer_angle_deg),
                   stiffness_n_per_m=docking.contact_stiffness_n_per_m,
                   damping_n_s_per_m=docking.contact_damping_n_s_per_m,
                   friction_coefficient=docking.friction_coefficient, slip_velocity_m_s=docking.slip_velocity_m_s)

    def evaluate(self, depth_m, lateral_m, velocity_m_s, kind) -> PinContactResult:
        """The contact at n points of the pin's axis (or of the connector's face).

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

        d = np.asarray(depth_m, dtype=float)
        lat = np.asarray(lateral_m, dtype=float)
        vel = np.asarray(velocity_m_s, dtype=float)
        kind = np.asarray(kind)
        rho = np.hypot(lat[:, 0], lat[:, 1])
        safe = np.where(rho > 1e-12, rho, 1.0)
        e_y = np.where(rho > 1e-12, lat[:, 0] / safe, 1.0)
        e_z = np.where(rho > 1e-12, lat[:, 1] / safe, 0.0)
        r = rho + self.pin_radius_m
        sa, ca = np.sin(self.chamfer_angle_rad), np.cos(self.chamfer_angle_rad)
        mouth = self.bore_radius_m + self.chamfer_width_m
        big = np.inf
        planes = np.stack([np.where(kind == BORE, big, d),
                           np.where(kind == TIP, d * sa + (r - mouth) * ca, big),
                           np.where(kind == FACE, big, r - self.bore_radius_m)], axis=1)
        active = np.argmin(planes, axis=1)
        delta = planes[np.arange(len(d)), active]
        grad_x = np.select([active == 0, active == 1], [1.0, sa], 0.0)
        grad_r = np.select([active == 0, active == 1], [0.0, ca], 1.0)
        normal = -np.stack([grad_x, grad_r * e_y, grad_r * e_z], axis=1)
        touching = delta > 0.0
        rate = -np.sum(normal * vel, axis=1)                       # delta'
        k, b = self.stiffness_n_per_m, self.damping_n_s_per_m
        f_n = np.where(touching, spring_damper_force(np.where(touching, delta, 0.0), rate, k, b, ops=NUMPY_OPS), 0.0)
        v_t = vel - np.sum(vel * normal, axis=1)[:, None] * normal
        speed2 = np.sum(v_t * v_t, axis=1)
        scale = self.friction_coefficient * f_n / np.sqrt(speed2 + self.slip_velocity_m_s ** 2)
        force = f_n[:, None] * normal - scale[:, None] * v_t
        pen = np.where(touching, delta, 0.0)
        loss = float(np.sum(f_n * rate - k * pen * rate + scale * speed2))
        return PinContactResult(force_n=force, penetration_m=np.where(np.isfinite(delta), delta, -big),
                                normal=normal, stored_j=float(0.5 * k * np.sum(pen * pen)), loss_w=loss)
