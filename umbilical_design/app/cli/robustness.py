"""``umbilical-design robustness``: Monte-Carlo over dispersions of the rig, on Dask. Thin over
``robustness.job`` and ``reports.robustness_plots``."""

from __future__ import annotations

import click

from .support import (CriterionFailed, FiniteFloat, InputError, dumps_json, guarded, json_option, out_option,
                      prepare_out_dir, progress, quiet_option)


def _default_jobs() -> int:
    import os

    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


@click.command("robustness")
@click.argument("gains_path", metavar="GAINS", type=click.Path(dir_okay=False))
@click.option("--plant", "plant_path", type=click.Path(dir_okay=False), default=None,
              help="The rig's plant file: the nominal truth the dispersions perturb. Default: the gain file's copy.")
@click.option("--dispersions", "dispersions_path", type=click.Path(dir_okay=False), default=None,
              help="Dispersion file (TOML, umbilical-dispersions/1). Default: the one shipped for the shipped rig.")
@click.option("--samples", type=click.IntRange(1, 10_000_000), default=1000, show_default=True,
              help="Samples of the sweep.")
@click.option("--seed", type=click.IntRange(0, 2**63 - 1), default=0, show_default=True,
              help="Sweep seed: sample i's draws depend on (seed, i) only, whatever the workers.")
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="Workers of the local Dask cluster (one thread each); 1 runs in-process without Dask. "
                   "Default: one per CPU.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Run on the existing Dask cluster whose scheduler is at ADDRESS (tcp://HOST:PORT, or "
                   "tls://HOST:PORT with --tls-ca-file); default $DASK_SCHEDULER_ADDRESS, else a local cluster. "
                   "The scheduler is trusted: it can run code in this process.")
@click.option("--connect-timeout", "connect_timeout_s", type=FiniteFloat(gt=0.0, le=3600.0), default=30.0,
              show_default=True, help="Seconds to connect to --scheduler and complete its handshake (and for a "
                                      "first worker to join).")
@click.option("--tls-ca-file", type=click.Path(dir_okay=False), default=None,
              help="PEM file of the CA that signed the tls:// scheduler's certificate.")
@click.option("--tls-cert", type=click.Path(dir_okay=False), default=None,
              help="PEM file of this client's certificate (and key), for a scheduler that requires one.")
@click.option("--tls-key", type=click.Path(dir_okay=False), default=None,
              help="PEM file of this client's private key, when not in --tls-cert.")
@click.option("--criteria", "criteria_text", default=None, metavar="LIST",
              help="Comma-separated evaluations to run: coupled, contact, adaptive (and following when "
                   "installed), or 'cheap' for all but the coupled grid. Default: every one available.")
@click.option("--docking", is_flag=True, help="Also run simulate-docking's 'inserting' scenario on every sample.")
@click.option("--results", "results_path", type=click.Path(dir_okay=False), default=None,
              help="CSV file the samples stream to as they complete. Default: OUT/samples.csv with --out.")
@click.option("--resume", is_flag=True, help="Continue the results file: evaluate only the samples it lacks.")
@click.option("--batch-size", type=click.IntRange(min=1), default=None,
              help="Samples per Dask task. Default: about 2 s of work, from a pilot sample.")
@click.option("--interval", "interval_method", type=click.Choice(["wilson", "clopper-pearson"]), default="wilson",
              show_default=True, help="The 95 % interval of each failure probability.")
@click.option("--max-failure-probability", type=FiniteFloat(ge=0.0, le=1.0), default=None,
              help="Exit 1 when the failure probability (the estimate) of any criterion, or of any failure at all, exceeds this fraction.")
@out_option
@json_option
@quiet_option
@guarded
def robustness(gains_path, plant_path, dispersions_path, samples, seed, jobs, scheduler, connect_timeout_s,
               tls_ca_file, tls_cert, tls_key, criteria_text, docking, results_path, resume, batch_size,
               interval_method, max_failure_probability, out_dir, as_json, quiet) -> None:
    """Monte-Carlo proof of a gain file over the rig's uncertainty.

    Every sample perturbs the rig (bulk modulus, masses and inertia, leakage, valve bandwidth,
    friction, the port's stiffness and position, sensor noise, vision latency, sway: the
    dispersion file) and evaluates the STORED gains on it: the coupled loop's least damping
    over the workspace grid, the three contact verdicts, the adaptive force loop (and with
    --docking the inserting scenario). Prints per criterion the failure probability with its
    95 % interval and the parameters that drive the failures; --out writes the samples (CSV),
    robustness.json and the figures. Runs on Dask: a local cluster of --jobs workers, or an
    existing one with --scheduler. Exit 1 when --max-failure-probability is exceeded.
    """
    import hashlib
    from pathlib import Path

    from .support import check_out_dir
    from ...gainfile.file import load_gainfile
    from ...plant.file import load_plant
    from ...robustness.context import make_context, select_evaluations
    from ...robustness.dispersions import load_dispersions
    from ...robustness.job import SweepRequest, run_sweep, sweep_identity
    from ...robustness.runners import scheduler_address
    from ...robustness.scheduler import TlsFiles, security_for

    check_out_dir(out_dir)
    address = scheduler_address(scheduler)
    if tls_ca_file is None and (tls_cert or tls_key):
        raise InputError("--tls-cert, --tls-key: need --tls-ca-file (and a tls:// --scheduler)")
    tls = None if tls_ca_file is None else TlsFiles(tls_ca_file, tls_cert, tls_key)
    if address is None and tls is not None:
        raise InputError(f"--tls-ca-file = {tls_ca_file!r}: needs --scheduler tls://HOST:PORT")
    security = None if address is None else security_for(address, tls)
    if resume and results_path is None and out_dir is None:
        raise InputError("--resume: give the results file to continue (--results FILE or --out DIR)")
    if results_path is None and out_dir is not None:
        results_path = str(Path(out_dir) / "samples.csv")
    gf = load_gainfile(gains_path)
    gains_sha = hashlib.sha256(Path(gains_path).read_bytes()).hexdigest()
    if plant_path is not None:
        loaded = load_plant(plant_path)
        plant, plant_sha = loaded.plant, loaded.sha256
    else:
        plant, plant_sha = gf.plant, gf.plant_sha256
    disp = load_dispersions(dispersions_path)
    names = None if criteria_text is None else tuple(p.strip() for p in criteria_text.split(",") if p.strip())
    ctx = make_context(gf, plant, disp, seed=seed, evaluations=select_evaluations(names, docking=docking))
    request = SweepRequest(samples=samples, jobs=_default_jobs() if jobs is None else jobs,
                           scheduler=address, results_path=results_path, resume=resume,
                           batch_size=batch_size, interval_method=interval_method,
                           max_failure_probability=max_failure_probability, connect_timeout_s=connect_timeout_s,
                           security=security)
    if results_path is not None:
        prepare_out_dir(out_dir)
    identity = sweep_identity(ctx, gains_sha256=gains_sha, plant_sha256=plant_sha)
    with progress(samples, "robustness", quiet=quiet, unit="samples") as bar:
        result = run_sweep(ctx, request, identity=identity, progress=bar.update)
    doc = result.to_json()
    doc["dispersions"] = disp.to_json()
    doc["gains"] = str(gains_path)
    out = prepare_out_dir(out_dir)
    written = [] if results_path is None else [Path(results_path)]
    if out is not None:
        from ...core.atomic import write_files_atomic
        from ..reports._figure import figure_png
        from ..reports.robustness_plots import margin_histograms, scatter_matrix

        files = {out / "robustness_margins.png": figure_png(margin_histograms(result)),
                 out / "robustness_scatter.png": figure_png(scatter_matrix(result)),
                 out / "robustness.json": (dumps_json(doc) + "\n").encode("utf-8")}
        write_files_atomic(files)                      # all or none
        written += list(files)
    if as_json:
        click.echo(dumps_json(doc))
    else:
        click.echo(result.summary())
        if written:
            click.echo("wrote " + ", ".join(str(p) for p in written))
    if result.exceeded:
        raise CriterionFailed("; ".join(f"{s.name}: failure probability {s.probability:.4g} exceeds "
                                        f"--max-failure-probability {max_failure_probability:g}" for s in result.exceeded))
