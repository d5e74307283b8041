"""[impedance]: the proven range, the three contact verdicts per axis, their evidence."""

from __future__ import annotations

import math
from typing import Any

from ..gainfile.file import GainFile
from .checks import REL, REL_EVIDENCE, Checks, close as _close
from ..plant.file import AXES


def verify_impedance(gf: GainFile, c: Checks) -> None:
    from ..design.impedance import stability as st
    from ..design.impedance.check import axes_from_section, check_axis

    imp, plant = gf.impedance, gf.plant
    env = plant.environment
    for i, axis in enumerate(AXES):
        covers = (imp.stiffness_min[i] <= env.stiffness_min[i] * (1 + REL)
                  and imp.stiffness_max[i] >= env.stiffness_max[i] * (1 - REL)
                  and _close(imp.environment_damping[i], env.damping[i], REL)
                  and _close(imp.environment_mass[i], env.mass[i], REL))
        if not covers:
            c.add(f"impedance.range[{axis}]", False, [imp.stiffness_min[i], imp.stiffness_max[i]],
                  [env.stiffness_min[i], env.stiffness_max[i]],
                  f"{axis}: proven for k_e in [{imp.stiffness_min[i]:g}, {imp.stiffness_max[i]:g}] (b_e = "
                  f"{imp.environment_damping[i]:g}, m_e = {imp.environment_mass[i]:g}); the plant states "
                  f"[{env.stiffness_min[i]:g}, {env.stiffness_max[i]:g}] (b_e = {env.damping[i]:g}, m_e = {env.mass[i]:g})")
    if not any(ch.name.startswith("impedance.range") for ch in c.items):
        c.add("impedance.range", True, "covers", "plant environment", "the proven range covers the plant's environment")
    force_ok = all(_close(a, b, REL) for a, b in zip(imp.desired_force, plant.impedance.desired_force))
    c.add("impedance.desired_force", force_ok, list(imp.desired_force), list(plant.impedance.desired_force),
          "f_r per axis matches the plant file" if force_ok else "f_r per axis differs from the plant file")
    h = gf.hydraulic
    servo = None
    if h is not None:
        servo = st.ServoTF.three_state(h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af)
        same = _close(imp.servo_omega_nc_rad_s, h.omega_nc_rad_s, REL)
        c.add("impedance.servo", same, imp.servo_omega_nc_rad_s, h.omega_nc_rad_s,
              "proven with the [hydraulic] servo" if same else
              f"proven with a servo at omega_nc = {imp.servo_omega_nc_rad_s:.6g} rad/s, but [hydraulic] has "
              f"{h.omega_nc_rad_s:.6g} rad/s: rerun impedance-check")
    specs = axes_from_section(plant, imp)
    seen: dict[tuple, Any] = {}
    for i, axis in enumerate(AXES):
        spec = specs[i]
        key = spec.design_key
        if key not in seen:  # identical axes (x, y, z here) are computed once
            seen[key] = check_axis(spec, servo)
        v = seen[key]
        c.add(f"impedance.eq54[{axis}]", v.bound_ok, v.zeta_d, v.bound_min_zeta_d,
              f"{axis}: zeta_d = {v.zeta_d:.4g}, eq. 54 needs >= {v.bound_min_zeta_d:.4g} at k_e = {spec.k_e_max:g}")
        c.add(f"impedance.frequency[{axis}]", v.frequency_ok, v.frequency_margin, 0.0,
              f"{axis}: exact eq. 53 margin over the range = {v.frequency_margin:.4g} (>= 0 passes)")
        c.add(f"impedance.contact_ideal[{axis}]", v.contact_ok_ideal, v.contact_min_ideal, 0.0,
              f"{axis}: least penetration with the ideal servo = {v.contact_min_ideal:.4g} x the step (>= 0 passes)")
        if servo is not None:
            c.add(f"impedance.contact_hydraulic[{axis}]", bool(v.contact_ok_hydraulic), v.contact_min_hydraulic, 0.0,
                  f"{axis}: least penetration with the hydraulic servo = {v.contact_min_hydraulic:.4g} x the step "
                  "(>= 0 passes; -inf: the closed loop is unstable)")
            pairs = [("zeta_d", imp.zeta_d[i], v.zeta_d), ("bound_min_zeta_d", imp.bound_min_zeta_d[i], v.bound_min_zeta_d),
                     ("frequency_margin", imp.frequency_margin[i], v.frequency_margin),
                     ("contact_min_ideal", imp.contact_min_ideal[i], v.contact_min_ideal),
                     ("contact_min_hydraulic", imp.contact_min_hydraulic[i],
                      v.contact_min_hydraulic if math.isfinite(v.contact_min_hydraulic) else -1e300)]
            c.evidence(f"impedance.evidence[{axis}]", pairs, REL_EVIDENCE, 1e-9)
    from .following import verify_following

    verify_following(gf, c)              # [following]: judged with this impedance
