"""Where the samples run: in-process (``--jobs 1``, no Dask) or on Dask distributed -- a
``LocalCluster`` of ``jobs`` single-threaded worker processes, or an existing cluster at a
scheduler address.

Both take the pending indices in batches and hand every finished batch to ``on_batch`` as it
completes (the Dask runner in completion order). A batch is sized so that one task runs for
about :data:`TASK_SECONDS` (its cost measured on a pilot sample the driver evaluates itself),
and never so large that fewer than :data:`TASKS_PER_WORKER` tasks per worker remain, so the
workers stay busy to the end. The sweep's context (gain file, plant, dispersions) is scattered
to every worker once. Dask is imported here, and only when a Dask runner is used.
"""

from __future__ import annotations

import logging
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from .context import SweepContext
from .evaluate import SampleRecord, evaluate_batch

TASK_SECONDS = 2.0
TASKS_PER_WORKER = 4
SCHEDULER_ENV = "DASK_SCHEDULER_ADDRESS"

OnBatch = Callable[[list[SampleRecord]], None]


@dataclass(frozen=True)
class RunInfo:
    """How a run went: the engine, its workers, the batch size, the samples it evaluated, its
    wall time and the part of it spent starting or joining the cluster [s]."""

    engine: str
    workers: int
    batch_size: int
    evaluated: int
    wall_s: float
    startup_s: float = 0.0

    @property
    def samples_per_s(self) -> float:
        """Samples per second once the workers were up (the cluster's start-up left out)."""
        busy = self.wall_s - self.startup_s
        return self.evaluated / busy if busy > 0 else math.nan


def batches(indices: Sequence[int], size: int) -> list[list[int]]:
    """``indices`` cut into consecutive batches of ``size`` (the last one shorter)."""
    size = max(1, int(size))
    return [list(indices[i:i + size]) for i in range(0, len(indices), size)]


def batch_size_for(seconds_per_sample: float, pending: int, workers: int) -> int:
    """Samples per task: about :data:`TASK_SECONDS` of work, at least 1, and at most what
    leaves :data:`TASKS_PER_WORKER` tasks per worker."""
    if not (math.isfinite(seconds_per_sample) and seconds_per_sample > 0):
        seconds_per_sample = 1e-3
    want = max(1, int(round(TASK_SECONDS / seconds_per_sample)))
    cap = max(1, math.ceil(pending / (TASKS_PER_WORKER * max(1, workers))))
    return min(want, cap)


def _pilot(ctx: SweepContext, pending: list[int], on_batch: OnBatch) -> tuple[list[int], float]:
    """Evaluate the first two pending samples here; the second one's time is the cost of a
    sample (the first pays for the imports)."""
    on_batch(evaluate_batch(ctx, pending[:1]))
    t0 = time.perf_counter()
    if len(pending) > 1:
        on_batch(evaluate_batch(ctx, pending[1:2]))
    return pending[2:], time.perf_counter() - t0


def run_serial(ctx: SweepContext, pending: list[int], on_batch: OnBatch, *, batch_size: int | None = None) -> RunInfo:
    """Every pending sample in this process, in index order."""
    t0 = time.perf_counter()
    if not pending:
        return RunInfo("serial", 1, 0, 0, 0.0)
    rest, per = (pending, math.nan) if batch_size else _pilot(ctx, pending, on_batch)
    size = batch_size or batch_size_for(per, len(rest), 1)
    for b in batches(rest, size):
        on_batch(evaluate_batch(ctx, b))
    return RunInfo("serial", 1, size, len(pending), time.perf_counter() - t0)


def warm_up() -> None:
    """Import what the evaluations use (run on every worker before the first task, so the
    first batches do not pay for it)."""
    import importlib

    for name in ("scipy.stats", "umbilical_design.robustness.evaluations", "umbilical_design.design.coupled.workspace",
                 "umbilical_design.design.coupled.sampled", "umbilical_design.design.impedance.check",
                 "umbilical_design.design.single_axis.single_axis", "umbilical_design.design.single_axis.adaptive_job",
                 "umbilical_design.laws.hydraulic.servo"):
        importlib.import_module(name)


def scheduler_address(option: str | None) -> str | None:
    """``--scheduler`` if given, else ``$DASK_SCHEDULER_ADDRESS``, else None (a local cluster);
    checked (:func:`.scheduler.parse_address`).

    Raises
    ------
    ParameterError
        An address that is not ``tcp://HOST:PORT`` or ``tls://HOST:PORT``.
    """
    from .scheduler import parse_address

    if option:
        return parse_address(option)
    env = os.environ.get(SCHEDULER_ENV)
    return parse_address(env, field="$" + SCHEDULER_ENV) if env else None


def run_dask(ctx: SweepContext, pending: list[int], on_batch: OnBatch, *, jobs: int, address: str | None = None,
             batch_size: int | None = None, connect_timeout_s: float = 30.0, security: Any = None) -> RunInfo:
    """The pending samples on Dask: a ``LocalCluster`` of ``jobs`` single-threaded worker
    processes, or the cluster whose scheduler is at ``address`` (``security``: Dask's
    ``Security`` for a ``tls://`` one). Reaching it -- connection and handshake -- takes at
    most ``connect_timeout_s`` (:mod:`.scheduler`); a first worker must join within as long.

    Raises
    ------
    ParameterError
        The scheduler cannot be reached, does not answer as one in time, or has no worker.
    """
    from distributed import Client, LocalCluster, as_completed

    from ..core.errors import ParameterError, one_line
    from .scheduler import Deadline, check_timeout, probe_scheduler

    t0 = time.perf_counter()
    cluster = None
    try:
        if address is None:
            import warnings

            with warnings.catch_warnings():      # "port 8787 in use": the scheduler's HTTP routes move on
                warnings.simplefilter("ignore", UserWarning)
                cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=None,
                                       silence_logs=logging.ERROR)
            client = Client(cluster)
        else:
            deadline = Deadline.after(check_timeout(connect_timeout_s))
            probe_scheduler(address, security, timeout_s=connect_timeout_s)
            try:
                client = Client(address, timeout=max(deadline.left(), 0.5), security=security)
            except Exception as exc:       # noqa: BLE001 - a scheduler that fails its second connect
                raise ParameterError("--scheduler", address, f"no Dask client could connect "
                                     f"({type(exc).__name__}: {one_line(exc, 160)})") from None
        try:
            if address is not None:
                try:
                    client.wait_for_workers(1, timeout=connect_timeout_s)
                except TimeoutError:
                    raise ParameterError("--scheduler", address, f"no worker joined within "
                                         f"{connect_timeout_s:g} s (--connect-timeout)") from None
            workers = max(1, sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values()))
            client.run(warm_up)
            startup = time.perf_counter() - t0
            if not pending:
                return RunInfo("dask", workers, 0, 0, time.perf_counter() - t0, startup)
            rest, per = (pending, math.nan) if batch_size else _pilot(ctx, pending, on_batch)
            size = batch_size or batch_size_for(per, len(rest), workers)
            shared = client.scatter(ctx, broadcast=True, hash=False)
            futures = [client.submit(evaluate_batch, shared, b, pure=False) for b in batches(rest, size)]
            for fut in as_completed(futures):
                on_batch(fut.result())
                fut.release()
            return RunInfo("dask", workers, size, len(pending), time.perf_counter() - t0, startup)
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()


__all__ = ["RunInfo", "SCHEDULER_ENV", "batch_size_for", "batches", "run_dask", "run_serial", "scheduler_address",
           "warm_up"]
