"""Batched linear algebra on a stack of small matrices (N x n x n), split over the process's
CPUs: numpy's LAPACK and BLAS loops release the GIL, so a few threads each taking a slice of
the stack run at once. Each matrix is computed exactly as in one call on the whole stack (the
same routine on the same numbers), so the split changes no result.

The coupled proof's eigenproblems, exponentials and covariances (217 poses of 30-60 states)
are the gate's arithmetic; on a 2-core machine the split halves their wall time. The threads
live for one call. Worker processes that already share the cores (``check-gains --jobs``)
call :func:`set_threads` (1).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

__all__ = ["concurrently", "eigvals_stack", "map_stack", "set_threads", "threads"]

MIN_CHUNK = 16
"""Fewer matrices than this a thread are done in one call (a thread's start costs ~0.1 ms, a
30 x 30 eigenproblem ~0.15 ms)."""

POOL_PREFIX = "umbilical-stacks"

_lock = threading.Lock()
_state: dict = {"threads": None}


def set_threads(n: int | None) -> None:
    """Threads for :func:`map_stack` in this process: ``n`` >= 1, or None for one per CPU the
    process may run on."""
    if n is not None and int(n) < 1:
        raise ValueError(f"threads = {n!r}: at least 1")
    with _lock:
        _state["threads"] = None if n is None else int(n)


def threads() -> int:
    """The threads :func:`map_stack` uses (one per CPU the process may run on, unless set)."""
    n = _state["threads"]
    if n is not None:
        return n
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _in_pool() -> bool:
    return threading.current_thread().name.startswith(POOL_PREFIX)


def _with_errstate(fn: Callable):
    err = np.geterr()                       # the caller's floating-point error handling, in each thread

    def run(*args):
        with np.errstate(**err):
            return fn(*args)

    return run


def _run_split(first: Callable[[], object], others: list[tuple]) -> list:
    """``first()`` here and ``fn(*args)`` for each (fn, args) of ``others`` on threads started
    for the call and joined before it returns (the process keeps no threads: a later fork, e.g.
    the report's figure workers, finds it single-threaded). Results in order; an exception
    propagates as from the sequential calls (the first in order)."""
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=len(others), thread_name_prefix=POOL_PREFIX) as pool:
        futures = [pool.submit(_with_errstate(fn), *args) for fn, args in others]
        try:
            head = first()
        except BaseException:
            for f in futures:
                f.cancel()
            raise
        return [head, *(f.result() for f in futures)]


def concurrently(*fns: Callable[[], object]) -> list:
    """``[fn() for fn in fns]``, the first in this thread and the others each on a thread of
    their own at the same time (independent computations, mostly in numpy's GIL-free loops); in
    order when there is one thread or when called from such a thread. A computation on one of
    those threads does its stacks unsplit."""
    if len(fns) < 2 or threads() <= 1 or _in_pool():
        return [fn() for fn in fns]
    return _run_split(fns[0], [(fn, ()) for fn in fns[1:]])


def map_stack(fn: Callable[..., npt.NDArray], *stacks: npt.NDArray, min_chunk: int = MIN_CHUNK) -> npt.NDArray:
    """``fn(*stacks)`` computed slice by slice along the first axis, the slices on
    :func:`threads` threads, the results joined in order. ``fn`` must treat each matrix of the
    stack on its own (numpy's batched linalg and matmul do) and return one array whose first
    axis is the stack's."""
    n = len(stacks[0])
    workers = min(threads(), n // max(1, min_chunk))
    if workers <= 1 or _in_pool():
        return fn(*stacks)
    edges = np.linspace(0, n, workers + 1).round().astype(int)
    parts = [tuple(s[lo:hi] for s in stacks) for lo, hi in zip(edges[:-1], edges[1:])]
    out = _run_split(lambda: fn(*parts[0]), [(fn, p) for p in parts[1:]])
    return np.concatenate(out, axis=0)


def eigvals_stack(a: npt.NDArray) -> npt.NDArray:
    """``np.linalg.eigvals`` of a stack (N x n x n), split over the CPUs: complex whenever any
    matrix has a complex eigenvalue (numpy returns a real array for a stack whose eigenvalues
    are all real)."""
    a = np.asarray(a)
    if a.ndim < 3:
        return np.linalg.eigvals(a)
    return map_stack(np.linalg.eigvals, a)
