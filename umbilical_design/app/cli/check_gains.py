"""`check-gains`: re-verify gain files (the CI gate)."""

from __future__ import annotations

import click

from .support import dumps_json, json_option


@click.command("check-gains")
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("--plant", "plant_path", type=click.Path(dir_okay=False), default=None,
              help="Also check this plant file's SHA-256 against the provenance, and its contents against the copy.")
@click.option("--jobs", type=click.IntRange(min=0), default=0, show_default=True,
              help="Worker processes for many files: 0 = one per CPU from 4 files on, 1 = none.")
@click.option("--coupled/--no-coupled", default=True, show_default=True,
              help="Re-run the gains on the coupled 6-dof platform (eq. 14) over the plant's workspace grid, "
                   "as the runtime runs them (the [hydraulic] decoupling law, 500 Hz, the leg observer); "
                   "--no-coupled checks the per-leg criteria only (the runtime still requires the coupled proof).")
@click.option("--full", is_flag=True,
              help="Re-run each file's docking proof ([docking]: simulate-docking's inserting, a few seconds a "
                   "file) and compare it with the stored result; without it the proof's binding to the file (its "
                   "digests, seal, scenario, sensors and figures) is checked and the report says it was not re-run. "
                   "A [certificate] is re-run at its stored sample sizes and seed and compared with the stored one "
                   "(as long as `certify` took).")
@click.option("--allow-unproven", is_flag=True,
              help="Accept a file without its docking proof ([docking]), which fails by default (\"not proven\", "
                   "exit 1; `design --no-prove-docking` writes such a file); the report says it was accepted. Every "
                   "other criterion is still checked; the runtime refuses such a file unless allow_unproven=True. "
                   "--full still requires the proof.")
@click.option("--dispersions", "dispersions_path", type=click.Path(dir_okay=False), default=None,
              help="The dispersion file a [certificate] must have sampled (its SHA-256). Default: the shipped one.")
@click.option("--list", "every", is_flag=True,
              help="Print every criterion (value, limit and margin in engineering units, as the report shows them), "
                   "not only the failed ones.")
@click.option("--sign", "sign_key", type=click.Path(dir_okay=False), default=None,
              help="With --plant: sign each file that passes with this Ed25519 private key (`keygen`), writing "
                   "FILE.att atomically (nothing for a file that fails); the rig's runtime runs a file so signed "
                   "(Controller.from_gain_file(FILE, trusted_keys=[PUBLIC_KEY])).")
@json_option
def check_gains(files, plant_path, as_json, jobs, coupled, full, allow_unproven, dispersions_path, every, sign_key) -> None:
    """Re-verify gain files for CI: exit 0 all pass, 1 a criterion fails, 2 a file is unreadable.

    Strict schema validation, then every criterion recomputed from the file alone: gains
    re-derived from the stored plant and omega_nc, closed-loop poles and the full Routh
    condition, the eq. 54, frequency-domain and contact verdicts over the stored environment
    range, adaptive and operating parameters against the plant, and the coupled platform over
    the stored workspace (unless --no-coupled); stored evidence that disagrees with the recomputation
    is reported as stale or edited by hand. The docking proof ([docking]: simulate-docking's inserting,
    which design runs as its last proving step) is required (unless --allow-unproven) and must be bound
    to the file's plant, sections, scenario and sensors, as the runtime's activation checks it; --full
    re-runs it. A [certificate] (`certify`) must be bound to the file's plant and sections and to
    the dispersion file, and must have passed; --full re-runs it. Each file's count says what it
    holds (the plant file's checks, the coupled platform, the docking proof bound or re-run).
    """
    import sys

    from ...core.blas_threads import single_threaded_blas

    single_threaded_blas()      # before numpy loads: the gate's matrices (60 x 60 at most) gain nothing from
    #                             BLAS threads, which spin on a busy machine, and --jobs forks its workers
    from .support import InputError
    from ...core.errors import ParameterError
    from ...verify import check_files

    key = before = None
    if sign_key is not None:
        if plant_path is None:
            raise InputError("--sign: needs --plant (the attestation signs the verdict against the rig's plant file)")
        if not coupled:
            raise InputError("--sign: needs the coupled proof (drop --no-coupled): the runtime requires it")
        from ._sign import read_before
        from ...verify.attestation import load_private_key

        try:
            key = load_private_key(sign_key)
        except ParameterError as exc:
            raise InputError(str(exc)) from None
        before = read_before(files)
    try:
        report = check_files(list(files), plant_path=plant_path, jobs=jobs, coupled=coupled,
                             require_docking=coupled and (full or not allow_unproven))
    except ParameterError as exc:
        raise InputError(str(exc)) from None
    if full:
        from ...sim.docking_proof import with_docking_rerun

        report = with_docking_rerun(report)
    report = with_certificate(report, dispersions_path=dispersions_path, full=full)
    signed = None
    if key is not None:
        from ._sign import sign_passing
        from ...core.atomic import WriteError

        try:
            signed = sign_passing(report, before, plant_path=plant_path, key=key, full=full)
        except WriteError as exc:
            raise InputError(f"{exc.filename}: {exc.strerror}") from None
    if as_json:
        doc = report.to_json()
        for f in doc["files"] if signed is not None else ():
            f["signed"] = signed.get(f["path"])
        click.echo(dumps_json(doc))
    else:
        click.echo(report.summary(every=every))
        for path, s in (signed or {}).items():
            click.echo(f"{path}: {s['status']}")
    sys.exit(report.exit_code)


# -- the certificate part (``verify.certificate``: the binding; ``robustness.certificate_check``:
# the re-run with --full). A file without [certificate] is reported NOT certified (not a failure).
NOT_CERTIFIED = "NOT certified: no [certificate] section (`umbilical-design certify FILE` writes it)"


def with_certificate(report, *, dispersions_path, full: bool):
    """``report`` with each readable file's certificate checks and status."""
    import hashlib
    from dataclasses import replace
    from pathlib import Path

    from .support import InputError
    from ...core.errors import GainFileError, ParameterError
    from ...gainfile.file import load_gainfile

    files, disp = [], None
    for f in report.files:
        if f.error is not None:
            files.append(f)
            continue
        try:
            gf = load_gainfile(f.path)
        except GainFileError:
            files.append(f)
            continue
        if gf.certificate is None:
            files.append(replace(f, certificate={"present": False, "re_run": False, "status": NOT_CERTIFIED}))
            continue
        if disp is None:
            from ...robustness.dispersions import load_dispersions

            try:
                disp = load_dispersions(dispersions_path)
            except ParameterError as exc:
                raise InputError(str(exc)) from None
        from ...verify.certificate import verify_certificate
        from ...verify.checks import Checks

        c = Checks()
        verify_certificate(gf, c, dispersions_sha256=disp.sha256, dispersions_source=disp.source)
        cert = gf.certificate
        what = (f"{cert.verdict.upper()}, seed {cert.seed}, {cert.cheap_samples} cheap + {cert.docking_samples} "
                f"docking samples")
        status = {"present": True, "re_run": False, "verdict": cert.verdict,
                  "status": f"{what}; bound, not re-run (use --full)"}
        if full:
            from ...robustness.certificate_check import rerun_check
            from .robustness import _default_jobs
            from ...robustness.runners import scheduler_address

            check = rerun_check(gf, disp, jobs=_default_jobs(), scheduler=scheduler_address(None),
                                gains_sha256=hashlib.sha256(Path(f.path).read_bytes()).hexdigest())
            c.add(check.name, check.ok, check.value, check.limit, check.message)
            status = {"present": True, "re_run": True, "verdict": cert.verdict,
                      "status": f"{what}; bound and re-run (--full): {check.message}"}
        files.append(replace(f, checks=f.checks + tuple(c.items), certificate=status))
    return replace(report, files=tuple(files))
