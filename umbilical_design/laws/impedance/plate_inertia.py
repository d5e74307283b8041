"""The force plate's inertial wrench (paper Fig. 19c): what the plate reads besides the contact.

The 6-axis force plate sits between the platform and the part in front of it (docking device and
connector, ``[body] front_*``). It measures the wrench it exerts on that part, which Newton-Euler
gives as (base frame {B}, moment about the plate's origin)::

    F_plate = m_f (a_f - g) - F_c
    M_plate = (r_f - r_p) x m_f (a_f - g) + I_f alpha + omega x (I_f omega) - M_c

with a_f the acceleration of the front part's centre of gravity r_f, r_p the plate's origin,
I_f = R I_f' R^T its inertia about r_f in {B} axes and (F_c, M_c) the contact wrench on the
connector (M_c here about the plate's origin). The plate is tared at rest before the run (it
then reads zero: the weight in front is taken out at the tare pose). So the contact wrench as the
runtime needs it, -(F_c, M_c), is::

    contact = reading - (W(q, q', q'') - W_rest(q_tare))

:class:`PlateInertia` computes W and W_rest on plain floats into buffers built once (no
allocation, nothing raised for finite input: the runtime's tick calls it). The pose's angles are
roll, pitch, yaw of R = Rz Ry Rx with omega = E(q) [roll', pitch', yaw'] (as
``dynamics.rigid_body`` and the plant simulation ``sim.world_sx``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...core.statefields import delegate, state_field as _f

__all__ = ["ContactGateFilter", "GateState", "ModelRates", "ModelRatesState", "PlateInertia", "TareState",
           "anti_alias_poles", "low_pass_gain"]


@dataclass(slots=True, kw_only=True)
class TareState:
    """What :class:`PlateInertia` keeps between calls: the tare."""

    rest: list = _f("N | N m", "W at rest at the tare pose (the plate reads zero there)", factory=lambda: [0.0] * 6)


@dataclass(slots=True, kw_only=True)
class ModelRatesState:
    """:class:`ModelRates`' working values."""

    rates: list = _f("m/s | rad/s", "the pose rates the designed loop delivers, per axis", factory=lambda: [0.0] * 6)
    accelerations: list = _f("m/s^2 | rad/s^2", "their difference over the last tick, per axis",
                             factory=lambda: [0.0] * 6)
    memory: list = _f("m/s | rad/s", "per axis, per Tustin section: its last two inputs and outputs (u1, u2, y1, "
                        "y2)", factory=list)


@dataclass(slots=True, kw_only=True)
class GateState:
    """:class:`ContactGateFilter`'s working values."""

    value: float = _f("N", "the filtered contact Fx", 0.0)
    stamp: float = _f("s", "the stamp of the last sample filtered (NaN: none)", math.nan)


@delegate("rest")
class PlateInertia:
    """The inertial wrench of the part in front of the force plate.

    Parameters
    ----------
    mass_kg
        ``[body] front_mass_kg`` [kg].
    cog_m
        ``[body] front_cog_m``: its centre of gravity in {P} [m].
    inertia_kg_m2
        ``[body] front_inertia_kg_m2``: (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) about its centre of
        gravity in {P} axes [kg m^2].
    plate_m
        ``[body] force_plate_m``: the plate's measuring origin in {P} [m].
    gravity_m_s2
        ``[body] gravity_m_s2``: gravity in {B} [m/s^2].

    Examples
    --------
    >>> pi = PlateInertia(240.0, (0.45, 0, 0), (6.4, 8.2, 8.2, 0, 0, 0), (0.2, 0, 0), (0, 0, -9.81))
    >>> q = [1.0, 0.0, 0.5, 0.0, 0.0, 0.0]
    >>> pi.tare(q)
    >>> w = pi.wrench(q, [0.0] * 6, [0.04, 0, 0, 0, 0, 0])
    >>> round(w[0] - pi.rest[0], 6)       # 240 kg at 0.04 m/s^2 along x
    9.6
    """

    __slots__ = ("mass", "cog", "inertia", "plate", "gravity", "out", "state", "contact", "lever", "rot")
    SCRATCH = ("out", "contact", "lever", "rot")     # each call's results, rewritten by the next

    def __init__(self, mass_kg: float, cog_m, inertia_kg_m2, plate_m, gravity_m_s2,
                 state: TareState | None = None) -> None:
        self.state = TareState() if state is None else state
        self.mass = float(mass_kg)
        self.cog = tuple(float(v) for v in cog_m)
        self.inertia = tuple(float(v) for v in inertia_kg_m2)
        self.plate = tuple(float(v) for v in plate_m)
        self.gravity = tuple(float(v) for v in gravity_m_s2)
        self.out = [0.0] * 6         # W(q, q', q'') of the last call
        self.contact = [0.0] * 6     # the last contact wrench (reading minus the change of W)
        self.lever = [0.0] * 3       # r_f - r_p in {B} at the last call [m]
        self.rot = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]   # R of the last call's pose, row by row

    @classmethod
    def from_body(cls, body) -> "PlateInertia":
        """From a plant's ``[body]`` (:class:`~umbilical_design.plant.sections.body.Body`)."""
        return cls(body.front_mass_kg, body.front_cog_m, body.front_inertia_kg_m2, body.force_plate_m,
                   body.gravity_m_s2)

    def tare(self, pose) -> None:
        """Record W at rest at ``pose`` (the plate's tare: it reads zero there)."""
        self._compute(pose, (0.0,) * 6, (0.0,) * 6, self.state.rest)

    def wrench(self, pose, rates, accelerations) -> list:
        """W at ``pose`` with pose ``rates`` and ``accelerations`` (x, y, z [m, m/s, m/s^2],
        roll, pitch, yaw [rad, rad/s, rad/s^2]): force [N] in {B}, moment [N m] about the plate's
        origin in {B} axes. Returns the (reused) list ``out``."""
        return self._compute(pose, rates, accelerations, self.out)

    def contact_wrench(self, reading, pose, rates, accelerations) -> list:
        """The contact wrench from a tared plate ``reading`` (six floats, force [N], moment [N m]):
        ``reading - (W - W_rest)``. Returns the (reused) list ``contact``."""
        w = self._compute(pose, rates, accelerations, self.out)
        rest, c = self.state.rest, self.contact
        for i in range(6):
            c[i] = reading[i] - (w[i] - rest[i])
        return c

    def contact_wrench_measured(self, reading, specific_force, pose, rates, accelerations) -> list:
        """The contact wrench with the front part's inertial force MEASURED: ``specific_force``
        the accelerometer's a_f - g at its centre of gravity in {B} [m/s^2] (sampled with the
        plate, through the same low-pass). W's force is m_f times it and its moment about the
        plate (r_f - r_p) x m_f (a_f - g) from it too; only I_f alpha + omega x I_f omega, the
        front part's own rotation, comes from the model ``rates``, ``accelerations``.
        Returns the (reused) list ``contact``."""
        w = self._compute(pose, rates, accelerations, self.out)
        m = self.mass
        lx, ly, lz = self.lever
        dfx = m * specific_force[0] - w[0]
        dfy = m * specific_force[1] - w[1]
        dfz = m * specific_force[2] - w[2]
        w[0] += dfx
        w[1] += dfy
        w[2] += dfz
        w[3] += ly * dfz - lz * dfy
        w[4] += lz * dfx - lx * dfz
        w[5] += lx * dfy - ly * dfx
        rest, c = self.state.rest, self.contact
        for i in range(6):
            c[i] = reading[i] - (w[i] - rest[i])
        return c

    def _compute(self, q, qd, qdd, out: list) -> list:
        cos, sin = math.cos, math.sin
        cr, sr, cp, sp, cy, sy = cos(q[3]), sin(q[3]), cos(q[4]), sin(q[4]), cos(q[5]), sin(q[5])
        # R = Rz Ry Rx, row by row
        r00, r01, r02 = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
        r10, r11, r12 = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
        r20, r21, r22 = -sp, cp * sr, cp * cr
        self.rot[:] = (r00, r01, r02, r10, r11, r12, r20, r21, r22)
        # omega = E phi', E = [Rz Ry e_x, Rz e_y, e_z]; alpha = E phi'' + E' phi'
        dr, dp, dy = qd[3], qd[4], qd[5]
        ar, ap, ay = qdd[3], qdd[4], qdd[5]
        e0x, e0y, e0z = cy * cp, sy * cp, -sp
        e1x, e1y = -sy, cy
        wx = e0x * dr + e1x * dp
        wy = e0y * dr + e1y * dp
        wz = e0z * dr + dy
        d0x, d0y, d0z = -sy * cp * dy - cy * sp * dp, cy * cp * dy - sy * sp * dp, -cp * dp
        d1x, d1y = -cy * dy, -sy * dy
        alx = e0x * ar + e1x * ap + d0x * dr + d1x * dp
        aly = e0y * ar + e1y * ap + d0y * dr + d1y * dp
        alz = e0z * ar + ay + d0z * dr
        # rho: the centre of gravity from the platform's origin; s: from the plate's origin
        cx, cyy, cz = self.cog
        px, py, pz = self.plate
        rx = r00 * cx + r01 * cyy + r02 * cz
        ry = r10 * cx + r11 * cyy + r12 * cz
        rz = r20 * cx + r21 * cyy + r22 * cz
        dx, dyy, dz = cx - px, cyy - py, cz - pz
        sx = r00 * dx + r01 * dyy + r02 * dz
        sy_ = r10 * dx + r11 * dyy + r12 * dz
        sz = r20 * dx + r21 * dyy + r22 * dz
        lever = self.lever
        lever[0], lever[1], lever[2] = sx, sy_, sz
        # a_f = c'' + alpha x rho + omega x (omega x rho)
        vx, vy, vz = wy * rz - wz * ry, wz * rx - wx * rz, wx * ry - wy * rx
        afx = qdd[0] + (aly * rz - alz * ry) + (wy * vz - wz * vy)
        afy = qdd[1] + (alz * rx - alx * rz) + (wz * vx - wx * vz)
        afz = qdd[2] + (alx * ry - aly * rx) + (wx * vy - wy * vx)
        m, g = self.mass, self.gravity
        fx, fy, fz = m * (afx - g[0]), m * (afy - g[1]), m * (afz - g[2])
        # I_B = R I R^T applied to alpha and omega: R (I (R^T v))
        ixx, iyy, izz, ixy, ixz, iyz = self.inertia
        out[0], out[1], out[2] = fx, fy, fz
        tx, ty, tz = self._inertia_times(alx, aly, alz, r00, r01, r02, r10, r11, r12, r20, r21, r22,
                                         ixx, iyy, izz, ixy, ixz, iyz)
        hx, hy, hz = self._inertia_times(wx, wy, wz, r00, r01, r02, r10, r11, r12, r20, r21, r22,
                                         ixx, iyy, izz, ixy, ixz, iyz)
        out[3] = sy_ * fz - sz * fy + tx + (wy * hz - wz * hy)
        out[4] = sz * fx - sx * fz + ty + (wz * hx - wx * hz)
        out[5] = sx * fy - sy_ * fx + tz + (wx * hy - wy * hx)
        return out

    @staticmethod
    def _inertia_times(vx, vy, vz, r00, r01, r02, r10, r11, r12, r20, r21, r22, ixx, iyy, izz, ixy, ixz, iyz):
        """R I R^T v with I symmetric from its six entries (products of inertia as given)."""
        bx = r00 * vx + r10 * vy + r20 * vz
        by = r01 * vx + r11 * vy + r21 * vz
        bz = r02 * vx + r12 * vy + r22 * vz
        cx = ixx * bx + ixy * by + ixz * bz
        cy = ixy * bx + iyy * by + iyz * bz
        cz = ixz * bx + iyz * by + izz * bz
        return (r00 * cx + r01 * cy + r02 * cz, r10 * cx + r11 * cy + r12 * cz, r20 * cx + r21 * cy + r22 * cz)


@delegate("rates", "accelerations")
class ModelRates:
    """The platform's pose rates and accelerations as the designed servo loop delivers them:
    the reference's rates through the closed loop's transfer function (the leg loop's poles,
    ``[hydraulic] poles_re/poles_im``, unity DC gain), per pose axis, discretised by Tustin at
    the servo period; the acceleration is the filtered rate's difference over a tick.

    Noise-free (the reference is), so the inertial compensation adds no noise to the contact
    force; its error is what the loop does beyond its design (coupling, vibration).

    Parameters
    ----------
    poles_re, poles_im
        The closed loop's poles [rad/s] (real poles and complex pairs, left half-plane).
    dt_s
        The servo period [s].

    Examples
    --------
    >>> mr = ModelRates((-124.3, -62.2, -62.2), (0.0, -107.7, 107.7), 0.002)
    >>> for _ in range(500):
    ...     _ = mr.update([0.01, 0, 0, 0, 0, 0])
    >>> round(mr.rates[0], 6), abs(mr.accelerations[0]) < 1e-9
    (0.01, True)
    """

    __slots__ = ("sections", "dt", "state", "_plan")

    def __init__(self, poles_re, poles_im, dt_s: float, state: ModelRatesState | None = None) -> None:
        k = 2.0 / dt_s
        sections = []
        for re, im in zip(poles_re, poles_im):
            if im < 0.0:
                continue
            if im == 0.0:
                a = -float(re)
                sections.append((a, 0.0, 0.0, k + a, -(k - a), 0.0))   # y (K+a) = y1 (K-a) + a (u+u1)
            else:
                b, c = -2.0 * float(re), float(re) * float(re) + float(im) * float(im)
                sections.append((c, 2.0 * c, c, k * k + b * k + c, -2.0 * k * k + 2.0 * c, k * k - b * k + c))
        self.sections = tuple(sections)
        # per section: whether it is first order (the branch of ``update``), then its coefficients
        self._plan = tuple((a2 == 0.0 and b2 == 0.0 and b1 == 0.0, b0, b1, b2, a0, a1, a2)
                           for b0, b1, b2, a0, a1, a2 in self.sections)
        self.dt = dt_s
        self.state = s = ModelRatesState() if state is None else state
        # per axis, per section: u1, u2, y1, y2
        s.memory[:] = [[[0.0, 0.0, 0.0, 0.0] for _ in sections] for _ in range(6)]

    def reset(self, rates=None) -> None:
        """At rest (or at steady ``rates``)."""
        s = self.state
        for i in range(6):
            v = 0.0 if rates is None else float(rates[i])
            for st in s.memory[i]:
                st[0] = st[1] = st[2] = st[3] = v
            s.rates[i] = v
            s.accelerations[i] = 0.0

    def update(self, reference_rates) -> list:
        """One servo tick with the reference's pose ``reference_rates``; returns ``rates``."""
        inv_dt = 1.0 / self.dt
        s = self.state
        rates, accelerations, state = s.rates, s.accelerations, s.memory
        plan = self._plan
        for i in range(6):
            u = reference_rates[i]
            for (first, b0, b1, b2, a0, a1, a2), st in zip(plan, state[i]):
                s0, s1, s2, s3 = st
                if first:                                      # first order: b0 = a
                    y = (b0 * (u + s0) - a1 * s2) / a0
                else:
                    y = (b0 * u + b1 * s0 + b2 * s1 - a1 * s2 - a2 * s3) / a0
                st[0], st[1], st[2], st[3] = u, s0, y, s2
                u = y
            accelerations[i] = (u - rates[i]) * inv_dt
            rates[i] = u
        return rates


def low_pass_gain(filter_s: float, period_s: float) -> float:
    """alpha of the first-order low-pass y += alpha (x - y) run every ``period_s`` [s] with the
    time constant ``filter_s`` [s]: 1 - exp(-period / filter), exact for an input held over the
    period; 1 (no filter) for ``filter_s`` = 0.

    Examples
    --------
    >>> round(low_pass_gain(0.1, 0.01), 6), low_pass_gain(0.0, 0.01)
    (0.095163, 1.0)
    """
    return 1.0 if filter_s <= 0.0 else 1.0 - math.exp(-period_s / filter_s)


@delegate("value")
class ContactGateFilter:
    """The contact Fx the contact gate compares: a first-order low-pass of each new plate sample
    (``[runtime] contact_filter_s`` at the force rate). The platform's LVDT-noise-driven
    vibration reaches the plate as the inertial force of the part in front of it, broadband around
    the legs' hydraulic resonance; a contact force is sustained. check-gains'
    ``coupled.plate_noise`` computes what the filter leaves of that noise (``dynamics.noise_path``).

    Parameters
    ----------
    filter_s
        The time constant [s] (0: each sample as it is).
    force_period_s
        The plate's sample period [s].

    Examples
    --------
    >>> g = ContactGateFilter(0.1, 0.01)
    >>> [round(g(0.01 * k, 10.0), 3) for k in range(1, 4)]       # a 10 N step, three samples
    [0.952, 1.813, 2.592]
    >>> round(g(0.03, 99.0), 3)                                  # the same sample again: no step
    2.592
    """

    __slots__ = ("alpha", "state")

    def __init__(self, filter_s: float, force_period_s: float, state: GateState | None = None) -> None:
        self.alpha = low_pass_gain(filter_s, force_period_s)
        self.state = GateState() if state is None else state
        self.reset()

    def reset(self) -> None:
        """Back to zero (the plate tared at rest)."""
        s = self.state
        s.value = 0.0
        s.stamp = math.nan

    def __call__(self, stamp_s: float, fx_n: float) -> float:
        """The filtered Fx [N] after the sample ``fx_n`` [N] stamped ``stamp_s`` [s] (a sample
        already seen, same stamp, does not step the filter; a non-finite one is skipped)."""
        s = self.state
        if stamp_s != s.stamp and fx_n - fx_n == 0.0:
            s.stamp = stamp_s
            s.value += self.alpha * (fx_n - s.value)
        return s.value


def anti_alias_poles(cutoff_hz: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(re, im) [rad/s] of the force plate's second-order Butterworth anti-aliasing low-pass at
    ``cutoff_hz`` [Hz] (``[sensors] force_filter_hz``): w e^(+-3j pi/4); none for 0. As
    :class:`ModelRates` poles they filter what passes through it (the simulated plate, and the
    runtime's model of the inertia it reads, by the same Tustin sections).

    Examples
    --------
    >>> re, im = anti_alias_poles(40.0)
    >>> round(re[0], 3), round(im[1], 3), anti_alias_poles(0.0)
    (-177.715, 177.715, ((), ()))
    """
    if cutoff_hz <= 0.0:
        return (), ()
    a = 2.0 * math.pi * cutoff_hz / math.sqrt(2.0)
    return (-a, -a), (-a, a)
