"""`flow-compensation`: the nonlinear valve with and without h(p_L) (paper Figs. 8-9)."""

from __future__ import annotations

import click

from .support import (CriterionFailed, FiniteFloat, check_out_dir, dumps_json, guarded, json_option, out_option,
                      plant_option, prepare_out_dir, progress, quiet_option)


@click.command("flow-compensation")
@plant_option
@click.option("--frequency-hz", "frequencies", type=FiniteFloat(gt=0, le=200), multiple=True,
              help="Reference sinusoid frequency [Hz]; repeat for several. Default: 5, 10, 20, 30.")
@click.option("--load-pressure-ratio", type=FiniteFloat(ge=0, lt=0.9), default=0.4, show_default=True,
              help="Constant external load as a fraction of p_s A: where it holds the operating "
                   "point p_L0 / p_s.")
@click.option("--deadband-v", type=FiniteFloat(ge=0, lt=5), default=None,
              help="The compensation's deadband [V], e.g. a gain file's [hydraulic] compensation_deadband_v "
                   "(derived from the sensor noise). Default: the plant's [compensation] floor.")
@out_option
@json_option
@quiet_option
@guarded
def flow_compensation(plant_path, frequencies, load_pressure_ratio, deadband_v, out_dir, as_json, quiet) -> None:
    """Nonlinear valve-cylinder tracking with and without h(p_L) (paper Figs. 8-9).

    Runs the three-state loop designed for the plant on the nonlinear valve model (eq. 20,
    valve dynamics, a load that moves the operating point) for each frequency, with and
    without the compensation, and reports the acceleration distortion.
    """
    from ...design.servo.flow_study import DEFAULT_FREQUENCIES_HZ, run_flow_study
    from ...design.servo.flow_gain import placed_servo_model
    from ...design.servo.three_state import design_from_plant
    from ...plant.file import load_plant

    loaded = load_plant(plant_path)
    check_out_dir(out_dir)          # output paths are checked before the computation
    plant = loaded.plant
    servo = placed_servo_model(plant, flow_gain="no-load")     # the study's leg is eq. 20's symmetric law
    design = design_from_plant(plant, servo, plant.design.omega_nc_ratio * servo.omega_h_rad_s)
    if design.violations:
        raise CriterionFailed("the plant's default three-state design is refused: " + "; ".join(design.violations))
    freqs = tuple(frequencies) or DEFAULT_FREQUENCIES_HZ
    with progress(2 * len(freqs), "simulating", quiet=quiet, unit="runs") as bar:
        study = run_flow_study(plant, servo, design.gains, frequencies_hz=freqs,
                               load_pressure_ratio=load_pressure_ratio, progress=bar.update, deadband_v=deadband_v)
    doc = {
        "plant": {"rig": plant.rig, "source": loaded.source, "sha256": loaded.sha256},
        "load_pressure_ratio": study.load_pressure_ratio,
        "deadband_v": deadband_v if deadband_v is not None else plant.compensation.deadband_fraction * plant.valve.input_max_v,
        "load_force_n": study.load_force_n,
        "omega_nc_rad_s": design.omega_nc_rad_s,
        "method": study.method,
        "tones": [{"frequency_hz": t.frequency_hz, "amplitude_m": t.amplitude_m,
                   "thd_compensated_pct": t.thd_compensated_pct,
                   "thd_uncompensated_pct": t.thd_uncompensated_pct,
                   "residual_compensated_pct": t.accel_error_compensated_pct,
                   "residual_uncompensated_pct": t.accel_error_uncompensated_pct}
                  for t in study.tones],
    }
    if as_json:
        click.echo(dumps_json(doc))
    else:
        click.echo(f"load {study.load_force_n / 1e3:.2f} kN holds p_L at {load_pressure_ratio:g} p_s; "
                   f"three-state loop at omega_nc = {design.omega_nc_rad_s:.1f} rad/s")
        from ...core.table import format_table, num

        rows = [[num(t.frequency_hz), num(t.amplitude_m * 1e3), num(t.thd_uncompensated_pct),
                 num(t.thd_compensated_pct)] for t in study.tones]
        for line in format_table(["f [Hz]", "amp [mm]", "THD without [%]", "THD with [%]"], rows, left=0):
            click.echo(line)
    out = prepare_out_dir(out_dir)
    if out is not None:
        from ...core.atomic import write_text_atomic
        from ..reports.plots import flow_distortion_figure, flow_tracking_figure, save_figure

        save_figure(flow_tracking_figure(study), out / "flow_tracking.png")
        save_figure(flow_distortion_figure(study), out / "flow_distortion.png")
        write_text_atomic(out / "flow_compensation.json", dumps_json(doc) + "\n")
        if not as_json:
            click.echo(f"wrote {out / 'flow_tracking.png'}, {out / 'flow_distortion.png'}, "
                       f"{out / 'flow_compensation.json'}")


