"""Stewart-platform kinematics (paper eqs. 11-13, corrected): inverse kinematics, the analytic
Jacobian dl/dq, and Newton forward kinematics warm-started from the last pose.

Pose q = [x, y, z, roll, pitch, yaw] of {P} in {B} [m, rad], with R = Rz(yaw) Ry(pitch) Rx(roll).

Errata (DESIGN.md): in eq. 11 R is 3x3 (the paper says 6x6); eq. 13 needs J = dl/dq for the
chosen orientation parameters -- with the analytic dl/dq below Newton converges in a few
iterations; in eq. 14 C is 6x6 and G a 6-vector.

Numpy only; the per-call functions write into preallocated arrays where they can.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..plant import Plant

Array = npt.NDArray[np.float64]


def rotation(roll: float, pitch: float, yaw: float, out: Array | None = None) -> Array:
    """R = Rz(yaw) Ry(pitch) Rx(roll) (3x3)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    r = np.empty((3, 3)) if out is None else out
    r[0, 0], r[0, 1], r[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    r[1, 0], r[1, 1], r[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    r[2, 0], r[2, 1], r[2, 2] = -sp, cp * sr, cp * cr
    return r


def rotation_derivatives(roll: float, pitch: float, yaw: float) -> tuple[Array, Array, Array]:
    """dR/droll, dR/dpitch, dR/dyaw (analytic)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1.0]])
    ry = np.array([[cp, 0, sp], [0, 1.0, 0], [-sp, 0, cp]])
    rx = np.array([[1.0, 0, 0], [0, cr, -sr], [0, sr, cr]])
    drz = np.array([[-sy, -cy, 0], [cy, -sy, 0], [0, 0, 0.0]])
    dry = np.array([[-sp, 0, cp], [0, 0, 0.0], [-cp, 0, -sp]])
    drx = np.array([[0.0, 0, 0], [0, -sr, -cr], [0, cr, -sr]])
    return rz @ ry @ drx, rz @ dry @ rx, drz @ ry @ rx


@dataclass(frozen=True)
class ForwardResult:
    """Forward kinematics: the pose, the Newton iterations used, the final length residual [m]."""

    pose: Array
    iterations: int
    residual_m: float
    converged: bool


class Stewart:
    """Geometry, inverse and forward kinematics, stroke and workspace checks of the rig."""

    def __init__(self, base_joints_m: Array, platform_joints_m: Array, *, length_min_m: float,
                 length_max_m: float) -> None:
        self.base = np.asarray(base_joints_m, dtype=float)          # 3 x 6, in {B}
        self.platform = np.asarray(platform_joints_m, dtype=float)  # 3 x 6, in {P}
        self.length_min_m, self.length_max_m = length_min_m, length_max_m
        self.home = np.array([self._home_height(), 0, 0, 0, 0, 0], dtype=float)
        self._r = np.empty((3, 3))
        self._ra = np.empty((3, 6))
        self._v = np.empty((3, 6))
        self._j = np.empty((6, 6))
        self._l = np.empty(6)

    @classmethod
    def from_plant(cls, plant: Plant) -> "Stewart":
        g, c = plant.stewart, plant.cylinder
        # base pairs at 120 k deg, platform pairs at 60 + 120 k deg, each +-half_angle; sorted
        # by angle from the first base joint, leg i joins base joint i to platform joint i, so
        # each leg spans 60 - half_b - half_p deg and the legs alternate in twist
        b_ang = sorted((120.0 * k + sg * g.base_half_angle_deg) % 360.0 for k in range(3) for sg in (-1, 1))
        p_ang = sorted((60.0 + 120.0 * k + sg * g.platform_half_angle_deg) % 360.0 for k in range(3) for sg in (-1, 1))
        base = [(0.0, g.base_radius_m * math.cos(math.radians(a)), g.base_radius_m * math.sin(math.radians(a)))
                for a in b_ang]
        plat = [(0.0, g.platform_radius_m * math.cos(math.radians(a)), g.platform_radius_m * math.sin(math.radians(a)))
                for a in p_ang]
        # usable leg lengths: the stroke between the cushions (Table 1: l0 + 12.5 mm ... l_max - 12.5 mm)
        lo = c.retracted_length_m + c.cushion_length_m / 2.0
        hi = c.extended_length_m - c.cushion_length_m / 2.0
        return cls(np.array(base).T, np.array(plat).T, length_min_m=lo, length_max_m=hi)

    @property
    def mid_length_m(self) -> float:
        return 0.5 * (self.length_min_m + self.length_max_m)

    def _home_height(self) -> float:
        """x of the home pose: every leg at mid-stroke (all legs are equal there by symmetry)."""
        d = self.platform[1:, 0] - self.base[1:, 0]
        lateral = float(d @ d)
        mid = 0.5 * (self.length_min_m + self.length_max_m)
        if lateral >= mid * mid:
            from ..errors import ParameterError
            raise ParameterError("stewart.base_radius_m", math.sqrt(lateral),
                                 f"the joint circles are too far apart for a {mid:g} m mid-stroke leg")
        return math.sqrt(mid * mid - lateral)

    def leg_vectors(self, pose: Array) -> Array:
        """R A_i + c - B_i, 3 x 6 [m] (eq. 11 before the norm); a view of an internal buffer."""
        r = rotation(pose[3], pose[4], pose[5], self._r)
        np.matmul(r, self.platform, out=self._ra)
        np.add(self._ra, pose[:3, None], out=self._v)
        self._v -= self.base
        return self._v

    def inverse(self, pose: Array, out: Array | None = None) -> Array:
        """Leg lengths l_i = ||R A_i + c - B_i|| [m] (eq. 11)."""
        v = self.leg_vectors(pose)
        out = np.empty(6) if out is None else out
        np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2], out=out)
        return out

    def jacobian(self, pose: Array, out: Array | None = None) -> Array:
        """dl/dq (6 x 6), analytic (eq. 12, with J = dl/dq as eq. 13 needs).

        With n_i the unit leg vector and w_i = (R A_i) x n_i, row i is [n_i^T, w_i^T E], where
        E maps (roll, pitch, yaw) rates to the angular velocity of R = Rz Ry Rx:
        E = [Rz Ry e_x, Rz e_y, e_z]."""
        self.inverse(pose, self._l)
        return self._jacobian_from_buffers(pose, np.empty((6, 6)) if out is None else out)

    def _jacobian_from_buffers(self, pose: Array, j: Array) -> Array:
        """dl/dq from the leg vectors and lengths the last :meth:`inverse` left for ``pose``."""
        v, lengths = self._v, self._l
        n0, n1, n2 = v[0] / lengths, v[1] / lengths, v[2] / lengths
        a0, a1, a2 = self._ra[0], self._ra[1], self._ra[2]
        w0, w1, w2 = a1 * n2 - a2 * n1, a2 * n0 - a0 * n2, a0 * n1 - a1 * n0
        cp, sp = math.cos(pose[4]), math.sin(pose[4])
        cy, sy = math.cos(pose[5]), math.sin(pose[5])
        j[:, 0], j[:, 1], j[:, 2] = n0, n1, n2
        j[:, 3] = w0 * (cy * cp) + w1 * (sy * cp) - w2 * sp
        j[:, 4] = w1 * cy - w0 * sy
        j[:, 5] = w2
        return j

    def forward(self, lengths_m: Array, guess: Array | None = None, *, tol_m: float = 1e-12,
                max_iter: int = 12) -> ForwardResult:
        """Newton forward kinematics q <- q + J(q)^-1 (l - l(q)) (eq. 13), from ``guess`` (the
        last pose; default the home pose). Stops when every leg length matches to ``tol_m``."""
        q = (self.home if guess is None else np.asarray(guess, dtype=float)).copy()
        res = math.inf
        for it in range(max_iter + 1):
            self.inverse(q, self._l)
            err = lengths_m - self._l
            res = float(np.max(np.abs(err)))
            if not math.isfinite(res):
                return ForwardResult(q, it, res, False)
            if res <= tol_m:
                return ForwardResult(q, it, res, True)
            if it == max_iter:
                break
            try:
                q += np.linalg.solve(self._jacobian_from_buffers(q, self._j), err)
            except np.linalg.LinAlgError:
                return ForwardResult(q, it, res, False)
        return ForwardResult(q, max_iter, res, False)

    def within_stroke(self, lengths_m: Array, margin_m: float = 0.0) -> bool:
        """Every leg within [length_min + margin, length_max - margin]."""
        return bool(np.all(lengths_m >= self.length_min_m + margin_m) and np.all(lengths_m <= self.length_max_m - margin_m))

    def reachable(self, pose: Array, margin_m: float = 0.0) -> bool:
        """The pose is in the workspace: its legs are within the stroke (with the margin)."""
        return self.within_stroke(self.inverse(pose), margin_m)
