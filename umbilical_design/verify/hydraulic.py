"""[hydraulic]: the servo model, the gains, the poles, Routh, the valve loop, the command range."""

from __future__ import annotations

from ..gainfile.file import GainFile
from .checks import REL, REL_EVIDENCE, Checks


def verify_hydraulic(gf: GainFile, c: Checks):
    import numpy as np

    from ..numerics import lti
    from ..design.servo.flow_gain import placed_servo_model
    from ..design.servo.three_state import (RigLimits, closed_loop_matrices, min_damping, place_three_state,
                                            three_state_gains, valve_loop_matrix)

    h, plant = gf.hydraulic, gf.plant
    servo = placed_servo_model(plant, cylinder_model=h.cylinder_model, compensated=h.compensated)
    c.evidence("hydraulic.model", [("omega_h_rad_s", h.omega_h_rad_s, servo.omega_h_rad_s),
                                   ("zeta_h", h.zeta_h, servo.zeta_h), ("k_sh", h.k_sh, servo.k_sh)], REL)
    derived = three_state_gains(servo, h.omega_nc_rad_s)
    stored = (h.k_df, h.k_vf, h.k_af)
    c.evidence("hydraulic.gains", list(zip(("k_df", "k_vf", "k_af"), stored, derived)), REL, 1e-12)
    a, b, cc, d = closed_loop_matrices(servo, stored)
    a2, a1, a0 = -a[2, 2], -a[2, 1], -a[2, 0]
    stable = lti.routh_third_order(a2, a1, a0)
    c.add("hydraulic.routh", stable, a2 * a1 - a0, 0.0,
          f"Routh-Hurwitz with the stored gains: a2 = {a2:.6g} > 0, a0 = {a0:.6g} > 0, "
          f"a2 a1 - a0 = {a2 * a1 - a0:.6g} > 0" + ("" if stable else ": UNSTABLE"))
    poles = np.linalg.eigvals(a)
    c.add("hydraulic.routh_evidence", h.routh_stable == stable, h.routh_stable, stable,
          "stored Routh verdict agrees" if h.routh_stable == stable else
          f"stored routh_stable = {h.routh_stable} but the recomputation gives {stable}: stale or edited by hand")
    stored_poles = np.array(h.poles_re) + 1j * np.array(h.poles_im)
    match = all(np.min(np.abs(stored_poles - p)) <= 1e-9 * h.omega_nc_rad_s for p in poles)
    c.add("hydraulic.poles", match, [[float(p.real), float(p.imag)] for p in poles],
          [[float(p.real), float(p.imag)] for p in stored_poles],
          "stored poles equal eig(A - B K_f)" if match else "stored poles differ from eig(A - B K_f): stale or edited")
    limits = RigLimits.from_plant(plant)
    w_lim = limits.max_valve_bandwidth_fraction * limits.valve_natural_frequency_rad_s
    c.add("hydraulic.valve_bandwidth", h.omega_nc_rad_s <= w_lim, h.omega_nc_rad_s, w_lim,
          f"omega_nc = {h.omega_nc_rad_s:.6g} rad/s, limit {w_lim:.6g} rad/s "
          f"({limits.max_valve_bandwidth_fraction:g} x the valve's natural frequency)")
    vl = min_damping(np.linalg.eigvals(valve_loop_matrix(
        servo, stored, valve_natural_frequency_rad_s=limits.valve_natural_frequency_rad_s,
        valve_damping_ratio=limits.valve_damping_ratio)))
    c.add("hydraulic.valve_loop_damping", vl >= limits.min_valve_loop_damping, vl, limits.min_valve_loop_damping,
          f"least damping with the valve's dynamics in the loop = {vl:.4g}, required >= {limits.min_valve_loop_damping:g}")
    if stable:
        d_re = place_three_state(servo, omega_nc_rad_s=h.omega_nc_rad_s, limits=limits)
        c.add("hydraulic.command_range", d_re.peak_command_v <= limits.input_max_v, d_re.peak_command_v,
              limits.input_max_v, f"peak valve command for a {limits.reference_step_m * 1e3:g} mm step = "
                                  f"{d_re.peak_command_v:.4g} V, range +-{limits.input_max_v:g} V")
        c.evidence("hydraulic.evidence", [("bandwidth_rad_s", h.bandwidth_rad_s, d_re.bandwidth_rad_s),
                                          ("overshoot_pct", h.overshoot_pct, d_re.overshoot_pct),
                                          ("rise_time_s", h.rise_time_s, d_re.rise_time_s),
                                          ("settling_time_s", h.settling_time_s, d_re.settling_time_s),
                                          ("peak_command_v", h.peak_command_v, d_re.peak_command_v)],
                   REL_EVIDENCE, 1e-12)
    c.add("hydraulic.decoupling", h.decoupling == plant.design.decoupling, h.decoupling, plant.design.decoupling,
          f"leg law '{h.decoupling}' (the plant's [design] decoupling is '{plant.design.decoupling}')")
    comp = plant.compensation
    c.evidence("hydraulic.compensation", [
        ("input_max_v", h.input_max_v, plant.valve.input_max_v),
        ("compensation_guard_fraction", h.compensation_guard_fraction, comp.guard_fraction),
        ("reference_step_m", h.reference_step_m, plant.design.reference_step_m)], REL)
    floor, d = comp.deadband_fraction * plant.valve.input_max_v, h.compensation_deadband_v
    c.add("hydraulic.compensation_deadband", floor * (1 - REL) <= d < 0.5 * h.input_max_v, d, [floor, 0.5 * h.input_max_v],
          f"the compensation's deadband {d:.4g} V between the plant's floor {floor:.4g} V and half the command range "
          f"(its value, 3 sigma of the noise's valve command, is re-derived with the coupled proof: coupled.compensation_deadband)")
    return servo


