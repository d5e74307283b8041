"""Three-state (position, velocity, acceleration) feedback placed against the ideal
third-order response (paper eqs. 35-43, eq. 43 corrected), with its own evidence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ...numerics import lti
from ...plant.file import Plant
from ...laws.hydraulic.servo import ServoModel

Array = npt.NDArray[np.float64]


def three_state_gains(servo: ServoModel, omega_nc_rad_s: float) -> tuple[float, float, float]:
    """Gains (k_df [V/m], k_vf [V/(m/s)], k_af [V/(m/s^2)]) matching eq. 42.

    Matching s^3 + (2 z w + k_af k w^2) s^2 + (w^2 + k_vf k w^2) s + k_df k w^2 (eq. 39, with
    w = omega_h, z = zeta_h, k = k_sh) to s^3 + 2 w_nc s^2 + 2 w_nc^2 s + w_nc^3 (eq. 42):

        k_df = w_nc^3 / (k w^2)
        k_vf = (2 w_nc^2 - w^2) / (k w^2)
        k_af = 2 (w_nc - z w) / (k w^2)

    Notes
    -----
    erratum to eq. 43 (docs/errata.md): its first line reads ``2 w_nc = 2 z w + k_df k w^2``; the s^2
    coefficient of eq. 39 holds k_af, so the correct line is ``2 w_nc = 2 z w + k_af k w^2``.
    k_vf < 0 below w_nc = w/sqrt(2) and k_af < 0 below w_nc = z w: legal, reported as notes.
    """
    w, z, k = servo.omega_h_rad_s, servo.zeta_h, servo.k_sh
    den = k * w * w
    return (omega_nc_rad_s**3 / den, (2.0 * omega_nc_rad_s**2 - w * w) / den,
            2.0 * (omega_nc_rad_s - z * w) / den)


def butterworth3_poles(omega_nc_rad_s: float) -> npt.NDArray[np.complex128]:
    """Roots of s^3 + 2w s^2 + 2w^2 s + w^3 = (s + w)(s^2 + w s + w^2): -w and w e^(+-j 2pi/3)."""
    w = omega_nc_rad_s
    return np.array([-w, w * complex(-0.5, math.sqrt(3) / 2), w * complex(-0.5, -math.sqrt(3) / 2)])


def closed_loop_matrices(servo: ServoModel, gains: tuple[float, float, float]
                         ) -> tuple[Array, Array, Array, Array]:
    """(A - B K_f, B k_df, C_g, 0) of eq. 37: reference r [m] to position l [m]."""
    k = np.array([gains])
    a = servo.a_matrix - servo.b_matrix @ k
    return a, servo.b_matrix * gains[0], servo.c_matrix, np.zeros((1, 1))


def sort_poles(p: npt.NDArray[np.complex128]) -> npt.NDArray[np.complex128]:
    """Poles in a stable order: by real part, then imaginary part."""
    return np.array(sorted(p, key=lambda z: (round(z.real, 9), z.imag)))


@dataclass(frozen=True, kw_only=True)
class ThreeStateDesign:
    """A three-state design and the evidence that it is what was asked.

    Attributes
    ----------
    servo
        The plant model it was designed on.
    omega_nc_rad_s
        Requested integrated frequency of eq. 41 [rad/s].
    k_df, k_vf, k_af
        Gains [V/m], [V/(m/s)], [V/(m/s^2)].
    requested_poles, poles
        Butterworth poles asked for, and eig(A - B K_f) recomputed [rad/s].
    characteristic
        (a2, a1, a0) of the closed-loop characteristic polynomial recomputed from A - B K_f.
    routh_stable
        Full Routh-Hurwitz verdict (erratum to eq. 40 (docs/errata.md)).
    bandwidth_rad_s
        -3 dB bandwidth of r -> l, found numerically [rad/s].
    overshoot_pct, rise_time_s, settling_time_s
        Unit-step figures (10-90 % rise, 2 % settling).
    peak_command_v
        Largest |u| over the step response for the stated reference step [V].
    reference_step_m
        That step [m].
    valve_loop_poles, valve_loop_min_damping
        Closed-loop poles with the valve's second-order dynamics included, and their least
        damping ratio (the check eq. 25's ideal valve cannot make).
    notes, violations
        Legal-but-noteworthy facts, and reasons the rig cannot deliver the request.
    """

    servo: ServoModel
    omega_nc_rad_s: float
    k_df: float
    k_vf: float
    k_af: float
    requested_poles: npt.NDArray[np.complex128]
    poles: npt.NDArray[np.complex128]
    characteristic: tuple[float, float, float]
    routh_stable: bool
    bandwidth_rad_s: float
    overshoot_pct: float
    rise_time_s: float
    settling_time_s: float
    peak_command_v: float
    reference_step_m: float
    valve_loop_poles: npt.NDArray[np.complex128]
    valve_loop_min_damping: float
    notes: tuple[str, ...] = field(default=())
    violations: tuple[str, ...] = field(default=())

    @property
    def gains(self) -> tuple[float, float, float]:
        return (self.k_df, self.k_vf, self.k_af)

    def closed_loop(self) -> tuple[Array, Array, Array, Array]:
        return closed_loop_matrices(self.servo, self.gains)


def step_horizon_s(poles: npt.NDArray[np.complex128]) -> float:
    """A step-response horizon [s] long enough to settle: 12 time constants of the slowest pole."""
    slow = float(np.min(np.abs(poles.real)))
    return 12.0 / slow if slow > 0 else 1.0


@dataclass(frozen=True, kw_only=True)
class RigLimits:
    """What the rig allows a design to ask (from the plant file's valve and design sections)."""

    reference_step_m: float
    input_max_v: float
    valve_natural_frequency_rad_s: float
    valve_damping_ratio: float
    max_valve_bandwidth_fraction: float
    min_valve_loop_damping: float

    @classmethod
    def from_plant(cls, plant: Plant) -> "RigLimits":
        return cls(reference_step_m=plant.design.reference_step_m,
                   input_max_v=plant.valve.input_max_v,
                   valve_natural_frequency_rad_s=2.0 * math.pi * plant.valve.natural_frequency_hz,
                   valve_damping_ratio=plant.valve.damping_ratio,
                   max_valve_bandwidth_fraction=plant.design.max_valve_bandwidth_fraction,
                   min_valve_loop_damping=plant.design.min_valve_loop_damping)


def valve_loop_matrix(servo: ServoModel, gains: tuple[float, float, float], *,
                      valve_natural_frequency_rad_s: float, valve_damping_ratio: float) -> Array:
    """Closed-loop state matrix with the servo valve's second-order dynamics in the loop.

    States [l, v, a, y, y_dot] with y = x_v / k_sv the spool position in volts:
    a_dot = w_h^2 k_sh y - w_h^2 v - 2 z_h w_h a,  y_ddot = w_v^2 (u - y) - 2 z_v w_v y_dot,
    u = -K_f [l, v, a]. Eq. 25 assumes an ideal valve (y = u); the paper notes that the valve
    limits what three-state feedback can reach, and this matrix is how that is checked.
    """
    w, z, k = servo.omega_h_rad_s, servo.zeta_h, servo.k_sh
    wv, zv = valve_natural_frequency_rad_s, valve_damping_ratio
    a = np.zeros((5, 5))
    a[0, 1] = a[1, 2] = a[3, 4] = 1.0
    a[2, 1], a[2, 2], a[2, 3] = -w * w, -2.0 * z * w, w * w * k
    a[4, 3], a[4, 4] = -wv * wv, -2.0 * zv * wv
    a[4, :3] -= wv * wv * np.asarray(gains)
    return a


def min_damping(poles: npt.NDArray[np.complex128]) -> float:
    """Least damping ratio -Re(p)/|p| over the poles (negative when one is unstable)."""
    return float(np.min(-poles.real / np.abs(poles)))


def _peak_command_v(servo: ServoModel, gains: tuple[float, float, float], reference_step_m: float) -> float:
    """Largest |u| [V] over the step response for a reference step (exact extrema)."""
    a, b, _, _ = closed_loop_matrices(servo, gains)
    # valve command u = k_df r - K_f g for a step r: output matrix -K_f, feedthrough k_df
    c, d = -np.array([gains]), np.array([[gains[0]]])
    m = lti.ModalStep.from_ss(a, b, c, d)
    if m is None:  # pragma: no cover - defective closed loop (repeated poles)
        t = np.linspace(0.0, step_horizon_s(np.linalg.eigvals(a)), 20001)
        return float(np.max(np.abs(lti.step_response(a, b, c, d, t)))) * reference_step_m
    return max(abs(m.maximum()), abs(m.minimum())) * reference_step_m


def place_three_state(servo: ServoModel, *, omega_nc_rad_s: float,
                      limits: RigLimits) -> ThreeStateDesign:
    """Three-state gains matching s^3 + 2w s^2 + 2w^2 s + w^3 (paper eqs. 39-43, corrected).

    The result carries the achieved poles (eig of A - B K_f, not the formula), the Routh
    verdict, bandwidth and step figures, and the reasons (in numbers) the rig cannot deliver
    it, if any: omega_nc above ``max_valve_bandwidth_fraction`` of the valve's natural
    frequency; a closed loop that, with the valve's own dynamics included, has a pole damped
    less than ``min_valve_loop_damping``; or a valve command beyond +-u_max for the stated
    reference step.
    """
    gains = three_state_gains(servo, omega_nc_rad_s)
    a, b, c, d = closed_loop_matrices(servo, gains)
    poles = sort_poles(np.linalg.eigvals(a))
    a2, a1, a0 = (-a[2, 2], -a[2, 1], -a[2, 0])  # companion form: last row is -[a0, a1, a2]
    stable = lti.routh_third_order(a2, a1, a0)
    bw = lti.bandwidth(a, b, c, d)
    modal = lti.ModalStep.from_ss(a, b, c, d)
    if modal is not None:
        metrics = modal.metrics()
    else:  # pragma: no cover - defective closed loop (repeated poles): sampled figures
        t = np.linspace(0.0, step_horizon_s(poles), 20001)
        metrics = lti.step_metrics(t, lti.step_response(a, b, c, d, t), 1.0)
    peak_u = _peak_command_v(servo, gains, limits.reference_step_m)
    vl_poles = sort_poles(np.linalg.eigvals(valve_loop_matrix(
        servo, gains, valve_natural_frequency_rad_s=limits.valve_natural_frequency_rad_s,
        valve_damping_ratio=limits.valve_damping_ratio)))
    vl_damping = min_damping(vl_poles)
    notes = []
    w_h = servo.omega_h_rad_s
    if gains[1] < 0:
        notes.append(f"k_vf = {gains[1]:.4g} V/(m/s) < 0 because omega_nc = {omega_nc_rad_s:.4g} rad/s "
                     f"< omega_h/sqrt(2) = {w_h / math.sqrt(2):.4g} rad/s (positive velocity feedback; legal)")
    if gains[2] < 0:
        notes.append(f"k_af = {gains[2]:.4g} V/(m/s^2) < 0 because omega_nc = {omega_nc_rad_s:.4g} rad/s "
                     f"< zeta_h omega_h = {servo.zeta_h * w_h:.4g} rad/s (positive acceleration feedback; legal)")
    violations = []
    w_limit = limits.max_valve_bandwidth_fraction * limits.valve_natural_frequency_rad_s
    if omega_nc_rad_s > w_limit:
        violations.append(
            f"omega_nc = {omega_nc_rad_s:.4g} rad/s exceeds {limits.max_valve_bandwidth_fraction:g} x the "
            f"valve's natural frequency = {w_limit:.4g} rad/s")
    if vl_damping < limits.min_valve_loop_damping:
        worst = vl_poles[int(np.argmin(-vl_poles.real / np.abs(vl_poles)))]
        violations.append(
            f"with the valve's dynamics in the loop the least-damped pole {worst.real:.4g}"
            f"{worst.imag:+.4g}j rad/s has damping {vl_damping:.3g}, below design.min_valve_loop_damping "
            f"= {limits.min_valve_loop_damping:g}")
    if peak_u > limits.input_max_v:
        violations.append(
            f"a {limits.reference_step_m * 1e3:g} mm reference step needs a valve command of {peak_u:.4g} V, "
            f"beyond the input range +-{limits.input_max_v:g} V")
    if not stable:
        violations.append(f"closed loop is not Routh-Hurwitz stable (a2 = {a2:.4g}, a1 = {a1:.4g}, a0 = {a0:.4g})")
    return ThreeStateDesign(
        servo=servo, omega_nc_rad_s=omega_nc_rad_s, k_df=gains[0], k_vf=gains[1], k_af=gains[2],
        requested_poles=sort_poles(butterworth3_poles(omega_nc_rad_s)), poles=poles,
        characteristic=(a2, a1, a0), routh_stable=stable, bandwidth_rad_s=bw,
        overshoot_pct=metrics.overshoot_pct, rise_time_s=metrics.rise_time_s,
        settling_time_s=metrics.settling_time_s, peak_command_v=peak_u,
        reference_step_m=limits.reference_step_m, valve_loop_poles=vl_poles,
        valve_loop_min_damping=vl_damping, notes=tuple(notes), violations=tuple(violations))


def max_feasible_omega_nc(servo: ServoModel, limits: RigLimits) -> tuple[float, str]:
    """The widest omega_nc [rad/s] the rig allows, and which limit binds.

    The valve-bandwidth limit is explicit; for the valve-loop damping and the input range the
    top edge of the feasible set is found on a 200-point log grid and refined by bisection.
    """
    w_valve = limits.max_valve_bandwidth_fraction * limits.valve_natural_frequency_rad_s

    def damping_ok(w: float) -> bool:
        g = three_state_gains(servo, w)
        p = np.linalg.eigvals(valve_loop_matrix(
            servo, g, valve_natural_frequency_rad_s=limits.valve_natural_frequency_rad_s,
            valve_damping_ratio=limits.valve_damping_ratio))
        return min_damping(p) >= limits.min_valve_loop_damping

    def command_ok(w: float) -> bool:
        return _peak_command_v(servo, three_state_gains(servo, w), limits.reference_step_m) <= limits.input_max_v

    def largest(ok) -> float:
        # top of the feasible set: a log grid from 0.05 omega_h finds the largest feasible
        # grid point, bisection refines the edge above it (relative tolerance 1e-6)
        grid = np.geomspace(0.05 * servo.omega_h_rad_s, w_valve, 200)
        lo = next((w for w in grid[::-1] if ok(w)), None)     # the largest: searched from the top
        if lo is None:
            return 0.0
        if lo >= w_valve:
            return w_valve
        hi = grid[int(np.searchsorted(grid, lo)) + 1]
        while hi - lo > 1e-6 * hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if ok(mid) else (lo, mid)
        return float(lo)

    candidates = [(w_valve, "valve bandwidth fraction"), (largest(damping_ok), "valve-loop damping"),
                  (largest(command_ok), "input range")]
    return min(candidates, key=lambda c: c[0])


def design_from_plant(plant: Plant, servo: ServoModel, omega_nc_rad_s: float) -> ThreeStateDesign:
    """:func:`place_three_state` with the plant file's limits."""
    return place_three_state(servo, omega_nc_rad_s=omega_nc_rad_s, limits=RigLimits.from_plant(plant))
