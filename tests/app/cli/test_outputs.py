"""Outputs never destroy: --gains refuses what is not a gain file and
the --plant input, before computing; temporaries are removed on failure, on SIGTERM, and after
a SIGKILL by the next run of the same command; new files follow the umask."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.gainfile.file import load_gainfile

from tests.conftest import REPO


def run(*args):
    return CliRunner().invoke(main, list(args))


def _temporaries(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


@pytest.mark.parametrize("command", [["design", "--quiet"], ["place-poles"]])
def test_gains_never_overwrites_the_plant_input(tmp_path, command):
    rig = tmp_path / "rig.toml"
    rig.write_bytes((REPO / "examples" / "plant.toml").read_bytes())
    before = rig.read_bytes()
    out = tmp_path / "out"
    t0 = time.perf_counter()
    r = run(*command, "--plant", str(rig), "--gains", str(rig), "--out", str(out))
    assert r.exit_code == 2, r.output
    assert "is the --plant input" in r.output
    assert rig.read_bytes() == before
    assert not out.exists() or list(out.iterdir()) == []   # refused before any step ran
    assert time.perf_counter() - t0 < 60


@pytest.mark.parametrize("command", [["design", "--quiet"], ["place-poles"],
                                     ["impedance-check", "--write"], ["simulate-adaptive", "--write", "--quiet"]])
def test_gains_refuses_a_file_that_is_not_a_gain_file(tmp_path, command):
    victim = tmp_path / "pyproject.toml"
    victim.write_bytes((REPO / "pyproject.toml").read_bytes())
    before = victim.read_bytes()
    r = run(*command, "--gains", str(victim), "--out", str(tmp_path / "out"))
    assert r.exit_code == 2, r.output
    assert "not a gain file" in r.output and "refusing to overwrite" in r.output
    assert victim.read_bytes() == before


def test_gains_refuses_a_plant_file_by_name(tmp_path):
    rig = tmp_path / "other_rig.toml"
    rig.write_bytes((REPO / "examples" / "plant.toml").read_bytes())
    r = run("place-poles", "--gains", str(rig))
    assert r.exit_code == 2 and "is a plant file" in r.output


def test_missing_output_folder_is_refused_before_computing(tmp_path):
    r = run("place-poles", "--gains", str(tmp_path / "nowhere" / "g.toml"))
    assert r.exit_code == 2 and "does not exist" in r.output


def test_new_files_follow_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        assert run("place-poles", "--gains", str(tmp_path / "g.toml")).exit_code == 0
    finally:
        os.umask(old)
    assert (tmp_path / "g.toml").stat().st_mode & 0o777 == 0o640
    os.chmod(tmp_path / "g.toml", 0o600)                       # an existing file keeps its mode
    assert run("place-poles", "--gains", str(tmp_path / "g.toml")).exit_code == 0
    assert (tmp_path / "g.toml").stat().st_mode & 0o777 == 0o600


def test_a_failing_write_removes_its_temporary(tmp_path, monkeypatch):
    from umbilical_design.core import atomic

    target = tmp_path / "g.toml"
    target.write_text("old")

    def full(fd, data):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "write", full)
    with pytest.raises(OSError):
        atomic.write_text_atomic(target, "new")
    assert target.read_text() == "old" and _temporaries(tmp_path) == []


# A CLI run whose first fsync (the temporary file written, the target not yet replaced)
# announces itself and waits to be killed.
PAUSED = r"""
import os, sys, time
from umbilical_design.core import atomic
real = os.fsync
state = {"first": True}
def paused(fd):
    if state["first"]:
        state["first"] = False
        print("tmp", file=sys.stderr, flush=True)
        time.sleep(60)
    real(fd)
atomic.os.fsync = paused
from umbilical_design.app.cli import main
main(sys.argv[1:])
"""


def _start_paused(args):
    proc = subprocess.Popen([sys.executable, "-c", PAUSED, *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, cwd=REPO)
    line = proc.stderr.readline()
    assert line.strip() == b"tmp", line
    return proc


@pytest.mark.parametrize("existing", [False, True])
def test_sigkill_while_the_temporary_exists(tmp_path, existing):
    target = tmp_path / "gains.toml"
    args = ["place-poles", "--gains", str(target)]
    if existing:
        assert run(*args).exit_code == 0
    old = target.read_bytes() if existing else None
    proc = _start_paused(args)
    assert len(_temporaries(tmp_path)) == 1                       # the moment it exists
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert (target.read_bytes() if target.exists() else None) == old   # the old file (or none)
    r = run(*args)                                                  # the next run of the same command
    assert r.exit_code == 0, r.output
    assert _temporaries(tmp_path) == []
    assert load_gainfile(target).hydraulic is not None              # the new file


def test_sigterm_removes_the_temporary(tmp_path):
    target = tmp_path / "gains.toml"
    proc = _start_paused(["place-poles", "--gains", str(target)])
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 128 + signal.SIGTERM
    assert _temporaries(tmp_path) == [] and not target.exists()


def test_a_live_writers_temporary_is_left_alone(tmp_path):
    from umbilical_design.core.atomic import remove_stale_temporaries

    target = tmp_path / "g.toml"
    live = tmp_path / f".g.toml.{os.getppid()}.{'0' * 16}.tmp"
    dead = tmp_path / f".g.toml.{2**22 + 12345}.{'1' * 16}.tmp"
    other = tmp_path / f".h.toml.{2**22 + 12345}.{'2' * 16}.tmp"
    for p in (live, dead, other):
        p.write_text("x")
    assert remove_stale_temporaries(target) == [dead]
    assert live.exists() and other.exists()


@pytest.mark.parametrize("command", [["place-poles"], ["impedance-check"], ["simulate-adaptive", "--quiet"],
                                     ["flow-compensation", "--quiet"]])
def test_an_out_folder_that_cannot_be_made_is_refused_first(tmp_path, command):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    t0 = time.perf_counter()
    r = run(*command, "--out", str(blocker / "sub"))
    assert r.exit_code == 2 and "--out" in r.output and "cannot create folder" in r.output, r.output
    assert "final f" not in r.output and "axis" not in r.output       # nothing was computed or printed
    assert time.perf_counter() - t0 < 60


def _full_disk_under(folder, monkeypatch):
    """Every write to a file under ``folder`` fails with ENOSPC after its first byte (a disk
    that fills in the middle of a file); every other write (pipes, other folders) goes through."""
    import errno

    from umbilical_design.core import atomic

    real = os.write
    prefix = str(folder.resolve()) + os.sep

    def write(fd, data):
        try:
            where = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            where = ""
        if where.startswith(prefix):
            if len(data) > 1 and os.fstat(fd).st_size == 0:
                return real(fd, bytes(data[:1]))
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd, data)

    monkeypatch.setattr(atomic.os, "write", write)


@pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="needs /proc/self/fd to tell the files apart")
def test_design_on_a_full_disk_names_the_path_and_writes_no_file(tmp_path, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    (out / "design.json").write_text("old\n")
    _full_disk_under(out, monkeypatch)
    r = CliRunner().invoke(main, ["design", "--out", str(out), "--quiet", "--no-prove-docking"])
    assert r.exit_code == 2, r.output
    msg = r.stderr.strip()
    assert "\n" not in msg and "Traceback" not in msg
    assert msg.startswith(f"Error: {out}{os.sep}") and "No space left on device" in msg
    assert "none of the 10 files was written" in msg
    assert sorted(p.name for p in out.iterdir()) == ["design.json"]     # no gains.toml, no temporary
    assert (out / "design.json").read_text() == "old\n"


def test_a_set_of_files_is_replaced_all_or_none(tmp_path, monkeypatch):
    import errno

    from umbilical_design.core import atomic

    files = {tmp_path / f"{n}.txt": n.encode() * 1000 for n in "abc"}
    (tmp_path / "a.txt").write_text("old a")
    atomic.write_files_atomic(files)
    assert all(p.read_bytes() == data for p, data in files.items())
    # the third file does not fit: the first two stay as they were
    (tmp_path / "a.txt").write_text("old a")
    real = os.write

    def write(fd, data):
        if os.readlink(f"/proc/self/fd/{fd}").startswith(str(tmp_path / ".c.txt")):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd, data)

    monkeypatch.setattr(atomic.os, "write", write)
    new = {p: b"new" for p in files}
    with pytest.raises(atomic.WriteError) as exc:
        atomic.write_files_atomic(new)
    assert exc.value.filename == str(tmp_path / "c.txt") and exc.value.errno == errno.ENOSPC
    assert "none of the 3 files was written" in exc.value.strerror
    assert (tmp_path / "a.txt").read_text() == "old a" and (tmp_path / "b.txt").read_bytes() == b"b" * 1000
    assert _temporaries(tmp_path) == []
    # a rename that fails half way says how many were replaced, and leaves no temporary
    monkeypatch.setattr(atomic.os, "write", real)
    renames = []
    real_replace = os.replace

    def replace(src, dst):
        if len(renames) == 1:
            raise OSError(errno.EIO, os.strerror(errno.EIO))
        renames.append(dst)
        return real_replace(src, dst)

    monkeypatch.setattr(atomic.os, "replace", replace)
    with pytest.raises(atomic.WriteError, match="1 of the 3 files were replaced before it"):
        atomic.write_files_atomic(new)
    assert _temporaries(tmp_path) == []


def test_a_results_file_on_a_full_disk_keeps_its_whole_lines(tmp_path, monkeypatch):
    import errno

    from umbilical_design.core import atomic
    from umbilical_design.robustness.evaluate import SampleRecord
    from umbilical_design.robustness.store import ResultsWriter

    path = tmp_path / "samples.csv"
    with ResultsWriter(path, "# header\nindex,x,y\n") as w:
        w.write([SampleRecord(0, (1.0,), (2.0,))])
        real = os.write

        def half(fd, data):
            real(fd, bytes(data[: len(data) // 2]))
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        monkeypatch.setattr(atomic.os, "write", half)
        with pytest.raises(atomic.WriteError) as exc:
            w.write([SampleRecord(1, (3.0,), (4.0,)), SampleRecord(2, (5.0,), (6.0,))])
        monkeypatch.setattr(atomic.os, "write", real)
    assert exc.value.filename == str(path) and "continue with --resume" in exc.value.strerror
    assert path.read_text() == "# header\nindex,x,y\n0,1.0,2.0\n"
