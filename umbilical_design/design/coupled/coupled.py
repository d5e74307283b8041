"""The coupled linearised loop at a pose: eq. 14's platform on six hydraulic legs, each run by
the three-state law u = k_df (l_ref - l) - k_vf l' - k_af l'' (eq. 36) through its valve.

States (per leg i, linearised about rest at pose q0 held against gravity):
    dq (6), dq' (6), dp_L (6) and, with the valve's dynamics, the spool y (6) and y' (6) [V]:
    M dq''   = J^T (A1 dp_L - B_p J dq') + K_g dq          (eq. 14; K_g: gravity and the
                                                            leg forces turning with the pose)
    dp_L_i'  = (K_i / A1) (k_sh,i y_i - dl_i') - c_i dp_L_i (legs.py: eqs. 19-21, 24)
    y_i''    = w_v^2 (u_i - y_i) - 2 z_v w_v y_i'          (ideal valve: y_i = u_i)
    u_i      = -k_df dl_i - k_vf dl_i' - k_af dl_i'',  dl = J dq, dl'' = J dq''
With M_l = m I and equal legs this is the per-leg model of ``hydraulic.servo`` six times; on the
platform the legs share one body, and the mass each feels is M_l = J^-T M J^-1 (its
eigenvalues are the modal masses).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ...plant.file import Plant
from ...laws.hydraulic.legs import LegModel, LegOperatingPoint
from ...laws.platform.decoupling import LegSpaceDecoupling
from ...laws.platform.rigid_body import PlatformDynamics
from ...laws.platform.stewart import rotation
from ...laws.platform.rigid_body import euler_rate_matrix, skew


def _skews(v: Array) -> Array:
    """[v_i]x for the columns of v (3 x n) -> n x 3 x 3."""
    out = np.zeros((v.shape[1], 3, 3))
    out[:, 0, 1], out[:, 0, 2], out[:, 1, 2] = -v[2], v[1], -v[0]
    out[:, 1, 0], out[:, 2, 0], out[:, 2, 1] = v[2], -v[1], v[0]
    return out


def _rotation(q: Array) -> Array:
    return rotation(q[3], q[4], q[5])

Array = npt.NDArray[np.float64]
GEOMETRIC_STEP = 1e-6   # central-difference step of K_g [m, rad]


def _per_leg(gains) -> tuple[Array, Array, Array]:
    k_df, k_vf, k_af = gains
    return tuple(np.broadcast_to(np.asarray(g, dtype=float), (6,)).copy() for g in (k_df, k_vf, k_af))


def least_damping(poles: npt.NDArray[np.complex128]) -> float:
    """Least damping ratio -Re(p)/|p| (negative when a pole is unstable; 1 for no poles)."""
    mag = np.abs(poles)
    keep = mag > 1e-9
    return float(np.min(-poles.real[keep] / mag[keep])) if np.any(keep) else 1.0


@dataclass(frozen=True)
class CoupledLoop:
    """The linearised coupled loop at one pose and what it shows."""

    pose: Array
    legs: LegOperatingPoint
    mass_matrix: Array              # M(q0), 6 x 6
    jacobian: Array                 # dl/dq at q0
    leg_space_mass: Array           # M_l = J^-T M J^-1 [kg]
    modal_masses_kg: Array          # eigenvalues of M_l, ascending
    a_matrix: Array                 # 18 x 18 (ideal valve) or 30 x 30
    poles: npt.NDArray[np.complex128]
    least_damping: float
    max_real_part_rad_s: float
    platform_frequencies_rad_s: Array   # undamped modes of M on the leg stiffness J^T K J

    @property
    def worst_pole(self) -> complex:
        p = self.poles
        mag = np.maximum(np.abs(p), 1e-300)
        return complex(p[int(np.argmin(-p.real / mag))])


class CoupledModel:
    """The coupled loop of one plant and gain set, at any pose.

    Parameters
    ----------
    plant
        The rig ([body], [stewart], legs, valve).
    gains
        (k_df, k_vf, k_af) [V/m, V/(m/s), V/(m/s^2)]: three floats, or three arrays of six
        (one value per actuator).
    cylinder_model
        'asymmetric' (single-rod stiffness, the default: the rig as built) or 'symmetric' (eq. 26).
    compensated
        Flow compensation h(p_L) fitted (default: ``compensation.enabled``).
    valve_dynamics
        Include the valve's second-order dynamics (default True).
    decoupling
        A :class:`~.decoupling.LegSpaceDecoupling`: the valve commands are then
        u = l'/k_sh + D(q) (v - l'/k_sh) with v the three-state law's (``decoupling`` module);
        None (default): u = v.
    flow_direction
        The legs' flow gain (``legs.LegModel``): None, the symmetric law; 'extend', 'retract',
        'mean': the single-rod leg's (``verify.flow_gain``).
    """

    def __init__(self, plant: Plant, gains, *, cylinder_model: str = "asymmetric",
                 compensated: bool | None = None, valve_dynamics: bool = True,
                 dynamics: PlatformDynamics | None = None, decoupling=None, flow_direction: str | None = None) -> None:
        self.plant = plant
        self.decoupling = decoupling
        self.dyn = dynamics or PlatformDynamics.from_plant(plant)
        self._own_dynamics = dynamics is not None
        self.stewart = self.dyn.stewart
        self.k_df, self.k_vf, self.k_af = _per_leg(gains)
        comp = plant.compensation.enabled if compensated is None else compensated
        self.legs = LegModel(plant, cylinder_model=cylinder_model, compensated=comp, flow_direction=flow_direction)
        self.valve_dynamics = valve_dynamics
        self.w_v = 2.0 * np.pi * plant.valve.natural_frequency_hz
        self.z_v = plant.valve.damping_ratio

    def geometric_stiffness(self, q0: Array, f0: Array) -> Array:
        """K_g = d/dq (J(q)^T f0 - G(q)) at q0 (6 x 6), analytic.

        With p_i = R a_i, n_i the unit leg vectors, P_i = I - n_i n_i^T, a rotation increment
        dtheta = E dphi: dn_i = P_i (dc - [p_i]x E dphi) / l_i, dp_i = -[p_i]x E dphi. J^T f0 =
        [sum f_i n_i; E^T tau], tau = sum f_i p_i x n_i, and G = -[W; E^T (rho x W)], W = m g.
        Checked against central differences in the tests."""
        d, st = self.dyn, self.stewart
        q0 = np.asarray(q0, dtype=float)
        r = _rotation(q0)
        e = euler_rate_matrix(*q0[3:])
        p = r @ st.platform
        v = p + q0[:3, None] - st.base
        ln = np.linalg.norm(v, axis=0)
        n = v / ln
        proj = (np.eye(3)[None] - np.einsum("ai,bi->iab", n, n)) * (f0 / ln)[:, None, None]   # 6 x 3 x 3
        px, nx = _skews(p), _skews(n)
        kg = np.zeros((6, 6))
        kg[:3, :3] = proj.sum(axis=0)
        kg[:3, 3:] = -np.einsum("iab,ibc->ac", proj, px) @ e
        kg[3:, :3] = e.T @ np.einsum("iab,ibc->ac", px, proj)
        inner = np.einsum("i,iab,ibc->ac", f0, nx, px) - np.einsum("iab,ibc,icd->ad", px, proj, px)
        kg[3:, 3:] = e.T @ inner @ e
        tau = np.einsum("i,iab,bi->a", f0, px, n)
        w = d.mass_kg * d.gravity
        rho = r @ d.cog_m
        kg[3:, 3:] += e.T @ skew(w) @ skew(rho) @ e
        tq = tau + skew(rho) @ w
        cp, sp, cy, sy = np.cos(q0[4]), np.sin(q0[4]), np.cos(q0[5]), np.sin(q0[5])
        de_dpitch = np.array([[-cy * sp, 0, 0], [-sy * sp, 0, 0], [-cp, 0, 0]])
        de_dyaw = np.array([[-sy * cp, -cy, 0], [cy * cp, -sy, 0], [0, 0, 0]])
        kg[3:, 4] += de_dpitch.T @ tq
        kg[3:, 5] += de_dyaw.T @ tq
        return kg

    def geometric_stiffness_numeric(self, q0: Array, f0: Array, step: float = GEOMETRIC_STEP) -> Array:
        """K_g by central differences of J(q)^T f0 - G(q) (the cross-check of the analytic one)."""
        d = self.dyn
        kg = np.empty((6, 6))
        for j in range(6):
            dq = np.zeros(6)
            dq[j] = step
            plus = d.stewart.jacobian(q0 + dq).T @ f0 - d.gravity_force(q0 + dq)
            minus = d.stewart.jacobian(q0 - dq).T @ f0 - d.gravity_force(q0 - dq)
            kg[:, j] = (plus - minus) / (2.0 * step)
        return kg

    def operating_point(self, pose: Array) -> tuple[Array, Array, LegOperatingPoint]:
        """(M, J, legs) at rest at ``pose``."""
        q0 = np.asarray(pose, dtype=float)
        s = self.dyn.state(q0)
        m = self.dyn.mass_matrix(q0, s)
        f0 = np.linalg.solve(s.jacobian.T, self.dyn.gravity_force(q0, s))
        st = self.stewart
        legs = self.legs.operating_point(st.inverse(q0), f0, length_min_m=st.length_min_m,
                                         length_max_m=st.length_max_m)
        return m, s.jacobian, legs

    def plant_matrices(self, pose: Array) -> tuple[Array, Array, Array, Array, Array, LegOperatingPoint]:
        """The open loop at ``pose``: (A_p, B_p, U, M, J, legs) with x' = A_p x + B_p u for the six
        valve commands u [V], and U (6 x n) the three-state law u = U x (l'' = J q'' from eq. 14)."""
        return self.pose_matrices(pose)[:6]

    def pose_matrices(self, pose: Array) -> tuple[Array, Array, Array, Array, Array, LegOperatingPoint, Array | None]:
        """:meth:`plant_matrices` and the decoupling matrix D(q) it used (None without decoupling),
        each computed once (the workspace proof reuses D for the sampled loop and the command budget)."""
        q0 = np.asarray(pose, dtype=float)
        return self.closed_with_law(q0, self.open_loop(q0))

    def open_loop(self, q0: Array) -> tuple:
        """What :meth:`pose_matrices` computes at ``q0`` (an array of six) before the three-state
        gains enter: (A_p, B_p, M, J, legs, Q_q, Q_v, Q_p, D) with q'' = Q_q dq + Q_v dq' + Q_p dp_L
        and D(q) (None without decoupling). The same for any gains (:meth:`open_loop_key`)."""
        m, j, legs = self.operating_point(q0)
        a1 = self.legs.a1
        minv = np.linalg.inv(m)
        kg = self.geometric_stiffness(q0, legs.static_force_n)
        b = self.legs.viscous
        # q'' = Qq dq + Qv dq' + Qp dp_L
        qq, qv, qp = minv @ kg, -b * minv @ j.T @ j, a1 * minv @ j.T
        k_leg = legs.stiffness_n_per_m / a1                 # K_i / A1
        n = 30 if self.valve_dynamics else 18
        a = np.zeros((n, n))
        bp = np.zeros((n, 6))
        a[0:6, 6:12] = np.eye(6)
        a[6:12, 0:6], a[6:12, 6:12], a[6:12, 12:18] = qq, qv, qp
        # dp_L' = (K/A1) (k_sh y - J dq') - c dp_L
        a[12:18, 6:12] = -k_leg[:, None] * j
        a[12:18, 12:18] = -np.diag(legs.pressure_decay_per_s)
        gain = np.diag(k_leg * legs.velocity_gain)
        if self.valve_dynamics:
            a[12:18, 18:24] = gain
            a[18:24, 24:30] = np.eye(6)
            w2 = self.w_v**2
            a[24:30, 18:24] = -w2 * np.eye(6)
            a[24:30, 24:30] = -2.0 * self.z_v * self.w_v * np.eye(6)
            bp[24:30] = w2 * np.eye(6)
        else:
            bp[12:18] = gain
        d = None
        if self.decoupling is not None:
            if self.decoupling.plant == self.plant:
                # the law's own plant: reuse this model's M, J (and K_h where the models agree)
                d = self.decoupling.matrix_at(q0, m, j, legs.stiffness_n_per_m
                                              if self.decoupling.cylinder_model == self.legs.cylinder_model else None)
            else:
                # a law built on another (nominal) plant than this model's truth (robustness): D
                # is what the runtime computes from its own plant, not from the truth's M, J, K_h
                d = self.decoupling.matrix(q0)
        return a, bp, m, j, legs, qq, qv, qp, d

    def closed_with_law(self, q0: Array, open_loop: tuple) -> tuple:
        """:meth:`pose_matrices` at ``q0`` from its :meth:`open_loop` (this model's or one with
        the same :meth:`open_loop_key`): the three-state command rows with this model's gains."""
        a, bp, m, j, legs, qq, qv, qp, d = open_loop
        n = a.shape[0]
        # the three-state command u = -Kd J dq - Kv J dq' - Ka J dq''
        ka, kv, kd = self.k_af[:, None], self.k_vf[:, None], self.k_df[:, None]
        law = np.zeros((6, n))
        law[:, 0:6] = -kd * j - ka * (j @ qq)
        law[:, 6:12] = -kv * j - ka * (j @ qv)
        law[:, 12:18] = -ka * (j @ qp)
        if self.decoupling is not None:
            law = self.decouple(q0, law, j, d)
        return a, bp, law, m, j, legs, d

    def open_loop_key(self) -> tuple | None:
        """What :meth:`open_loop` depends on, by value: the plant, the legs' model, the valve's
        dynamics and the decoupling law (its plant, omega_nom, k_sh, cylinder model) -- not the
        gains. None when it cannot be said by value (a model or a law given its own dynamics),
        then nothing is shared."""
        if self._own_dynamics:
            return None
        dec = self.decoupling
        if dec is None:
            dec_key = None
        elif type(dec) is LegSpaceDecoupling and dec.plant is not None and not dec.own_dynamics:
            dec_key = (dec.plant, dec.omega_nom_rad_s, dec.k_sh, dec.cylinder_model)
        else:
            return None
        legs = self.legs
        return (self.plant, legs.cylinder_model, legs.compensated, legs.flow_direction, self.valve_dynamics, dec_key)

    def decouple(self, pose: Array, law: Array, j: Array, d: Array | None = None) -> Array:
        """The valve commands u = l'/k_sh + D (v - l'/k_sh) for the virtual commands v = law x
        (law: 6 x n on the state, l' = J dq' at columns 6:12); ``d``: D(pose) if already known."""
        dec = self.decoupling
        d = dec.matrix(pose) if d is None else d
        out = d @ law
        out[:, 6:12] += (np.eye(6) - d) @ j * dec.inv_k_sh
        return out

    def state_matrix(self, pose: Array) -> tuple[Array, Array, Array, LegOperatingPoint]:
        """(A, M, J, legs) of the continuous closed loop at ``pose``: A = A_p + B_p U."""
        a, bp, law, m, j, legs = self.plant_matrices(pose)
        return a + bp @ law, m, j, legs

    def loop(self, pose: Array, a_poles: npt.NDArray[np.complex128] | None = None) -> CoupledLoop:
        """The loop at ``pose`` with its poles (pass them if already computed in a batch)."""
        a, m, j, legs = self.state_matrix(pose)
        return self._result(pose, a, m, j, legs, np.linalg.eigvals(a) if a_poles is None else a_poles)

    def _result(self, pose, a, m, j, legs, poles) -> CoupledLoop:
        ji = np.linalg.inv(j)
        ml = ji.T @ m @ ji
        ml = 0.5 * (ml + ml.T)
        kq = j.T @ np.diag(legs.stiffness_n_per_m) @ j
        import scipy.linalg as sla

        w2 = sla.eigh(0.5 * (kq + kq.T), m, eigvals_only=True)
        return CoupledLoop(pose=np.asarray(pose, dtype=float), legs=legs, mass_matrix=m, jacobian=j,
                           leg_space_mass=ml, modal_masses_kg=np.linalg.eigvalsh(ml), a_matrix=a,
                           poles=poles, least_damping=least_damping(poles),
                           max_real_part_rad_s=float(np.max(poles.real)),
                           platform_frequencies_rad_s=np.sqrt(np.maximum(w2, 0.0)))


def section_model(plant: Plant, h: Any) -> CoupledModel:
    """The coupled loop a gain file's [hydraulic] section ``h`` runs on ``plant``: single-rod
    legs with the valve's dynamics, decoupled as ``h.decoupling`` says."""
    dec = (LegSpaceDecoupling(plant, omega_nom_rad_s=h.omega_h_rad_s, k_sh=h.k_sh)
           if h.decoupling == "leg-space-mass" else None)
    return CoupledModel(plant, (h.k_df, h.k_vf, h.k_af), cylinder_model="asymmetric", compensated=h.compensated,
                        valve_dynamics=True, decoupling=dec)
