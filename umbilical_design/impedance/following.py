"""Following verdicts: what the target impedance costs when the port moves (issue 14; paper
§5.2-5.3; DESIGN.md erratum on eq. 45's X_d', X_d'').

One axis, a port moving at speed v with acceleration a (steady: the errors below are constant),
the target impedance of eq. 45 with the runtime's port tracker (``impedance.port_motion``)::

    m_d (x'' - X_d'') + b_d (x' - X_d') + k_d (x - X_d) = f_r - f,   f = k_e (x - p)

With the feedforward (the runtime since issue 14) X_d' is the tracker's speed and X_d the
tracked port (lateral) or eq. 80's x_e~ + f_r/k_e~ with x_e~ advanced at the tracker's speed
(insertion axis); X_d'' is not estimated. Without it (``feedforward=False``: the runtime before
issue 14) X_d' = X_d'' = 0 and X_d is the last vision sample (lateral) or the estimator alone.
Writing the residual drive

    D = m_d e_a + b_d e_v + k_d e_p

(e_a, e_v, e_p: acceleration, speed and set-point errors, true minus what the law uses), the
steady offset from the static contact is delta = -D / (k_d + k_e), so

- lateral axes (y, z; f_r = 0): the following lag is D / k_d with no lateral contact (the pin
  in its clearance: the largest), the force needed to follow k_e D / (k_d + k_e) at the stiffest
  k_e (the largest; -> D as k_e >> k_d: the issue's b_d v);
- the insertion axis x (port receding at v): the contact force is f_r - k_e D / (k_d + k_e),
  contact is kept while that stays above the estimator's contact gate at the stiffest k_e
  (the worst), and f_r + k_e |D| / (k_d + k_e) must stay within the force budget (a port
  approaching at v); the lag is |D| / (k_d + k_e_min).

The errors: with the feedforward, e_v and e_p are the tracker's at the oldest age a vision
sample reaches (latency + one period: :func:`~.port_motion.tracker_errors`), e_a = a, and on x
e_p is the estimator's lag e_v / gamma2 (eq. 79 linearised at k_e~ = k_e: x_e~' = gamma2
(x_e - x_e~) + v^, gamma1's share neglected -- tested against the single-axis simulation);
without it e_v = v, e_a = a, e_p = v (latency + period) + a (latency + period)^2 / 2 laterally
and v / gamma2 on x.
Each figure is linear in b_d, so the largest b_d that follows is closed-form
(:func:`damping_ceiling`); contact stability sets the least (``impedance.check``), and
``--suggest`` needs the two to meet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from .port_motion import tracker_errors

__all__ = ["FollowingCase", "AxisFollowing", "follow_axis", "damping_ceiling", "residual_errors",
           "AXIS_CRITERIA"]

AXIS_CRITERIA = {
    "x": ("contact", "contact kept while the port recedes", "force budget"),
    "y": ("contact", "following lag", "force budget"),
    "z": ("contact", "following lag", "force budget"),
    "roll": ("contact",), "pitch": ("contact",), "yaw": ("contact",),
}
"""What each axis is designed for: its job in the docking (the gain file stores it)."""


@dataclass(frozen=True, kw_only=True)
class FollowingCase:
    """The port's motion and the limits the following is judged against (SI).

    speed, accel: per axis (x, y, z, roll, pitch, yaw) [m/s | rad/s], [m/s^2 | rad/s^2];
    vision_period_s and vision_latency_s: the tracker's sample period and the samples' age on
    arrival [s]; theta: its discount; gamma2: the estimator's [1/s]; contact_gate_n: the least
    force that keeps the estimator running [N]; force_budget_n [N]; lag_limit_m [m] (§5.3's 7 mm
    near the port); feedforward: eq. 45 with the port's motion (the runtime since issue 14).
    """

    speed: tuple[float, ...]
    accel: tuple[float, ...]
    vision_period_s: float
    vision_latency_s: float
    theta: float
    gamma2: float
    contact_gate_n: float
    force_budget_n: float
    lag_limit_m: float
    feedforward: bool = True

    @classmethod
    def from_plant(cls, plant: Any, *, speed=None, accel=None, force_budget_n=None,
                   feedforward: bool = True) -> "FollowingCase":
        """The case of a plant's ``[following]``, ``[rates]``, ``[adaptive]``, ``[limits]``
        (speed, accel, budget overridable)."""
        f = plant.following
        return cls(speed=tuple(f.port_speed_m_s if speed is None else speed),
                   accel=tuple(f.port_accel_m_s2 if accel is None else accel),
                   vision_period_s=1.0 / plant.rates.vision_hz, vision_latency_s=f.vision_latency_s,
                   theta=f.tracker_discount, gamma2=plant.adaptive.gamma2,
                   contact_gate_n=plant.adaptive.contact_gate_n,
                   force_budget_n=f.force_budget_n if force_budget_n is None else force_budget_n,
                   lag_limit_m=plant.limits.tracking_error_near_m, feedforward=feedforward)

    def to_json(self) -> dict[str, Any]:
        return {"port_speed": list(self.speed), "port_accel": list(self.accel),
                "vision_period_s": self.vision_period_s, "vision_latency_s": self.vision_latency_s,
                "tracker_discount": self.theta, "gamma2_1_per_s": self.gamma2,
                "contact_gate_n": self.contact_gate_n, "force_budget_n": self.force_budget_n,
                "lag_limit_m": self.lag_limit_m, "feedforward": self.feedforward}


def residual_errors(case: FollowingCase, n: int) -> tuple[float, float, float]:
    """(e_a, e_v, e_p) of axis ``n`` (0 = x) for ``case`` (module docstring)."""
    v, a = case.speed[n], case.accel[n]
    age = case.vision_latency_s + case.vision_period_s
    if case.feedforward:
        e_p, e_v = tracker_errors(a, case.vision_period_s, age, case.theta)
        if n == 0:
            e_p = e_v / case.gamma2
        return a, e_v, e_p
    e_p = v / case.gamma2 if n == 0 else v * age + 0.5 * a * age * age
    return a, v, e_p


@dataclass(frozen=True)
class AxisFollowing:
    """The following figures of one axis (SI). lag_m, force_n: the issue's following_lag_m and
    following_force_n; contact_min_force_n, contact_max_force_n: the insertion axis' contact
    force range while following (None elsewhere)."""

    axis: str
    speed: float
    accel: float
    drive_n: float
    lag_m: float
    force_n: float
    contact_min_force_n: float | None
    contact_max_force_n: float | None
    criteria: tuple[str, ...]
    failures: tuple[str, ...] = field(default=())

    @property
    def ok(self) -> bool:
        return not self.failures

    def to_json(self) -> dict[str, Any]:
        return {"following_lag_m": self.lag_m, "following_force_n": self.force_n, "following_ok": self.ok,
                "port_speed": self.speed, "port_accel": self.accel, "following_drive_n": self.drive_n,
                "following_contact_min_force_n": self.contact_min_force_n,
                "following_contact_max_force_n": self.contact_max_force_n,
                "criteria": list(self.criteria), "following_failures": list(self.failures)}


def _drive(m_d: float, b_d: float, k_d: float, errors: tuple[float, float, float]) -> float:
    e_a, e_v, e_p = errors
    return m_d * e_a + b_d * e_v + k_d * e_p


def follow_axis(spec: Any, n: int, case: FollowingCase) -> AxisFollowing:
    """The following verdict of axis ``n`` of an impedance ``spec`` (m_d, b_d, k_d, k_e_min,
    k_e_max, f_r, axis) for ``case``."""
    axis = spec.axis
    crit = AXIS_CRITERIA.get(axis, ("contact",))
    errs = residual_errors(case, n)
    d = _drive(spec.m_d, spec.b_d, spec.k_d, errs)
    ke, kd = spec.k_e_max, spec.k_d
    force = ke * abs(d) / (kd + ke)
    fails = []
    v, a = case.speed[n], case.accel[n]
    what = f"port at {v * 1e3:.4g} mm/s, {a * 1e3:.4g} mm/s^2" if n < 3 else f"port at {v:.4g} rad/s, {a:.4g} rad/s^2"
    if n == 0:
        lag = abs(d) / (kd + spec.k_e_min)
        f_min, f_max = spec.f_r - force, spec.f_r + force
        if not f_min >= case.contact_gate_n:
            fails.append(f"x: contact not kept while the port recedes ({what}): contact force f_r - k_e D/(k_d + k_e) "
                         f"= {f_min:.4g} N at k_e = {ke:.6g} N/m, needs >= the contact gate {case.contact_gate_n:g} N")
        if not f_max <= case.force_budget_n:
            fails.append(f"x: force budget exceeded ({what}, approaching): f_r + k_e D/(k_d + k_e) = {f_max:.4g} N "
                         f"> {case.force_budget_n:g} N")
        return AxisFollowing(axis, v, a, d, lag, force, f_min, f_max, crit, tuple(fails))
    lag = abs(d) / kd
    if "following lag" in crit:
        if not lag <= case.lag_limit_m:
            fails.append(f"{axis}: following lag D/k_d = {lag * 1e3:.4g} mm ({what}) > {case.lag_limit_m * 1e3:g} mm "
                         f"(the tracking threshold near the port)")
        if not force <= case.force_budget_n:
            fails.append(f"{axis}: force to follow k_e D/(k_d + k_e) = {force:.4g} N at k_e = {ke:.6g} N/m ({what}) "
                         f"> the budget {case.force_budget_n:g} N")
    bad = [k for k, x in (("lag", lag), ("force", force)) if not math.isfinite(x)]
    if bad:
        fails.append(f"{axis}: non-finite following figures ({', '.join(bad)})")
    return AxisFollowing(axis, v, a, d, lag, force, None, None, crit, tuple(fails))


def damping_ceiling(spec: Any, n: int, case: FollowingCase) -> tuple[float, str]:
    """The largest b_d with which axis ``n`` still follows (its criteria; every figure is
    linear in b_d), and the bound's name. inf: no bound; -inf: no b_d follows."""
    e_a, e_v, e_p = residual_errors(case, n)
    rest = spec.m_d * e_a + spec.k_d * e_p            # D = rest + b_d e_v, all >= 0
    kd, ke = spec.k_d, spec.k_e_max
    gain = ke / (kd + ke)
    bounds: list[tuple[float, str]] = []
    if n == 0:
        bounds.append(((spec.f_r - case.contact_gate_n) / gain, "contact kept while the port recedes"))
        bounds.append(((case.force_budget_n - spec.f_r) / gain, "force budget"))
    elif "following lag" in AXIS_CRITERIA.get(spec.axis, ()):
        bounds.append((case.lag_limit_m * kd, "following lag"))
        bounds.append((case.force_budget_n / gain, "force budget"))
    best, name = math.inf, ""
    for cap, what in bounds:     # cap on D
        b = math.inf if e_v == 0 and rest <= cap else (-math.inf if e_v == 0 else (cap - rest) / e_v)
        if b < best:
            best, name = b, what
    return best, name
