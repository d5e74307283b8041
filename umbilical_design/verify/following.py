"""[following]: the following proof of the target impedance, recomputed from the
stored port motion and the [impedance] section, its inputs held to the plant file."""

from __future__ import annotations

from ..gainfile.file import GainFile
from ..plant.file import AXES
from .checks import REL, REL_EVIDENCE, Checks, close as _close


def verify_following(gf: GainFile, c: Checks) -> None:
    """Add the [following] checks (nothing when the section is absent: ``sections.complete``
    names it)."""
    from ..gainfile.following import criteria_text
    from ..design.impedance.check import axes_from_section
    from ..design.impedance.following import AXIS_CRITERIA, FollowingCase, follow_axis

    fol, imp, plant = gf.following, gf.impedance, gf.plant
    if fol is None or imp is None:
        return
    want = FollowingCase.from_plant(plant)
    stored = FollowingCase(speed=fol.port_speed, accel=fol.port_accel, vision_period_s=fol.vision_period_s,
                           vision_latency_s=fol.vision_latency_s, theta=fol.tracker_discount,
                           gamma2=fol.gamma2_1_per_s, contact_gate_n=fol.contact_gate_n,
                           force_budget_n=fol.force_budget_n, lag_limit_m=fol.lag_limit_m)
    pairs = [("port_speed", stored.speed, want.speed), ("port_accel", stored.accel, want.accel),
             ("vision_period_s", stored.vision_period_s, want.vision_period_s),
             ("vision_latency_s", stored.vision_latency_s, want.vision_latency_s),
             ("tracker_discount", stored.theta, want.theta), ("gamma2", stored.gamma2, want.gamma2),
             ("contact_gate_n", stored.contact_gate_n, want.contact_gate_n),
             ("force_budget_n", stored.force_budget_n, want.force_budget_n),
             ("lag_limit_m", stored.lag_limit_m, want.lag_limit_m)]

    def same(a, b):
        if isinstance(a, tuple):
            return all(_close(x, y, REL, 1e-12) for x, y in zip(a, b))
        return _close(a, b, REL, 1e-12)

    differ = [n for n, a, b in pairs if not same(a, b)]
    c.add("following.match_plant", not differ, differ or "all", "plant [following], [rates], [adaptive], [limits]",
          "the port motion and the limits judged are the plant file's" if not differ else
          "stored following inputs differ from the plant file: " + ", ".join(differ) + "; rerun impedance-check --write")
    if fol.force_budget_n > plant.limits.contact_force_limit_n:
        c.add("following.budget", False, fol.force_budget_n, plant.limits.contact_force_limit_n,
              "the following's force budget exceeds limits.contact_force_limit_n")
    crit = criteria_text(AXIS_CRITERIA, AXES)
    c.add("following.criteria", fol.criteria == crit, fol.criteria, crit,
          "each axis states what it was designed for" if fol.criteria == crit else
          "the stored criteria are not the axes' criteria")
    specs = axes_from_section(plant, imp)
    for i, axis in enumerate(AXES):
        v = follow_axis(specs[i], i, stored)
        c.add(f"following.verdict[{axis}]", v.ok, [v.lag_m, v.force_n], [fol.lag_limit_m, fol.force_budget_n],
              f"{axis} ({', '.join(v.criteria)}): lag {v.lag_m * 1e3:.4g} mm, force to follow {v.force_n:.4g} N"
              + ("" if i else f", least contact force {v.contact_min_force_n:.4g} N")
              + ("" if v.ok else ": " + "; ".join(v.failures)))
        ev = [("following_lag_m", fol.following_lag_m[i], v.lag_m),
              ("following_force_n", fol.following_force_n[i], v.force_n)]
        if i == 0:
            ev.append(("contact_min_force_n", fol.contact_min_force_n, v.contact_min_force_n))
        c.evidence(f"following.evidence[{axis}]", ev, REL_EVIDENCE, 1e-9)
