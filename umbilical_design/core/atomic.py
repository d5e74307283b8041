"""Atomic file writes: a temporary file in the same folder, flushed and fsynced, then renamed.

A reader (or a crash) sees either the old file or the new one, never a partial one.

- The temporary is ``.<name>.<pid>.<random>.tmp`` beside the target, created exclusively with
  mode 0o666 filtered by the umask (so a new file's mode follows the umask, as any tool's
  would); an existing target keeps its mode.
- It is removed when the write fails or is interrupted (Ctrl-C; SIGTERM, which the CLI turns
  into an orderly exit). A process killed outright (SIGKILL, power loss) cannot clean up: the
  next write of the same target removes the temporaries of that target whose process is gone.
"""

from __future__ import annotations

import os
import re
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


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Replace ``path`` with ``data`` atomically (POSIX rename semantics)."""
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    remove_stale_temporaries(target)
    tmp = folder / f".{target.name}.{os.getpid()}.{os.urandom(8).hex()}.tmp"
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666)
    try:
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view):]
            os.fsync(fd)
        finally:
            os.close(fd)
        try:
            os.chmod(tmp, target.stat().st_mode & 0o7777)
        except FileNotFoundError:
            pass                                # a new file: the umask decided its mode
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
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


def write_text_atomic(path: str | Path, text: str) -> None:
    """:func:`write_bytes_atomic` for UTF-8 text."""
    write_bytes_atomic(path, text.encode("utf-8"))
