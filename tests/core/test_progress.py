"""The progress reporter (core.progress): heartbeats on a pipe at the interval, a live line on a
terminal, nothing when quiet."""

from __future__ import annotations

import io
import time

from umbilical_design.core.progress import Progress


class Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def _pipe(**kw):
    out, clock = io.StringIO(), Clock()
    return out, clock, Progress(out, live=False, interval_s=10.0, clock=clock, thread=False, **kw)


def test_a_pipe_gets_a_line_every_interval_of_a_running_task_and_none_before():
    out, clock, p = _pipe()
    p.start("certify", total=358, unit="samples")
    clock.t += 9.9
    p.update(10)
    p.heartbeat()
    assert out.getvalue() == ""                 # short work: silent
    clock.t += 0.1
    p.heartbeat()
    p.heartbeat()                               # (at most one line an interval)
    clock.t += 10.0
    p.update(30)
    p.heartbeat()
    assert out.getvalue().splitlines() == ["certify: 10 s, 10 of 358 samples (3 %)",
                                           "certify: 20 s, 40 of 358 samples (11 %)"]


def test_the_interval_runs_across_tasks_and_stops_with_them():
    out, clock, p = _pipe()
    for i in range(4):                          # four 6 s steps: a line every 10 s of the whole
        p.start(f"step {i}")
        clock.t += 6.0
        p.heartbeat()
        p.end("step done")                      # (a pipe: no end text, the heartbeats said enough)
    assert out.getvalue().splitlines() == ["step 1: 6 s", "step 3: 6 s"]
    clock.t += 60.0
    p.heartbeat()                               # no task running: nothing
    assert len(out.getvalue().splitlines()) == 2


def test_quiet_writes_nothing():
    out, clock, p = _pipe(quiet=True)
    p.start("design", total=5)
    clock.t += 100.0
    p.update(3)
    p.heartbeat()
    p.end("done")
    p.close()
    assert out.getvalue() == ""


def test_a_terminal_gets_one_line_redrawn_and_cleared():
    out, clock = io.StringIO(), Clock()
    p = Progress(out, live=True, clock=clock, thread=False)
    p.start("[5/6] simulate-docking", unit="s simulated")
    clock.t += 3.0
    p.update(7.0)
    p.heartbeat()
    p.end("[5/6] simulate-docking 3.00 s")
    text = out.getvalue()
    assert "\n" not in text.split("[5/6] simulate-docking 3.00 s")[0]      # redrawn in place until the end
    assert "\r[5/6] simulate-docking: 3 s, 7 s simulated" in text
    assert text.endswith("\r[5/6] simulate-docking 3.00 s\n")               # cleared, the step's line left


def test_the_thread_writes_heartbeats_on_its_own():
    out = io.StringIO()
    with Progress(out, live=False, interval_s=0.05) as p:
        p.start("sweep", total=10, unit="samples")
        deadline = time.monotonic() + 5.0
        while out.getvalue().count("\n") < 2 and time.monotonic() < deadline:
            time.sleep(0.01)
    assert out.getvalue().count("\n") >= 2 and out.getvalue().startswith("sweep: 0 s, 0 of 10 samples")
