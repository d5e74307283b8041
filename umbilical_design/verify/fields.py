"""What check-gains does not hold to an equality: every gain-file field is re-derived,
bounded by a stated criterion (``BOUNDED``), or listed here with the reason it cannot be
(``NOT_REVERIFIED``). ``tests/test_verify_fields.py`` walks the schema so that a new field
cannot be added silently unverified."""

from __future__ import annotations

NOT_REVERIFIED = {
    # field (prefix) -> why check-gains does not hold it to a recomputation
    "provenance": "who wrote the file and when; the plant file's SHA-256 is checked with --plant",
    "plant.rig": "a name", "plant.description": "a description",
    "following.k_d_scale": "informative: the k_d multiple --suggest needed (the k_d itself is [impedance]'s, verified)",
    "plant.design.omega_nc_ratio": "the default request for new designs; the stored omega_nc is checked",
    "plant.design.cylinder_model": "the default for new designs; [hydraulic] states the model it used",
    "plant.compensation.enabled": "the default for new designs; [hydraulic] states whether it compensated",
    "plant.impedance.mass": "the impedance a new design starts from; [impedance] holds the proven one",
    "plant.impedance.damping": "as above", "plant.impedance.stiffness": "as above",
    "plant.impedance.position_estimate_error": "feeds the force-error figures only",
    "plant.impedance.stiffness_estimate_error": "feeds the force-error figures only",
    "plant.impedance.suggest_margin": "a design option", "plant.environment.stiffness_nominal": "force-error figures only",
    "plant.adaptive": "defaults for new simulations; [adaptive] holds the proven estimator",
    "plant.simulation.control_period_s": "the default period of a study; the proof runs at the force-loop rate",
    "plant.cylinder.retracted_length_m": "geometry for the kinematics (the plant loader checks its consistency)",
    "plant.cylinder.extended_length_m": "as above", "plant.cylinder.cushion_length_m": "as above",
    "plant.cylinder.max_speed_m_s": "held as an upper bound of limits.approach_speed_max_m_s only",
    "plant.valve.discharge_coefficient": "cancels out of k_sh (the rated flow fixes C_d w)",
    "plant.valve.spool_stroke_m": "cancels out of k_sh (k_sv k_q = rated flow sqrt(p_s/dp) / u_max)",
    "plant.valve.flow_pressure_coefficient_m3_per_s_pa": "not in the compensated model's zeta_h",
    "plant.supply.return_pressure_pa": "not in the linear model",
    "plant.docking": "the docking plant's physics (simulate-docking's sim.world): no gain depends on it; the plant "
                     "file's bounds hold it (pins a mouth apart, the chamfer shallower than the pin)",
    "plant.fluid.density_kg_per_m3": "cancels out of k_sh (the rated flow fixes the orifice)",
    "plant.stewart": "no gain depends on the geometry; check-gains proves its home pose (home_offset_m from "
                     "mid-stroke) inside the stroke and well conditioned, and the coupled loop over [workspace] about it",
    "impedance.suggested": "how b_d was chosen", "impedance.suggest_margin": "how b_d was chosen",
    "plant.body": "the coupled platform: re-verified by check-gains' coupled proof (verify.coupled; on by default, "
                  "--no-coupled leaves it out), not by the per-leg criteria",
    "plant.workspace": "as above",
    "plant.vision": "no gain depends on the camera geometry: the plant file's bounds hold it (lasers not collinear, "
                    "a range span), the runtime's vision chain screens every frame against it",
    "adaptive.origin": "a statement of where x is measured from (the re-simulation uses the stored positions)",
    "plant.sensors": "the docking simulation's sensors (simulate-docking reads them; no gain depends on the bias, "
                     "latency, pressure, vision or laser figures: the runtime screens what the sensors deliver)",
}
"""What check-gains reads but does not hold to a recomputation."""

BOUNDED = {
    # field (prefix) -> the bound it is held to (a change inside the bound passes)
    "plant.cylinder.max_speed_m_s": ">= limits.approach_speed_max_m_s",
    "plant.environment.stiffness_min": "inside the range [impedance] and [adaptive] were proven for",
    "plant.environment.stiffness_max": "as above",
    "impedance.stiffness_min": "<= the plant's range (the verdicts are recomputed over it)",
    "impedance.stiffness_max": ">= the plant's range (the verdicts are recomputed over it)",
    "adaptive.stiffness_min": "<= the x-axis environment range", "adaptive.stiffness_max": ">= it",
    "adaptive.gamma1": "re-simulated, and (gamma1 x_max^2 + gamma2) dt <= 1 (adaptive.step_gain)",
    "adaptive.gamma2": "as gamma1",
    "adaptive.k_e_initial": "re-simulated, and inside the x-axis environment range (adaptive.initial_estimate)",
    "adaptive.contact_gate_n": "3 sigma of the plant's force noise <= gate < f_r (adaptive.contact_gate)",
    "adaptive.force_noise_n": ">= the plant's sensors.force_noise_n (adaptive.noise); re-simulated",
    "adaptive.position_noise_m": ">= the plant's sensors.lvdt_noise_m (adaptive.noise); re-simulated",
    "plant.sensors.force_noise_n": "the sensor noise the contact gate, the proving run and the noise path "
                                   "(coupled.plate_noise) are held to",
    "plant.sensors.lvdt_noise_m": "the sensor noise the proving run and the noise path (coupled.plate_noise, "
                                  "its largest tolerable LVDT noise) are held to",
    # inputs of the proving run: re-simulated; a change whose run reproduces the stored evidence
    # (1e-6) is the same proof (e.g. a duration 0.1 % shorter rounds to the same number of ticks)
    **{f"adaptive.{name}": "re-simulated: passes only if the run still gives the stored evidence"
       for name in ("duration_s", "x_start_m", "x_e_initial", "scenario_k_e_n_per_m", "scenario_x_e_m",
                    "seed", "freeze_out_of_contact", "control_period_s")},
    "plant.design.min_valve_loop_damping": "a requirement: the recomputed damping must meet it",
    "plant.design.max_valve_bandwidth_fraction": "a requirement: omega_nc must stay below it",
    "plant.valve.natural_frequency_hz": "enters only the valve-loop damping, recomputed and held to its requirement",
    "plant.valve.damping_ratio": "as above",
    "plant.compensation.deadband_fraction": "the floor of hydraulic.compensation_deadband_v: the stored deadband "
                                            "must not lie below it (hydraulic.compensation_deadband)",
    "hydraulic.observer_pole": "a design choice in [0, 1): the coupled proof (coupled.damping, coupled.decay_rate, "
                               "coupled.held_decoupling, the noise path and deadband) and the docking proof's "
                               "inputs hold it",
    "hydraulic.compensation_deadband_v": "between the plant's floor and half the command range "
                                         "(hydraulic.compensation_deadband); equal to 3 sigma of the noise's "
                                         "valve command with the coupled proof (coupled.compensation_deadband)",
}
"""What check-gains holds to a bound rather than an equality. The fuzz tests use both lists:
a mutated file may pass only by changing fields named in them."""

