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
              help="Require each file's docking proof ([docking]: simulate-docking's inserting, a few seconds a "
                   "file), re-run it and compare it with the stored result; without it a [docking] section's binding "
                   "to the file is checked, the report says it was not re-run, and a file without one is reported "
                   "NOT proven to dock (not a failure: a file from `design --no-prove-docking`, or written before the "
                   "proof, passes every other criterion). A [certificate] is re-run at its stored sample sizes and seed "
                   "and compared with the stored one (as long as `certify` took).")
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
def check_gains(files, plant_path, as_json, jobs, coupled, full, dispersions_path, every, sign_key) -> None:
    """Re-verify gain files for CI: exit 0 all pass, 1 a criterion fails, 2 a file is unreadable.

    Strict schema validation, then every criterion recomputed from the file alone: gains
    re-derived from the stored plant and omega_nc, closed-loop poles and the full Routh
    condition, the eq. 54, frequency-domain and contact verdicts over the stored environment
    range, adaptive and operating parameters against the plant, and the coupled platform over
    the stored workspace (unless --no-coupled); stored evidence that disagrees with the recomputation
    is reported as stale or edited by hand. A [docking] result (simulate-docking's inserting, which
    design runs as its last proving step) must be bound to the file's plant and sections; --full requires
    it and re-runs it. A [certificate] (`certify`) must be bound to the file's plant and sections and to
    the dispersion file, and must have passed; --full re-runs it. Each file's count says what it
    holds (the plant file's checks, the coupled platform, the docking proof bound or re-run).
    """
    import sys

    from ..reports.render import single_threaded_blas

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
        report = check_files(list(files), plant_path=plant_path, jobs=jobs, coupled=coupled, require_docking=coupled and full)
    except ParameterError as exc:
        raise InputError(str(exc)) from None
    report = with_docking(report, full=full, require=coupled and full, coupled=coupled)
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


# -- the docking part: above the binding that ``verify.docking`` checks in every file, the checks
# only the docking simulation's layer can make (``sim.docking_proof``): the stored scenario and
# sensors are this tool's, and with --full the run again. Each file's report says plainly which
# was done (``FileReport.docking``).
NOT_REQUIRED = "not required (--no-coupled: the per-leg criteria only)"
NOT_DEMANDED = ("NOT proven: no [docking] section (--full requires it; `umbilical-design design` "
                "or `simulate-docking --gains FILE --write` binds it)")


def with_docking(report, *, full: bool, require: bool, coupled: bool = True):
    """``report`` (a ``verify.CheckReport``) with each readable file's docking checks and status."""
    from dataclasses import replace

    from ...core.errors import GainFileError
    from ...gainfile.file import load_gainfile

    files = []
    for f in report.files:
        if f.error is not None:
            files.append(f)
            continue
        try:
            gf = load_gainfile(f.path)
        except GainFileError:           # (changed since it was checked: the report already holds it)
            files.append(f)
            continue
        if gf.docking is None:
            others = [c.name for c in f.checks if not c.ok and not c.name.startswith("docking.")]
            why = (f"the runtime refuses this file (it fails {', '.join(others)}), so it cannot be docked" if others
                   else "run `umbilical-design simulate-docking --gains FILE --write`")
            status = ({"present": False, "re_run": False, "status": f"NOT proven: no [docking] section; {why}"}
                      if require else {"present": False, "re_run": False, "status": NOT_REQUIRED if not coupled
                                       else NOT_DEMANDED})
            files.append(replace(f, docking=status))
            continue
        from ...sim.docking_proof import docking_checks

        extra, status = docking_checks(gf, full=full)
        files.append(replace(f, checks=f.checks + tuple(extra), docking=status))
    return replace(report, files=tuple(files))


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
