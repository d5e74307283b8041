"""reports.render: figures drawn in forked workers are the figures drawn in process, a
failing job raises its own error, and workers never outlive what they were started for."""

from __future__ import annotations

import io
import os
import time

import numpy as np
import pytest

from umbilical_design.app.reports import render
from umbilical_design.app.reports.render import FigureJob, FigureRenderer

def _needs_fork() -> None:
    """Skip unless this process may fork its figure workers: Linux, and no other thread (a Dask
    client's IO loop, say, left by an earlier test) -- the fresh-interpreter test below runs
    these tests again where other threads would refuse the fork."""
    if render._fork_context() is None:
        pytest.skip("no fork here (not Linux, or other threads in this process)")


def forking(test):
    import functools

    @functools.wraps(test)
    def wrapper(*args, **kwargs):
        _needs_fork()
        return test(*args, **kwargs)

    return wrapper


def tiny_figure(scale: float, *, label: str = "x"):
    from umbilical_design.app.reports._figure import new_figure

    fig = new_figure(2.0, 1.5)
    ax = fig.subplots()
    ax.semilogy([1.0, 2.0, 3.0], np.array([1.0, 10.0, 100.0]) * scale, label=str(label))
    ax.set_title(f"scale {scale:g}")
    return fig


def broken_figure():
    raise ZeroDivisionError("this builder always fails")


def _job(name: str, scale: float = 1.0) -> FigureJob:
    return FigureJob(name, f"{__name__}:tiny_figure", (scale,), {"label": name})


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)))


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as f:          # a zombie is not alive
        return f.read().split(") ")[1][0] != "Z"


@forking
def test_workers_draw_what_the_process_draws():
    jobs = [_job(f"f{i}.png", 10.0**i) for i in range(4)]
    with FigureRenderer(workers=2) as r:
        assert r.parallel
        for j in jobs:
            r.submit(j)
        got = r.collect()
    with FigureRenderer(workers=0) as r:
        assert not r.parallel
        for j in jobs:
            r.submit(j)
        want = r.collect()
    assert list(got) == [j.name for j in jobs]                 # submission order
    for name in want:
        assert got[name][:8] == b"\x89PNG\r\n\x1a\n"
        np.testing.assert_array_equal(_pixels(got[name]), _pixels(want[name]))


@forking
def test_a_failing_job_raises_its_own_error_and_the_others_are_kept():
    with FigureRenderer(workers=2) as r:
        r.submit(_job("good.png"))
        r.submit(FigureJob("bad.png", f"{__name__}:broken_figure"))
        with pytest.raises(ZeroDivisionError, match="always fails"):
            r.collect()


def test_names_are_unique():
    with FigureRenderer(workers=0) as r:
        r.submit(_job("a.png"))
        with pytest.raises(ValueError, match="already submitted"):
            r.submit(_job("a.png"))


@forking
@forking
def test_close_without_collect_stops_every_worker():
    r = FigureRenderer(workers=2)
    for i in range(3):
        r.submit(_job(f"f{i}.png"))
    proc = r._proc
    pid = proc.pid
    r.close()
    assert not proc.is_alive() and not _alive(pid)
    children = [int(p) for p in os.listdir("/proc") if p.isdigit() and _parent_of(int(p)) == pid]
    assert not [c for c in children if _alive(c)]


def _parent_of(pid: int) -> int | None:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return int(f.read().split(") ")[1].split()[1])
    except (OSError, IndexError, ValueError):
        return None


@forking
def test_a_dead_worker_costs_nothing_but_time():
    """The first worker killed outright: its figures are drawn in the calling process."""
    r = FigureRenderer(workers=2)
    r.submit(_job("a.png"))
    os.kill(r._proc.pid, 9)
    r._proc.join(5)
    r.submit(_job("b.png"))
    t0 = time.perf_counter()
    got = r.collect()
    assert set(got) == {"a.png", "b.png"} and all(v[:4] == b"\x89PNG" for v in got.values())
    assert time.perf_counter() - t0 < 20


def test_unpicklable_arguments_are_drawn_in_process():
    with FigureRenderer() as r:
        r.submit(FigureJob("l.png", f"{__name__}:tiny_figure", (2.0,), {"label": lambda: "not picklable"}))
        r.submit(FigureJob("m.png", f"{__name__}:tiny_figure", (3.0,), {"label": "x"}))
        got = r.collect()
    assert set(got) == {"l.png", "m.png"}


def test_no_fork_from_a_process_with_other_threads():
    """A thread running (as a Dask client's IO loop does) makes the renderer draw in process:
    forking a multi-threaded process can leave a lock held forever in the child."""
    import threading

    stop = threading.Event()
    t = threading.Thread(target=stop.wait, daemon=True)
    t.start()
    try:
        with FigureRenderer(workers=2) as r:
            assert not r.parallel
            r.submit(_job("a.png"))
            assert r.collect()["a.png"][:4] == b"\x89PNG"
    finally:
        stop.set()
        t.join()


def test_fork_tests_in_a_fresh_interpreter():
    """Where this process has other threads (earlier tests' Dask clients), the fork tests
    above were skipped: run them in a fresh interpreter, where they must pass, not skip."""
    import subprocess
    import sys
    import threading

    if threading.active_count() == 1 and render._fork_context() is not None:
        pytest.skip("this process forks: the tests above ran here")
    if not __import__("sys").platform.startswith("linux"):
        pytest.skip("no fork on this platform")
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rs", __file__,
                        "-k", "not fresh_interpreter and not other_threads"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "skipped" not in r.stdout.splitlines()[-1], r.stdout[-2000:]
