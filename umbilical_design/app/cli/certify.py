"""``umbilical-design certify``: the stored gains on an independent validation sample of the
rig's dispersions, the failure-probability bounds, and the [certificate] section. Thin over
``robustness.certificate``."""

from __future__ import annotations

import click

from .support import (CriterionFailed, FiniteFloat, InputError, dumps_json, guarded, json_option, out_option,
                      prepare_out_dir, progress, quiet_option)
from .robustness import _default_jobs

DEFAULT_SEED = 24_051_999      # robustness.certificate.VALIDATION_SEED (kept here so --help imports nothing heavy)


@click.command("certify")
@click.argument("gains_path", metavar="GAINS", type=click.Path(dir_okay=False))
@click.option("--plant", "plant_path", type=click.Path(dir_okay=False), default=None,
              help="The rig's plant file: the nominal truth the dispersions perturb; it must say what the gain "
                   "file's [plant] copy says. Default: the gain file's copy.")
@click.option("--dispersions", "dispersions_path", type=click.Path(dir_okay=False), default=None,
              help="Dispersion file (TOML, umbilical-dispersions/1). Default: the one shipped for the shipped rig.")
@click.option("--cheap-samples", type=click.IntRange(1, 1_000_000), default=299, show_default=True,
              help="Samples of the cheap criteria (299 prove 1 % at 95 % with no failure).")
@click.option("--docking-samples", type=click.IntRange(1, 100_000), default=59, show_default=True,
              help="Samples of the closed-loop docking, inserting and following each (59 prove 5 % at 95 %).")
@click.option("--epsilon-cheap", type=FiniteFloat(gt=0.0, lt=1.0), default=0.01, show_default=True,
              help="Failure probability the cheap criteria must be shown below (a fraction).")
@click.option("--epsilon-docking", type=FiniteFloat(gt=0.0, lt=1.0), default=0.05, show_default=True,
              help="Failure probability the docking must be shown below (a fraction).")
@click.option("--confidence", type=FiniteFloat(gt=0.0, lt=1.0), default=0.95, show_default=True,
              help="Confidence 1 - beta of the bounds (a fraction).")
@click.option("--seed", type=click.IntRange(0, 2**63 - 1), default=DEFAULT_SEED, show_default=True,
              help="Seed of the validation sample; the design's seed (0) is refused.")
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="Workers of the local Dask cluster (one thread each); 1 runs in-process without Dask. "
                   "Default: one per CPU.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Run on the existing Dask cluster whose scheduler is at ADDRESS (tcp://host:8786); "
                   "default $DASK_SCHEDULER_ADDRESS, else a local cluster.")
@click.option("--batch-size", type=click.IntRange(min=1), default=None,
              help="Samples per Dask task. Default: about 2 s of work, from a pilot sample.")
@click.option("--no-write", is_flag=True, help="Do not store the [certificate] section in GAINS.")
@out_option
@json_option
@quiet_option
@guarded
def certify(gains_path, plant_path, dispersions_path, cheap_samples, docking_samples, epsilon_cheap, epsilon_docking,
            confidence, seed, jobs, scheduler, batch_size, no_write, out_dir, as_json, quiet) -> None:
    """Certify a gain file on an independent validation sample of the dispersions.

    The STORED gains are evaluated on --cheap-samples dispersed rigs (the coupled platform over
    the workspace grid, the contact verdicts, the adaptive force loop, the following verdicts)
    and, with the runtime in closed loop, on --docking-samples of them (the docking simulation
    of 'inserting', fitted to the proven workspace, and of 'following', with the sensors'
    noise and a seed per run). From each part's failure count it states the failure
    probability bound at --confidence (no failure: 1 - beta^(1/N); k failures: the one-sided
    Clopper-Pearson bound) and stores a [certificate] section in GAINS, pass or fail, bound to
    the file's sections and the dispersion file's SHA-256 (check-gains checks the binding;
    check-gains --full re-runs it). Runs on Dask. Exit 1 when a bound exceeds its target.
    """
    from pathlib import Path

    from .support import check_out_dir, command_line
    from ...gainfile.file import load_gainfile, update_design_section
    from ...plant.file import LoadedPlant, load_plant
    from ...robustness.certificate import CertifyRequest, run_certificate
    from ...robustness.dispersions import load_dispersions
    from ...robustness.runners import scheduler_address

    check_out_dir(out_dir)
    import hashlib

    gf = load_gainfile(gains_path)
    if plant_path is not None:
        loaded = load_plant(plant_path)
        if loaded.plant != gf.plant:
            raise InputError(f"--plant {plant_path}: differs from the gain file's [plant] copy (the file was designed "
                             "for another rig); give the rig's plant file or leave --plant out")
    else:
        loaded = LoadedPlant(plant=gf.plant, source=gf.plant_source, sha256=gf.plant_sha256,
                             defaulted=gf.plant_defaults)
    disp = load_dispersions(dispersions_path)
    request = CertifyRequest(cheap_samples=cheap_samples, docking_samples=docking_samples, epsilon_cheap=epsilon_cheap,
                             epsilon_docking=epsilon_docking, confidence=confidence, seed=seed,
                             jobs=_default_jobs() if jobs is None else jobs, scheduler=scheduler_address(scheduler),
                             batch_size=batch_size)
    gains_sha = hashlib.sha256(Path(gains_path).read_bytes()).hexdigest()
    with progress(cheap_samples + docking_samples, "certify", quiet=quiet, unit="samples") as bar:
        result = run_certificate(gf, loaded.plant, disp, request, gains_sha256=gains_sha, plant_sha256=loaded.sha256,
                                 progress=bar.update)
    messages = []
    if not no_write:
        from ...core.version import __version__

        if load_gainfile(gains_path) != gf:
            raise InputError(f"{gains_path}: changed while it was being certified; nothing written, rerun certify")
        res = update_design_section(gains_path, loaded, "certificate", result.section(), command=command_line(),
                                    tool_version=__version__)
        messages += res.messages(gains_path)
        messages.append(f"wrote [certificate] ({'pass' if result.passed else 'FAIL'}) to {gains_path}, bound to its "
                        "sections and the dispersion file (check-gains checks the binding; --full re-runs it)")
    doc = result.to_json()
    doc["gains"] = str(gains_path)
    doc["written"] = not no_write
    out = prepare_out_dir(out_dir)
    if out is not None:
        from ...core.atomic import write_text_atomic

        for part in (result.cheap, result.docking):
            write_text_atomic(out / f"certificate_{part.name}_samples.csv", _samples_csv(part.sweep))
        write_text_atomic(out / "certificate.json", dumps_json(doc) + "\n")
        messages.append(f"wrote {out / 'certificate.json'}, {out / 'certificate_cheap_samples.csv'}, "
                        f"{out / 'certificate_docking_samples.csv'}")
    if as_json:
        click.echo(dumps_json(doc))
    else:
        click.echo(result.summary())
        for line in messages:
            click.echo(line)
    if not result.passed:
        raise CriterionFailed("; ".join(
            f"{p.name}: {p.failures} of {p.samples} samples fail, failure probability bound {100 * p.bound:.3g} % "
            f"exceeds the target {100 * p.target:g} % at {100 * p.confidence:g} % confidence"
            for p in result.failed_parts))


def _samples_csv(sweep) -> str:
    """Every sample of a part: index, parameter values, result columns (as the sweep's CSV)."""
    rows = [",".join(["index", *sweep.names, *sweep.columns])]
    rows += [",".join(repr(float(v)) if i else str(int(v)) for i, v in enumerate(r.row())) for r in sweep.records]
    return "\n".join(rows) + "\n"


__all__ = ["certify"]
