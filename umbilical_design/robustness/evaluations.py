"""The built-in evaluations of a sample: the coupled loop over the workspace grid, the three
contact verdicts, the adaptive simulation. Each re-uses the code check-gains runs (no second
implementation), with the STORED gains and the runtime's stored models on the sample's truth.

- ``coupled`` (``verify.coupled``'s loop): the truth's platform, legs, valve and leakage; the
  stored three-state gains; the runtime's decoupling matrix D(q) built from the gain file's
  nominal plant (the runtime does not know the truth) and its leg observer on the stored
  servo model, sampled at the stored rate. ``coupled.damping``: least damping over the grid
  minus ``workspace.min_coupled_damping``; ``coupled.decay_rate``: the slowest pole's decay
  rate minus sigma_min (``design.coupled.decay``); ``coupled.gravity_load``: (1 - guard) - |p_L|/p_s.
- ``contact`` (``impedance.check``): the stored m_d, b_d, k_d per axis over the stored
  environment range scaled by the sample's port stiffness, the hydraulic servo being the
  stored gains on the truth's single-leg model (its design mass times the body's mass ratio).
  ``contact.eq54``: min over axes of zeta_d - the eq. 54 bound; ``contact.frequency``: the
  exact eq. 53 margin; ``contact.loss``: the least penetration ratio (ideal and hydraulic
  servo; >= 0 keeps contact).
- ``adaptive`` (``sim.single_axis``, as check-gains re-runs the proof): the stored estimator,
  impedance, initial estimates, period and duration; the truth's port stiffness and position,
  the sway (a triangle wave along x), the sensor noise scaled, drawn from the sample's seed.
  ``adaptive.physics``: finite, in contact (made, and kept once made), below the contact
  force limit;
  ``adaptive.force_error``: |f(end) - f_r| within ``criteria.force_error_max_fraction`` f_r;
  ``adaptive.settling``: inside that band from ``criteria.settling_time_max_s`` on.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .criteria import Criterion, Evaluation, Outcome, register


def _coupled(ctx, truth) -> dict[str, Outcome]:
    return coupled_outcomes(ctx, truth)[0]


def coupled_outcomes(ctx, truth, *, observer_pole: float | None = None, delay_ticks: int | None = None, stack=None,
                     offsets=None):
    """(the ``coupled`` evaluation's outcomes, the workspace result) on ``truth``.
    ``observer_pole``: the leg observer's z-plane pole instead of the gains' ``[hydraulic]
    observer_pole`` (the robust design's search over it); ``delay_ticks``: the sampled loop's
    compute delay instead of the nominal plant's ``[workspace] compute_delay_ticks``; ``stack``: the truth's
    open loops at the poses if already built (``WorkspaceResult.stack`` of an earlier call on
    the same truth and poses, for any gains: the law is re-derived for these,
    ``workspace.with_gains``); ``offsets``: those poses only (n x 6 offsets from home) instead
    of the workspace grid."""
    from ..design.coupled.coupled import CoupledModel
    from ..design.coupled.decay import required_decay_rate_rad_s
    from ..laws.platform.decoupling import LegSpaceDecoupling
    from ..design.coupled.sampled import observer_matrices, runtime_sampling
    from ..design.coupled.workspace import analyse_workspace, with_gains

    gf = ctx.gains
    h, nominal = gf.hydraulic, gf.plant
    dec = None
    if h.decoupling == "leg-space-mass":
        dec = ctx.cached("decoupling", lambda: LegSpaceDecoupling(nominal, omega_nom_rad_s=h.omega_h_rad_s, k_sh=h.k_sh))
    if observer_pole is None:
        sampling = ctx.cached("sampling", lambda: runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, nominal,
                                                                   h.observer_pole))
    else:
        dt = 1.0 / nominal.rates.servo_hz
        sampling = (observer_matrices(h.omega_h_rad_s, h.zeta_h, h.k_sh, dt, float(observer_pole)), dt)
    sampling = (*sampling, nominal.workspace.compute_delay_ticks if delay_ticks is None else int(delay_ticks))
    model = CoupledModel(truth.plant, (h.k_df, h.k_vf, h.k_af), cylinder_model="asymmetric", compensated=h.compensated,
                         valve_dynamics=True, decoupling=dec)
    if stack is not None:
        stack = with_gains(stack, model)
    with np.errstate(all="ignore"):
        res = analyse_workspace(truth.plant, (h.k_df, h.k_vf, h.k_af), model=model, sampled=sampling, stack=stack,
                                offsets=offsets)
        z = float(res.min_least_damping)
        sigma = float(res.min_decay_rate_rad_s)
        ratio = max(float(np.max(np.abs(r.load_pressure_ratio))) for r in res.records)
    need = nominal.workspace.min_coupled_damping
    sigma_min = required_decay_rate_rad_s(nominal)     # the nominal plant's requirement (the truth's watchdog is the same)
    limit = 1.0 - nominal.compensation.guard_fraction
    return ({"coupled.damping": Outcome.judge(z - need, {"least_damping": z}),
             "coupled.decay_rate": Outcome.judge(sigma - sigma_min, {"decay_rate_rad_s": sigma}),
             "coupled.gravity_load": Outcome.judge(limit - ratio, {"load_pressure_ratio": ratio})}, res)


def truth_servo(ctx, truth):
    """The stored three-state gains closing the loop on the truth's single-leg servo model."""
    from ..design.servo.flow_gain import placed_servo_model
    from ..design.impedance.stability import ServoTF

    h = ctx.gains.hydraulic
    p = truth.plant
    p = p.replace(cylinder=replace(p.cylinder, load_mass_kg=p.cylinder.load_mass_kg * truth.servo_mass_factor))
    sm = placed_servo_model(p, cylinder_model=h.cylinder_model, compensated=h.compensated)
    return ServoTF.three_state(sm.omega_h_rad_s, sm.zeta_h, sm.k_sh, h.k_df, h.k_vf, h.k_af)


def truth_axes(ctx, truth):
    """The stored impedance per axis over the truth's environment range: the nominal rig's
    range scaled by the sample's port stiffness (``truth.perturbed_plant``), not the range
    the design claims (a design proven beyond the plant's range is judged on the truth's)."""
    from ..design.impedance.check import AxisSpec
    from ..plant.file import AXES

    imp, k = ctx.gains.impedance, truth["port_stiffness_factor"]
    stated = ctx.gains.plant.impedance
    env = truth.plant.environment
    return tuple(AxisSpec(axis=a, m_d=imp.mass[n], b_d=imp.damping[n], k_d=imp.stiffness[n],
                          k_e_min=env.stiffness_min[n], k_e_max=env.stiffness_max[n],
                               k_e_nominal=min(max(env.stiffness_nominal[n], env.stiffness_min[n]), env.stiffness_max[n]),
                               b_e=imp.environment_damping[n], m_e=imp.environment_mass[n], f_r=imp.desired_force[n],
                               dx_e=stated.position_estimate_error[n],
                               dk_e=stated.stiffness_estimate_error[n] * k)
                 for n, a in enumerate(AXES))


def _contact(ctx, truth) -> dict[str, Outcome]:
    from ..design.impedance.check import check_axis, hydraulic_contact

    servo = truth_servo(ctx, truth)
    verdicts, seen = [], {}
    for spec in truth_axes(ctx, truth):
        key = (spec.m_d, spec.b_d, spec.k_d, spec.k_e_min, spec.k_e_max, spec.b_e, spec.m_e)
        if key not in seen:
            seen[key] = check_axis(spec, servo, hydraulic=hydraulic_contact(spec, servo))
        verdicts.append(seen[key])
    eq54 = min(v.zeta_d - v.bound_min_zeta_d for v in verdicts)
    freq = min(v.frequency_margin for v in verdicts)
    loss = min(min(v.contact_min_ideal, -math.inf if v.contact_min_hydraulic is None else v.contact_min_hydraulic)
               for v in verdicts)
    from ..design.impedance.servo_contact import CONTACT_TOLERANCE

    return {"contact.eq54": Outcome(ok=all(v.bound_ok for v in verdicts), margin=eq54),
            "contact.frequency": Outcome(ok=all(v.frequency_ok for v in verdicts), margin=freq),
            "contact.loss": Outcome(ok=all(v.contact_ok_ideal and v.contact_ok_hydraulic for v in verdicts),
                                    margin=loss + CONTACT_TOLERANCE, metrics={"min_penetration_ratio": loss})}


def _adaptive(ctx, truth) -> dict[str, Outcome]:
    return adaptive_outcomes(ctx, truth, truth_servo(ctx, truth))


def adaptive_outcomes(ctx, truth, servo) -> dict[str, Outcome]:
    """The ``adaptive`` evaluation with the truth's servo (``truth_servo``) given: a caller
    evaluating several gain sets on one truth builds it once."""
    from ..plant.sections.adaptive import AdaptiveParams
    from ..design.single_axis.adaptive_job import Scenario, physics_failures
    from ..design.single_axis.single_axis import SingleAxisModel, simulate

    a = ctx.gains.adaptive
    crit = ctx.dispersions.criteria
    scenario = Scenario(name="robustness", k_e_n_per_m=a.scenario_k_e_n_per_m * truth["port_stiffness_factor"],
                        x_e_m=a.scenario_x_e_m + truth["port_position_error_m"], f_r_n=a.desired_force_n,
                        k_e_initial=a.k_e_initial, x_e_initial=a.x_e_initial, x_start_m=a.x_start_m,
                        duration_s=a.duration_s, port_amplitude_m=truth["sway_amplitude_m"],
                        port_speed_m_s=truth["sway_speed_m_s"], port_wave="triangle")
    params = AdaptiveParams(gamma1=a.gamma1, gamma2=a.gamma2, stiffness_min=a.stiffness_min,
                            stiffness_max=a.stiffness_max, contact_gate_n=a.contact_gate_n,
                            freeze_out_of_contact=a.freeze_out_of_contact)
    model = SingleAxisModel(m_d=a.impedance_m_d, b_d=a.impedance_b_d, k_d=a.impedance_k_d, f_r=a.desired_force_n,
                            servo=servo, dt_s=a.control_period_s, adaptive=params, adaptive_on=True,
                            k_e_initial=a.k_e_initial, x_e_initial=a.x_e_initial, x_start_m=a.x_start_m)
    env = scenario.environment(a.control_period_s, seed=truth.noise_seed,
                               force_noise_n=a.force_noise_n * truth["force_noise_factor"],
                               position_noise_m=a.position_noise_m * truth["position_noise_factor"])
    limit = (ctx.gains.limits or ctx.gains.plant.limits).contact_force_limit_n
    with np.errstate(all="ignore"):
        run = simulate(model, env, engine="python")
        f, t = run["force_n"], run.t_s
        failures = physics_failures(run, force_limit_n=limit)
    fr = a.desired_force_n
    band = crit.force_error_max_fraction * fr
    err = float(abs(f[-1] - fr)) if np.isfinite(f[-1]) else math.inf
    outside = np.nonzero(~(np.abs(f - fr) <= band))[0]
    settle = 0.0 if len(outside) == 0 else (math.inf if outside[-1] >= len(f) - 1 else float(t[outside[-1] + 1]))
    contact = np.nonzero(f > 0)[0]
    least = float(np.min(f[contact[0]:])) if len(contact) and np.all(np.isfinite(f)) else -math.inf
    peak = float(np.max(f)) if np.all(np.isfinite(f)) else math.inf
    if not len(contact):
        failures.append("the connector never touched the port")
    return {"adaptive.physics": Outcome(ok=not failures, margin=min(least, limit - peak),
                                        metrics={"peak_force_n": peak}),
            "adaptive.force_error": Outcome.judge(band - err, {"final_force_error_n": err}),
            "adaptive.settling": Outcome.judge(crit.settling_time_max_s - settle, {"settling_time_s": settle})}


register(Evaluation(
    "coupled", (Criterion("coupled.damping", "1", "least damping over the workspace grid - required",
                          ("least_damping",), margin_decides=True),
                Criterion("coupled.decay_rate", "rad/s", "slowest pole's -Re(s) over the grid (sampled: -ln|z|/T) - "
                          "1 / [runtime] watchdog_s", ("decay_rate_rad_s",), margin_decides=True),
                Criterion("coupled.gravity_load", "1", "(1 - guard) - gravity's |p_L|/p_s",
                          ("load_pressure_ratio",), margin_decides=True)),
    _coupled, cheap=False, doc="the coupled platform over the workspace grid (continuous and sampled)"))
register(Evaluation(
    "contact", (Criterion("contact.eq54", "1", "zeta_d - the eq. 54 bound, least over the axes"),
                Criterion("contact.frequency", "1", "the exact eq. 53 numerator margin, least over the axes"),
                Criterion("contact.loss", "1", "least penetration / step (ideal and hydraulic servo)",
                          ("min_penetration_ratio",))),
    _contact, cheap=True, doc="the three contact verdicts over the port's stiffness range"))
register(Evaluation(
    "adaptive", (Criterion("adaptive.physics", "N", "least force after first contact, and limit - peak",
                           ("peak_force_n",)),
                 Criterion("adaptive.force_error", "N", "band - |f(end) - f_r|", ("final_force_error_n",),
                           margin_decides=True),
                 Criterion("adaptive.settling", "s", "settling_time_max_s - time into the band",
                           ("settling_time_s",), margin_decides=True)),
    _adaptive, cheap=True, doc="the adaptive force loop on the port (final force error, settling)"))
