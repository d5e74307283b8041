"""Contact stability of position-based impedance control, three verdicts (paper §4.2).

One Cartesian axis: target impedance G_d(s) = m_d s^2 + b_d s + k_d (eq. 45), environment
G_e(s) = m_e s^2 + b_e s + k_e (eq. 48, corrected: f = m_e p'' + b_e p' + k_e p, p = x - x_e),
position servo x = G_p(s) x_c with x_c = x_d + (f_r - f)/G_d. While in contact,

    p = H(s) (x_d - x_e),    H(s) = G_p G_d / (G_d + G_p G_e),

and for the ideal servo of the paper (G_p = 1) H = G_d / (G_d + G_e).

Verdicts:

1. **eq. 54 bound**: zeta_d = b_d / (2 sqrt(m_d k_d)) >= (sqrt(1 + kappa) - 1)/2, kappa = k_e/k_d
   (erratum, docs/errata.md: the paper's zeta-tilde is zeta_d).
2. **eq. 53 frequency-domain condition** Re{H(jw)} >= 0 for all w >= 0 (ideal servo). The
   numerator of Re{G_d/(G_d + G_e)} at s = jw is a quadratic in y = w^2,

       N(y) = m_d (m_d + m_e) y^2 - [m_d (k_d + k_e) + k_d (m_d + m_e) - b_d (b_d + b_e)] y + k_d (k_d + k_e),

   so the condition is exact without a grid: N >= 0 on y >= 0. For a pure spring it reduces
   to the eq. 54 bound exactly; with damping to b_d (b_d + b_e) >= m_d k_d (sqrt(1+kappa) - 1)^2,
   which the bound implies but does not equal; with mass, the bound no longer implies it.
   The 200-point frequency grid is kept as a cross-check (and for G_p of higher order).
3. **time-domain contact check** (eq. 52): the end-effector rests on the surface (p = 0) when
   the desired position steps into it; contact holds if p(t) stays >= 0 for all t > 0. For the
   ideal servo the minimum of p(t) is found exactly from the extrema of the second-order
   response; for the hydraulic three-state servo from the exact partial-fraction step response
   of H(s) on a fine grid, together with the closed loop's asymptotic stability.

Everything is vectorised over environments (numpy broadcasting).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ...numerics import lti
from ...numerics.integrate import rk4_step
from . import servo_contact as sc
from .servo_contact import CONTACT_TOLERANCE  # noqa: F401 - one tolerance for every contact verdict

Array = npt.NDArray[np.float64]

GRID_POINTS = 200


def zeta_d(m_d, b_d, k_d):
    """Target damping ratio zeta_d = b_d / (2 sqrt(m_d k_d)) (eq. 54)."""
    return np.asarray(b_d) / (2.0 * np.sqrt(np.asarray(m_d) * np.asarray(k_d)))


def eq54_min_zeta(k_e, k_d):
    """Least zeta_d the eq. 54 bound allows: (sqrt(1 + k_e/k_d) - 1)/2."""
    return 0.5 * (np.sqrt(1.0 + np.asarray(k_e) / np.asarray(k_d)) - 1.0)


def eq54_min_damping(m_d, k_d, k_e):
    """Least b_d [N s/m] the eq. 54 bound allows: sqrt(m_d k_d) (sqrt(1 + kappa) - 1)."""
    return 2.0 * np.sqrt(np.asarray(m_d) * np.asarray(k_d)) * eq54_min_zeta(k_e, k_d)


def eq54_ok(m_d, b_d, k_d, k_e):
    """The eq. 54 verdict, elementwise."""
    return zeta_d(m_d, b_d, k_d) >= eq54_min_zeta(k_e, k_d)


def passivity_quadratic(m_d, b_d, k_d, k_e, b_e=0.0, m_e=0.0):
    """Coefficients (a, b, c) of N(y) = a y^2 - b y + c, the numerator of Re{G_d/(G_d+G_e)}(jw)
    with y = w^2 (module docstring)."""
    m_d, b_d, k_d = (np.asarray(v, dtype=float) for v in (m_d, b_d, k_d))
    k_e, b_e, m_e = (np.asarray(v, dtype=float) for v in (k_e, b_e, m_e))
    a = m_d * (m_d + m_e)
    b = m_d * (k_d + k_e) + k_d * (m_d + m_e) - b_d * (b_d + b_e)
    c = k_d * (k_d + k_e)
    return a, b, c


def frequency_margin(m_d, b_d, k_d, k_e, b_e=0.0, m_e=0.0):
    """Exact min over y >= 0 of N(y)/N(0) (dimensionless): 1 when N is increasing, else
    1 - b^2/(4ac). The eq. 53 condition holds iff it is >= 0."""
    a, b, c = passivity_quadratic(m_d, b_d, k_d, k_e, b_e, m_e)
    with np.errstate(divide="ignore", invalid="ignore"):
        interior = 1.0 - b * b / (4.0 * a * c)
    return np.where(b <= 0.0, 1.0, interior)


def frequency_ok(m_d, b_d, k_d, k_e, b_e=0.0, m_e=0.0):
    """The exact eq. 53 verdict, elementwise."""
    return frequency_margin(m_d, b_d, k_d, k_e, b_e, m_e) >= 0.0


def frequency_grid(m_d, k_d, k_e, m_e=0.0, n: int = GRID_POINTS) -> Array:
    """Per-environment log grid [rad/s], 1e-2 to 1e2 times sqrt((k_d+k_e)/(m_d+m_e)); shape (..., n)."""
    w0 = np.sqrt((np.asarray(k_d) + np.asarray(k_e)) / (np.asarray(m_d) + np.asarray(m_e)))
    return w0[..., None] * np.geomspace(1e-2, 1e2, n)


def real_part_on_grid(m_d, b_d, k_d, k_e, b_e=0.0, m_e=0.0, n: int = GRID_POINTS):
    """Re{G_d/(G_d+G_e)}(jw) on :func:`frequency_grid`; returns (w, re), both shape (..., n)."""
    m_d, b_d, k_d, k_e, b_e, m_e = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in
                                                        (m_d, b_d, k_d, k_e, b_e, m_e)))
    w = frequency_grid(m_d, k_d, k_e, m_e, n)
    y = w * w
    a = k_d[..., None] - m_d[..., None] * y
    bb = b_d[..., None] * w
    c = k_e[..., None] - m_e[..., None] * y
    d = b_e[..., None] * w
    re = (a * (a + c) + bb * (bb + d)) / ((a + c) ** 2 + (bb + d) ** 2)
    return w, re


def frequency_ok_grid(m_d, b_d, k_d, k_e, b_e=0.0, m_e=0.0, n: int = GRID_POINTS):
    """The eq. 53 verdict on an n-point grid (a cross-check; it can miss a narrow dip)."""
    _, re = real_part_on_grid(m_d, b_d, k_d, k_e, b_e, m_e, n)
    return np.min(re, axis=-1) >= 0.0


def contact_min_ideal(m_d, b_d, k_d, k_e, b_e=0.0, m_e=0.0):
    """Exact min over t > 0 of p(t)/dx for a step dx of x_d into the surface, ideal servo.

    H(s) = N(s)/D(s) with N = m_d s^2 + b_d s + k_d and D = M s^2 + B s + K (M = m_d + m_e,
    B = b_d + b_e, K = k_d + k_e). The step response jumps to m_d/M at t = 0+, then
    y(t) = m_d/M + sum_i c_i (exp(p_i t) - 1)/p_i with c_i the impulse-response residues of
    (N - (m_d/M) D)/D. Its extrema are the zeros of the impulse response; their deviations from
    y(inf) = k_d/K shrink, so the minimum over t > 0 is the least of y(0+), the first two
    extrema, and y(inf) (for real poles: the single extremum, if any).
    """
    m_d, b_d, k_d, k_e, b_e, m_e = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in
                                                        (m_d, b_d, k_d, k_e, b_e, m_e)))
    M, B, K = m_d + m_e, b_d + b_e, k_d + k_e
    y0 = m_d / M
    r1 = b_d - y0 * B
    r0 = k_d - y0 * K
    disc = (B * B - 4.0 * M * K).astype(complex)
    sq = np.sqrt(disc)
    # keep the two poles apart at critical damping (relative 1e-7 nudge; y is continuous there)
    tiny = np.abs(sq) < 1e-7 * B
    sq = np.where(tiny, 1e-7 * B + 0j, sq)
    p1 = (-B + sq) / (2.0 * M)
    p2 = (-B - sq) / (2.0 * M)
    c1 = (r1 * p1 + r0) / (M * (p1 - p2))
    c2 = (r1 * p2 + r0) / (M * (p2 - p1))

    def y_at(t):
        return (y0 + c1 * (np.exp(p1 * t) - 1.0) / p1 + c2 * (np.exp(p2 * t) - 1.0) / p2).real

    best = np.minimum(y0, k_d / K)
    under = np.abs(p1.imag) > 0
    # underdamped: h(t) = 2|c1| e^{sigma t} cos(omega t + arg c1); zeros at omega t = pi/2 - arg c1 + k pi
    omega = np.abs(p1.imag)
    with np.errstate(divide="ignore", invalid="ignore"):
        phase = np.angle(np.where(p1.imag >= 0, c1, c2))
        t_first = np.mod(np.pi / 2.0 - phase, np.pi) / np.where(under, omega, 1.0)
        for k in range(3):
            t_k = t_first + k * np.pi / np.where(under, omega, 1.0)
            yk = np.where(under & (t_k > 0), y_at(np.where(under, t_k, 0.0)), np.inf)
            best = np.minimum(best, yk)
        # overdamped: c1 e^{p1 t} + c2 e^{p2 t} = 0 at t = ln(-c2/c1)/(p1 - p2)
        ratio = (-c2 / c1).real
        t_star = np.log(np.where(ratio > 0, ratio, 1.0)) / (p1 - p2).real
        ok_t = (~under) & (ratio > 0) & (t_star > 0) & np.isfinite(t_star)
        y_star = np.where(ok_t, y_at(np.where(ok_t, t_star, 0.0)), np.inf)
    return np.minimum(best, y_star)


def contact_ok_ideal(m_d, b_d, k_d, k_e, b_e=0.0, m_e=0.0):
    """Time-domain contact verdict (eq. 52), ideal servo."""
    return contact_min_ideal(m_d, b_d, k_d, k_e, b_e, m_e) >= -CONTACT_TOLERANCE


@dataclass(frozen=True)
class ServoTF:
    """A position servo x = (num/den) x_c (descending powers), e.g. the three-state closed loop."""

    num: Array
    den: Array

    @classmethod
    def three_state(cls, omega_h_rad_s: float, zeta_h: float, k_sh: float, k_df: float,
                    k_vf: float, k_af: float) -> "ServoTF":
        """The closed loop r -> l of eq. 37 from the plant model and the gains (eq. 39)."""
        w2 = omega_h_rad_s**2
        return cls(np.array([k_df * k_sh * w2]),
                   np.array([1.0, 2 * zeta_h * omega_h_rad_s + k_af * k_sh * w2,
                             w2 + k_vf * k_sh * w2, k_df * k_sh * w2]))

    @classmethod
    def butterworth3(cls, omega_nc_rad_s: float) -> "ServoTF":
        """The three-state closed loop of eq. 41: w^3 / (s^3 + 2 w s^2 + 2 w^2 s + w^3)."""
        w = omega_nc_rad_s
        return cls(np.array([w**3]), np.array([1.0, 2 * w, 2 * w * w, w**3]))


def servo_contact_tf(servo: ServoTF, m_d: float, b_d: float, k_d: float, k_e: float,
                     b_e: float = 0.0, m_e: float = 0.0) -> tuple[Array, Array]:
    """H(s) = G_p G_d / (G_d + G_p G_e) = N_p G_d / (G_d D_p + N_p G_e)."""
    gd = np.array([m_d, b_d, k_d])
    ge = np.array([m_e, b_e, k_e])
    num = np.convolve(servo.num, gd)
    a, b = np.convolve(gd, servo.den), np.convolve(servo.num, ge)
    den = np.zeros(max(len(a), len(b)))
    den[len(den) - len(a):] += a
    den[len(den) - len(b):] += b
    return num, np.trim_zeros(den, "f")


@dataclass(frozen=True)
class ServoContact:
    """Contact verdict with a real servo for one environment."""

    stable: bool
    min_penetration: float
    """least p(t)/dx after the first swing (negative: contact lost); see :func:`contact_servo`."""
    t_s: Array
    penetration: Array


def contact_servo(servo: ServoTF, m_d: float, b_d: float, k_d: float, k_e: float,
                  b_e: float = 0.0, m_e: float = 0.0, *, with_series: bool = False) -> ServoContact:
    """Step of x_d into the surface through a real servo, from the closed-form step response
    (one case of :func:`.servo_contact.contact_margins`, which does many at once).

    p starts at 0 and rises (the servo is strictly proper). The margin is the least p(t) after
    the first swing (the first extremum past half the final value), found exactly at the
    response's extrema -- p(inf) if the approach is monotone; a dip below zero before then is
    reported instead. ``with_series`` also returns p(t) on the grid that brackets the extrema.
    """
    stable, margin = sc.contact_margins(servo, m_d, b_d, k_d, k_e, b_e, m_e)
    t = y = np.zeros(0)
    if with_series and stable:
        num, den = servo_contact_tf(servo, m_d, b_d, k_d, k_e, b_e, m_e)
        modal = lti.ModalStep.from_tf(num, den)
        t = modal.grid() if modal is not None else np.linspace(0.0, 12.0 / float(np.min(-np.roots(den).real)), 40001)
        y = lti.tf_step_response(num, den, t)
    return ServoContact(bool(stable), float(margin), t, y)


def contact_ok_servo(servo: ServoTF, m_d, b_d, k_d, k_e, b_e=0.0, m_e=0.0) -> Array:
    """Time-domain contact verdict through a real servo, for each environment (vectorised)."""
    return sc.contact_ok(servo, m_d, b_d, k_d, k_e, b_e, m_e)


def simulate_contact_step(m_d: float, b_d: float, k_d: float, k_e: float, b_e: float = 0.0,
                          m_e: float = 0.0, *, servo: ServoTF | None = None, dt: float,
                          t_end: float) -> tuple[Array, Array]:
    """Direct simulation of the same step (fixed-step RK4), an independent check of the
    analytic verdicts: returns (t, p/dx), stopping at the first loss of contact.

    States: the impedance filter z (x_c = x_d + z, m_d z'' + b_d z' + k_d z = -f) and, with a
    servo, the servo's controllable canonical states driven by x_c. Before the step x_d = x_e,
    z = 0 and the end-effector rests on the surface. The environment acts only while p > 0
    (eq. 55).
    """
    dx = 1.0
    if servo is None:
        def accel(z, zd):
            # ideal servo: x = x_d + z, so p = dx + z, p' = z', p'' = z''
            p = dx + z
            if p <= 0.0:
                return (-b_d * zd - k_d * z) / m_d
            return (-b_d * zd - k_d * z - b_e * zd - k_e * p) / (m_d + m_e)

        def f(state):
            z, zd = state
            return np.array([zd, accel(z, zd)])

        # before the step x_d = x_e and z = 0 (touching, at rest, no force). The ideal servo
        # jumps x to x_d: the environment mass and damper answer with impulses, and the impulse
        # balance (M z' + B z + ... integrated across t = 0) gives z(0+) = -(m_e/M) dx and
        # z'(0+) = (b_d - (m_d/M) B)/M dx with M = m_d + m_e, B = b_d + b_e.
        mm, bb = m_d + m_e, b_d + b_e
        state = np.array([-m_e / mm * dx, (b_d - m_d / mm * bb) / mm * dx])

        def penetration(state):
            return dx + state[0]
    else:
        a, b, c, _ = lti.companion(servo.num, servo.den)
        n = a.shape[0]
        cv = c[0]
        # output x = c q, x' = c A q (relative degree >= 2), x'' = c A^2 q + c A b u
        ca, ca2, cab = cv @ a, cv @ a @ a, float(cv @ a @ b[:, 0])

        def f(state):
            q, z, zd = state[:n], state[n], state[n + 1]
            u = dx + z
            p, pd = cv @ q, ca @ q
            # with contact, f = m_e p'' + b_e p' + k_e p and p'' = ca2 q + cab u (explicit)
            force = (m_e * (ca2 @ q + cab * u) + b_e * pd + k_e * p) if p > 0.0 else 0.0
            return np.concatenate([a @ q + b[:, 0] * u, [zd, (-b_d * zd - k_d * z - force) / m_d]])

        state = np.zeros(n + 2)  # servo at rest at x = x_e, filter z = 0: x_c jumps to x_d

        def penetration(state):
            return float(cv @ state[:n])

    steps = int(math.ceil(t_end / dt))
    ts = [0.0]
    ps = [penetration(state)]
    for i in range(steps):
        state, _ = rk4_step(f, state, dt)
        ts.append((i + 1) * dt)
        ps.append(penetration(state))
        if ps[-1] < 0.0 and i > 2:
            break
    return np.array(ts), np.array(ps)
