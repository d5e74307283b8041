"""`impedance-check`: contact stability of the target impedance (paper §4.2-4.3)."""

from __future__ import annotations

import click

from .support import (CriterionFailed, FiniteFloat, check_out_dir, dumps_json, guarded, json_option, out_option,
                      plant_option, prepare_out_dir)
from ._inputs import axis_values, check_force_option, resolve_plant_and_gains, write_section


@click.command("impedance-check")
@plant_option
@click.option("--gains", "gains_path", type=click.Path(dir_okay=False), default=None,
              help="Gain file: its [hydraulic] servo goes inside the impedance loop and its "
                   "[impedance] section (if any) is the design checked; --write stores the result here.")
@click.option("--md", default=None, help="Target inertia m_d: one value or six (x,y,z,roll,pitch,yaw) [kg | kg m^2].")
@click.option("--bd", default=None, help="Target damping b_d: one value or six [N s/m | N m s/rad].")
@click.option("--kd", default=None, help="Target stiffness k_d: one value or six [N/m | N m/rad].")
@click.option("--ke-range", nargs=2, type=FiniteFloat(gt=0), default=None,
              help="Environment stiffness range MIN MAX for the x, y, z axes [N/m].")
@click.option("--be", type=FiniteFloat(ge=0), default=None, help="Environment damping b_e, x, y, z axes [N s/m].")
@click.option("--me", type=FiniteFloat(ge=0), default=None, help="Environment mass m_e, x, y, z axes [kg].")
@click.option("--fr", type=FiniteFloat(), default=None, help="Desired contact force f_r on the insertion axis x [N].")
@click.option("--servo", "servo_mode", type=click.Choice(["ideal", "hydraulic", "both"]), default="both",
              show_default=True, help="Servo model(s) for the time-domain contact check.")
@click.option("--suggest", is_flag=True,
              help="Choose per axis the smallest b_d passing every verdict over the whole range, times (1 + margin).")
@click.option("--margin", type=FiniteFloat(ge=0, le=10), default=None,
              help="Margin for --suggest [1]. Default: the plant file's impedance.suggest_margin.")
@click.option("--port-speed-mm-s", "port_speed", default=None,
              help="Port speed to follow along x (receding), y, z [mm/s]: 'X,Y,Z' or one value. Default: the "
                   "plant's [following] port_speed_m_s (§5.3: 10, 50, 40; §5.2's tracking: 0,100,80 with --latched).")
@click.option("--port-accel-mm-s2", "port_accel", default=None,
              help="Port acceleration along x, y, z [mm/s^2]: 'X,Y,Z' or one value. Default: [following] "
                   "port_accel_m_s2 (a sway of amplitude A at speed v: v^2/A).")
@click.option("--force-budget-n", type=FiniteFloat(gt=0), default=None,
              help="Contact force the following may spend [N]. Default: [following] force_budget_n (Fig. 20c: "
                   "150 N), or limits.contact_force_limit_n with --latched.")
@click.option("--latched", is_flag=True, help="Judge the latched following (§5.2): the force against the budget only.")
@click.option("--no-feedforward", is_flag=True,
              help="Judge the law without eq. 45's X_d' (the earlier runtime), for comparison.")
@click.option("--write", is_flag=True, help="Store the [impedance] section and its evidence in --gains FILE "
                                              "(only when every verdict holds with --servo both).")
@out_option
@json_option
@guarded
def impedance_check(plant_path, gains_path, md, bd, kd, ke_range, be, me, fr, servo_mode, suggest,
                    margin, port_speed, port_accel, force_budget_n, latched, no_feedforward, write, out_dir,
                    as_json) -> None:
    """Contact stability of the target impedance over the environment range (paper §4.2-4.3).

    Three verdicts per axis: the eq. 54 bound, the exact frequency-domain condition of eq. 53,
    and a time-domain contact check (eq. 52) with the ideal servo and with the hydraulic
    three-state servo inside the loop; plus the steady-state force error of eq. 63. Beside them
    the following verdicts for a port moving at the stated speed and acceleration: the lag, the
    force to follow, contact kept along x while the port recedes, the force budget. --suggest
    designs each axis for contact AND following, or names the two bounds that contradict. Exit 0
    when every verdict holds over the whole range, 1 naming each failure, 2 for bad input.
    """
    from .support import figure_renderer
    from ...core.blas_threads import single_threaded_blas

    single_threaded_blas()
    from dataclasses import replace

    from .support import InputError
    from ...design.impedance.check import axes_from_plant, axes_from_section, hydraulic_servo
    from ...design.impedance.following import FollowingCase
    from ...design.impedance.following_check import run_following_check

    figures = figure_renderer(out_dir is not None)     # its workers load matplotlib while the check runs

    if write and gains_path is None:
        raise InputError("--write needs --gains FILE")
    if write and servo_mode != "both":
        raise InputError(f"--write needs --servo both (got {servo_mode}): the gain file is proven for both servo models")
    if ke_range is not None and ke_range[0] > ke_range[1]:
        raise InputError(f"--ke-range = {ke_range[0]:g} {ke_range[1]:g}: MIN must not exceed MAX")
    md_v = axis_values(md, "--md", gt=0)
    bd_v = axis_values(bd, "--bd", ge=0)
    kd_v = axis_values(kd, "--kd", gt=0)
    if write and (no_feedforward or latched):
        raise InputError("--write judges the runtime's law at the docking's port motion: leave out --no-feedforward "
                         "and --latched")
    speed_v = _xyz(port_speed, "--port-speed-mm-s", 1e-3)
    accel_v = _xyz(port_accel, "--port-accel-mm-s2", 1e-3)
    loaded, gains = resolve_plant_and_gains(plant_path, gains_path, writing=write)
    if fr is not None:
        check_force_option("--fr", fr, loaded.plant, gains)
    check_out_dir(out_dir)          # output paths are checked before the computation
    plant = loaded.plant
    axes = list(axes_from_plant(plant))
    stored = gains.impedance if gains is not None else None
    for n, spec in enumerate(axes):
        if stored is not None:
            spec = replace(spec, m_d=stored.mass[n], b_d=stored.damping[n], k_d=stored.stiffness[n],
                           k_e_min=stored.stiffness_min[n], k_e_max=stored.stiffness_max[n],
                           b_e=stored.environment_damping[n], m_e=stored.environment_mass[n],
                           f_r=stored.desired_force[n])
        if md_v:
            spec = replace(spec, m_d=md_v[n])
        if bd_v:
            spec = replace(spec, b_d=bd_v[n])
        if kd_v:
            spec = replace(spec, k_d=kd_v[n])
        if n < 3:
            if ke_range is not None:
                lo, hi = ke_range
                spec = replace(spec, k_e_min=lo, k_e_max=hi, k_e_nominal=min(max(spec.k_e_nominal, lo), hi))
            if be is not None:
                spec = replace(spec, b_e=be)
            if me is not None:
                spec = replace(spec, m_e=me)
        if n == 0 and fr is not None:
            spec = replace(spec, f_r=fr)
        axes[n] = spec
    servo = omega = None
    if servo_mode != "ideal":
        servo, omega, _ = hydraulic_servo(plant, gains.hydraulic if gains is not None else None)
    m = plant.impedance.suggest_margin if margin is None else margin
    f = plant.following
    case = FollowingCase.from_plant(
        plant, speed=None if speed_v is None else speed_v + tuple(f.port_speed_m_s[3:]),
        accel=None if accel_v is None else accel_v + tuple(f.port_accel_m_s2[3:]), force_budget_n=force_budget_n,
        feedforward=not no_feedforward, latched=latched)
    full = run_following_check(tuple(axes), servo=servo, servo_mode=servo_mode, servo_omega_nc_rad_s=omega,
                               suggest=suggest, margin=m, case=case)
    if servo is not None:        # the engaged admittance's verdicts through the hydraulic servo
        from ...design.impedance.latched import latched_verdicts
        full = replace(full, latched=latched_verdicts(plant, servo))
    result = full.contact
    click.echo(dumps_json(full.to_json()) if as_json else full.summary())
    out = prepare_out_dir(out_dir)
    if out is not None:
        from ...core.atomic import write_files_atomic
        from ..reports.jobs import impedance_jobs

        for job in impedance_jobs(result, servo):      # the stability maps are computed in the workers
            figures.submit(job)
        files = {out / name: png for name, png in figures.collect().items()}
        files[out / "impedance_check.json"] = (dumps_json(full.to_json()) + "\n").encode("utf-8")
        write_files_atomic(files)                      # all or none
        written = list(files)
        if not as_json:
            click.echo("wrote " + ", ".join(str(p) for p in written))
    if not full.ok:
        raise CriterionFailed(f"{len(full.failures)} verdict(s) failed" + ("" if as_json else ", see FAIL above")
                              + ("; nothing was written" if write else ""))
    if write:
        from ...design.impedance.section import impedance_section_from_check

        write_section(gains_path, loaded, "impedance", impedance_section_from_check(result), as_json=as_json)
        from ...design.impedance.section import following_section_from_check

        write_section(gains_path, loaded, "following", following_section_from_check(full), as_json=as_json)


def _xyz(text, name: str, scale: float):
    """'v' or 'x,y,z' (>= 0, finite) -> three floats times ``scale`` (None when not given)."""
    if text is None:
        return None
    from .support import InputError

    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) not in (1, 3):
        raise InputError(f"{name} = {text!r}: give one value for x, y, z or three (x,y,z)")
    conv = FiniteFloat(ge=0)
    try:
        vals = [conv.convert(p, None, None) * scale for p in parts]
    except click.BadParameter as exc:
        raise InputError(f"{name} = {text!r}: {exc.message}") from None
    return tuple(vals * 3) if len(vals) == 1 else tuple(vals)
