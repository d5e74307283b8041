"""The robustness job: which samples are pending (all of them, or those a resumed results
file lacks), the runner that evaluates them, the results streamed as batches complete, and the
:class:`~.result.RobustnessResult` built from every sample in index order -- so a resumed sweep
gives the same result as an uninterrupted one."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .context import SweepContext
from .evaluate import SampleRecord
from .result import RobustnessResult
from .runners import RunInfo, run_dask, run_serial
from .resume_check import verify_rows
from .store import ResultsWriter, check_results_target, header_lines, read_rows


@dataclass(frozen=True)
class SweepRequest:
    """How to run a sweep.

    Attributes
    ----------
    samples
        Samples of the sweep (indices 0 .. samples - 1).
    jobs
        Workers of the local cluster; 1 runs in-process without Dask (unless ``scheduler``).
    scheduler
        Address of an existing Dask scheduler (``tcp://host:8786``), or None.
    results_path
        The results file to stream to (None: keep the records in memory only).
    resume
        Continue the results file: evaluate only the samples it lacks.
    batch_size
        Samples per task (None: sized from a pilot sample, :func:`.runners.batch_size_for`).
    connect_timeout_s, security
        The scheduler's connection and handshake timeout [s], and Dask's ``Security`` for a
        ``tls://`` scheduler (:mod:`.scheduler`).
    """

    samples: int
    jobs: int = 1
    scheduler: str | None = None
    results_path: str | Path | None = None
    resume: bool = False
    batch_size: int | None = None
    interval_method: str = "wilson"
    max_failure_probability: float | None = None
    connect_timeout_s: float = 30.0
    security: Any = None


def sweep_identity(ctx: SweepContext, *, gains_sha256: str, plant_sha256: str) -> dict[str, Any]:
    """What makes two sweeps the same (a resume must match it)."""
    from ..core.version import __version__

    return {"gains_sha256": gains_sha256, "plant_sha256": plant_sha256, "dispersions_sha256": ctx.dispersions.sha256,
            "seed": ctx.seed, "evaluations": [ev.name for ev in ctx.evaluations],
            "parameters": list(ctx.dispersions.names), "columns": ctx.columns, "tool_version": __version__}


def run_sweep(ctx: SweepContext, request: SweepRequest, *, identity: dict[str, Any],
              progress: Callable[[int], None] | None = None) -> RobustnessResult:
    """Evaluate the sweep's pending samples and return the whole sweep's result.

    Raises
    ------
    ParameterError
        A results file that cannot be written, or resumed (another sweep's, or a row this
        sweep would not have produced: ``resume_check``), or an unreachable scheduler.
    """
    done: dict[int, SampleRecord] = {}
    writer = None
    if request.scheduler is not None:           # an unreachable scheduler leaves no results file behind
        from .scheduler import probe_scheduler

        probe_scheduler(request.scheduler, request.security, timeout_s=request.connect_timeout_s)
    if request.results_path is not None:
        check_results_target(request.results_path, resume=request.resume)
        resume_at = None
        if request.resume:
            rows, resume_at = read_rows(request.results_path, identity,
                                        (len(ctx.dispersions.names), len(ctx.columns)))
            verify_rows(ctx, rows, samples=request.samples, path=request.results_path)
            done = {r.index: r for _, r in rows}
        writer = ResultsWriter(request.results_path, header_lines(identity, list(ctx.dispersions.names), ctx.columns),
                               resume_at=resume_at)
    pending = [i for i in range(request.samples) if i not in done]
    if progress is not None and done:
        progress(sum(1 for i in done if i < request.samples))

    def on_batch(records: list[SampleRecord]) -> None:
        if writer is not None:
            writer.write(records)
        for r in records:
            done[r.index] = r
        if progress is not None:
            progress(len(records))

    try:
        if request.scheduler is None and request.jobs <= 1:
            info = run_serial(ctx, pending, on_batch, batch_size=request.batch_size)
        else:
            info = run_dask(ctx, pending, on_batch, jobs=request.jobs, address=request.scheduler,
                            batch_size=request.batch_size, connect_timeout_s=request.connect_timeout_s,
                            security=request.security)
    finally:
        if writer is not None:
            writer.close()
    return result_of(ctx, done, request, info, identity)


def result_of(ctx: SweepContext, done: dict[int, SampleRecord], request: SweepRequest, info: RunInfo,
              identity: dict[str, Any]) -> RobustnessResult:
    """The result of the samples 0 .. samples - 1 among ``done``, in index order."""
    from .criteria import registry

    records = tuple(done[i] for i in sorted(done) if i < request.samples)
    missing = [n for n, ev in registry().items() if ev.default and ev.available() is not None]
    return RobustnessResult(names=tuple(ctx.dispersions.names), columns=tuple(ctx.columns),
                            criteria=tuple(ctx.criterion_names), records=records, run=info,
                            interval_method=request.interval_method, identity=identity,
                            max_failure_probability=request.max_failure_probability,
                            not_available=tuple(f"{n}: {registry()[n].available()}" for n in missing))


__all__ = ["SweepRequest", "result_of", "run_sweep", "sweep_identity"]
