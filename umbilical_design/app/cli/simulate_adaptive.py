"""`simulate-adaptive`: the adaptive impedance of eqs. 78-82, simulated."""

from __future__ import annotations

import click

from .support import (CriterionFailed, FiniteFloat, check_out_dir, dumps_json, guarded, json_option, out_option,
                      plant_option, prepare_out_dir, progress, quiet_option)
from ._inputs import check_force_option, check_proof_options, resolve_plant_and_gains, write_section


@click.command("simulate-adaptive")
@plant_option
@click.option("--gains", "gains_path", type=click.Path(dir_okay=False), default=None,
              help="Gain file: the x-axis [impedance] and the [hydraulic] servo are read from it; "
                   "--write stores the [adaptive] section here.")
@click.option("--scenario", type=click.Choice(["paper", "stiffness-step", "moving-port"]), default="paper",
              show_default=True, help="paper: section 4.5; stiffness-step: k_e triples half way; "
                                      "moving-port: the port sways along the insertion axis.")
@click.option("--ke", type=FiniteFloat(gt=0), default=None, help="True environment stiffness k_e [N/m].")
@click.option("--xe", type=FiniteFloat(), default=None, help="True port position x_e [m] (from the origin).")
@click.option("--fr", type=FiniteFloat(gt=0), default=None, help="Desired contact force f_r [N].")
@click.option("--ke0", type=FiniteFloat(gt=0), default=None, help="Initial stiffness estimate k_e~(0) [N/m].")
@click.option("--xe0", type=FiniteFloat(), default=None, help="Initial position estimate x_e~(0) [m].")
@click.option("--x-start", "x_start", type=FiniteFloat(), default=None, help="Connector start position [m].")
@click.option("--gamma1", type=FiniteFloat(gt=0), default=None, help="Stiffness adaptation gain [1/(m^2 s)].")
@click.option("--gamma2", type=FiniteFloat(gt=0), default=None, help="Position adaptation gain [1/s].")
@click.option("--md", type=FiniteFloat(gt=0), default=None, help="Target inertia m_d [kg].")
@click.option("--bd", type=FiniteFloat(ge=0), default=None, help="Target damping b_d [N s/m].")
@click.option("--kd", type=FiniteFloat(gt=0), default=None, help="Target stiffness k_d [N/m].")
@click.option("--servo", "servo_mode", type=click.Choice(["ideal", "hydraulic", "nonlinear"]), default="hydraulic",
              show_default=True, help="Position servo: the paper's ideal G_p = 1, the three-state loop, or the "
                                      "three-state loop on the nonlinear valve with flow compensation (slow).")
@click.option("--freeze/--no-freeze", default=None,
              help="Freeze the estimator out of contact (default: the plant file's adaptive.freeze_out_of_contact).")
@click.option("--duration", type=FiniteFloat(gt=0, le=3600), default=None, help="Simulated time [s].")
@click.option("--dt", "dt_s", type=FiniteFloat(gt=0, le=0.1), default=None,
              help="Control period of the force loop and estimator [s] (default: plant simulation.control_period_s).")
@click.option("--port-amplitude-m", type=FiniteFloat(ge=0), default=None, help="moving-port: sway amplitude [m].")
@click.option("--port-speed-m-s", type=FiniteFloat(ge=0), default=None, help="moving-port: peak sway speed [m/s].")
@click.option("--port-wave", type=click.Choice(["triangle", "sine"]), default=None, help="moving-port: wave shape.")
@click.option("--force-noise-n", type=FiniteFloat(ge=0), default=None, help="Force-sensor noise, standard deviation [N].")
@click.option("--position-noise-m", type=FiniteFloat(ge=0), default=None, help="Position noise, standard deviation [m].")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Noise seed.")
@click.option("--engine", type=click.Choice(["casadi", "python"]), default="casadi", show_default=True,
              help="Evaluator of the (same) tick: compiled once with CasADi, or plain Python.")
@click.option("--write", is_flag=True, help="Store the [adaptive] section in --gains FILE (only if the force settles).")
@out_option
@json_option
@quiet_option
@guarded
def simulate_adaptive(plant_path, gains_path, scenario, ke, xe, fr, ke0, xe0, x_start, gamma1, gamma2, md,
                      bd, kd, servo_mode, freeze, duration, dt_s, port_amplitude_m, port_speed_m_s, port_wave,
                      force_noise_n, position_noise_m, seed, engine, write, out_dir, as_json, quiet) -> None:
    """Adaptive impedance with online estimation of k_e and x_e (paper eqs. 78-82), simulated.

    A single-axis closed loop along the insertion axis: target impedance driven by the force
    error, the position servo, the contact, and the estimator, against a non-adaptive
    baseline with the same impedance and the initial estimates.
    """
    from dataclasses import replace

    from .support import InputError
    from ...design.impedance.check import hydraulic_servo
    from ...design.single_axis.adaptive_job import SCENARIOS, run_adaptive, with_overrides

    if write and gains_path is None:
        raise InputError("--write needs --gains FILE")
    loaded, gains = resolve_plant_and_gains(plant_path, gains_path, writing=write)
    plant = loaded.plant
    if fr is not None:
        check_force_option("--fr", fr, plant, gains)
    check_out_dir(out_dir)          # output paths are checked before the computation
    rates = gains.rates if gains is not None and gains.rates is not None else plant.rates
    if write:
        check_proof_options(scenario=scenario, servo_mode=servo_mode, dt_s=dt_s, force_hz=rates.force_hz,
                            port_options=(port_amplitude_m, port_speed_m_s, port_wave),
                            noise=(force_noise_n, position_noise_m), plant=plant)
    imp = gains.impedance if gains is not None else None
    m_d = md if md is not None else (imp.mass[0] if imp else plant.impedance.mass[0])
    b_d = bd if bd is not None else (imp.damping[0] if imp else plant.impedance.damping[0])
    k_d = kd if kd is not None else (imp.stiffness[0] if imp else plant.impedance.stiffness[0])
    params = plant.adaptive
    params = replace(params, **{k: v for k, v in (("gamma1", gamma1), ("gamma2", gamma2),
                                                   ("freeze_out_of_contact", freeze)) if v is not None})
    sc = with_overrides(SCENARIOS[scenario], k_e_n_per_m=ke, x_e_m=xe, f_r_n=fr, k_e_initial=ke0,
                        x_e_initial=xe0, x_start_m=x_start, duration_s=duration,
                        port_amplitude_m=port_amplitude_m, port_speed_m_s=port_speed_m_s, port_wave=port_wave)
    servo = nonlinear = None
    if servo_mode in ("hydraulic", "nonlinear"):
        servo, _, _ = hydraulic_servo(plant, gains.hydraulic if gains is not None else None)
    if servo_mode == "nonlinear":
        from ...design.servo.flow_study import NonlinearLoop
        from ...design.servo.flow_gain import placed_servo_model
        from ...design.servo.three_state import three_state_gains

        h = gains.hydraulic if gains is not None else None
        sm = placed_servo_model(plant, cylinder_model=h.cylinder_model if h else None, compensated=h.compensated if h else None)
        g3 = (h.k_df, h.k_vf, h.k_af) if h else three_state_gains(sm, plant.design.omega_nc_ratio * sm.omega_h_rad_s)
        nonlinear = NonlinearLoop(plant, sm, g3, compensated=sm.compensated)
    dt = dt_s if dt_s is not None else (1.0 / rates.force_hz if write else plant.simulation.control_period_s)
    ticks = 2 * int(round(sc.duration_s / dt))
    import numpy as np

    with progress(ticks, "simulating", quiet=quiet, unit="ticks") as bar, np.errstate(all="ignore"):
        run = run_adaptive(sc, m_d=m_d, b_d=b_d, k_d=k_d, servo=servo, adaptive=params, dt_s=dt, seed=seed,
                           force_noise_n=plant.sensors.force_noise_n if force_noise_n is None else force_noise_n,
                           position_noise_m=plant.sensors.lvdt_noise_m if position_noise_m is None else position_noise_m,
                           engine=engine, nonlinear=nonlinear, progress=bar.update)
    from ...design.single_axis.adaptive_job import physics_failures

    limit = (gains.limits if gains is not None and gains.limits is not None else plant.limits).contact_force_limit_n
    failures = physics_failures(run.adaptive, force_limit_n=limit)
    base_failures = physics_failures(run.baseline, force_limit_n=limit)
    with np.errstate(all="ignore"):                # a diverged run's figures are nan, said once below
        doc = run.to_json()
        text = None if as_json else run.summary()
    doc.update({"force_limit_n": limit, "failures": failures, "baseline_failures": base_failures})
    click.echo(dumps_json(doc) if as_json else text)
    if not as_json:
        for line in failures:
            click.echo(f"FAIL adaptive: {line}")
        for line in base_failures:
            click.echo(f"note baseline (not a verdict on the adaptive law): {line}")
    out = prepare_out_dir(out_dir)
    if out is not None:
        from ...core.atomic import write_files_atomic
        from ..reports._figure import figure_png
        from ..reports.plots import adaptive_figure

        write_files_atomic({out / f"adaptive_{sc.name}.png": figure_png(adaptive_figure(run)),   # all or none
                            out / f"adaptive_{sc.name}.csv": run.csv().encode("utf-8"),
                            out / f"adaptive_{sc.name}.json": (dumps_json(doc) + "\n").encode("utf-8")})
        if not as_json:
            click.echo(f"wrote {out / f'adaptive_{sc.name}.png'}, {out / f'adaptive_{sc.name}.csv'}, "
                       f"{out / f'adaptive_{sc.name}.json'}")
    if failures:
        raise CriterionFailed("the adaptive run " + "; ".join(failures) + ("; nothing was written" if write else ""))
    if write:
        if run.metrics.settling_time_s is None:
            raise CriterionFailed(f"the force does not settle within 1 % of f_r = {sc.f_r_n:g} N in "
                                  f"{sc.duration_s:g} s (final {run.metrics.final_force_n:.4g} N); nothing was written")
        from ...design.single_axis.section import adaptive_section_from_run

        write_section(gains_path, loaded, "adaptive", adaptive_section_from_run(run), as_json=as_json)
