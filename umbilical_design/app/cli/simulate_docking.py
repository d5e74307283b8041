"""`simulate-docking`: the paper's §5 experiments in closed loop with the runtime controller."""

from __future__ import annotations

import click

from .support import (CriterionFailed, FiniteFloat, InputError, check_out_dir, dumps_json, guarded, json_option,
                      out_option, plant_option, prepare_out_dir, progress, quiet_option)

SCENARIO_NAMES = ("tracking", "inserting", "following", "latched-stop", "vision-lost", "force-spike", "stuck-valve")
SIMULATOR_AMPLITUDE_MAX_MM = 120.0      # the §5.1 target simulator's range
SIMULATOR_SPEED_MAX_MM_S = 100.0        # and its speed


class Triplet(click.ParamType):
    """'X,Y,Z': three finite numbers within [lo, hi] (in the option's unit)."""

    name = "X,Y,Z"

    def __init__(self, lo: float, hi: float) -> None:
        self.lo, self.hi = lo, hi

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        parts = str(value).split(",")
        try:
            vals = tuple(float(p) for p in parts)
        except ValueError:
            vals = ()
        if len(vals) != 3 or not all(self.lo <= v <= self.hi for v in vals):   # (False for nan)
            self.fail(f"{value!r} is not three comma-separated numbers X,Y,Z within [{self.lo:g}, {self.hi:g}]",
                      param, ctx)
        return vals


@click.command("simulate-docking")
@plant_option
@click.option("--gains", "gains_path", type=click.Path(dir_okay=False), default=None,
              help="Gain file the runtime runs (it must pass check-gains). Default: the design of the plant, "
                   "made in memory as `design` would.")
@click.option("--scenario", type=click.Choice(SCENARIO_NAMES), default="inserting", show_default=True,
              help="tracking: section 5.2 (track only); inserting: section 5.3 (track, approach, insert, latch, "
                   "follow, undock, return); following: latched while the port sways in x, y, z; vision-lost, "
                   "force-spike, stuck-valve: inserting with that fault (passes when the runtime stops safely).")
@click.option("--duration", "duration_s", type=FiniteFloat(gt=0, le=3600), default=None,
              help="Simulated time [s] (default: the scenario's, 70 s for inserting).")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="Seed of every sensor's noise and dropouts (the same seed gives the same result).")
@click.option("--sway-amplitude-mm", type=Triplet(0.0, SIMULATOR_AMPLITUDE_MAX_MM), default=None,
              help="Target simulator: triangle amplitude per axis X,Y,Z [mm], each 0-120 (section 5.1).")
@click.option("--sway-speed-mm-s", type=Triplet(0.0, SIMULATOR_SPEED_MAX_MM_S), default=None,
              help="Target simulator: slideway speed per axis X,Y,Z [mm/s], each 0-100 (section 5.1).")
@click.option("--sway-accel-mm-s2", "sway_accel_mm_s2", type=click.FLOAT, default=None,
              help="Target simulator: the slideways' acceleration at each reversal [mm/s^2], > 0; inf: ideal "
                   "triangle waves, the velocity stepping at each corner (default: the scenario's, 1000).")
@click.option("--port-start-mm", type=Triplet(-2000.0, 2000.0), default=None,
              help="The port's start (the waves' midpoint) relative to home X,Y,Z [mm] (inserting: 133,-26,-93).")
@click.option("--vision-noise-px", type=FiniteFloat(ge=0, le=50), default=None,
              help="Camera target-centre noise, standard deviation per image axis [px] (default: the plant's sensors.vision_noise_px).")
@click.option("--laser-noise-mm", type=FiniteFloat(ge=0, le=50), default=None,
              help="Laser range noise, standard deviation [mm] (default: the plant's sensors.laser_noise_m).")
@click.option("--force-noise-n", type=FiniteFloat(ge=0, le=1000), default=None,
              help="Force-plate noise, standard deviation per component [N] (default: the plant's "
                   "sensors.force_noise_n).")
@click.option("--force-sensor", type=click.Choice(["plate", "contact"]), default="plate", show_default=True,
              help="plate: the force plate's reading (contact plus the inertial force and weight of what is in "
                   "front of it, tared); contact: an idealised sensor of the contact wrench alone (a diagnostic).")
@click.option("--fault-at-s", "fault_t_s", type=FiniteFloat(ge=0, le=3600), default=None,
              help="Fault scenarios: when the fault starts [s] (default 4 s, in the approach).")
@click.option("--world", "world", type=click.Choice(["world", "reference"]), default="world", show_default=True,
              help="Plant physics: world (legs with chambers, pin and chamfered holes, compliant port mount) or "
                   "reference (the cross-check: eq. 14 on legs in load pressure, a contact spring along x only; proves nothing).")
@click.option("--write", is_flag=True,
              help="Bind the result into the --gains file's [docking] section (check-gains requires it; design writes "
                   "it by default): only the shipped inserting scenario, fitted to the plant's proven workspace, as "
                   "the plant file's sensors see it (no scenario, noise, sensor or world option but --seed; "
                   "--fit-workspace is implied); written only when every criterion holds.")
@click.option("--fit-workspace", is_flag=True,
              help="Move the port's start (and, only where it is larger than half the box, shrink the sway amplitude, "
                   "saying so) so that the platform's whole path, docked, lies in the plant's proven [workspace] with "
                   "--fit-margin-mm to spare; speeds unchanged. The JSON's scenario_fitted records the change. Not "
                   "with --port-start-mm (it moves the start); a given --sway-amplitude-mm is kept or refused.")
@click.option("--fit-margin-mm", type=FiniteFloat(ge=0, le=1000), default=None,
              help="--fit-workspace: distance kept inside the proven workspace [mm] (default: the plant's [limits] "
                   "tracking_error_far_m, 10 mm: the error the platform may lag the port by).")
@click.option("--seeds", "seeds_text", default=None, metavar="A-B | N",
              help="Run the scenario once for each seed A to B inclusive (or 0 to N-1) and print, per failing seed, "
                   "the failed criteria with their numbers, then the pass count with its Wilson 95 % interval; exit 1 "
                   "if any seed fails. Not with --seed, --write or --out.")
@click.option("--jobs", type=click.IntRange(min=1, max=64), default=1, show_default=True,
              help="--seeds: processes to run the seeds in (the result does not depend on it).")
@click.option("--no-timing", is_flag=True,
              help="Leave the one wall-clock figure out of the JSON (\"realtime_factor\": null), so that one seed "
                   "gives one document, byte for byte.")
@out_option
@json_option
@quiet_option
@guarded
def simulate_docking(plant_path, gains_path, scenario, duration_s, seed, sway_amplitude_mm, sway_speed_mm_s,
                     sway_accel_mm_s2, port_start_mm, vision_noise_px, laser_noise_mm, force_noise_n, force_sensor, fault_t_s, world,
                     write, fit_workspace, fit_margin_mm, seeds_text, jobs, no_timing, out_dir, as_json, quiet) -> None:
    """The docking of paper section 5 in closed loop, with the runtime controller of the machine.

    The runtime (Controller.from_gain_file) ticks at its rates against the simulated rig: six
    hydraulic legs under the platform (eq. 14), the connector's guide pin against the port's
    chamfered holes, the port on its compliant mount moved by the target simulator's triangle
    waves, and the sensors at their rates with noise, latency and bias (LVDT 500 Hz, force
    plate 100 Hz, camera and three lasers 25 Hz, handed to the runtime raw). Prints the phases,
    the tracking errors after convergence, contact, latch, peak force and the return home;
    exit 1 when a criterion fails, among them that the scenario's port path, docked, lies in the
    plant's proven workspace (--fit-workspace moves it there).
    """
    from ...verify.docking_scenarios import SCENARIOS, with_overrides

    _check_fit(fit_workspace, fit_margin_mm, port_start_mm, write)
    seeds = _check_seeds(seeds_text, jobs, write, out_dir)
    if sway_accel_mm_s2 is not None and not sway_accel_mm_s2 > 0.0:         # (False for nan)
        raise InputError(f"--sway-accel-mm-s2 = {sway_accel_mm_s2}: the slideways' acceleration must be > 0 mm/s^2 "
                         "(inf: ideal triangle waves)")
    if write and sway_accel_mm_s2 is not None:
        raise InputError("--write: the docking proof is --scenario inserting as shipped; --sway-accel-mm-s2 is not "
                         "for the proof")
    if write:
        _check_write(gains_path, scenario, duration_s, sway_amplitude_mm, sway_speed_mm_s, port_start_mm,
                     vision_noise_px, laser_noise_mm, force_noise_n, force_sensor, fault_t_s, world)
    check_out_dir(out_dir)
    mm = (lambda v: None if v is None else tuple(x * 1e-3 for x in v))
    sc = with_overrides(SCENARIOS[scenario], duration_s=duration_s, sway_amplitude_m=mm(sway_amplitude_mm),
                        sway_speed_m_s=mm(sway_speed_mm_s), port_start_m=mm(port_start_mm),
                        sway_accel_m_s2=None if sway_accel_mm_s2 is None else sway_accel_mm_s2 * 1e-3,
                        fault_t_s=fault_t_s if SCENARIOS[scenario].fault else None)
    loaded, gains = _plant_and_gains(plant_path, gains_path, quiet=quiet or as_json)
    if write and loaded.plant != gains.plant:        # (before the run: update_design_section would refuse it)
        raise InputError(f"--write: {loaded.source} differs from the plant {gains_path} was designed from "
                         f"({gains.plant_source}); the proof runs the file's own plant: give that plant or none")
    fit = None
    if fit_workspace and not write:          # (--write: the proof fits the shipped scenario itself)
        from ...verify.scenario_workspace import fit_scenario

        fit = fit_scenario(loaded.plant, sc, margin_m=None if fit_margin_mm is None else fit_margin_mm * 1e-3,
                           keep_amplitude=sway_amplitude_mm is not None)
        sc = fit.fitted
    if not (quiet or as_json):               # said before the run: the rig's proof covers only its box
        from ...sim.docking_proof import proof_scenario
        from ...verify.scenario_workspace import port_path

        planned = proof_scenario(loaded.plant).fitted if write else sc
        click.echo("before simulating: " + port_path(loaded.plant, planned).text(), err=True)
    from ...sim.docking_job import run_docking
    from ...sim.sensors import SensorSettings

    sensors = SensorSettings.for_plant(loaded.plant, vision_noise_px=vision_noise_px, force_noise_n=force_noise_n,
                                       laser_noise_m=None if laser_noise_mm is None else laser_noise_mm * 1e-3,
                                       force_reads=force_sensor)
    from ...sim.docking_job import runtime_for_run

    from ...core.errors import GainFileError

    try:
        reads = "contact" if force_sensor == "contact" or world == "reference" else "plate"
        # activated against the plant simulated (--plant: its SHA-256 and contents, else the file's own);
        # not on its proof: this run makes or explores one
        ctl = runtime_for_run(gains, plant=plant_path if plant_path is not None else loaded, force_sensor=reads)
    except GainFileError as exc:
        if "check-gains criteria" in str(exc):        # a readable file the runtime refuses: a criterion
            raise CriterionFailed(f"the runtime refuses the gain file: {exc}") from None
        raise
    if seeds is not None:
        _run_seeds(gains, sc, seeds, loaded, sensors, world, reads, jobs,
                   as_json=as_json, quiet=quiet)
        return
    servo_hz = gains.rates.servo_hz
    # the simulated time, with no total: a run may end before the scenario's duration (home after the undock)
    with progress(None, f"simulating {sc.name} (at most {sc.duration_s:g} s)", quiet=quiet, unit="s simulated") as bar:
        ticked = (lambda n: bar.update(n / servo_hz))
        if write:                            # the proof: the same run, bound into [docking] if it passes
            from ...sim.docking_proof import prove_docking

            proof = prove_docking(gains, seed=seed, progress=ticked, controller=ctl)   # (fitted to its plant)
            run = proof.run
        else:
            run = run_docking(gains, sc, plant=loaded.plant, sensors=sensors, seed=seed, world=world,
                              progress=ticked, controller=ctl)
            if fit is not None:
                from dataclasses import replace

                run = replace(run, scenario_fit=fit)
    doc = run.to_json(timing=not no_timing)
    click.echo(dumps_json(doc) if as_json else run.summary())
    out = prepare_out_dir(out_dir)
    if out is not None:
        from ...core.atomic import write_files_atomic
        from ..reports._figure import figure_png
        from ..reports.docking_plots import docking_error_figure, docking_force_figure, docking_position_figure

        stem = f"docking_{sc.name}"
        files = {out / f"{stem}_position.png": figure_png(docking_position_figure(run)),
                 out / f"{stem}_error.png": figure_png(docking_error_figure(run)),
                 out / f"{stem}_force.png": figure_png(docking_force_figure(run)),
                 out / f"{stem}.csv": run.csv().encode("utf-8"),
                 out / f"{stem}.json": (dumps_json(doc) + "\n").encode("utf-8")}
        write_files_atomic(files)                      # all or none
        written = list(files)
        if not as_json:
            click.echo("wrote " + ", ".join(str(p) for p in written))
    failed = [c for c in run.criteria() if not c.ok]
    if failed:
        raise CriterionFailed(f"{sc.name}: " + "; ".join(run.failure_text(c) for c in failed)
                              + (f"; nothing written to {gains_path}" if write else ""))
    if write:
        _write_section(gains_path, loaded, proof, quiet=as_json)


def _check_seeds(seeds_text, jobs, write, out_dir):
    """--seeds' range (one line, exit 2, on a bad one) and what it does not go with."""
    if seeds_text is None:
        if jobs != 1:
            raise InputError("--jobs is the processes of --seeds: give --seeds too")
        return None
    from ...sim.docking_seeds import parse_seeds

    seeds = parse_seeds(seeds_text)                  # (ParameterError: one line, exit 2)
    ctx = click.get_current_context()
    if ctx.get_parameter_source("seed") == click.core.ParameterSource.COMMANDLINE:
        raise InputError("--seeds runs a range of seeds: give --seeds or --seed, not both")
    if write:
        raise InputError("--write binds one run (--seed) into the gain file; not with --seeds")
    if out_dir is not None:
        raise InputError("--out writes one run's figures and series; not with --seeds")
    return seeds


def _run_seeds(gains, sc, seeds, plant, sensors, world, reads, jobs, *, as_json: bool, quiet: bool) -> None:
    """The sweep (``sim.docking_seeds.run_seeds``): the failing seeds and the pass count; exit 1 if any fails."""
    from ...sim.docking_seeds import run_seeds

    with progress(len(seeds), f"simulating {sc.name} for {len(seeds)} seeds", quiet=quiet or as_json,
                  unit="seeds") as bar:
        res = run_seeds(gains, sc, seeds, plant=plant, sensors=sensors, world=world, force_sensor=reads, jobs=jobs,
                        progress=bar.update)
    click.echo(dumps_json(res.to_json()) if as_json else res.summary())
    if not res.ok:
        lo, hi = res.interval
        raise CriterionFailed(f"{sc.name}: {res.n - res.passed} of {res.n} seeds fail (seeds "
                              + " ".join(str(o.seed) for o in res.failing)
                              + f"); pass rate {100.0 * res.passed / res.n:.1f} %, Wilson 95 % {100.0 * lo:.1f}-{100.0 * hi:.1f} %")


def _check_fit(fit_workspace, fit_margin_mm, port_start_mm, write) -> None:
    """--fit-workspace's combinations: the margin only with it; not with a start it would move."""
    if fit_margin_mm is not None and not fit_workspace:
        raise InputError("--fit-margin-mm is the margin of --fit-workspace: give --fit-workspace too")
    if fit_workspace and port_start_mm is not None:
        raise InputError("--fit-workspace moves the port's start: give --port-start-mm or --fit-workspace, not both")
    if write and fit_margin_mm is not None:
        raise InputError("--write: the docking proof is fitted to the plant's proven workspace at the default margin; "
                         "--fit-margin-mm is not for the proof")


def _check_write(gains_path, scenario, *overrides) -> None:
    """--write binds only the proof check-gains re-runs: the shipped scenario, the plant's sensors."""
    from ...sim.docking_proof import PROOF_SCENARIO

    if gains_path is None:
        raise InputError("--write: give the gain file to bind the docking result into (--gains FILE)")
    duration, amp, speed, start, vision, laser, force, sensor, fault, world = overrides
    changed = [name for name, v in (("--duration", duration), ("--sway-amplitude-mm", amp),
                                    ("--sway-speed-mm-s", speed), ("--port-start-mm", start),
                                    ("--vision-noise-px", vision), ("--laser-noise-mm", laser),
                                    ("--force-noise-n", force), ("--fault-at-s", fault)) if v is not None]
    if sensor != "plate":
        changed.append("--force-sensor " + sensor)
    if world != "world":
        changed.append("--world " + world)
    if scenario != PROOF_SCENARIO or changed:
        raise InputError(f"--write: the docking proof is --scenario {PROOF_SCENARIO} as shipped, with the plant "
                         f"file's sensors (only --seed may be given); got --scenario {scenario}"
                         + (" and " + ", ".join(changed) if changed else ""))


def _write_section(gains_path, loaded, proof, *, quiet: bool) -> None:
    from ...core.version import __version__
    from .support import command_line
    from ...gainfile.file import update_design_section

    if proof.section is None:          # (criteria all held, but nothing to bind: not a proof)
        raise CriterionFailed(f"the run has no figure to bind; nothing written to {gains_path}")
    res = update_design_section(gains_path, loaded, "docking", proof.section, command=command_line(),
                                tool_version=__version__)
    if not quiet:
        for line in res.messages(gains_path):
            click.echo(line)
        click.echo(f"wrote [docking] to {gains_path}: the {proof.section.scenario} result, bound to its plant and "
                   "sections (check-gains checks the binding; --full re-runs it)")


def _plant_and_gains(plant_path, gains_path, *, quiet: bool):
    """The plant file (the truth) and the gain file; without --gains, the plant's design in memory."""
    from ...core.version import __version__
    from .support import command_line
    from ...gainfile.file import load_gainfile
    from ...plant.file import LoadedPlant, load_plant

    if gains_path is not None:
        gains = load_gainfile(gains_path)
        if plant_path is None:
            return LoadedPlant(plant=gains.plant, source=gains.plant_source, sha256=gains.plant_sha256,
                               defaulted=gains.plant_defaults), gains
        return load_plant(plant_path), gains
    loaded = load_plant(plant_path)
    if not quiet:
        click.echo(f"no --gains: designing the gains for {loaded.source} in memory", err=True)
    from ..pipeline import run_design

    from .support import reporter

    with reporter(quiet=quiet) as rep:        # (a pipe: a line every 10 s of the design)
        result = run_design(loaded, command=command_line(), tool_version=__version__, prove_docking=False,
                            on_step=lambda i, name: rep.start(f"designing in memory: {name}"),
                            on_done=lambda i, name: rep.end())
    if not all(c.ok for c in result.checks):
        raise InputError(f"the design of {loaded.source} fails check-gains; give --gains FILE")
    return loaded, result.gainfile
