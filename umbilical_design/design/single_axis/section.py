"""The gain file's [adaptive] section of a settled adaptive run: the estimator's gains, bounds
and initial estimates, and the simulation that proved them (check-gains re-runs it)."""

from __future__ import annotations

from ...gainfile.sections import AdaptiveSection
from ...laws.impedance.adaptive import ORIGIN
from .adaptive_job import AdaptiveRun

__all__ = ["adaptive_section_from_run"]


def adaptive_section_from_run(run: AdaptiveRun) -> AdaptiveSection:
    """The [adaptive] section of a settled :class:`~umbilical_design.design.single_axis.adaptive_job.AdaptiveRun`."""
    p, s, m = run.model.adaptive, run.scenario, run.metrics
    fields = dict(
        gamma1=p.gamma1, gamma2=p.gamma2, stiffness_min=p.stiffness_min, stiffness_max=p.stiffness_max,
        contact_gate_n=p.contact_gate_n, freeze_out_of_contact=p.freeze_out_of_contact,
        k_e_initial=s.k_e_initial, x_e_initial=s.x_e_initial, desired_force_n=s.f_r_n, origin=ORIGIN,
        control_period_s=run.model.dt_s, scenario=s.name, scenario_k_e_n_per_m=s.k_e_n_per_m,
        scenario_x_e_m=s.x_e_m, x_start_m=s.x_start_m, duration_s=s.duration_s, servo=run.model.servo_name,
        impedance_m_d=run.model.m_d, impedance_b_d=run.model.b_d, impedance_k_d=run.model.k_d,
        force_noise_n=run.force_noise_n, position_noise_m=run.position_noise_m, seed=run.seed,
        final_force_n=m.final_force_n, settling_time_s=float(m.settling_time_s),
        lyapunov_initial=run.lyapunov_initial, lyapunov_final=run.lyapunov_final)
    return AdaptiveSection(**fields)
