"""Atomic writes: a writer killed at random points leaves the old file or the new one."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np

WRITER = r"""
import sys
from umbilical_design.core.atomic import write_bytes_atomic
target = sys.argv[1]
a = b"A" * 3_000_000 + b"\n"
b = b"B" * 3_000_000 + b"\n"
print("ready", flush=True)
i = 0
while True:
    write_bytes_atomic(target, a if i % 2 else b)
    i += 1
"""


def test_killed_writer_never_leaves_a_partial_file(tmp_path):
    target = tmp_path / "gains.toml"
    target.write_bytes(b"A" * 3_000_000 + b"\n")
    valid = {b"A" * 3_000_000 + b"\n", b"B" * 3_000_000 + b"\n"}
    rng = np.random.default_rng(42)
    for _ in range(12):
        proc = subprocess.Popen([sys.executable, "-c", WRITER, str(target)], stdout=subprocess.PIPE)
        assert proc.stdout.readline().strip() == b"ready"
        time.sleep(float(rng.uniform(0.0, 0.05)))
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        assert target.read_bytes() in valid


def test_failed_write_keeps_the_old_file(tmp_path, monkeypatch):
    from umbilical_design.core import atomic

    target = tmp_path / "g.toml"
    target.write_text("old")

    def boom(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "replace", boom)
    try:
        atomic.write_text_atomic(target, "new")
    except OSError:
        pass
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["g.toml"]  # the temporary file is removed
