"""check-gains over files: bounded reads, one report per file, optional worker processes.

One bad file never stops the report: an unreadable, oversized or malformed file is reported
as such (exit 2), numbers that break a formula fail the file's ``verification`` check, and a
worker process that dies takes only its own files with it.
"""

from __future__ import annotations

from ..core.errors import GainFileError, ParameterError, one_line
from ..core.safe_input import InputRefused, parse_toml_input, read_regular_file
from ..plant.file import plant_and_defaults
from .checks import Check
from .docking import docking_status
from .gainfile import verify_gainfile
from .report import CheckReport, FileReport


def check_bytes(data: bytes, path: str, *, plant_file: tuple[bytes, str] | None = None,
                coupled: bool = True, require_docking: bool = True) -> FileReport:
    """Check one gain file's bytes (:func:`~.gainfile.verify_gainfile`, the runtime's checks);
    never raises for bad content. ``coupled`` (default True): also the coupled-platform proof
    over the stored workspace (``verify.coupled``); ``require_docking`` (default True): a file
    without [docking] fails ``docking.proven`` (``verify.docking``). The report's ``docking``
    says what was found (:func:`~.docking.docking_status`)."""
    from ..gainfile.file import parse_gainfile_bytes

    try:
        gf = parse_gainfile_bytes(data, path=path)
    except GainFileError as exc:
        return FileReport(path=path, error=str(exc))
    try:
        import numpy as np

        with np.errstate(all="ignore"):
            checks = verify_gainfile(gf, plant_file=plant_file, coupled=coupled, require_docking=require_docking)
    except (ValueError, ArithmeticError, np_errors()) as exc:  # numbers that break a formula
        return FileReport(path=path, checks=(Check("verification", False, type(exc).__name__, "finite arithmetic",
                                                   one_line(f"the stored numbers break the recomputation: {exc}")),))
    except Exception as exc:  # noqa: BLE001 - the report of the other files must survive
        return FileReport(path=path, error=one_line(f"{path}: the verification could not complete "
                                                    f"({type(exc).__name__}: {exc})"))
    return FileReport(path=path, checks=tuple(checks),
                      docking=docking_status(gf, checks, required=require_docking, coupled=coupled))


def _check_job(job: tuple[bytes, str, tuple[bytes, str] | None, bool, bool]) -> FileReport:
    data, path, plant_file, coupled, require_docking = job
    return check_bytes(data, path, plant_file=plant_file, coupled=coupled, require_docking=require_docking)


def check_files(paths: list[str], *, plant_path: str | None = None, jobs: int = 0,
                coupled: bool = True, require_docking: bool = True) -> CheckReport:
    """Check every file; never raises for a bad file (it is reported as unreadable).

    ``plant_path``: the rig's plant file, the truth each file's provenance SHA-256 and
    ``[plant]`` copy are checked against (without it the report says that the plant was not
    checked against a source). ``jobs``: worker processes for many files (0: one per CPU, from
    4 files on; 1: none). Each file's verification is independent and the report keeps the
    order of ``paths``; where processes cannot be forked the files are checked one after another.
    ``coupled`` (default True): also re-run each file's gains on the coupled platform over its
    workspace grid; False: the per-leg criteria only. ``require_docking`` (default True, the
    gate's and the runtime's): a file without a [docking] section fails ``docking.proven``.

    Raises
    ------
    ParameterError
        ``plant_path`` is not a readable regular file within the size cap, or not a valid
        plant file (the field, the value and the accepted range named): unreadable input, not a
        failed criterion.
    """
    plant_file = None
    if plant_path is not None:
        try:
            plant_file = (read_regular_file(plant_path), plant_path)
        except InputRefused as exc:
            raise ParameterError("--plant", plant_path, str(exc)) from None
        plant_and_defaults(parse_toml_input(plant_file[0], source=plant_path), source=plant_path)
    reports: list[FileReport | None] = []
    todo: list[tuple[int, tuple[bytes, str, tuple[bytes, str] | None, bool, bool]]] = []
    for p in paths:
        try:
            data = read_regular_file(p)
        except InputRefused as exc:
            reports.append(FileReport(path=p, error=one_line(f"{p}: {exc}")))
            continue
        todo.append((len(reports), (data, p, plant_file, coupled, require_docking)))
        reports.append(None)
    workers = _workers(jobs, len(todo))
    results = _parallel(workers, [job for _, job in todo]) if workers > 1 else None
    if results is None:
        results = [_check_job(job) for _, job in todo]
    for (i, _), r in zip(todo, results):
        reports[i] = r
    return CheckReport(files=tuple(r for r in reports if r is not None), plant=plant_path)


def _workers(jobs: int, n_files: int) -> int:
    import os

    if jobs == 1 or n_files < 2:
        return 1
    if jobs <= 0:
        return min(os.cpu_count() or 1, n_files) if n_files >= 4 else 1
    return min(jobs, n_files)


def _parallel(workers: int, jobs: list) -> list[FileReport] | None:
    """The jobs in ``workers`` forked processes, in order; None where that is not possible.
    A file whose worker died is reported as unreadable (the others keep their reports)."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    if "fork" not in mp.get_all_start_methods():
        return None
    try:
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("fork"), initializer=_one_thread)
    except OSError:
        return None
    out: list[FileReport] = []
    with pool:
        futures = [pool.submit(_check_job, job) for job in jobs]
        for job, fut in zip(jobs, futures):
            try:
                out.append(fut.result())
            except BrokenProcessPool:
                out.append(FileReport(path=job[1], error=f"{job[1]}: the worker process checking it died "
                                                         "(rerun with --jobs 1 to see why)"))
    return out


def _one_thread() -> None:
    """A worker process's stacks on one thread: the workers already share the CPUs."""
    from ..numerics.stacks import set_threads

    set_threads(1)


def np_errors() -> type:
    import numpy as np

    return np.linalg.LinAlgError
