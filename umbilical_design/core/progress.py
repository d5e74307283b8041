"""Progress of long work, for a person watching a terminal or reading a CI log.

One :class:`Progress` object is made by a command and passed to the work (no global state).
The work says which task runs (:meth:`Progress.start`), how far it is (:meth:`Progress.update`,
the increments a loop already reports: samples, ticks) and when it ends (:meth:`Progress.end`).
On a terminal the running task's line is redrawn in place (carriage return) and cleared at the
end; on a pipe, where a redrawn line would be noise, a line is written at most every
:data:`HEARTBEAT_S` while a task runs (the task, the time it has run, how far it is), so a log
shows the job alive during minutes of work and nothing for a short one. A heartbeat thread does
the writing; the work's own loops only count. ``quiet``: nothing at all.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable
from typing import IO, Any

__all__ = ["HEARTBEAT_S", "Progress"]

HEARTBEAT_S = 10.0
"""On a pipe, the longest silence [s] while a task runs: a CI log that shows nothing for longer
looks hung, so a long task writes a line at least this often."""

REFRESH_S = 0.25
"""On a terminal, how often [s] the live line is redrawn (its elapsed time, its fraction)."""


class Progress:
    """The progress of one command's tasks, on ``stream`` (default stderr).

    Parameters
    ----------
    stream
        Where the lines go (the command's stderr: stdout keeps its JSON).
    quiet
        Write nothing (``--quiet``).
    live
        Redraw one line in place (a terminal); default ``stream.isatty()``.
    interval_s
        On a pipe, the heartbeat interval (default :data:`HEARTBEAT_S`, read when made).
    clock
        Seconds, monotonic (a test passes a fake one and calls :meth:`heartbeat` itself).
    thread
        Run the heartbeat thread (False: only explicit :meth:`heartbeat` calls write).

    Examples
    --------
    >>> import io
    >>> now = [0.0]
    >>> out = io.StringIO()
    >>> p = Progress(out, live=False, interval_s=10.0, clock=lambda: now[0], thread=False)
    >>> p.start("certify", total=358, unit="samples")
    >>> now[0] = 12.0; p.update(40); p.heartbeat()
    >>> out.getvalue()
    'certify: 12 s, 40 of 358 samples (11 %)\\n'
    """

    def __init__(self, stream: IO[str] | None = None, *, quiet: bool = False, live: bool | None = None,
                 interval_s: float | None = None, clock: Callable[[], float] = time.monotonic,
                 thread: bool = True) -> None:
        self._stream = sys.stderr if stream is None else stream
        self.quiet = quiet
        self.live = bool(self._isatty()) if live is None else live
        self.interval_s = HEARTBEAT_S if interval_s is None else float(interval_s)
        self._clock = clock
        self._want_thread = thread
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._name: str | None = None
        self._total: float | None = None
        self._unit = ""
        self._done = 0.0
        self._started = 0.0
        self._last_line: float | None = None      # when the pipe last got a line (or the first task started)
        self._drawn = 0                            # width of the live line on the terminal
        self._shown = ""                           # and its text

    def _isatty(self) -> bool:
        try:
            return self._stream.isatty()
        except (AttributeError, ValueError):
            return False

    # -- what the work calls --------------------------------------------------------------
    def start(self, name: str, *, total: float | None = None, unit: str = "") -> None:
        """Task ``name`` begins; ``total``: its amount of work in ``unit`` (None: not known)."""
        if self.quiet:
            return
        with self._lock:
            now = self._clock()
            self._name, self._total, self._unit, self._done, self._started = name, total, unit, 0.0, now
            if self._last_line is None:
                self._last_line = now
            if self.live:
                self._draw(now)
        self._ensure_thread()

    def update(self, n: float = 1) -> None:
        """``n`` more units of the running task done (the loops' ``progress(n)`` callbacks)."""
        if self.quiet:
            return
        with self._lock:
            self._done += n

    def expect(self, total: float, unit: str = "") -> None:
        """The running task's amount of work, once known."""
        with self._lock:
            self._total, self._unit = total, unit or self._unit

    def end(self, text: str | None = None) -> None:
        """The running task ended; on a terminal its line is cleared and ``text`` (a step's
        timing, say) printed in its place. A pipe gets nothing: its heartbeats said enough."""
        if self.quiet:
            return
        with self._lock:
            self._name = None
            if self.live:
                self._clear()
                if text:
                    self._write(text + "\n")

    def heartbeat(self) -> None:
        """Write what the running task is doing if it is due: on a terminal always (the redraw),
        on a pipe when :attr:`interval_s` has passed since the last line. The thread calls this."""
        if self.quiet:
            return
        with self._lock:
            if self._name is None:
                return
            now = self._clock()
            if self.live:
                self._draw(now)
            elif self._last_line is not None and now - self._last_line >= self.interval_s:
                self._write(self._text(now) + "\n")
                self._last_line = now

    def close(self) -> None:
        """Stop the thread and clear a live line (idempotent)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        if not self.quiet:
            with self._lock:
                self._name = None
                if self.live:
                    self._clear()

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    # -- the writing -----------------------------------------------------------------------
    def _text(self, now: float) -> str:
        parts = [f"{self._name}: {now - self._started:.0f} s"]
        if self._total:
            unit = f" {self._unit}" if self._unit else ""
            share = 100.0 * min(self._done / self._total, 1.0)
            parts.append(f"{_count(self._done)} of {_count(self._total)}{unit} ({share:.0f} %)")
        elif self._done:
            parts.append(_count(self._done) + (f" {self._unit}" if self._unit else ""))
        return ", ".join(parts)

    def _draw(self, now: float) -> None:
        text = self._text(now)
        if text == self._shown:               # (unchanged: nothing to redraw)
            return
        self._write("\r" + text + " " * max(0, self._drawn - len(text)))
        self._drawn, self._shown = len(text), text

    def _clear(self) -> None:
        if self._drawn:
            self._write("\r" + " " * self._drawn + "\r")
            self._drawn, self._shown = 0, ""

    def _write(self, text: str) -> None:
        try:
            self._stream.write(text)
            self._stream.flush()
        except (OSError, ValueError):        # a closed pipe: progress is never worth an error
            pass

    def _ensure_thread(self) -> None:
        if not self._want_thread or self._thread is not None or self._stop.is_set():
            return
        tick = REFRESH_S if self.live else min(1.0, self.interval_s / 4.0)

        def run() -> None:
            while not self._stop.wait(tick):
                self.heartbeat()

        self._thread = threading.Thread(target=run, name="progress-heartbeat", daemon=True)
        self._thread.start()


def _count(v: float) -> str:
    return f"{v:.0f}" if float(v).is_integer() else f"{v:.3g}"
