"""The results file: samples streamed to CSV as they complete, so an interrupted sweep keeps
its finished work and ``--resume`` continues it.

Layout: one comment line ``# umbilical-robustness/1 {identity JSON}`` (what the sweep is: the
gain file's, plant's and dispersion file's SHA-256, the seed, the evaluations, the columns),
the CSV header, then one row per sample in completion order, floats written exactly
(``repr``: a row read back is bit-identical). A batch of rows is one ``write`` of whole lines,
flushed and fsynced: a sweep killed mid-write leaves at most one partial last line, which a
resume drops (and re-evaluates). A resume refuses a file whose identity differs from the
sweep's, and never writes over a file that is not a results file.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

from ..core.errors import ParameterError
from .evaluate import SampleRecord

RESULTS_SCHEMA = "umbilical-robustness/1"
_PREFIX = f"# {RESULTS_SCHEMA} "


def _fmt(v: float) -> str:
    return repr(float(v)) if math.isfinite(v) else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))


def header_lines(identity: dict[str, Any], names: list[str], columns: list[str]) -> str:
    """The comment line and the CSV header of a results file."""
    return _PREFIX + json.dumps(identity, sort_keys=True) + "\n" + ",".join(["index", *names, *columns]) + "\n"


def read_rows(path: str | Path, identity: dict[str, Any],
              widths: tuple[int, int]) -> tuple[list[tuple[int, SampleRecord]], int]:
    """The rows already in ``path``, each with its line number (the identity line is line 1),
    and the byte length of its complete lines (``widths``: the numbers of parameter and result
    columns). What the rows say is not checked here (``resume_check.verify_rows``).

    Raises
    ------
    ParameterError
        Not a results file, or one of another sweep (its identity named), or a row that is
        not ``index`` and that many numbers.
    """
    data = Path(path).read_bytes()
    text = data.decode("utf-8", errors="replace")
    first, _, rest = text.partition("\n")
    if not first.startswith(_PREFIX):
        raise ParameterError("--results", str(path), f"is not a robustness results file (no '{_PREFIX.strip()}' line)")
    try:
        found = json.loads(first[len(_PREFIX):])
    except json.JSONDecodeError:
        raise ParameterError("--results", str(path), "has a damaged identity line") from None
    for key in sorted(set(identity) | set(found)):
        if found.get(key) != identity.get(key):
            raise ParameterError("--resume", str(path), f"belongs to another sweep: its {key} is {found.get(key)!r}, "
                                 f"this sweep's {identity.get(key)!r} (give another --results file, or the same inputs)")
    complete = data.rfind(b"\n") + 1
    lines = data[:complete].decode("utf-8", errors="replace").split("\n")[2:-1]
    n_values, n_results = widths
    rows: list[tuple[int, SampleRecord]] = []
    for number, line in enumerate(lines, start=3):
        parts = line.split(",")
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            raise ParameterError("--results", str(path), f"line {number}: a malformed row {line[:60]!r}") from None
        if len(vals) != 1 + n_values + n_results or not vals[0].is_integer():
            raise ParameterError("--results", str(path), f"line {number}: a row of {len(vals)} fields, expected "
                                 f"{1 + n_values + n_results} (an integer index first)")
        i = int(vals[0])
        rows.append((number, SampleRecord(index=i, values=tuple(vals[1:1 + n_values]),
                                          results=tuple(vals[1 + n_values:]))))
    return rows, complete


def read_results(path: str | Path, identity: dict[str, Any], widths: tuple[int, int]) -> tuple[dict[int, SampleRecord], int]:
    """The samples already in ``path`` by index, and the byte length of its complete lines
    (:func:`read_rows`; an index that appears twice is refused).

    Raises
    ------
    ParameterError
        As :func:`read_rows`, or a repeated index.
    """
    rows, complete = read_rows(path, identity, widths)
    done: dict[int, SampleRecord] = {}
    for number, r in rows:
        if r.index in done:
            raise ParameterError("--resume", str(path), f"line {number}: sample {r.index} appears twice")
        done[r.index] = r
    return done, complete


class ResultsWriter:
    """Appends batches of records to a results file (see the module docstring)."""

    def __init__(self, path: str | Path, header: str, *, resume_at: int | None = None) -> None:
        self.path = Path(path)
        if resume_at is None:
            from ..core.atomic import write_text_atomic

            write_text_atomic(self.path, header)         # a fresh file: the header, atomically
        else:
            with open(self.path, "r+b") as fh:           # drop a partial last line
                fh.truncate(resume_at)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | getattr(os, "O_CLOEXEC", 0))

    def write(self, records: list[SampleRecord]) -> None:
        """One write of whole lines, then fsync. A write that fails (a full disk) is cut back
        to the lines before it, and raised naming the file."""
        if not records:
            return
        data = "".join(",".join([str(r.index), *(_fmt(v) for v in (*r.values, *r.results))]) + "\n"
                       for r in records).encode("utf-8")
        start = os.fstat(self._fd).st_size
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(self._fd, view):]
            os.fsync(self._fd)
        except OSError as exc:
            try:
                os.ftruncate(self._fd, start)
            except OSError:
                pass                                     # a resume drops a partial last line anyway
            from ..core.atomic import WriteError

            raise WriteError(exc.errno or 0, f"{exc.strerror or exc}; the samples before this batch are "
                                   "kept (continue with --resume)", str(self.path)) from exc

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1

    def __enter__(self) -> "ResultsWriter":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def check_results_target(path: str | Path, *, resume: bool) -> None:
    """A results file may be written: with ``resume`` it must exist; without, it must not be a
    file that is not ours (an existing results file is replaced only with ``--resume`` or after
    it is removed)."""
    p = Path(path)
    if resume:
        if not p.is_file():
            raise ParameterError("--resume", str(path), "no results file to resume (run without --resume first)")
        return
    if p.exists():
        raise ParameterError("--results", str(path), "exists: continue it with --resume, or remove it to start over")
    if not p.parent.exists() and str(p.parent):
        raise ParameterError("--results", str(path), f"its folder {p.parent} does not exist")


__all__ = ["RESULTS_SCHEMA", "ResultsWriter", "check_results_target", "header_lines", "read_results", "read_rows"]
