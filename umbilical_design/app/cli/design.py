"""`design`: the main job, a complete proven gain file in one command."""

from __future__ import annotations

import click

from ...core.version import __version__
from .support import (CriterionFailed, command_line, dumps_json, guarded, json_option, plant_option, prepare_out_dir,
                      quiet_option, reporter)


@click.command("design")
@plant_option
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="out", show_default=True,
              help="Folder for the plots and data of every step; created if missing.")
@click.option("--gains", "gains_path", type=click.Path(dir_okay=False), default=None,
              help="Gain file to write (replaced whole, atomically). Default: OUT/gains.toml.")
@click.option("--prove-docking/--no-prove-docking", default=True, show_default=True,
              help="Last proving step: simulate-docking's inserting scenario (section 5.3, fitted to the rig's "
                   "proven workspace, with the runtime on the designed file; a few seconds), its result bound into "
                   "the file's [docking] section; a failed criterion fails the design (exit 1, no file written). "
                   "--no-prove-docking skips it: the output and the file's header then say the file is not proven "
                   "to dock; it fails the default check-gains gate (\"not proven\", exit 1) and the runtime refuses "
                   "it until `simulate-docking --gains FILE --write` (or check-gains --allow-unproven).")
@click.option("--report", "report_path", type=click.Path(dir_okay=False), default=None,
              help="Also write the sign-off report of the written gain file (as `umbilical-design report GAINS "
                   "--plant PLANT --out REPORT`: one HTML file; its docking re-run adds some 10-30 s).")
@click.option("--robust/--nominal", default=False, show_default=True,
              help="--robust: choose omega_nc (backed off to what the rig delivers), the proven contact-stiffness "
                   "range and the following case for a design set drawn from the dispersion file (every choice "
                   "reported with the criterion that bounds it, and the design set's worst case of every cheap "
                   "criterion); a rig no omega_nc fits is refused with the binding criterion and the plant changes "
                   "that would relieve it. --nominal: the plant file's point as stated, omega_nc backed off (said, with "
                   "the criterion that bounds it) only where the request breaks place-poles' limits or the coupled "
                   "proof; a rig no omega_nc fits is refused the same way.")
@click.option("--dispersions", "dispersions_path", type=click.Path(dir_okay=False), default=None,
              help="Dispersion file of --robust (default: the shipped one).")
@json_option
@quiet_option
@guarded
def design(plant_path, out_dir, gains_path, prove_docking, report_path, robust, dispersions_path, as_json, quiet) -> None:
    """The main job: a complete, proven gain file for a rig in one command.

    Runs place-poles, impedance-check --suggest (with the hydraulic servo inside the
    impedance loop), simulate-adaptive on the paper scenario at the rig's force-loop rate,
    verifies the assembled gain file with check-gains, then runs simulate-docking's inserting
    scenario (section 5.3) with the runtime on it and binds the result into the file
    (--no-prove-docking skips it), before writing it. A failing step says which step failed and
    why, and leaves any existing gain file untouched.
    """
    import time
    from pathlib import Path

    from ..reports.render import FigureRenderer, single_threaded_blas

    single_threaded_blas()
    from ..pipeline import STEPS, run_design
    from ...gainfile.update import check_gains_target
    from ...plant.file import load_plant
    from ..reports import jobs
    from ...verify import CheckReport, FileReport

    loaded = load_plant(plant_path)
    dispersions = None
    if robust or dispersions_path is not None:
        from ...robustness.dispersions import load_dispersions

        dispersions = load_dispersions(dispersions_path)
    out = prepare_out_dir(out_dir)
    target = Path(gains_path) if gains_path is not None else out / "gains.toml"
    check_gains_target(target, plant_path=plant_path)       # before an expensive design
    if report_path is not None:
        from .support import check_out_file

        check_out_file("--report", report_path, {"gain file": target, "plant file": plant_path})
    from ...design.servo import place  # noqa: F401  (loaded before the fork: once, for the workers too)
    from ...design.impedance import check  # noqa: F401

    # the figure workers, forked with what is loaded: matplotlib's import and the drawing
    # overlap the design steps
    with FigureRenderer(workers=_figure_workers(prove_docking)) as figures, reporter(quiet=quiet) as rep:
        started = [0.0]

        skipped = {STEPS[4]} if not prove_docking else set()

        def on_step(i, name):
            started[0] = time.perf_counter()
            rep.start(f"[{i + 1}/{len(STEPS)}] {name}", unit="s simulated" if name == STEPS[4] else "")

        def on_done(i, name):
            rep.end(f"[{i + 1}/{len(STEPS)}] {name} " + ("skipped (--no-prove-docking)" if name in skipped else
                                                         f"{time.perf_counter() - started[0]:.2f} s"))

        # each step's figures are drawn as soon as its result exists (written only at the end)
        figure_jobs = {"place-poles": lambda r: jobs.place_poles_jobs(r.place),
                       "impedance-check --suggest": lambda r: jobs.impedance_jobs(r.impedance, r.servo),
                       "simulate-adaptive": lambda r: jobs.adaptive_jobs(r.adaptive),
                       STEPS[4]: lambda r: jobs.docking_jobs(r.docking.run) if r.docking is not None else []}

        def on_result(i, partial):
            for job in figure_jobs.get(STEPS[i], lambda r: [])(partial):
                figures.submit(job)

        choices = None
        if robust:
            from ..design_robust.choices import choose_robust

            t0 = time.perf_counter()
            rep.start(f"[0/{len(STEPS)}] robust choices for the design set")
            choices = choose_robust(loaded, dispersions)
            rep.end(f"[0/{len(STEPS)}] robust choices for the design set {time.perf_counter() - t0:.2f} s")
        result = run_design(loaded, command=command_line(), tool_version=__version__, prove_docking=prove_docking,
                            choices=choices, on_step=on_step, on_done=on_done, on_result=on_result, progress=rep)
        worst = ()
        if choices is not None:
            from ..design_robust.check import design_set_check

            worst = design_set_check(result.gainfile, loaded.plant, dispersions, choices.design_set)
        on_step(len(STEPS) - 1, STEPS[-1])
        # the file verified in memory is the one written: its checks are not run a second time
        report = CheckReport(files=(FileReport(path=str(target), checks=tuple(result.checks)),),
                             plant=loaded.source)
        doc = {"gains": str(target), "omega_nc": result.omega.to_json(), "place_poles": result.place.to_json(),
               "impedance_check": result.impedance.to_json(), "simulate_adaptive": result.adaptive.to_json(),
               "simulate_docking": (result.docking.run.to_json() if result.docking is not None else
                                    {"skipped": "not run (design --no-prove-docking)", "docking_proven": False}),
               "check_gains": report.to_json()}
        if choices is not None:
            doc["robust"] = {**choices.to_json(), "design_set_worst_case": [w.to_json() for w in worst]}
            if result.adaptive_choice is not None:
                doc["robust"]["adaptive"] = result.adaptive_choice.to_json()
        text = dumps_json(doc) + "\n"
        csv = result.adaptive.csv()
        dock = result.docking.run if result.docking is not None else None
        pngs = figures.collect()
        from ...core.atomic import write_files_atomic

        files: dict[Path, bytes] = {out / name: png for name, png in pngs.items()}
        files[out / "adaptive_paper.csv"] = csv.encode("utf-8")
        if dock is not None:
            files[out / f"docking_{dock.scenario.name}.csv"] = dock.csv().encode("utf-8")
        files[out / "design.json"] = text.encode("utf-8")
        files[target] = result.gainfile.dumps().encode("utf-8")     # renamed last
        write_files_atomic(files)              # all or none: a full disk leaves no new file
        on_done(len(STEPS) - 1, STEPS[-1])
    if report_path is not None and report.exit_code == 0:
        with reporter(quiet=quiet) as rep:
            rep.start("sign-off report (the docking proof re-run)")
            _write_report(target, loaded, report_path, quiet=quiet or as_json)
            rep.end()
    if as_json:
        click.echo(dumps_json(doc))
    else:
        pp = result.place.design
        click.echo(f"hydraulic  omega_nc = {pp.omega_nc_rad_s:.2f} rad/s, k_df = {pp.k_df:.6g} V/m, "
                   f"k_vf = {pp.k_vf:.6g} V/(m/s), k_af = {pp.k_af:.6g} V/(m/s^2); bandwidth "
                   f"{pp.bandwidth_rad_s / 6.283185307179586:.2f} Hz, overshoot {pp.overshoot_pct:.2f} %")
        if choices is None and result.omega.backed_off:
            click.echo(f"           {result.omega.bound_text()}")
        ax = result.impedance.axes
        click.echo("impedance  b_d = " + ", ".join(f"{a.spec.b_d:.5g}" for a in ax[:3]) + " N s/m (x, y, z), "
                   + ", ".join(f"{a.spec.b_d:.5g}" for a in ax[3:]) + " N m s/rad (roll, pitch, yaw); k_d = "
                   + ", ".join(f"{a.spec.k_d:.5g}" for a in ax[:3]) + " N/m: every contact and following "
                   "verdict holds")
        m = result.adaptive.metrics
        click.echo(f"adaptive   paper scenario at {1 / result.adaptive.model.dt_s:g} Hz: force {m.final_force_n:.4f} N "
                   f"(f_r {result.adaptive.scenario.f_r_n:g} N), settled at {m.settling_time_s:.3f} s")
        click.echo(_docking_line(result.docking))
        if choices is not None:
            for line in choices.lines() + (result.adaptive_choice.lines() if result.adaptive_choice else []):
                click.echo(line)
            for w in worst:
                click.echo(f"           design set: {w.text()}")
        click.echo(report.summary())
        click.echo(f"wrote {target} and the plots in {out}/")
    if report.exit_code != 0:
        raise CriterionFailed(f"check-gains failed on the written file {target}")


def _write_report(target, loaded, report_path, *, quiet: bool) -> None:
    """The sign-off report of the gain file just written (``reports.html_report``), against the
    plant file it was designed from (the shipped rig: its own [plant] copy)."""
    from pathlib import Path

    from ...core.atomic import write_text_atomic
    from ..reports.html_report import build_report

    plant = None if loaded.source.startswith("<") else loaded.source
    result = build_report(str(target), plant_path=plant, command=command_line())
    out = Path(report_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out, result.html)
    if not quiet:
        click.echo(f"wrote the sign-off report {out} ({len(result.checks)} criteria, {len(result.figures)} figures)",
                   err=True)


def _docking_line(proof) -> str:
    """design's summary line of step 5: the bound docking result, or plainly that there is none."""
    if proof is None:
        return ("docking    NOT proven (not run: --no-prove-docking): the file has no [docking] section, so it "
                "FAILS the default gate (check-gains exits 1, \"not proven\") and the runtime refuses it, until "
                "`umbilical-design simulate-docking --gains FILE --write` (check-gains --allow-unproven accepts it)")
    d = proof.section
    return (f"docking    {d.scenario} (section 5.3, seed {d.seed}, {d.force_sensor} sensor): the pins "
            f"{d.capture_error_m * 1e3:.2f} mm off their holes at chamfer entry (<= {d.capture_width_m * 1e3:.2f} mm "
            f"capture), latched {d.latched} after {d.time_to_dock_s:.2f} s (the section 5.3 gate held the advance "
            f"{d.gate_hold_s:.2f} s), peak contact force {d.peak_contact_force_n:.1f} N "
            f"(<= {d.force_criterion_n:g} N), home at the end; {d.simulated_s:g} s simulated in "
            f"{proof.run.wall_s:.2f} s; bound into [docking]")




def _figure_workers(prove_docking: bool) -> int | None:
    """Figure workers: with the docking proof (the longest step, in this process) one, so that on
    two cores the proof keeps one to itself while the figures are drawn on the other; else the
    renderer's default (``reports.render.default_workers``)."""
    from ..reports.render import default_workers

    return min(1, default_workers()) if prove_docking else None
