"""Decoupling the six legs through the leg-space mass M_l(q): the law the runtime's leg servos
and the coupled models (``coupled``, ``sampled``) share.

Why. The per-leg design (eqs. 29-32, placed by eq. 43) assumes each leg pushes the design
mass m_nom alone:  l''' = w^2 (k_sh u - l') - 2 zeta w l''  with w^2 = k_nom / m_nom. On the
platform (eq. 14, linearised about rest, geometric stiffness and the valve left out) the legs
share one body, l'' = M_l^-1 f with M_l = J^-T M J^-1, and each leg's pressure obeys
p_L' = (K_i / A1)(k_sh u - l') - c_i p_L (``legs``), so

    l''' = M_l(q)^-1 K_h(q) (k_sh u - l') - M_l^-1 C M_l l''      K_h = diag(K_i), C = diag(c_i)

whose modes see the modal masses (about 90-1 900 kg on the shipped rig), not m_nom.

The law. With v the command of the unchanged three-state law (eq. 36) and

    u = l'/k_sh + D(q) (v - l'/k_sh),     D(q) = w_nom^2 K_h(q)^-1 M_l(q)     (w_nom^2 = k_nom/m_nom)

k_sh u - l' = D (k_sh v - l'), so every leg sees the nominal plant from v:

    l''' = w_nom^2 (k_sh v - l') - M_l^-1 C M_l l''

-- exactly the per-leg design where the legs' c_i are equal (the damping term is then c l'',
and c = 2 zeta_h w_h of the design model without viscous friction). What the linearisation
drops -- the geometric stiffness and gravity's operating point (its k_sh per leg), the valve's
dynamics, sampling, unequal c_i -- the coupled models keep (they apply this law to the
coupled plant, they do not assume its result).

The leg-state observer (``hydraulic.observer``) is built on the nominal per-leg model, so it is
driven by v, not u. When u saturates, the v it corresponds to is v = l'/k_sh + D^-1 (u_sat -
l'/k_sh) (what the legs actually got, seen through the nominal model).

D changes slowly with the pose (J, M and the chamber volumes): the runtime computes it at
activation and refreshes it every ``REFRESH_TICKS`` servo ticks when the pose has moved more
than ``REFRESH_MOVE`` (:class:`LegSpaceDecoupling` holds it as plain lists for the hot path).

The stiffness model of K_h(q) is the single-rod cylinder (A1^2/V1 + A2^2/V2 at each leg's
extension: the rig as built) by default, whatever omega_h model the design used -- so D also
corrects eq. 26's symmetric omega_h at mid-stroke to each leg's real stiffness.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ...core.ops import FLOAT_OPS
from ...plant.file import Plant
from ..hydraulic.legs import leg_stiffness_n_per_m
from .rigid_body import PlatformDynamics

Array = npt.NDArray[np.float64]
MODES = ("none", "leg-space-mass")
REFRESH_TICKS = 10            # servo ticks between checks of the pose for a refresh of D (50 Hz at 500 Hz)
REFRESH_MOVE = (1e-3, 2e-3)   # a refresh when the pose moved more than 1 mm or 2 mrad since D was computed

__all__ = ["LegSpaceDecoupling", "MODES", "decoupled_commands", "decoupling_matrix", "observer_inputs", "peak_entry"]


def peak_entry(dec: "LegSpaceDecoupling", poses) -> float:
    """max |D_ij| over ``poses``: a step of v on one leg reaches every valve scaled by at most this
    (the command budget of a one-leg reference step; at the step the legs are at rest, u = D v)."""
    return float(max(np.max(np.abs(dec.matrix(q))) for q in poses))


def decoupling_matrix(leg_space_mass_kg: Array, stiffness_n_per_m: Array, omega_nom_rad_s: float) -> Array:
    """D = w_nom^2 K_h^-1 M_l (6 x 6, dimensionless).

    Parameters
    ----------
    leg_space_mass_kg
        M_l = J^-T M J^-1 (6 x 6) [kg].
    stiffness_n_per_m
        The legs' hydraulic stiffness K_i (6) [N/m].
    omega_nom_rad_s
        The per-leg design's omega_h = sqrt(k_nom / m_nom) [rad/s].

    Examples
    --------
    >>> import numpy as np
    >>> decoupling_matrix(100.0 * np.eye(2), np.array([1e6, 2e6]), 100.0).diagonal().tolist()
    [1.0, 0.5]
    """
    k = np.asarray(stiffness_n_per_m, dtype=float)
    return (omega_nom_rad_s**2) * np.asarray(leg_space_mass_kg, dtype=float) / k[:, None]


def decoupled_commands(d_rows, v_v, velocity_m_s, inv_k_sh: float, u_max_v: float, out_v, ops=FLOAT_OPS):
    """u = sat(l'/k_sh + D (v - l'/k_sh)) per leg into ``out_v``; True if any leg saturated.

    Plain lists (the runtime's hot path): ``d_rows`` is D as six rows of six; with ``ops`` the
    CasADi back-end, lists of its scalars (the generated C core), the flag then an expression.

    Examples
    --------
    >>> out = [0.0, 0.0]
    >>> decoupled_commands([[2.0, 0.0], [0.0, 1.0]], [1.0, 20.0], [0.0, 0.0], 10.0, 10.0, out), out
    (True, [2.0, 10.0])
    """
    n = len(out_v)
    if n == 6 and ops is FLOAT_OPS:
        return _decoupled_six(d_rows, v_v, velocity_m_s, inv_k_sh, u_max_v, out_v)
    ff = [velocity_m_s[i] * inv_k_sh for i in range(n)]
    e = [v_v[i] - ff[i] for i in range(n)]
    sat = False
    float_ops = ops is FLOAT_OPS     # floats: the saturation inline (no call per leg on the servo tick)
    for i in range(n):
        row = d_rows[i]
        u = ff[i]
        for j in range(n):
            u += row[j] * e[j]
        if float_ops:
            if u > u_max_v:
                u, sat = u_max_v, True
            elif u < -u_max_v:
                u, sat = -u_max_v, True
            out_v[i] = u
        else:
            sat = ops.either(sat, ops.fabs(u) > u_max_v)
            out_v[i] = ops.clip(u, -u_max_v, u_max_v)
    return sat


def _decoupled_six(d_rows, v_v, velocity_m_s, inv_k_sh: float, u_max_v: float, out_v) -> bool:
    """:func:`decoupled_commands` on six legs' floats (the runtime's servo tick), unrolled: the
    same products and sums in the same order (each u_i = ff_i + D_i0 e_0 + ... + D_i5 e_5, left
    to right), so the same bits, without the temporaries and the index loops."""
    w0, w1, w2, w3, w4, w5 = velocity_m_s
    f0, f1, f2, f3, f4, f5 = w0 * inv_k_sh, w1 * inv_k_sh, w2 * inv_k_sh, w3 * inv_k_sh, w4 * inv_k_sh, w5 * inv_k_sh
    v0, v1, v2, v3, v4, v5 = v_v
    e0, e1, e2, e3, e4, e5 = v0 - f0, v1 - f1, v2 - f2, v3 - f3, v4 - f4, v5 - f5
    r0, r1, r2, r3, r4, r5 = d_rows
    u0 = f0 + r0[0] * e0 + r0[1] * e1 + r0[2] * e2 + r0[3] * e3 + r0[4] * e4 + r0[5] * e5
    u1 = f1 + r1[0] * e0 + r1[1] * e1 + r1[2] * e2 + r1[3] * e3 + r1[4] * e4 + r1[5] * e5
    u2 = f2 + r2[0] * e0 + r2[1] * e1 + r2[2] * e2 + r2[3] * e3 + r2[4] * e4 + r2[5] * e5
    u3 = f3 + r3[0] * e0 + r3[1] * e1 + r3[2] * e2 + r3[3] * e3 + r3[4] * e4 + r3[5] * e5
    u4 = f4 + r4[0] * e0 + r4[1] * e1 + r4[2] * e2 + r4[3] * e3 + r4[4] * e4 + r4[5] * e5
    u5 = f5 + r5[0] * e0 + r5[1] * e1 + r5[2] * e2 + r5[3] * e3 + r5[4] * e4 + r5[5] * e5
    lo = -u_max_v
    if lo <= u0 <= u_max_v and lo <= u1 <= u_max_v and lo <= u2 <= u_max_v and lo <= u3 <= u_max_v \
            and lo <= u4 <= u_max_v and lo <= u5 <= u_max_v:
        out_v[0], out_v[1], out_v[2], out_v[3], out_v[4], out_v[5] = u0, u1, u2, u3, u4, u5
        return False
    sat = False                      # (a NaN passes unclipped, as in the loop's comparisons)
    for i, u in enumerate((u0, u1, u2, u3, u4, u5)):
        if u > u_max_v:
            u, sat = u_max_v, True
        elif u < lo:
            u, sat = lo, True
        out_v[i] = u
    return sat


def observer_inputs(d_inv_rows, u_v, velocity_m_s, inv_k_sh: float, out_v, when=True, ops=FLOAT_OPS) -> None:
    """The virtual command the (saturated) u corresponds to: v = l'/k_sh + D^-1 (u - l'/k_sh).

    ``when`` (the flag :func:`decoupled_commands` returned; True by default): where it is false
    ``out_v`` keeps its values -- the runtime calls this only on a saturated tick; a symbolic
    back-end (``ops``) evaluates both and selects.

    Examples
    --------
    >>> out = [0.0]
    >>> observer_inputs([[0.5]], [10.0], [0.0], 10.0, out); out
    [5.0]
    """
    n = len(out_v)
    e = [u_v[i] - velocity_m_s[i] * inv_k_sh for i in range(n)]
    for i in range(n):
        row = d_inv_rows[i]
        acc = velocity_m_s[i] * inv_k_sh
        for j in range(n):
            acc += row[j] * e[j]
        out_v[i] = acc if when is True else ops.if_else(when, acc, out_v[i])


class LegSpaceDecoupling:
    """D(q) of one plant and per-leg design, at any pose.

    Parameters
    ----------
    plant
        The rig ([body], [stewart], the cylinder and fluid).
    omega_nom_rad_s
        The per-leg design's omega_h [rad/s] (the gain file's ``hydraulic.omega_h_rad_s``).
    k_sh
        The per-leg design's velocity gain [(m/s)/V].
    cylinder_model
        Stiffness model of K_h(q): 'asymmetric' (single-rod, default) or 'symmetric'.

    Examples
    --------
    >>> from umbilical_design.plant.file import default_plant
    >>> dec = LegSpaceDecoupling(default_plant(), omega_nom_rad_s=278.0, k_sh=0.0375)
    >>> d = dec.matrix(dec.stewart.home)
    >>> d.shape, bool(np.all(np.linalg.eigvals(d).real > 0))
    ((6, 6), True)
    """

    def __init__(self, plant: Plant, *, omega_nom_rad_s: float, k_sh: float, cylinder_model: str = "asymmetric",
                 dynamics: PlatformDynamics | None = None) -> None:
        self.plant = plant
        self.dyn = dynamics or PlatformDynamics.from_plant(plant)
        self.own_dynamics = dynamics is not None        # not the plant's own: D is not a function of the plant alone
        self.stewart = self.dyn.stewart
        self.omega_nom_rad_s = float(omega_nom_rad_s)
        self.k_sh = float(k_sh)
        self.inv_k_sh = 1.0 / self.k_sh
        self.cylinder_model = cylinder_model
        self.rows: list = [[float(i == j) for j in range(6)] for i in range(6)]
        self.inv_rows: list = [list(r) for r in self.rows]
        self.pose_at: list | None = None

    def stiffness(self, pose: Array) -> Array:
        """K_i [N/m] at the legs' extensions at ``pose`` (clipped to the stroke)."""
        st = self.stewart
        pos = np.clip(st.inverse(np.asarray(pose, dtype=float)) - st.length_min_m, 0.0, self.plant.cylinder.stroke_m)
        return leg_stiffness_n_per_m(self.plant, pos, self.cylinder_model)

    def matrix(self, pose: Array) -> Array:
        """D(q) = w_nom^2 K_h(q)^-1 J^-T M(q) J^-1 (6 x 6)."""
        q = np.asarray(pose, dtype=float)
        s = self.dyn.state(q)
        return self.matrix_at(q, self.dyn.mass_matrix(q, s), s.jacobian)

    def matrix_at(self, pose: Array, mass_matrix: Array, jacobian: Array, stiffness_n_per_m: Array | None = None) -> Array:
        """D at ``pose`` from its M(q) and J(q) (and K_h(q) [N/m] of this model, if known)."""
        ji = np.linalg.inv(jacobian)
        ml = ji.T @ mass_matrix @ ji
        k = self.stiffness(pose) if stiffness_n_per_m is None else stiffness_n_per_m
        return decoupling_matrix(0.5 * (ml + ml.T), k, self.omega_nom_rad_s)

    def refresh(self, pose) -> bool:
        """Recompute D and D^-1 (as lists) at ``pose``; False (D kept) if it is not finite or
        not invertible there."""
        try:
            d = self.matrix(pose)
            di = np.linalg.inv(d)
        except (np.linalg.LinAlgError, ValueError):
            return False
        if not (np.all(np.isfinite(d)) and np.all(np.isfinite(di))):
            return False
        self.rows, self.inv_rows = d.tolist(), di.tolist()
        self.pose_at = [float(v) for v in pose]
        return True

    def moved(self, pose) -> bool:
        """The pose is further than ``REFRESH_MOVE`` from where D was computed."""
        at = self.pose_at
        if at is None:
            return True
        lin, ang = REFRESH_MOVE
        for i in range(3):
            if abs(pose[i] - at[i]) > lin or abs(pose[i + 3] - at[i + 3]) > ang:
                return True
        return False
