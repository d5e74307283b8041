"""`place-poles`: three-state feedback gains (paper §3.3, eq. 43 corrected)."""

from __future__ import annotations

import click

from .support import (CriterionFailed, FiniteFloat, check_out_dir, dumps_json, guarded, json_option, out_option,
                      plant_option, prepare_out_dir)
from ._inputs import write_section


@click.command("place-poles")
@plant_option
@click.option("--omega-nc-hz", type=FiniteFloat(gt=0), default=None,
              help="Requested omega_nc of eq. 41 [Hz].")
@click.option("--omega-nc-rad-s", type=FiniteFloat(gt=0), default=None,
              help="Requested omega_nc [rad/s].")
@click.option("--omega-nc-ratio", type=FiniteFloat(gt=0), default=None,
              help="Requested omega_nc as a multiple of omega_h. Default: the plant file's "
                   "design.omega_nc_ratio.")
@click.option("--cylinder", "cylinder_model", type=click.Choice(["symmetric", "asymmetric"]),
              default=None, help="omega_h model: eq. 26 (symmetric) or the single-rod form. "
                                 "Default: the plant file's design.cylinder_model.")
@click.option("--compensation/--no-compensation", default=None,
              help="Design for the plant with or without flow compensation h(p_L) (which "
                   "removes k_c from zeta_h). Default: the plant file's compensation.enabled.")
@click.option("--gains", "gains_path", type=click.Path(dir_okay=False), default=None,
              help="Write or update the [hydraulic] section of this gain file (atomically).")
@click.option("--show-derivation", is_flag=True,
              help="Print the sympy derivation of the gains and the Routh conditions, then exit.")
@click.option("--latex", is_flag=True, help="With --show-derivation: LaTeX instead of text.")
@out_option
@json_option
@guarded
def place_poles(plant_path, omega_nc_hz, omega_nc_rad_s, omega_nc_ratio, cylinder_model,
                compensation, gains_path, show_derivation, latex, out_dir, as_json) -> None:
    """Three-state feedback gains placed against the ideal third-order response.

    Computes k_df, k_vf, k_af (paper eq. 43, corrected), recomputes the poles of A - B K_f,
    the full Routh condition, bandwidth and step figures, and compares a Ziegler-Nichols PID
    on the same plant. A request the rig cannot deliver exits 1 with the reason in numbers
    and writes nothing.
    """
    if show_derivation:
        from ...design.servo.symbolic import render

        click.echo(render(latex=latex))
        return
    from ...design.servo.place import OmegaRequest, run_place_poles
    from ...plant.file import load_plant

    if gains_path is not None:
        from ...gainfile.update import check_gains_target

        check_gains_target(gains_path, plant_path=plant_path)
    loaded = load_plant(plant_path)
    check_out_dir(out_dir)          # output paths are checked before the computation
    result = run_place_poles(loaded, OmegaRequest(rad_s=omega_nc_rad_s, hz=omega_nc_hz,
                                                  ratio=omega_nc_ratio),
                             cylinder_model=cylinder_model, compensated=compensation)
    click.echo(dumps_json(result.to_json()) if as_json else result.summary())
    if not result.feasible:
        why = ("; ".join(result.design.violations) if as_json
               else f"{len(result.design.violations)} limit(s) violated, see REFUSED above")
        raise CriterionFailed(f"the rig cannot deliver omega_nc = {result.design.omega_nc_rad_s:.4g} rad/s: {why}; "
                              "nothing was written")
    out = prepare_out_dir(out_dir)
    if out is not None:
        from ...core.atomic import write_text_atomic
        from ..reports.plots import save_figure, servo_bode_figure, servo_step_figure

        lim = result.limits
        written = [save_figure(servo_bode_figure(result.design, result.pid, limits=lim), out / "servo_bode.png"),
                   save_figure(servo_step_figure(result.design, result.pid, input_max_v=lim.input_max_v),
                               out / "servo_step.png")]
        write_text_atomic(out / "place_poles.json", dumps_json(result.to_json()) + "\n")
        written.append(out / "place_poles.json")
        if not as_json:
            click.echo("wrote " + ", ".join(str(p) for p in written))
    if gains_path is not None:
        from ...design.servo.section import hydraulic_section_from_design

        write_section(gains_path, loaded, "hydraulic", hydraulic_section_from_design(result.design, loaded.plant),
                      as_json=as_json)
