"""Stewart-platform kinematics (paper eqs. 11-13, corrected): inverse kinematics, the analytic
Jacobian dl/dq, and Newton forward kinematics warm-started from the last pose.

Pose q = [x, y, z, roll, pitch, yaw] of {P} in {B} [m, rad], with R = Rz(yaw) Ry(pitch) Rx(roll).

Errata (docs/errata.md): in eq. 11 R is 3x3 (the paper says 6x6); eq. 13 needs J = dl/dq for the
chosen orientation parameters -- with the analytic dl/dq below Newton converges in a few
iterations; in eq. 14 C is 6x6 and G a 6-vector.

Plain floats for the per-pose arithmetic (fast for six legs); numpy arrays at the API.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ...plant.file import Plant
from ...core.errors import ParameterError

Array = npt.NDArray[np.float64]


def _rotation_entries(roll: float, pitch: float, yaw: float, cos=math.cos, sin=math.sin) -> tuple[float, ...]:
    """The nine entries of R = Rz(yaw) Ry(pitch) Rx(roll), row by row (``cos``, ``sin``: another
    back-end's, e.g. CasADi's, for symbolic angles)."""
    cr, sr = cos(roll), sin(roll)
    cp, sp = cos(pitch), sin(pitch)
    cy, sy = cos(yaw), sin(yaw)
    return (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
            sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
            -sp, cp * sr, cp * cr)


def leg_jacobian_rows(q, legs, lengths: list, ops=None) -> list[list]:
    """dl/dq of eq. 12 as six rows of six, the leg lengths at ``q`` into ``lengths`` (a list of
    six): the general form of :meth:`Stewart.jacobian_rows` (``legs``: six (A_i, B_i) joint
    triples [m]). ``ops`` (default: floats) the back-end's cos, sin and sqrt: on CasADi scalars,
    of symbolic joints as well, it is the refresh of D(q) in the generated C core.

    With n_i the unit leg vector and w_i = (R A_i) x n_i, row i is [n_i^T, w_i^T E], where
    E maps (roll, pitch, yaw) rates to the angular velocity of R = Rz Ry Rx:
    E = [Rz Ry e_x, Rz e_y, e_z]."""
    cos, sin, sqrt = (math.cos, math.sin, math.sqrt) if ops is None else (ops.cos, ops.sin, ops.sqrt)
    x, y, z, ro, pi, ya = q
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = _rotation_entries(ro, pi, ya, cos, sin)
    cy, sy = cos(ya), sin(ya)
    e0x, e0y, e0z = r00, r10, r20                 # E's first column, Rz Ry e_x
    rows = []
    for i, ((ax, ay, az), (bx, by, bz)) in enumerate(legs):
        px = r00 * ax + r01 * ay + r02 * az
        py = r10 * ax + r11 * ay + r12 * az
        pz = r20 * ax + r21 * ay + r22 * az
        vx, vy, vz = px + x - bx, py + y - by, pz + z - bz
        lengths[i] = length = sqrt(vx * vx + vy * vy + vz * vz)
        inv = 1.0 / length
        nx, ny, nz = vx * inv, vy * inv, vz * inv
        wx, wy, wz = py * nz - pz * ny, pz * nx - px * nz, px * ny - py * nx
        rows.append([nx, ny, nz, wx * e0x + wy * e0y + wz * e0z, wy * cy - wx * sy, wz])
    return rows


def rotation(roll: float, pitch: float, yaw: float, out: Array | None = None) -> Array:
    """R = Rz(yaw) Ry(pitch) Rx(roll) (3x3).

    Parameters
    ----------
    roll, pitch, yaw
        The angles [rad].
    out
        A 3 x 3 array to fill (none: a new one).

    Returns
    -------
    numpy.ndarray
        R [1].

    Examples
    --------
    A yaw of 90 deg turns x into y; R is orthonormal for any angles:

    >>> import math
    >>> (rotation(0.0, 0.0, math.pi / 2) @ [1.0, 0.0, 0.0]).round(12).tolist()
    [0.0, 1.0, 0.0]
    >>> r = rotation(0.3, -0.2, 1.1)
    >>> bool(np.allclose(r @ r.T, np.eye(3), atol=1e-15)), round(float(np.linalg.det(r)), 12)
    (True, 1.0)
    """
    r = np.empty((3, 3)) if out is None else out
    r.flat[:] = _rotation_entries(roll, pitch, yaw)
    return r


@dataclass(frozen=True)
class ForwardResult:
    """Forward kinematics: the pose, the Newton iterations used, the final length residual [m].

    Attributes
    ----------
    pose
        x, y, z [m], roll, pitch, yaw [rad].
    iterations
        Newton iterations used.
    residual_m
        The largest leg-length mismatch at ``pose`` [m].
    converged
        ``residual_m`` within the tolerance asked for.

    Examples
    --------
    >>> from umbilical_design.plant.file import default_plant
    >>> st = Stewart.from_plant(default_plant())
    >>> r = st.forward(st.inverse(st.home + [0.01, 0, 0, 0, 0, 0.02]), st.home)
    >>> r.converged, bool(np.allclose(r.pose, st.home + [0.01, 0, 0, 0, 0, 0.02], atol=1e-9))
    (True, True)
    """

    pose: Array
    iterations: int
    residual_m: float
    converged: bool


class Stewart:
    """Geometry, inverse and forward kinematics, stroke and workspace checks of the rig.

    The per-pose arithmetic is written once, over plain floats (``leg_lengths``,
    ``jacobian_rows``): for six legs that is several times faster than numpy's per-call
    overhead, which matters in the 500 Hz runtime tick. The array methods (``inverse``,
    ``jacobian``) wrap it.

    Parameters
    ----------
    base_joints_m, platform_joints_m
        3 x 6: the base joints in {B} and the platform joints in {P} [m] (leg i joins column i
        of each).
    length_min_m, length_max_m
        The legs' stroke: joint-to-joint length retracted and extended [m].
    home_offset_m
        x of the home pose relative to the level, centred pose with every leg at mid-stroke [m]
        (``[stewart] home_offset_m``; negative: home stands back, towards the base).

    Examples
    --------
    A leg's length is the distance between its joints (independently, with numpy):

    >>> from umbilical_design.plant.file import default_plant
    >>> st = Stewart.from_plant(default_plant())
    >>> q = [st.home[0] + 0.02, 0.01, -0.01, 0.01, 0.0, -0.02]
    >>> tips = np.array(q[:3])[:, None] + rotation(*q[3:]) @ st.platform
    >>> bool(np.allclose(st.leg_lengths(q), np.linalg.norm(tips - st.base, axis=0), atol=1e-12))
    True
    """

    SCRATCH = ("_rot_memo",)     # a memo of a pure function (R of the last orientation asked): it changes no result

    def __init__(self, base_joints_m: Array, platform_joints_m: Array, *, length_min_m: float,
                 length_max_m: float, home_offset_m: float = 0.0) -> None:
        self.base = np.asarray(base_joints_m, dtype=float)          # 3 x 6, in {B}
        self.platform = np.asarray(platform_joints_m, dtype=float)  # 3 x 6, in {P}
        # per leg: (platform joint in {P}, base joint in {B}) as float triples, for the float core
        self._legs = tuple((tuple(map(float, a)), tuple(map(float, b))) for a, b in zip(self.platform.T, self.base.T))
        self._joints = tuple(v for a, b in self._legs for v in (*a, *b))   # the same, flat: A_1, B_1, A_2, ...
        # every joint in the plane x = 0 of its frame (the rig's, ``from_plant``): the float core
        # then skips the products with those zeros (the same result to the bit: x * 0 added to a
        # sum, or 0 taken from one, changes no finite sum), about a third of its arithmetic
        self._planar = all(a[0] == 0.0 and b[0] == 0.0 for a, b in self._legs)
        self._joints_yz = tuple(v for a, b in self._legs for v in (a[1], a[2], b[1], b[2]))
        self._rot_memo: tuple = (None, None)    # (roll, pitch, yaw) -> R's entries, the last one asked
        self.length_min_m, self.length_max_m = length_min_m, length_max_m
        self.home_offset_m = float(home_offset_m)
        self.home = np.array([self._home_height(), 0, 0, 0, 0, 0], dtype=float)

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
        return cls(np.array(base).T, np.array(plat).T, length_min_m=lo, length_max_m=hi,
                   home_offset_m=g.home_offset_m)

    @property
    def mid_length_m(self) -> float:
        return 0.5 * (self.length_min_m + self.length_max_m)

    @property
    def mid_stroke_height_m(self) -> float:
        """x of the level, centred pose with every leg at mid-stroke [m] (all legs are equal there
        by symmetry)."""
        d = self.platform[1:, 0] - self.base[1:, 0]
        lateral = float(d @ d)
        mid = self.mid_length_m
        if lateral >= mid * mid:
            raise ParameterError("stewart.base_radius_m", math.sqrt(lateral),
                                 f"the joint circles are too far apart for a {mid:g} m mid-stroke leg")
        return math.sqrt(mid * mid - lateral)

    def _home_height(self) -> float:
        """x of the home pose: the mid-stroke height plus ``home_offset_m``, every leg (all equal
        there by symmetry) inside its stroke."""
        x = self.mid_stroke_height_m + self.home_offset_m
        d = self.platform[1:, 0] - self.base[1:, 0]
        leg = math.sqrt(x * x + float(d @ d)) if x > 0.0 else -1.0
        if not self.length_min_m < leg < self.length_max_m:
            lo = math.sqrt(max(self.length_min_m ** 2 - float(d @ d), 0.0)) - self.mid_stroke_height_m
            hi = math.sqrt(self.length_max_m ** 2 - float(d @ d)) - self.mid_stroke_height_m
            raise ParameterError("stewart.home_offset_m", self.home_offset_m,
                                 f"puts the home pose's legs outside their stroke: accepted ({lo:.4g}, {hi:.4g}) m")
        return x

    # -- the per-pose arithmetic, on floats ------------------------------------------------
    def leg_lengths(self, q, out: list | None = None) -> list:
        """Leg lengths l_i = ||R A_i + c - B_i|| [m] (eq. 11) of the pose ``q`` (any sequence
        of six floats), into the list ``out`` (six floats) or a new one."""
        x, y, z, ro, pi, ya = q
        angles = (ro, pi, ya)
        key, entries = self._rot_memo
        if angles != key:                     # the orientation rarely changes between ticks
            entries = _rotation_entries(ro, pi, ya)
            self._rot_memo = (angles, entries)
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = entries
        if out is None:
            out = [0.0] * 6
        sqrt = math.sqrt
        if self._planar:
            # per leg (A_i, B_i) = ((0, ay, az), (0, by, bz)): R A_i + c - B_i without the zeros
            (ay, az, by, bz, cy, cz, dy, dz, ey, ez, fy, fz,
             gy, gz, hy, hz, iy, iz, jy, jz, ky, kz, ly, lz) = self._joints_yz
            vx = r01 * ay + r02 * az + x
            vy = r11 * ay + r12 * az + y - by
            vz = r21 * ay + r22 * az + z - bz
            out[0] = sqrt(vx * vx + vy * vy + vz * vz)
            vx = r01 * cy + r02 * cz + x
            vy = r11 * cy + r12 * cz + y - dy
            vz = r21 * cy + r22 * cz + z - dz
            out[1] = sqrt(vx * vx + vy * vy + vz * vz)
            vx = r01 * ey + r02 * ez + x
            vy = r11 * ey + r12 * ez + y - fy
            vz = r21 * ey + r22 * ez + z - fz
            out[2] = sqrt(vx * vx + vy * vy + vz * vz)
            vx = r01 * gy + r02 * gz + x
            vy = r11 * gy + r12 * gz + y - hy
            vz = r21 * gy + r22 * gz + z - hz
            out[3] = sqrt(vx * vx + vy * vy + vz * vz)
            vx = r01 * iy + r02 * iz + x
            vy = r11 * iy + r12 * iz + y - jy
            vz = r21 * iy + r22 * iz + z - jz
            out[4] = sqrt(vx * vx + vy * vy + vz * vz)
            vx = r01 * ky + r02 * kz + x
            vy = r11 * ky + r12 * kz + y - ly
            vz = r21 * ky + r22 * kz + z - lz
            out[5] = sqrt(vx * vx + vy * vy + vz * vz)
            return out
        # the six legs unrolled (one unpacking of the joints, no loop): per leg (A_i, B_i) in
        # turn, the same arithmetic, in the same order, as one leg's ``R A_i + c - B_i``
        (ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz, ex, ey, ez, fx, fy, fz,
         gx, gy, gz, hx, hy, hz, ix, iy, iz, jx, jy, jz, kx, ky, kz, lx, ly, lz) = self._joints
        vx = r00 * ax + r01 * ay + r02 * az + x - bx
        vy = r10 * ax + r11 * ay + r12 * az + y - by
        vz = r20 * ax + r21 * ay + r22 * az + z - bz
        out[0] = sqrt(vx * vx + vy * vy + vz * vz)
        vx = r00 * cx + r01 * cy + r02 * cz + x - dx
        vy = r10 * cx + r11 * cy + r12 * cz + y - dy
        vz = r20 * cx + r21 * cy + r22 * cz + z - dz
        out[1] = sqrt(vx * vx + vy * vy + vz * vz)
        vx = r00 * ex + r01 * ey + r02 * ez + x - fx
        vy = r10 * ex + r11 * ey + r12 * ez + y - fy
        vz = r20 * ex + r21 * ey + r22 * ez + z - fz
        out[2] = sqrt(vx * vx + vy * vy + vz * vz)
        vx = r00 * gx + r01 * gy + r02 * gz + x - hx
        vy = r10 * gx + r11 * gy + r12 * gz + y - hy
        vz = r20 * gx + r21 * gy + r22 * gz + z - hz
        out[3] = sqrt(vx * vx + vy * vy + vz * vz)
        vx = r00 * ix + r01 * iy + r02 * iz + x - jx
        vy = r10 * ix + r11 * iy + r12 * iz + y - jy
        vz = r20 * ix + r21 * iy + r22 * iz + z - jz
        out[4] = sqrt(vx * vx + vy * vy + vz * vz)
        vx = r00 * kx + r01 * ky + r02 * kz + x - lx
        vy = r10 * kx + r11 * ky + r12 * kz + y - ly
        vz = r20 * kx + r21 * ky + r22 * kz + z - lz
        out[5] = sqrt(vx * vx + vy * vy + vz * vz)
        return out

    def jacobian_rows(self, q, lengths: list | None = None) -> list[list[float]]:
        """dl/dq of eq. 12 (with J = dl/dq as eq. 13 needs), as six rows of six floats; with
        ``lengths`` (a list of six), the leg lengths at ``q`` into it as well (the norms the rows
        divide by: :meth:`leg_lengths`' values to the bit). :func:`leg_jacobian_rows`, with the
        zero products skipped when every joint lies in its frame's x = 0 plane (the same bits)."""
        ls = [0.0] * 6 if lengths is None else lengths
        if self._planar:                               # (as in leg_lengths: the zeros skipped)
            x, y, z, ro, pi, ya = q
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = _rotation_entries(ro, pi, ya)
            cy, sy = math.cos(ya), math.sin(ya)
            e0x, e0y, e0z = r00, r10, r20                 # E's first column, Rz Ry e_x
            sqrt = math.sqrt
            rows = []
            j = self._joints_yz
            for i in range(6):
                ay, az, by, bz = j[4 * i:4 * i + 4]
                px = r01 * ay + r02 * az
                py = r11 * ay + r12 * az
                pz = r21 * ay + r22 * az
                vx, vy, vz = px + x, py + y - by, pz + z - bz
                ls[i] = length = sqrt(vx * vx + vy * vy + vz * vz)
                inv = 1.0 / length
                nx, ny, nz = vx * inv, vy * inv, vz * inv
                wx, wy, wz = py * nz - pz * ny, pz * nx - px * nz, px * ny - py * nx
                rows.append([nx, ny, nz, wx * e0x + wy * e0y + wz * e0z, wy * cy - wx * sy, wz])
            return rows
        return leg_jacobian_rows(q, self._legs, ls)

    # -- array API ----------------------------------------------------------------------------
    def inverse(self, pose: Array, out: Array | None = None) -> Array:
        """Leg lengths l_i = ||R A_i + c - B_i|| [m] (eq. 11), as an array (into ``out``)."""
        lengths = self.leg_lengths(pose.tolist() if isinstance(pose, np.ndarray) else pose)
        if out is None:
            return np.array(lengths)
        out[:] = lengths
        return out

    def jacobian(self, pose: Array, out: Array | None = None) -> Array:
        """dl/dq (6 x 6), analytic (eq. 12): :meth:`jacobian_rows` as an array."""
        rows = self.jacobian_rows(pose.tolist() if isinstance(pose, np.ndarray) else pose)
        if out is None:
            return np.array(rows)
        out[:] = rows
        return out

    def forward(self, lengths_m: Array, guess: Array | None = None, *, tol_m: float = 1e-12,
                max_iter: int = 12) -> ForwardResult:
        """Newton forward kinematics q <- q + J(q)^-1 (l - l(q)) (eq. 13), from ``guess`` (the
        last pose; default the home pose). Stops when every leg length matches to ``tol_m``."""
        q = (self.home if guess is None else np.asarray(guess, dtype=float)).copy()
        target = np.asarray(lengths_m, dtype=float)
        res = math.inf
        for it in range(max_iter + 1):
            err = target - self.inverse(q)
            res = float(np.max(np.abs(err)))
            if not math.isfinite(res):
                return ForwardResult(q, it, res, False)
            if res <= tol_m:
                return ForwardResult(q, it, res, True)
            if it == max_iter:
                break
            try:
                q += np.linalg.solve(self.jacobian(q), err)
            except np.linalg.LinAlgError:
                return ForwardResult(q, it, res, False)
        return ForwardResult(q, max_iter, res, False)

    def within_stroke(self, lengths_m, margin_m: float = 0.0) -> bool:
        """Every leg within [length_min + margin, length_max - margin] (lengths [m]: a list or
        an array; NaN is outside). The one stroke check: the runtime's retract, verification and
        (inline, on its hot path, with the same bounds) the runtime's screen."""
        lo, hi = self.length_min_m + margin_m, self.length_max_m - margin_m
        return all(lo <= float(v) <= hi for v in lengths_m)

    def reachable(self, pose: Array, margin_m: float = 0.0) -> bool:
        """The pose is in the workspace: its legs are within the stroke (with the margin)."""
        return self.within_stroke(self.inverse(pose), margin_m)
