"""The sweep on Dask gives exactly the serial in-process run's samples for the same seed: a
LocalCluster of two workers, and a scheduler and two workers started as separate processes on
localhost with the ``dask`` command line of this environment."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from umbilical_design.robustness.job import SweepRequest, run_sweep
from umbilical_design.robustness.runners import batch_size_for, batches

from tests.robustness.conftest import context

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps

SAMPLES = 24
IDENTITY = {"evaluations": ["coupled", "contact", "adaptive"]}


@pytest.fixture(scope="module")
def sweep_context(proven, small_plant, breaking):
    return context(proven, small_plant, breaking, names=("coupled", "contact", "adaptive"), seed=5)


@pytest.fixture(scope="module")
def serial(sweep_context):
    return run_sweep(sweep_context, SweepRequest(samples=SAMPLES, batch_size=5), identity=IDENTITY)


def _same(a, b):
    assert [r.index for r in a.records] == list(range(SAMPLES)) == [r.index for r in b.records]
    for x, y in zip(a.records, b.records):
        assert x.values == y.values
        assert x.results == y.results or all((u == v) or (u != u and v != v) for u, v in zip(x.results, y.results))


def test_local_cluster_of_two_workers_matches_the_serial_run(sweep_context, serial):
    res = run_sweep(sweep_context, SweepRequest(samples=SAMPLES, jobs=2, batch_size=5), identity=IDENTITY)
    assert res.run.engine == "dask" and res.run.workers == 2
    _same(serial, res)
    assert [s.to_json() for s in serial.stats] == [s.to_json() for s in res.stats]


def _dask(*args):
    exe = Path(sys.executable).with_name("dask")
    return [str(exe), *args]


@pytest.fixture()
def separate_cluster(tmp_path):
    """A scheduler and two single-threaded workers, each its own process, on localhost."""
    info = tmp_path / "scheduler.json"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    procs = [subprocess.Popen(_dask("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                    "--scheduler-file", str(info)), stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, env=env)]
    try:
        deadline = time.monotonic() + 60
        while not info.exists() or not info.read_text().strip():
            assert time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.2)
        address = json.loads(info.read_text())["address"]
        for _ in range(2):
            procs.append(subprocess.Popen(_dask("worker", address, "--nthreads", "1", "--no-dashboard",
                                                "--death-timeout", "60"), stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL, env=env))
        from distributed import Client

        with Client(address, timeout=30) as c:
            c.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_scheduler_and_workers_as_separate_processes_match_the_serial_run(sweep_context, serial, separate_cluster,
                                                                          monkeypatch):
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", separate_cluster)
    from umbilical_design.robustness.runners import scheduler_address

    res = run_sweep(sweep_context, SweepRequest(samples=SAMPLES, jobs=1, scheduler=scheduler_address(None),
                                                batch_size=4), identity=IDENTITY)
    assert res.run.engine == "dask" and res.run.workers == 2
    _same(serial, res)


def test_batches_amortise_and_keep_every_worker_busy():
    assert batches(list(range(7)), 3) == [[0, 1, 2], [3, 4, 5], [6]]
    assert batch_size_for(0.01, 10_000, 2) == 200          # 2 s of 10 ms samples
    assert batch_size_for(0.01, 100, 2) == 13              # but at least 4 tasks a worker
    assert batch_size_for(5.0, 10_000, 2) == 1


def test_unreachable_scheduler_is_one_line(sweep_context):
    from umbilical_design.core.errors import ParameterError
    from umbilical_design.robustness.runners import run_dask

    with pytest.raises(ParameterError, match="--scheduler = 'tcp://127.0.0.1:9'"):
        run_dask(sweep_context, [0], lambda r: None, jobs=1, address="tcp://127.0.0.1:9", connect_timeout_s=2)
