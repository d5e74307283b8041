"""``umbilical-design workspace``: the coupled platform over the workspace. A self-contained
command (``cli.py`` registers it); thin over ``dynamics.study`` and ``reports.workspace_plots``."""

from __future__ import annotations

import click

from .support import (CriterionFailed, InputError, dumps_json, guarded, json_option, out_option, plant_option,
                      prepare_out_dir, progress, quiet_option)


@click.command("workspace")
@plant_option
@click.option("--gains", "gains_path", type=click.Path(dir_okay=False), default=None,
              help="Take the three-state gains (and the plant) from this gain file. Default: place-poles' "
                   "design for the plant.")
@click.option("--cylinder", "cylinder_model", type=click.Choice(["asymmetric", "symmetric"]), default="asymmetric",
              show_default=True, help="Leg stiffness: single-rod A1^2/V1 + A2^2/V2 per leg, or eq. 26's symmetric model.")
@click.option("--ideal-valve", is_flag=True, help="Leave the valve's own dynamics out of the loop.")
@click.option("--decoupling", type=click.Choice(["none", "leg-space-mass"]), default=None,
              help="The runtime's leg law: 'leg-space-mass' decouples the legs through M_l(q), 'none' sends the "
                   "three-state command as it is. Default: the gain file's [hydraulic] decoupling, else the "
                   "plant's [design] decoupling.")
@click.option("--resolution", type=click.IntRange(3, 61), default=15, show_default=True,
              help="Points per axis of the x-y, x-z and roll-pitch maps.")
@click.option("--search-design", is_flag=True,
              help="Also search the per-leg design mass and omega_nc ratio that give the widest omega_nc "
                   "keeping the workspace's minimum coupled damping (values for [cylinder] load_mass_kg "
                   "and [design] omega_nc_ratio).")
@click.option("--from-mission", is_flag=True,
              help="Prove the box derived from the mission's port envelope (tracking, inserting, following, "
                   "widened by [limits] tracking_error_far_m, rotations +- the guide pins' misalignment room, "
                   "clipped to the legs' reach) instead of the file's, say per axis what the legs do not reach "
                   "(mm), and print the [workspace] section to put in the plant file (from_mission = true).")
@out_option
@json_option
@quiet_option
@guarded
def workspace(plant_path, gains_path, cylinder_model, ideal_valve, decoupling, resolution, search_design, from_mission,
              out_dir, as_json, quiet) -> None:
    """The coupled 6-dof platform (eq. 14) with the three-state gains, over the workspace.

    Re-runs the gains on the whole platform (six legs sharing one 600 kg body, each leg's
    stiffness from its chambers at its extension, gravity's operating point, the valve's
    dynamics) at every pose of the plant's [workspace] grid: least damping, worst pose and
    pole, modal masses, leg stiffness, gravity load and reach. --from-mission proves the box
    derived from the mission's port envelope instead and prints it as the plant file's
    [workspace] section. Maps (x-y, x-z, roll-pitch) go to --out. Exits 1 when a pose is under-damped or out of reach. Distances in mm and
    frequencies in Hz in the plots; SI in --json.
    """
    from ...plant.file import load_plant

    mission = None
    if gains_path is not None:
        if plant_path is not None:
            raise InputError("--plant: give either --plant or --gains (a gain file carries its plant)")
        from ...gainfile.file import load_gainfile

        gf = load_gainfile(gains_path)
        if gf.hydraulic is None:
            raise InputError(f"--gains {gains_path}: has no [hydraulic] section")
        plant, h = gf.plant, gf.hydraulic
        if from_mission:
            plant, mission = _with_mission_box(plant)
        gains, source, comp = (h.k_df, h.k_vf, h.k_af), f"[hydraulic] of {gains_path}", h.compensated
        servo, pole = (h.omega_h_rad_s, h.zeta_h, h.k_sh), h.observer_pole
        mode = h.decoupling if decoupling is None else decoupling
    else:
        from ...design.servo.place import OmegaRequest, run_place_poles

        loaded = load_plant(plant_path)
        if from_mission:              # the design placed for the plant with the mission's box, as `design` would
            loaded, mission = _with_mission_box(loaded)
        plant = loaded.plant
        d = run_place_poles(loaded, OmegaRequest()).design
        gains, source, comp = d.gains, f"place-poles for {loaded.source} (m_l = {plant.cylinder.load_mass_kg:g} kg, " \
                                        f"omega_nc = {d.omega_nc_rad_s:.4g} rad/s)", None
        servo, pole = (d.servo.omega_h_rad_s, d.servo.zeta_h, d.servo.k_sh), plant.runtime.observer_pole
        mode = plant.design.decoupling if decoupling is None else decoupling
    from ...laws.platform.decoupling import LegSpaceDecoupling
    from ...design.coupled.sampled import runtime_sampling
    from ...design.coupled.study import SLICES, run_workspace

    with progress(1 + len(SLICES), "coupled loop", quiet=quiet, unit="parts") as bar:
        study = run_workspace(plant, gains, gains_source=source, cylinder_model=cylinder_model, compensated=comp,
                              valve_dynamics=not ideal_valve, resolution=resolution, progress=bar.update,
                              sampled=(*runtime_sampling(*servo, plant, pole), plant.workspace.compute_delay_ticks),
                              decoupling=(LegSpaceDecoupling(plant, omega_nom_rad_s=servo[0], k_sh=servo[2])
                                          if mode == "leg-space-mass" else None))
    doc = study.to_json()
    if mission is not None:
        doc["mission"] = mission.to_json()
    search = None
    if search_design:
        from ...design.coupled.design_search import search_coupled_design

        search = search_coupled_design(plant)
        doc["search"] = None if search is None else {
            "load_mass_kg": search.load_mass_kg, "omega_nc_ratio": search.omega_nc_ratio,
            "omega_nc_rad_s": search.omega_nc_rad_s, "gains": list(search.gains),
            "min_least_damping": search.min_least_damping, "worst_pose": search.worst_pose}
    out = prepare_out_dir(out_dir)
    written = []
    if out is not None:
        from ...core.atomic import write_text_atomic
        from ..reports.plots import save_figure
        from ..reports.workspace_plots import workspace_slice_figure

        for sl in study.slices:
            written.append(save_figure(workspace_slice_figure(study, sl), out / f"workspace_{sl.name}.png"))
        write_text_atomic(out / "workspace.json", dumps_json(doc) + "\n")
        written.append(out / "workspace.json")
    if as_json:
        click.echo(dumps_json(doc))
    else:
        if mission is not None:
            click.echo(mission.text())
        click.echo(study.summary())
        if search_design:
            click.echo("search       " + ("no (m_l, omega_nc) pair keeps the required damping" if search is None else
                                          f"m_l = {search.load_mass_kg:.0f} kg, omega_nc = {search.omega_nc_ratio:.2f} "
                                          f"omega_h = {search.omega_nc_rad_s:.2f} rad/s: least damping "
                                          f"{search.min_least_damping:.3f}"))
        if written:
            click.echo("wrote " + ", ".join(str(p) for p in written))
        if mission is not None:
            click.echo("the plant file's section (SI; the box proven above):\n" + mission.section_toml().rstrip())
    if not study.ok:
        g = study.grid
        w = g.worst
        why = []
        if g.min_least_damping < g.required_min_damping:
            why.append(f"the coupled loop's least damping {g.min_least_damping:.4g} (pole "
                       f"{w.damping_pole.real:.4g}{w.damping_pole.imag:+.4g}j rad/s at pose "
                       f"{[round(float(v), 5) for v in w.pose]}) is below workspace.min_coupled_damping = "
                       f"{g.required_min_damping:g}")
        if not g.decays:
            slow = g.records[g.slowest_index]
            why.append(f"its slowest pole decays at {g.min_decay_rate_rad_s:.4g} rad/s (at pose "
                       f"{[round(float(v), 5) for v in slow.pose]}), below the required "
                       f"{g.required_min_decay_rate_rad_s:.4g} rad/s (1 / [runtime] watchdog_s)")
        if not g.reachable:
            why.append("a workspace pose is out of the legs' reach")
        raise CriterionFailed("; ".join(why))


def _with_mission_box(obj):
    """``obj`` (a plant, or a loaded plant) with its [workspace] the mission's box, and the derivation."""
    from dataclasses import replace

    from ...verify.mission_workspace import derive_workspace

    plant = getattr(obj, "plant", obj)
    mission = derive_workspace(plant)
    plant = replace(plant, workspace=mission.workspace)
    return (replace(obj, plant=plant) if plant is not obj and hasattr(obj, "plant") else plant), mission
