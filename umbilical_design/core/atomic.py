"""Atomic file writes: a temporary file in the same folder, flushed and fsynced, then renamed.

A reader (or a crash) sees either the old file or the new one, never a partial one.

- The temporary is ``.<name>.<pid>.<random>.tmp`` beside the target, created exclusively with
  mode 0o666 filtered by the umask (so a new file's mode follows the umask, as any tool's
  would); an existing target keeps its mode.
- Several files can be replaced all or none (:func:`write_files_atomic`): every temporary is
  written before the first rename, so a full disk replaces nothing.
- A file that must not replace anything (a key, an attestation) is created new
  (:func:`create_new`): its temporary, with exactly the mode asked, is hard-linked to the name,
  which fails if the name exists.
- A failed write raises :class:`WriteError` naming the target (not the temporary).
- It is removed when the write fails or is interrupted (Ctrl-C; SIGTERM, which the CLI turns
  into an orderly exit). A process killed outright (SIGKILL, power loss) cannot clean up: the
  next write of the same target removes the temporaries of that target whose process is gone.
"""

from __future__ import annotations

import errno
import os
import re
import stat
from collections.abc import Mapping
from pathlib import Path

_TMP = re.compile(r"^\.(?P<name>.+)\.(?P<pid>\d+)\.[0-9a-f]{16}\.tmp$")


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def remove_stale_temporaries(target: str | Path) -> list[Path]:
    """Remove the temporaries a killed writer of ``target`` left behind; returns them."""
    target = Path(target)
    folder = target.parent if str(target.parent) else Path(".")
    removed = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        m = _TMP.match(name)
        if m is None or m.group("name") != target.name or _alive(int(m.group("pid"))):
            continue
        try:
            os.unlink(folder / name)
            removed.append(folder / name)
        except OSError:
            pass
    return removed


class WriteError(OSError):
    """A write that failed (a full disk, a read-only folder): ``filename`` is the target, not
    the temporary; ``strerror`` says that nothing was replaced. The CLI prints it as
    ``PATH: REASON; ...`` in one line."""


def _failed(exc: OSError, target: Path, what: str) -> WriteError:
    reason = exc.strerror or str(exc)
    return WriteError(exc.errno or 0, f"{reason}; {what}", str(target))


def _temporary(folder: Path, name: str, data: bytes, mode: int, *, exact: bool) -> Path:
    """A new temporary ``.NAME.PID.RANDOM.tmp`` in ``folder`` holding ``data``, fsynced, created
    with ``mode`` (``exact``: that mode, not left to the umask); removed again when the write fails."""
    tmp = folder / f".{name}.{os.getpid()}.{os.urandom(8).hex()}.tmp"
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), mode)
    try:
        try:
            if exact:
                os.fchmod(fd, mode)
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view):]
            os.fsync(fd)
        finally:
            os.close(fd)
    except BaseException:
        _discard(tmp)
        raise
    return tmp


def _stage(target: Path, data: bytes) -> Path:
    """Write ``data`` to a new temporary beside ``target``, fsynced, with the target's mode when
    it exists; returns it (removed again when the write fails)."""
    folder = target.parent if str(target.parent) else Path(".")
    remove_stale_temporaries(target)
    tmp = _temporary(folder, target.name, data, 0o666, exact=False)
    try:
        os.chmod(tmp, target.stat().st_mode & 0o7777)
    except FileNotFoundError:
        pass                                # a new file: the umask decided its mode
    except BaseException:
        _discard(tmp)
        raise
    return tmp


def create_new(path: str | Path, data: bytes, mode: int) -> None:
    """Write ``data`` to a NEW file ``path`` with exactly ``mode``, never over an existing one: a
    temporary hard-linked to the name, which fails (``FileExistsError``) if it exists -- a reader
    sees no file or the whole one (a key, an attestation)."""
    path = Path(path)
    tmp = _temporary(path.parent if str(path.parent) else Path("."), path.name, data, mode, exact=True)
    try:
        os.link(tmp, path)
    finally:
        _discard(tmp)


def _discard(tmp: Path) -> None:
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass


def _sync_folder(folder: Path) -> None:
    try:
        dfd = os.open(folder, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(dfd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(dfd)


def write_files_atomic(files: Mapping[str | Path, bytes]) -> None:
    """Replace several files, all or none: every temporary is written and fsynced first, and
    only then is each renamed over its target. A write that fails (a full disk) removes every
    temporary and replaces nothing.

    Raises
    ------
    WriteError
        Naming the file whose write failed.
    """
    targets = [(Path(p), data) for p, data in files.items()]
    staged: list[tuple[Path, Path]] = []
    what = "nothing was written (files already there are unchanged)" if len(targets) == 1 else \
        f"none of the {len(targets)} files was written (files already there are unchanged)"
    for target, _ in targets:          # a rename would replace a device, a pipe or a folder's entry
        try:
            mode = os.stat(target).st_mode
        except FileNotFoundError:
            continue
        except OSError as exc:
            raise _failed(exc, target, what) from exc
        if not stat.S_ISREG(mode):
            raise WriteError(errno.EINVAL, f"is not a regular file (a device, a pipe or a folder); {what}", str(target))
    try:
        for target, data in targets:
            try:
                staged.append((_stage(target, data), target))
            except OSError as exc:
                raise _failed(exc, target, what) from exc
        for i, (tmp, target) in enumerate(staged):
            try:
                os.replace(tmp, target)
            except OSError as exc:
                done = i
                raise _failed(exc, target, "nothing was written" if done == 0 else
                              f"{done} of the {len(staged)} files were replaced before it") from exc
    except BaseException:
        for tmp, _ in staged:
            _discard(tmp)
        raise
    for folder in dict.fromkeys(t.parent if str(t.parent) else Path(".") for _, t in staged):
        _sync_folder(folder)


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Replace ``path`` with ``data`` atomically (POSIX rename semantics).

    Raises
    ------
    WriteError
        The write failed (``path`` named); the old file, if any, is unchanged.
    """
    write_files_atomic({path: data})


def write_text_atomic(path: str | Path, text: str) -> None:
    """:func:`write_bytes_atomic` for UTF-8 text."""
    write_bytes_atomic(path, text.encode("utf-8"))
