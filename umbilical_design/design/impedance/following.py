"""Following verdicts: what the target impedance costs when the port moves (paper
§5.2-5.3; Erratum (docs/errata.md) on eq. 45's X_d', X_d'').

One axis, a port moving at speed v with acceleration a (steady: the errors below are constant),
the target impedance of eq. 45 with the runtime's port tracker (``laws.impedance.port_tracker``)::

    m_d (x'' - X_d'') + b_d (x' - X_d') + k_d (x - X_d) = f_r - f,   f = k_e (x - p)

With the feedforward (as the runtime runs) X_d' is the tracker's speed and X_d the
tracked port (lateral) or eq. 80's x_e~ + f_r/k_e~ with the estimator's origin advanced at the
tracker's speed (insertion axis, ``runtime.cartesian``); X_d'' is not estimated. Without it (``feedforward=False``: the
earlier runtime) X_d' = X_d'' = 0 and X_d is the last vision sample (lateral) or the estimator alone.
Writing the residual drive

    D = m_d e_a + b_d e_v + k_d e_p

(e_a, e_v, e_p: acceleration, speed and set-point errors, true minus what the law uses), the
steady offset from the static contact is delta = -(D - b_d D' / (k_d + k_e)) / (k_d + k_e)
(D' = 0 with the feedforward; without it the errors grow with the port's speed at a), taken
for the worse of a port accelerating and decelerating at |a|, so

- lateral axes (y, z; f_r = 0): the following lag is D / k_d with no lateral contact (the pin
  in its clearance: the largest), the force needed to follow k_e D / (k_d + k_e) at the stiffest
  k_e (the largest; -> D as k_e >> k_d: the issue's b_d v);
- the insertion axis x (port receding at v): the contact force is f_r - k_e D / (k_d + k_e),
  contact is kept while that stays above the estimator's contact gate at the stiffest k_e
  (the worst), and f_r + k_e |D| / (k_d + k_e) must stay within the force budget (a port
  approaching at v); the lag is |D| / (k_d + k_e_min).

The errors: with the feedforward, e_v and e_p are the tracker's at the oldest age a vision
sample reaches (latency + one period: :func:`~umbilical_design.laws.impedance.port_tracker.tracker_errors`), e_a = a, and on x
e_p is the estimator's lag e_v / gamma2 (eq. 79 linearised at k_e~ = k_e: x_e~' = gamma2
(x_e - x_e~) + v^, gamma1's share neglected -- tested against the single-axis simulation);
without it e_v = v, e_a = a, e_p = v (latency + period) + a (latency + period)^2 / 2 laterally
and v / gamma2 on x.
With the feedforward each figure is linear in b_d, so the largest b_d that follows is
closed-form (:func:`damping_ceiling`); contact stability sets the least (``impedance.check``),
and ``--suggest`` needs the two to meet. On x the estimator's term neglects eq. 78's gamma1
path, which shrinks the lag: the closed form bounds the force loss from above (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from ...laws.impedance.port_tracker import tracker_errors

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
    near the port); feedforward: eq. 45 with the port's motion (the runtime);
    latched: the connector held in the port (§5.2's following): only the force is judged.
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
    latched: bool = False

    @classmethod
    def from_plant(cls, plant: Any, *, speed=None, accel=None, force_budget_n=None,
                   feedforward: bool = True, latched: bool = False) -> "FollowingCase":
        """The case of a plant's ``[following]``, ``[rates]``, ``[adaptive]``, ``[limits]``
        (speed, accel, budget overridable; latched: the budget defaults to
        ``limits.contact_force_limit_n``)."""
        f = plant.following
        if force_budget_n is None and latched:
            force_budget_n = plant.limits.contact_force_limit_n
        return cls(speed=tuple(f.port_speed_m_s if speed is None else speed),
                   accel=tuple(f.port_accel_m_s2 if accel is None else accel),
                   vision_period_s=1.0 / plant.rates.vision_hz, vision_latency_s=f.vision_latency_s,
                   theta=f.tracker_discount, gamma2=plant.adaptive.gamma2,
                   contact_gate_n=plant.adaptive.contact_gate_n,
                   force_budget_n=f.force_budget_n if force_budget_n is None else force_budget_n,
                   lag_limit_m=plant.limits.tracking_error_near_m, feedforward=feedforward, latched=latched)

    def to_json(self) -> dict[str, Any]:
        return {"port_speed": list(self.speed), "port_accel": list(self.accel),
                "vision_period_s": self.vision_period_s, "vision_latency_s": self.vision_latency_s,
                "tracker_discount": self.theta, "gamma2_1_per_s": self.gamma2,
                "contact_gate_n": self.contact_gate_n, "force_budget_n": self.force_budget_n,
                "lag_limit_m": self.lag_limit_m, "feedforward": self.feedforward, "latched": self.latched}


def residual_errors(case: FollowingCase, n: int, accel: float | None = None) -> tuple[float, float, float, float]:
    """(e_a, e_v, e_p, (de_v/dt, de_p/dt)) of axis ``n`` (0 = x) for ``case`` (module
    docstring); ``accel`` overrides the case's acceleration (its sign matters without the
    feedforward, where the errors grow with the port's speed: the drive's rate is
    D' = b_d de_v/dt + k_d de_p/dt)."""
    v = case.speed[n]
    a = case.accel[n] if accel is None else accel
    age = case.vision_latency_s + case.vision_period_s
    if case.feedforward:
        e_p, e_v = tracker_errors(a, case.vision_period_s, age, case.theta)
        if n == 0:
            e_p = e_v / case.gamma2
        return a, e_v, e_p, (0.0, 0.0)
    if n == 0:
        return a, v, v / case.gamma2, (a, a / case.gamma2)
    return a, v, v * age + 0.5 * a * age * age, (a, a * age)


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


def _imp(spec: Any) -> Any:
    """The target impedance (m_d, b_d, k_d) of an axis spec (``impedance.check.AxisSpec``)."""
    return spec.impedance


def _offset(spec: Any, n: int, case: FollowingCase, k_e: float, b_d: float | None = None) -> tuple[float, float]:
    """(|offset| [m], drive D [N]) from the static contact at environment stiffness ``k_e``,
    the worse of a port accelerating and decelerating at the case's |a|: the steady solution
    for a drive D(t) growing at D' is delta = (D - b_d D' / (k_d + k_e)) / (k_d + k_e)."""
    imp = _imp(spec)
    b = imp.b_d if b_d is None else b_d
    worst, d_worst = 0.0, 0.0
    a = case.accel[n]
    for acc in ((a, -a) if a else (0.0,)):
        e_a, e_v, e_p, (b_rate, k_rate) = residual_errors(case, n, acc)
        d = imp.m_d * e_a + b * e_v + imp.k_d * e_p
        d_rate = b * b_rate + imp.k_d * k_rate
        off = abs(d - b * d_rate / (imp.k_d + k_e)) / (imp.k_d + k_e)
        if off >= worst:
            worst, d_worst = off, d
    return worst, d_worst


def follow_axis(spec: Any, n: int, case: FollowingCase, *, b_d: float | None = None) -> AxisFollowing:
    """The following verdict of axis ``n`` of an ``impedance.check.AxisSpec`` (its target
    impedance, k_e range, f_r) for ``case`` (``b_d`` overrides the spec's)."""
    axis = spec.axis
    crit = AXIS_CRITERIA.get(axis, ("contact",))
    ke = spec.k_e_max
    off_stiff, d = _offset(spec, n, case, ke, b_d)
    force = ke * off_stiff
    fails = []
    v, a = case.speed[n], case.accel[n]
    what = f"port at {v * 1e3:.4g} mm/s, {a * 1e3:.4g} mm/s^2" if n < 3 else f"port at {v:.4g} rad/s, {a:.4g} rad/s^2"
    if n == 0:
        lag = _offset(spec, n, case, spec.k_e_min, b_d)[0]
        f_min, f_max = spec.f_r - force, spec.f_r + force
        if case.latched:        # held in the port, at zero force target: the force is the criterion
            f_min, f_max = -force, force
        if not case.latched and not f_min >= case.contact_gate_n:
            fails.append(f"x: contact not kept while the port recedes ({what}): contact force f_r - k_e |delta| "
                         f"= {f_min:.4g} N at k_e = {ke:.6g} N/m, needs >= the contact gate {case.contact_gate_n:g} N")
        if not f_max <= case.force_budget_n:
            fails.append(f"x: force budget exceeded ({what}, approaching): f_r + k_e |delta| = {f_max:.4g} N "
                         f"> {case.force_budget_n:g} N")
        return AxisFollowing(axis, v, a, d, lag, force, f_min, f_max, crit, tuple(fails))
    lag = _offset(spec, n, case, 0.0, b_d)[0]
    if "following lag" in crit:
        if not case.latched and not lag <= case.lag_limit_m:
            fails.append(f"{axis}: following lag |delta| = {lag * 1e3:.4g} mm with no lateral contact ({what}) "
                         f"> {case.lag_limit_m * 1e3:g} mm (the tracking threshold near the port)")
        if not force <= case.force_budget_n:
            fails.append(f"{axis}: force to follow k_e |delta| = {force:.4g} N at k_e = {ke:.6g} N/m ({what}) "
                         f"> the budget {case.force_budget_n:g} N")
    bad = [k for k, x in (("lag", lag), ("force", force)) if not math.isfinite(x)]
    if bad:
        fails.append(f"{axis}: non-finite following figures ({', '.join(bad)})")
    return AxisFollowing(axis, v, a, d, lag, force, None, None, crit, tuple(fails))


def damping_ceiling(spec: Any, n: int, case: FollowingCase) -> tuple[float, str]:
    """The largest b_d with which axis ``n`` still follows (its criteria), and the criterion
    that sets it: closed form with the feedforward (every figure is then linear in b_d),
    bisection without. inf: no bound; -inf: no b_d follows."""
    if not follow_axis(spec, n, case, b_d=0.0).ok:
        return -math.inf, _criterion(follow_axis(spec, n, case, b_d=0.0).failures[0])
    hi = 1.0
    while follow_axis(spec, n, case, b_d=hi).ok:
        hi *= 2.0
        if hi > 1e12:
            return math.inf, ""
    lo = hi / 2.0 if hi > 1.0 else 0.0
    if case.feedforward:
        e_a, e_v, e_p, _ = residual_errors(case, n)
        imp = _imp(spec)
        rest = abs(imp.m_d * e_a + imp.k_d * e_p)
        gain = spec.k_e_max / (imp.k_d + spec.k_e_max)
        caps = []
        if n == 0:
            caps = [((case.force_budget_n - (0.0 if case.latched else spec.f_r)) / gain, "force budget")]
            if not case.latched:
                caps.append(((spec.f_r - case.contact_gate_n) / gain, "contact kept while the port recedes"))
        elif "following lag" in AXIS_CRITERIA.get(spec.axis, ()):
            caps = [(case.force_budget_n / gain, "force budget")]
            if not case.latched:
                caps.append((case.lag_limit_m * imp.k_d, "following lag"))
        cands = [((cap - rest) / abs(e_v), what) for cap, what in caps if e_v]
        if cands:
            return min(cands)
    while hi - lo > 1e-6 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if follow_axis(spec, n, case, b_d=mid).ok else (lo, mid)
    fail = follow_axis(spec, n, case, b_d=hi).failures
    return lo, (_criterion(fail[0]) if fail else "")


def _criterion(failure: str) -> str:
    """The criterion a failure line of :func:`follow_axis` names."""
    for key, name in (("contact not kept", "contact kept while the port recedes"), ("budget", "force budget"),
                      ("lag", "following lag")):
        if key in failure:
            return name
    return failure
