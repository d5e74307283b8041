"""The docking device between the platform and the port: the two guide pins in their chamfered
holes, the connector's face against the port's face (``impedance.contact.PinHoleContact``) and,
once latched, the stiff link that holds connector and port together.

Where the contact law is evaluated, per pin i (frames in ``dynamics.docking_params``): its
root on the connector's face (a FACE point: the connector's face meeting the port's face), its
tip (a TIP point: the port's face, the chamfer, the bore) and, while the pin reaches past the
chamfer into the bore, the point of its axis at the bore's mouth (a BORE point: a tilted pin
bears on the mouth's edge there). Each point's force acts on the platform at that point and,
opposite, on the port's material at the same place, so the contact's power is exactly the
spring's rate plus its loss (``PinHoleContact``).

The latch (engaged by :class:`~umbilical_design.sim.world.DockingWorld` at full insertion)
is a spring-damper per axis between the connector's face frame and the port frame: along the
port's axes for the translation (e = R_O^T (c_face - o) against its value at engagement, so
engaging never jumps the force) and on the roll, pitch, yaw differences for the rotation (small
rotations). Generalised forces: Q = [F, E^T (r x F)] for a force F at r from the body's origin,
E the roll-pitch-yaw rate matrix of ``dynamics.rigid_body``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..dynamics.rigid_body import PlatformState, euler_rate_matrix
from ..impedance.contact import BORE, FACE, TIP, PinHoleContact
from ..kinematics.stewart import rotation
from ..plant import Plant

Array = npt.NDArray[np.float64]
_KINDS = np.array([FACE, FACE, TIP, TIP, BORE, BORE])


@dataclass(frozen=True)
class DeviceForces:
    """The docking device at one state."""

    platform_q: Array        # generalised force on the platform (6, eq. 14's F_e)
    port_q: Array            # generalised force on the port (6)
    wrench: Array            # on the connector: force [N] and moment about the face's centre [N m], {B}
    loss_w: float            # contact damping and friction, latch damping
    stored_j: float          # contact and latch springs
    pin_depth_m: float       # the shallower pin's insertion: its tip's depth past the port face
    face_gap_m: float        # how far the connector's face is from the port's (>= 0 before full insertion)
    latch_offset: Array      # the latch's coordinates now (e (3), roll/pitch/yaw difference (3))


def _cross_rows(a: Array, b: Array) -> Array:
    return np.cross(a, b)


class DockingDevice:
    """Pins, holes, faces and latch of one plant's ``[docking]`` (see the module notes)."""

    def __init__(self, plant: Plant) -> None:
        d = plant.docking
        self.contact = PinHoleContact.from_docking(d)
        self.face = np.asarray(d.connector_face_m, dtype=float)
        y1, z1, y2, z2 = d.pin_positions_m
        self.pins_f = np.array([[0.0, y1, z1], [0.0, y2, z2]])              # on the face, face axes
        self.length = d.pin_length_m
        self.chamfer_depth = d.chamfer_depth_m
        self.latch_k = np.asarray(d.latch_stiffness, dtype=float)
        self.latch_b = np.asarray(d.latch_damping, dtype=float)
        self.latch_tolerance = d.latch_tolerance_m

    def evaluate(self, q: Array, qd: Array, s: PlatformState, port: Array, port_rate: Array, *,
                 latch_rest: Array | None) -> DeviceForces:
        """Forces at the platform state (q, q', with its ``PlatformState``) and the port's
        (P, P'); ``latch_rest`` the latch's coordinates at engagement, or None when unlatched."""
        r, e_p, w_p = s.rotation, s.euler, s.omega
        c = q[:3]
        o = port[:3]
        r_o = rotation(port[3], port[4], port[5])
        e_o = euler_rate_matrix(port[3], port[4], port[5])
        w_o = e_o @ port_rate[3:]
        axis = r[:, 0]
        face_c = c + r @ self.face
        roots = face_c + self.pins_f @ r.T                                  # 2 x 3, {B}
        tips = roots + self.length * axis
        holes = o + self.pins_f @ r_o.T
        d_root = (roots - holes) @ r_o[:, 0]
        d_tip = (tips - holes) @ r_o[:, 0]
        along = float(axis @ r_o[:, 0])
        s_mouth = (self.chamfer_depth - d_root) / along if abs(along) > 1e-9 else np.full(2, -1.0)
        bearing = (d_tip > self.chamfer_depth) & (s_mouth >= 0.0) & (s_mouth <= self.length)
        mouths = roots + np.where(bearing, s_mouth, 0.0)[:, None] * axis
        points = np.vstack([roots, tips, mouths])                           # 6 x 3
        anchors = np.vstack([holes, holes, holes])
        local = (points - anchors) @ r_o                                    # {O} axes
        depth = local[:, 0].copy()
        lateral = local[:, 1:].copy()
        depth[4:] = np.where(bearing, depth[4:], -1.0)
        lateral[4:] = np.where(bearing[:, None], lateral[4:], 0.0)
        v_pl = qd[:3] + _cross_rows(w_p, points - c)
        v_po = port_rate[:3] + _cross_rows(w_o, points - o)
        res = self.contact.evaluate(depth, lateral, (v_pl - v_po) @ r_o, _KINDS)
        forces = res.force_n @ r_o.T                                        # 6 x 3, {B}
        f_total = forces.sum(axis=0)
        m_pl = _cross_rows(points - c, forces).sum(axis=0)
        m_po = _cross_rows(points - o, -forces).sum(axis=0)
        m_face = _cross_rows(points - face_c, forces).sum(axis=0)
        q_pl = np.concatenate([f_total, e_p.T @ m_pl])
        q_po = np.concatenate([-f_total, e_o.T @ m_po])
        loss, stored = res.loss_w, res.stored_j
        rel = face_c - o
        coords = np.concatenate([r_o.T @ rel, q[3:] - port[3:]])
        if latch_rest is not None:
            v_face = qd[:3] + np.cross(w_p, face_c - c)
            v_port_there = port_rate[:3] + np.cross(w_o, rel)
            e_rate = r_o.T @ (v_face - v_port_there)
            off = coords - latch_rest
            rates = np.concatenate([e_rate, qd[3:] - port_rate[3:]])
            gen = -(self.latch_k * off + self.latch_b * rates)
            f_l = r_o @ gen[:3]
            q_pl[:3] += f_l
            q_pl[3:] += e_p.T @ np.cross(face_c - c, f_l) + gen[3:]
            q_po[:3] -= f_l
            q_po[3:] += e_o.T @ np.cross(rel, -f_l) - gen[3:]
            f_total = f_total + f_l
            m_face = m_face + np.linalg.solve(e_p.T, gen[3:])
            loss += float(rates @ (self.latch_b * rates))
            stored += 0.5 * float(off @ (self.latch_k * off))
        gap = float(-np.min(d_root))
        return DeviceForces(platform_q=q_pl, port_q=q_po, wrench=np.concatenate([f_total, m_face]), loss_w=loss,
                            stored_j=stored, pin_depth_m=float(np.min(d_tip)), face_gap_m=gap, latch_offset=coords)

    def can_latch(self, forces: DeviceForces) -> bool:
        """Full insertion: both pins in, the connector's face within the latch's tolerance of the port's."""
        return forces.pin_depth_m > self.chamfer_depth and forces.face_gap_m <= self.latch_tolerance
