"""The docking device between the platform and the port, as CasADi expressions for the compiled
plant (``sim.world_sx``): the two guide pins in their chamfered holes, the connector's face
against the port's face (the contact law of ``impedance.contact.PinHoleContact``) and, once
latched, the stiff link that holds connector and port together.

Where the contact law is evaluated, per pin i (frames in ``dynamics.docking_params``): its root
on the connector's face (a FACE point: the connector's face meeting the port's face), its tip (a
TIP point: the port's face, the chamfer, the bore) and, while the pin reaches past the chamfer
into the bore, the point of its axis at the bore's mouth (a BORE point: a tilted pin bears on the
mouth's edge there; its push builds up over the tip's first penetration-depth past the mouth, so
no energy appears as it starts). Each point's force F acts on the platform at the pin's material point there
and, opposite, on the port's material point at the same place; with omega = J_w (roll, pitch,
yaw rates) (J_w by algorithmic differentiation) a point's velocity is v_o + omega x r and its
generalised force the transpose, [F, J_w^T (r x F)], so the contact's power is exactly the
spring's rate plus its loss.

The latch (engaged by :class:`~umbilical_design.sim.world.DockingWorld` at full insertion) is a
potential U = (e - e0)^T K (e - e0) / 2 + (th - th0)^T K_r (th - th0) / 2 and a Rayleigh
dissipation (e'^T B e' + th'^T B_r th') / 2, with e = R_O^T (c_face - o) the connector face's
centre in the port's axes, th the roll, pitch, yaw differences (small rotations) and e0, th0 their
values at engagement (engaging never jumps the force); its generalised forces are -dU/dq and
-dD/dq'. The latch's stored energy counts as potential, its loss as the contact's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..laws.platform.rigid_body_sx import angular_velocity_sx, rotation_sx
from ..laws.impedance.contact import BORE, FACE, TIP, PinHoleContact
from ..plant.file import Plant


@dataclass(frozen=True)
class DeviceTerms:
    """The docking device at symbolic state (CasADi SX)."""

    platform_q: Any          # generalised force on the platform (6, eq. 14's F_e)
    port_q: Any              # generalised force on the port (6)
    wrench: Any              # on the connector: force [N] and moment about the face's centre [N m], {B}
    loss_w: Any              # contact damping and friction, latch damping
    stored_j: Any            # contact and latch springs
    pin_depth_m: Any         # the shallower pin's insertion: its tip's depth past the port face
    face_gap_m: Any          # how far the connector's face is from the port's (the farther pin root)
    latch_coords: Any        # (e (3), roll/pitch/yaw difference (3)) now


class DockingDevice:
    """Pins, holes, faces and latch of one plant's ``[docking]`` (see the module notes)."""

    def __init__(self, plant: Plant) -> None:
        d = plant.docking
        self.contact = PinHoleContact.from_docking(d)
        self.face = tuple(d.connector_face_m)
        y1, z1, y2, z2 = d.pin_positions_m
        self.pins = ((0.0, y1, z1), (0.0, y2, z2))
        self.length = d.pin_length_m
        self.chamfer_depth = d.chamfer_depth_m
        self.latch_k = tuple(d.latch_stiffness)
        self.latch_b = tuple(d.latch_damping)
        self.latch_tolerance = d.latch_tolerance_m

    def symbolic(self, q: Any, qd: Any, port: Any, port_rate: Any, r: Any, omega: Any,
                 latch_on: Any, latch_rest: Any) -> DeviceTerms:
        """The device's terms at SX (q, q') of the platform (with its R and omega) and (P, P')
        of the port; ``latch_on`` 1 or 0, ``latch_rest`` (6) the latch's coordinates at engagement."""
        import casadi as ca

        from ..core.casadi_ops import CASADI_OPS as ops

        both = ca.vertcat(q, port)
        both_rate = ca.vertcat(qd, port_rate)
        r_o = rotation_sx(port[3:6])
        o = port[:3]
        w_o = angular_velocity_sx(r_o, port, port_rate)
        jw_p, jw_o = ca.jacobian(omega, qd[3:6]), ca.jacobian(w_o, port_rate[3:6])    # omega = J_w (rates)
        n_o = r_o[:, 0]
        axis = r[:, 0]
        c = q[:3]
        face_c = c + r @ ca.DM(self.face)
        force_sum = ca.SX.zeros(3)
        moment_pl, moment_po, moment = ca.SX.zeros(3), ca.SX.zeros(3), ca.SX.zeros(3)
        loss, stored = 0, 0
        tips, roots = [], []
        for pin in self.pins:
            root = face_c + r @ ca.DM(pin)
            hole = o + r_o @ ca.DM(pin)
            d_root = ca.dot(root - hole, n_o)
            d_tip = ca.dot(root + self.length * axis - hole, n_o)
            roots.append(d_root)
            tips.append(d_tip)
            s_mouth = (self.chamfer_depth - d_root) / ca.dot(axis, n_o)
            bearing = ca.logic_and(d_tip > self.chamfer_depth, ca.logic_and(s_mouth >= 0, s_mouth <= self.length))
            for kind, s_val in ((FACE, 0.0), (TIP, self.length), (BORE, s_mouth)):
                p = root + s_val * axis                                 # the pin's material point there
                rel = qd[:3] + ca.cross(omega, p - c) - port_rate[:3] - ca.cross(w_o, p - o)
                local = r_o.T @ (p - hole)
                v_loc = r_o.T @ rel
                depth, lat_y, lat_z = local[0], local[1], local[2]
                if kind == BORE:                                      # only while the pin reaches past the mouth
                    depth = ca.if_else(bearing, d_tip - self.chamfer_depth, -1.0)
                    lat_y, lat_z = ca.if_else(bearing, lat_y, 0.0), ca.if_else(bearing, lat_z, 0.0)
                fx, fy, fz, _, st, ls = self.contact.point(depth, lat_y, lat_z, v_loc[0], v_loc[1], v_loc[2], kind,
                                                           ops=ops)
                f = r_o @ ca.vertcat(fx, fy, fz)
                force_sum += f
                moment_pl += ca.cross(p - c, f)
                moment_po -= ca.cross(p - o, f)
                moment += ca.cross(p - face_c, f)
                loss += ls
                stored += st
        # generalised forces of point forces: [F, J_w^T (r x F)], the transpose of v = v_o + omega x r
        q_pl = ca.vertcat(force_sum, jw_p.T @ moment_pl)
        q_po = ca.vertcat(-force_sum, jw_o.T @ moment_po)
        e = r_o.T @ (face_c - o)
        coords = ca.vertcat(e, q[3:6] - port[3:6])
        off = coords - latch_rest
        rates = ca.jtimes(coords, both, both_rate)
        k, b = ca.DM(self.latch_k), ca.DM(self.latch_b)
        u_latch = latch_on * 0.5 * ca.dot(off, k * off)
        d_latch = latch_on * 0.5 * ca.dot(rates, b * rates)
        q_latch = -ca.gradient(u_latch, both) - ca.gradient(d_latch, both_rate)
        q_pl += q_latch[:6]
        q_po += q_latch[6:]
        # the latch's wrench on the connector: the force at the face's centre and the moment of
        # its rotational part (generalised roll/pitch/yaw force Q = E^T tau, E = d omega / d rates)
        f_latch = -latch_on * (r_o @ (k[:3] * off[:3] + b[:3] * rates[:3]))
        q_rot = -latch_on * (k[3:] * off[3:] + b[3:] * rates[3:])
        force_sum += f_latch
        moment += ca.solve(jw_p.T, q_rot)
        loss += 2.0 * d_latch
        stored += u_latch
        return DeviceTerms(platform_q=q_pl, port_q=q_po, wrench=ca.vertcat(force_sum, moment), loss_w=loss,
                           stored_j=stored, pin_depth_m=ca.fmin(tips[0], tips[1]),
                           face_gap_m=-ca.fmin(roots[0], roots[1]), latch_coords=coords)

    def can_latch(self, pin_depth_m: float, face_gap_m: float) -> bool:
        """Full insertion: both pins in past the chamfer, the connector's face within the latch's
        tolerance of the port's."""
        return pin_depth_m > self.chamfer_depth and face_gap_m <= self.latch_tolerance

