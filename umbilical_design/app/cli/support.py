"""CLI plumbing shared by the commands: option types, error mapping, JSON, progress.

Imports only click and the standard library, so ``--help`` stays fast.
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import shlex
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import click

from ...core.errors import DesignError, GainFileError, ParameterError, one_line


class InputError(click.ClickException):
    """Bad usage or unreadable/malformed input: exit status 2."""

    exit_code = 2


ERROR_LINE = 600
"""Longest error line [characters] (a file's strings in it are cut: ``core.errors.one_line``)."""

CRITERION_LINE = 2000
"""Longest line of a failed criterion [characters]: the tool's own words (the binding criterion,
its value and limit, the relief and its re-run), bounded by what the design composes, never cut
in the middle of a number: a refusal cut short names no remedy."""


class CriterionFailed(click.ClickException):
    """A design or check criterion failed: exit status 1."""

    exit_code = 1


class FiniteFloat(click.ParamType):
    """A finite float, optionally bounded (nan and inf are refused, unlike click.FLOAT)."""

    name = "number"

    def __init__(self, *, gt: float | None = None, ge: float | None = None,
                 lt: float | None = None, le: float | None = None) -> None:
        self.gt, self.ge, self.lt, self.le = gt, ge, lt, le

    def _range(self) -> str:
        parts = []
        if self.gt is not None:
            parts.append(f"> {self.gt:g}")
        if self.ge is not None:
            parts.append(f">= {self.ge:g}")
        if self.lt is not None:
            parts.append(f"< {self.lt:g}")
        if self.le is not None:
            parts.append(f"<= {self.le:g}")
        return "a finite number" + (" " + " and ".join(parts) if parts else "")

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        if isinstance(value, float) and math.isfinite(value):
            v = value
        else:
            try:
                v = float(value)
            except (TypeError, ValueError):
                self.fail(f"{value!r} is not {self._range()}", param, ctx)
        if not math.isfinite(v):
            self.fail(f"{value!r} is not {self._range()}", param, ctx)
        if ((self.gt is not None and not v > self.gt) or (self.ge is not None and not v >= self.ge)
                or (self.lt is not None and not v < self.lt) or (self.le is not None and not v <= self.le)):
            self.fail(f"{value!r} is not {self._range()}", param, ctx)
        return v


def guarded(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Map domain errors to one-line messages and meaningful exit codes (no traceback)."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except (ParameterError, GainFileError) as exc:
            raise InputError(str(exc)) from None
        except DesignError as exc:
            raise CriterionFailed(str(exc)) from None
        except OSError as exc:
            name = getattr(exc, "filename", None) or ""
            raise InputError(f"{name}: {exc.strerror or exc}") from None

    return wrapper


class OneLineErrorsGroup(click.Group):
    """A group whose errors are one line on stderr (``Error: <command>: <message>``), with
    click's exit codes (usage errors 2), SIGTERM turned into an orderly exit (so temporary
    files are removed, exit 143) and Ctrl-C into exit 130."""

    def main(self, args: Any = None, prog_name: str | None = None, complete_var: str | None = None,
             standalone_mode: bool = True, **extra: Any) -> Any:
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        import signal

        previous = None
        if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
            previous = signal.signal(signal.SIGTERM, _terminate)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.ClickException as exc:
            where = ""
            ctx = getattr(exc, "ctx", None)
            if ctx is not None:
                where = ctx.command_path + ": "
            hint = " (see --help)" if isinstance(exc, click.UsageError) else ""
            bound = CRITERION_LINE if isinstance(exc, CriterionFailed) else ERROR_LINE
            click.echo(one_line(f"Error: {where}{exc.format_message()}{hint}", bound), err=True)
            sys.exit(exc.exit_code)
        except click.Abort:
            click.echo("Error: interrupted", err=True)
            sys.exit(130)
        finally:
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)
        sys.exit(rv if isinstance(rv, int) else 0)


class LazyCommands(dict):
    """A group's commands by name, each command's module imported at its first lookup (so
    ``umbilical-design check-gains`` loads the check-gains module only: start-up time).

    Parameters
    ----------
    paths
        Command name -> ``"module:attribute"`` (absolute module name); a value that is already a
        command (``add_command``) is kept as it is.

    Examples
    --------
    >>> cmds = LazyCommands({"check-gains": "umbilical_design.app.cli.check_gains:check_gains"})
    >>> list(cmds), cmds["check-gains"].name
    (['check-gains'], 'check-gains')
    """

    def _load(self, name: str) -> Any:
        value = dict.__getitem__(self, name)
        if isinstance(value, str):
            import importlib

            module, attr = value.split(":")
            value = getattr(importlib.import_module(module), attr)
            dict.__setitem__(self, name, value)
        return value

    def __getitem__(self, name: str) -> Any:
        return self._load(name)

    def get(self, name: str, default: Any = None) -> Any:
        return self._load(name) if name in self else default

    def values(self) -> list:              # type: ignore[override]
        return [self._load(n) for n in self]

    def items(self) -> list:               # type: ignore[override]
        return [(n, self._load(n)) for n in self]


def _terminate(signum: int, frame: Any) -> None:
    raise SystemExit(128 + signum)


def jsonable(obj: Any) -> Any:
    """Plain JSON types; non-finite floats become null (JSON has no inf/nan)."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, int):
        return obj
    if getattr(getattr(obj, "dtype", None), "kind", None) == "b":  # numpy bool
        return bool(obj)
    try:
        f = float(obj)
    except (TypeError, ValueError):
        return str(obj)
    return f if math.isfinite(f) else None


def dumps_json(obj: Any) -> str:
    return json.dumps(jsonable(obj), indent=2, allow_nan=False)


def command_line() -> str:
    """The command line as a user would retype it."""
    return shlex.join(["umbilical-design", *sys.argv[1:]])


def check_out_dir(path: str | None) -> None:
    """Refuse, before any computation and without creating anything, an ``--out`` folder that
    cannot be made: an existing file, or a missing folder under a file or an unwritable folder."""
    if path is None:
        return
    p = Path(path)
    if p.exists():
        if not p.is_dir():
            raise InputError(f"--out {path}: cannot create folder (a file of that name exists)")
        if not os.access(p, os.W_OK):
            raise InputError(f"--out {path}: cannot create folder (not writable)")
        return
    parent = p.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise InputError(f"--out {path}: cannot create folder ({parent} is not a folder)")
    if not os.access(parent, os.W_OK):
        raise InputError(f"--out {path}: cannot create folder ({parent} is not writable)")


def check_out_file(option: str, path: str, inputs: dict[str, str | Path | None]) -> None:
    """Refuse, before any computation, an output file that would destroy what the command
    reads or what is not a file: a folder, a device or a pipe, or one of ``inputs`` (a label
    each: "gain file", "plant file") itself."""
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{option} {path}: is a folder; give a file name")
    if p.exists() and not p.is_file():
        raise InputError(f"{option} {path}: is not a regular file (a device or a pipe); give a file name")
    for label, q in inputs.items():
        if q is not None and p.resolve() == Path(q).resolve():
            raise InputError(f"{option} {path}: is the {label} itself; give another file")


def prepare_out_dir(path: str | None) -> Path | None:
    if path is None:
        return None
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out {path}: cannot create folder ({exc.strerror or exc})") from None
    return p


def reporter(*, quiet: bool) -> Any:
    """The command's ``core.progress.Progress`` on stderr: a live line on a terminal, a line at
    least every ``core.progress.HEARTBEAT_S`` of long work on a pipe, nothing with ``--quiet``."""
    from ...core.progress import Progress

    return Progress(sys.stderr, quiet=quiet)


@contextlib.contextmanager
def progress(total: int | None, label: str, *, quiet: bool, unit: str = "") -> Iterator[Any]:
    """One task of ``total`` units (None: not known) on stderr (:func:`reporter`); yields the reporter, whose
    ``update(n)`` the library's loops call as they advance."""
    with reporter(quiet=quiet) as rep:
        rep.start(label, total=total, unit=unit)
        yield rep
        rep.end()


def figure_renderer(wanted: bool) -> Any:
    """A ``reports.render.FigureRenderer`` whose workers start now (so that matplotlib loads
    while the command computes) and stop when the command ends; None without figures to draw."""
    if not wanted:
        return None
    from ..reports.render import FigureRenderer

    renderer = FigureRenderer()
    click.get_current_context().call_on_close(renderer.close)
    return renderer


plant_option = click.option(
    "--plant", "plant_path", type=click.Path(dir_okay=False), default=None,
    help="Plant file (TOML, SI units). Default: the paper's rig shipped with the package.")
json_option = click.option("--json", "as_json", is_flag=True,
                           help="Print the result as one JSON document on stdout (SI units).")
out_option = click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
                          help="Folder for plots (PNG) and data files; created if missing.")
quiet_option = click.option("--quiet", is_flag=True, help="No progress on stderr (a live line on a terminal, a line every 10 s of long work on a pipe).")
