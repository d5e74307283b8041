"""impedance-check with the following verdicts: the three contact verdicts of
``impedance.check`` per axis beside the following verdicts of ``impedance.following``, and the
``--suggest`` that designs each axis for both -- per axis the least b_d contact stability needs
(over the whole environment range, ``check.smallest_damping``) against the largest b_d its
following criteria allow (``following.damping_ceiling``); where they do not meet at the axis'
k_d, a stiffer k_d (x2, x4, x8: the lag falls as 1/k_d, contact needs a little less damping) is
tried; when none meets, the two contradicting bounds are named with their gap."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from . import check as ck
from .following import AXIS_CRITERIA, AxisFollowing, FollowingCase, damping_ceiling, follow_axis
from ...core.table import format_table, num

__all__ = ["FollowingImpedanceCheck", "run_following_check", "suggest_axis", "K_D_SCALES"]

K_D_SCALES = (1.0, 2.0, 4.0, 8.0)
"""The k_d multiples --suggest tries, in order (the first that meets wins)."""


@dataclass(frozen=True)
class AxisSuggestion:
    """What --suggest found for one axis: the impedance, or the contradiction."""

    spec: Any
    b_contact: float            # least b_d contact stability needs [N s/m | N m s/rad]
    b_following: float          # largest b_d following allows
    following_bound: str        # the criterion that sets b_following
    k_d_scale: float
    contradiction: str = ""     # non-empty: no impedance found


def suggest_axis(spec: Any, n: int, servo, case: FollowingCase, *, margin: float, check_ideal: bool) -> AxisSuggestion:
    """The first k_d in :data:`K_D_SCALES` x the axis' where contact's least b_d (times 1 +
    ``margin`` where following allows it) meets following's largest; else the contradiction at
    the axis' own k_d."""
    first = None
    for scale in K_D_SCALES:
        s = spec.with_impedance(k_d=spec.impedance.k_d * scale)
        lo = ck.smallest_damping(s, servo, check_ideal=check_ideal)
        hi, what = damping_ceiling(s, n, case)
        if first is None:
            first = (lo, hi, what)
        if math.isfinite(lo) and lo <= hi:
            b = min((1.0 + margin) * lo, hi)
            return AxisSuggestion(s.with_impedance(b_d=b), lo, hi, what, scale)
    lo, hi, what = first
    unit = "N s/m" if n < 3 else "N m s/rad"
    if not math.isfinite(lo):
        msg = f"{spec.axis}: no b_d up to 1e4 x eq. 54's passes the contact verdicts"
    elif hi == -math.inf:
        msg = (f"{spec.axis}: {what} fails at any b_d (even b_d = 0) for the stated port motion; contact needs "
               f"b_d >= {lo:.5g} {unit}")
    else:
        msg = (f"{spec.axis}: contact stability over k_e in [{spec.k_e_min:g}, {spec.k_e_max:g}] needs b_d >= "
               f"{lo:.5g} {unit}; {what} needs b_d <= {hi:.5g} {unit}: they contradict by {lo - hi:.5g} {unit} "
               f"(at k_d = {spec.impedance.k_d:g}; x{K_D_SCALES[-1]:g} tried)")
    held = spec.with_impedance(b_d=(1.0 + margin) * lo) if math.isfinite(lo) else spec   # contact first: a safety
    return AxisSuggestion(held, lo, hi, what, 1.0, msg)


@dataclass(frozen=True)
class FollowingImpedanceCheck:
    """The contact verdicts (:class:`~.check.ImpedanceCheck`), the following verdicts per axis,
    the port motion judged, and with --suggest what each axis was designed for."""

    contact: ck.ImpedanceCheck
    following: tuple[AxisFollowing, ...]
    case: FollowingCase
    suggestions: tuple[AxisSuggestion, ...] | None = None
    latched: tuple = ()          # the engaged admittance's verdicts (``impedance.latched``), x, y, z

    @property
    def contradictions(self) -> list[str]:
        return [s.contradiction for s in self.suggestions or () if s.contradiction]

    @property
    def failures(self) -> list[str]:
        return (self.contact.failures + [f for a in self.following for f in a.failures] + self.contradictions
                + [f for v in self.latched for f in v.failures])

    @property
    def ok(self) -> bool:
        return not self.failures

    def to_json(self) -> dict[str, Any]:
        doc = self.contact.to_json()
        for a in self.following:
            doc["axes"][a.axis].update(a.to_json())
        for s in self.suggestions or ():
            doc["axes"][s.spec.axis]["suggest"] = {
                "b_d_contact_min": s.b_contact, "b_d_following_max": s.b_following,
                "following_bound": s.following_bound, "k_d_scale": s.k_d_scale, "contradiction": s.contradiction}
        doc["following"] = self.case.to_json()
        for v in self.latched:
            doc["axes"][v.spec.axis]["latched"] = v.to_json()
        doc["ok"], doc["failures"] = self.ok, self.failures
        return doc

    def summary(self) -> str:
        lines = [line for line in self.contact.summary().splitlines() if not line.startswith("FAIL")]
        c = self.case
        law = "eq. 45 with the port motion" if c.feedforward else "no feedforward: X_d the last vision sample, X_d' = 0"
        lines.append(f"following ({law}"
                     f"{', latched' if c.latched else ''}; vision {1 / c.vision_period_s:g} Hz, "
                     f"{c.vision_latency_s * 1e3:g} ms latency; force budget {c.force_budget_n:g} N"
                     f"{'' if c.latched else f', lag limit {c.lag_limit_m * 1e3:g} mm'}):")

        def yn(v):
            return "ok" if v else "FAIL"

        rows = []
        for n, a in enumerate(self.following):
            tr = n < 3
            rows.append([a.axis, num(a.speed * (1e3 if tr else 1.0), 4), num(a.accel * (1e3 if tr else 1.0), 4),
                         num(a.lag_m * (1e3 if tr else 1.0), 4), num(a.force_n, 4),
                         "-" if a.contact_min_force_n is None else num(a.contact_min_force_n, 4),
                         ", ".join(AXIS_CRITERIA.get(a.axis, ())), yn(a.ok)])
        lines += format_table(["axis", "speed", "accel", "lag", "force", "f_min", "designed for", "follow"], rows)
        lines.append("units: speed mm/s, accel mm/s^2, lag mm (rotations rad/s, rad/s^2, rad), force N (N m); "
                     "lag with no lateral contact (x: at the softest k_e), force at the stiffest k_e")
        if self.latched:
            lines.append("engaged and latched ([compliance]: m_f x'' + b_f x' + b_h (x' - u) = -f; the port's mass on "
                         "its mount over the latched stiffness range, the servo, the force loop's delay):")
            lines += format_table(
                ["axis", "m_f", "b_f", "b_h", "k range", "speed", "amplitude", "margin", "force", "b_f v", "latched"],
                [[v.spec.axis, num(v.spec.m_f, 4), num(v.spec.b_f, 5), num(v.spec.b_h, 5),
                  f"{v.spec.k_min:g}-{v.spec.k_max:g}", num(v.spec.speed * 1e3, 4), num(v.spec.amplitude * 1e3, 4),
                  num(v.least_margin_1_per_s, 3), num(v.peak_force_n, 4), num(v.steady_force_n, 4), yn(v.ok)]
                 for v in self.latched])
            lines.append("units: kg, N s/m, N/m, mm/s, mm, margin 1/s (-max Re of the poles), force N: the peak of the "
                         f"triangle waves at the worst stiffness, against the {self.latched[0].limit_n:g} N limit")
        for s in self.suggestions or ():
            if not s.contradiction and s.k_d_scale != 1.0:
                lines.append(f"{s.spec.axis}: k_d x{s.k_d_scale:g} = {s.spec.impedance.k_d:g} to meet both: contact needs "
                             f"b_d >= {s.b_contact:.5g}, {s.following_bound} allows <= {s.b_following:.5g}")
        lines += [f"FAIL  {f}" for f in self.failures]
        return "\n".join(lines)


def run_following_check(axes: tuple, *, servo, servo_mode: str, servo_omega_nc_rad_s: float | None,
                        suggest: bool, margin: float, case: FollowingCase) -> FollowingImpedanceCheck:
    """Check (with ``suggest``: first design) every axis for contact and following."""
    check_ideal = servo_mode in ("ideal", "both")
    hyd = servo if servo_mode in ("hydraulic", "both") else None
    suggestions = None
    if suggest:
        suggestions = tuple(suggest_axis(spec, n, hyd, case, margin=margin, check_ideal=check_ideal)
                            for n, spec in enumerate(axes))
        axes = tuple(s.spec for s in suggestions)
    contact = ck.run_impedance_check(tuple(axes), servo=servo, servo_mode=servo_mode,
                                     servo_omega_nc_rad_s=servo_omega_nc_rad_s, suggest=False, margin=margin)
    if suggest:
        contact = replace(contact, suggested=True)
    following = tuple(follow_axis(spec, n, case) for n, spec in enumerate(axes))
    return FollowingImpedanceCheck(contact, following, case, suggestions)
