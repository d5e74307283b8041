"""Figures drawn in worker processes while the command that needs them computes.

A command's figures depend only on its results, and drawing them costs more than computing
them (matplotlib's import about 0.5 s, each figure 0.2-0.4 s). :class:`FigureRenderer` forks
one worker once the command has loaded what it shares with the workers (numpy, the plant,
the design modules: a fork copies them for free); that worker imports matplotlib and the
plot modules, draws
one small figure (fonts and the mathtext parser loaded), then forks its siblings, so the
import is paid once and overlaps the computation. The command submits a
:class:`FigureJob` as soon as its data exist and :meth:`FigureRenderer.collect` returns every
figure's PNG bytes, in the order submitted. The workers write none of the command's files
(only PNG bytes into a private temporary folder, removed at the end): the command writes
the files itself (atomically) once its own checks have passed, so a failing command leaves
no figure behind, and :meth:`FigureRenderer.close` stops workers whose figures were not
collected.

Where processes cannot be forked (not Linux, or the calling process runs other threads), or with ``workers=0``, the jobs are drawn in the calling
process by :meth:`~FigureRenderer.collect`. A job whose worker raised or died is drawn there
again, so its error (if any) surfaces exactly as it would without workers; so is a job
whose worker fell silent for :data:`STALL_S`. A worker whose parent has gone exits within a
second.
"""

from __future__ import annotations

import importlib
import os
import pickle
import queue
import signal
import sys
from typing import Any

from ...core.blas_threads import single_threaded_blas
from .figure_job import FigureJob

MAX_WORKERS = 2
"""Workers at most: the figures of `design` are six jobs of similar size, and a third worker
on two cores only adds a process start."""

_POLL_S = 0.25
"""How often a waiting worker checks that its parent is alive, and the caller its workers [s]."""

STALL_S = 60.0
"""The caller stops waiting for its workers when none has said anything for this long [s]
(a figure takes well under a second; a worker stuck behind a dead one's lock never answers)."""


def draw(job: FigureJob) -> bytes:
    """The PNG bytes of one job, drawn in this process."""
    from ._figure import figure_png

    module, _, name = job.builder.partition(":")
    return figure_png(getattr(importlib.import_module(module), name)(*job.args, **job.kwargs))


def default_workers() -> int:
    """Workers for this machine: up to :data:`MAX_WORKERS`, none on a single CPU (the
    figures are then drawn in the calling process, with nothing to overlap)."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cpus = os.cpu_count() or 1
    return 0 if cpus < 2 else min(MAX_WORKERS, cpus)


def _fork_context() -> Any:
    import multiprocessing as mp

    import threading

    if not sys.platform.startswith("linux") or "fork" not in mp.get_all_start_methods():
        return None              # fork is Linux's to rely on (macOS: unsafe with some system libraries)
    if threading.active_count() > 1:
        return None              # a process with other threads (a host program, a Dask client) is not
        #                          safe to fork: a lock held by another thread stays held in the child
    return mp.get_context("fork")


class FigureRenderer:
    """Draws :class:`FigureJob` s in ``workers`` forked processes (see the module's text);
    a context manager that stops its workers on leaving."""

    def __init__(self, workers: int | None = None) -> None:
        self._jobs: dict[str, FigureJob] = {}
        self._png: dict[str, bytes] = {}
        self._sent: set[str] = set()
        self._proc: Any = None
        self._workers = default_workers() if workers is None else max(0, workers)
        ctx = _fork_context() if self._workers > 0 else None
        if ctx is None:
            return
        import tempfile

        try:
            self._dir = tempfile.mkdtemp(prefix="umbilical-figures-")
            self._jobs_q, self._out_q = ctx.Queue(), ctx.Queue()
            proc = ctx.Process(target=_first_worker, name="umbilical-figures",
                               args=(self._jobs_q, self._out_q, self._dir, self._workers, os.getpid()))
            proc.start()
        except OSError:          # no processes (or no temporary folder) to be had: drawn here
            return
        self._proc = proc

    @property
    def parallel(self) -> bool:
        """Whether the jobs go to worker processes."""
        return self._proc is not None

    def submit(self, job: FigureJob) -> None:
        """Queue ``job``; its name must be new."""
        if job.name in self._jobs:
            raise ValueError(f"a figure named {job.name!r} was already submitted")
        self._jobs[job.name] = job
        if self._proc is None:
            return
        try:
            blob = pickle.dumps(job, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception:        # an unpicklable argument: drawn here by collect()
            return
        self._jobs_q.put(blob)
        self._sent.add(job.name)

    def collect(self) -> dict[str, bytes]:
        """Every submitted figure's PNG bytes by name, in submission order; waits for the
        workers, then stops them."""
        if self._proc is not None:
            try:
                self._receive()
            finally:
                self._stop(wait=True)
        for name, job in self._jobs.items():
            if name not in self._png:
                self._png[name] = draw(job)
        return {name: self._png[name] for name in self._jobs}

    def _receive(self) -> None:
        """The workers' figures until every sent job is in, or is lost: its worker (or the
        first worker) died, or nothing arrived for STALL_S. Lost jobs are drawn by collect()."""
        import time

        for _ in range(self._workers):
            self._jobs_q.put(None)           # one stop per worker, after every job
        pending = set(self._sent)
        running: dict[str, int] = {}         # job -> pid of the worker drawing it
        heard = time.monotonic()
        while pending:
            try:
                kind, name, detail = self._out_q.get(timeout=_POLL_S)
            except queue.Empty:
                if not self._proc.is_alive() and self._out_q.empty():
                    return
                for name, pid in list(running.items()):
                    if not _pid_alive(pid):
                        pending.discard(name)
                        del running[name]
                if time.monotonic() - heard > STALL_S:
                    return
                continue
            heard = time.monotonic()
            if kind == "start":
                running[name] = detail
                continue
            running.pop(name, None)
            pending.discard(name)
            if kind == "png":                # an "error" is drawn again by collect(), where it is raised
                try:
                    with open(detail, "rb") as f:
                        self._png[name] = f.read()
                except OSError:
                    pass

    def close(self) -> None:
        """Stop the workers at once (their figures, if not collected, are dropped)."""
        self._stop(wait=False)

    def _stop(self, *, wait: bool) -> None:
        proc, self._proc = self._proc, None
        if proc is None:
            return
        import shutil

        proc.join(timeout=1.0 if wait else 0.0)
        if proc.is_alive():
            proc.terminate()                 # the first worker stops its siblings (_first_worker)
            proc.join(timeout=2.0)
        if proc.is_alive():                  # deaf to SIGTERM: never leave it for the exit to wait on
            proc.kill()                      # (its siblings see their parent gone and stop)
            proc.join(timeout=1.0)
        for q in (self._jobs_q, self._out_q):
            q.cancel_join_thread()           # never wait at exit to hand jobs to a stopped worker
            q.close()
        shutil.rmtree(self._dir, ignore_errors=True)

    def __enter__(self) -> FigureRenderer:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def _pid_alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie, dead but not yet reaped by its parent, does not)."""
    try:
        os.kill(pid, 0)
        with open(f"/proc/{pid}/stat", "rb") as f:
            return f.read().rsplit(b") ", 1)[1][:1] != b"Z"
    except (OSError, IndexError):
        return False


def _warm() -> None:
    """Import what drawing needs and draw one small figure: fonts, the mathtext parser of log
    tick labels and the Agg canvas are loaded once, before the siblings are forked."""
    single_threaded_blas()          # drawing needs no BLAS threads (and none may run when a sibling is forked)
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ...design.impedance import check  # noqa: F401  (the stability maps' computation)
    from . import jobs, plots  # noqa: F401  (every plot module and what it imports)

    fig = Figure(figsize=(2.0, 1.5))
    ax = fig.subplots()
    ax.loglog([1.0, 10.0], [1.0, 100.0], label="a")
    ax.set_title("t")
    ax.text(0.1, 0.1, "m", family="monospace")
    ax.legend()
    FigureCanvasAgg(fig)
    fig.savefig(io.BytesIO(), format="png", dpi=30)


def _first_worker(jobs_q: Any, out_q: Any, folder: str, workers: int, parent_pid: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # Ctrl-C is the caller's: it stops us
    try:
        _warm()
    except Exception:
        pass                                          # each job then reports its own error
    import multiprocessing as mp

    siblings: list[Any] = []

    def stop(signum: int, frame: Any) -> None:
        for p in siblings:
            p.terminate()
        os._exit(128 + signum)

    signal.signal(signal.SIGTERM, stop)
    for _ in range(workers - 1):
        p = mp.get_context("fork").Process(target=_sibling, name="umbilical-figures",
                                           args=(jobs_q, out_q, folder, os.getpid()))
        try:
            p.start()
        except OSError:
            break
        siblings.append(p)
    try:
        _serve(jobs_q, out_q, folder, parent_pid)
    finally:
        for p in siblings:
            p.join()


def _sibling(jobs_q: Any, out_q: Any, folder: str, parent_pid: int) -> None:
    signal.signal(signal.SIGTERM, signal.SIG_DFL)     # not the first worker's handler
    _serve(jobs_q, out_q, folder, parent_pid)


def _serve(jobs_q: Any, out_q: Any, folder: str, parent_pid: int) -> None:
    """Draw jobs until a stop (None) arrives or the parent is gone. Each PNG goes to a file
    in ``folder`` and only its path through the queue: every message stays below the size
    a pipe writes at once, so a worker killed mid-message cannot leave half of one behind."""
    while True:
        try:
            blob = jobs_q.get(timeout=_POLL_S)
        except queue.Empty:
            if os.getppid() != parent_pid:   # orphaned: nobody reads what is still unsent
                out_q.cancel_join_thread()
                return
            continue
        if blob is None:
            return
        job = pickle.loads(blob)
        out_q.put(("start", job.name, os.getpid()))
        try:
            path = os.path.join(folder, f"{os.getpid()}-{job.name.replace(os.sep, '_')}")
            with open(path, "wb") as f:
                f.write(draw(job))
            out_q.put(("png", job.name, path))
        except Exception:
            out_q.put(("error", job.name, ""))
