"""``umbilical-design robustness`` end to end: the JSON a reviewer reads, the exit codes, one-line
errors, and an interrupted sweep resumed to the same result as an uninterrupted one."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import tomli_w

from tests.robustness.conftest import PROVEN, breaking_doc

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps

CHEAP = ["--criteria", "contact,adaptive", "--quiet"]


def cli(*args, check_rc=None):
    """The command in this process (click's runner: stdout and stderr apart, the exit code)."""
    from click.testing import CliRunner

    from umbilical_design.app.cli import main

    r = CliRunner().invoke(main, ["robustness", *map(str, args)])
    if check_rc is not None:
        assert r.exit_code == check_rc, (r.stderr, r.exception)
    return r


@pytest.fixture()
def breaking_file(tmp_path):
    p = tmp_path / "breaking.toml"
    p.write_text(tomli_w.dumps(breaking_doc()))
    return p


def _stable(doc):
    """The parts of the JSON that describe the sweep, not this run of it."""
    return {k: doc[k] for k in ("samples", "criteria", "drivers", "unused_parameters", "sweep")}


def test_json_has_what_a_reviewer_reads_and_the_bound_gives_exit_1(breaking_file, tmp_path):
    p = cli(PROVEN, "--dispersions", breaking_file, "--samples", 30, "--jobs", 1, *CHEAP, "--json",
            "--max-failure-probability", 0.05, "--out", tmp_path / "out", check_rc=1)
    doc = json.loads(p.stdout)
    assert doc["samples"] == 30 and doc["throughput_samples_per_s"] > 0
    crit = {c["name"]: c for c in doc["criteria"]}
    assert set(crit) >= {"contact.eq54", "contact.frequency", "contact.loss", "adaptive.physics",
                         "adaptive.force_error", "adaptive.settling", "any"}
    loss = crit["contact.loss"]
    assert loss["failures"] > 0 and loss["probability"] == loss["failures"] / 30
    assert loss["interval"][0] < loss["probability"] < loss["interval"][1]
    assert doc["drivers"][0]["parameter"] == "bulk_modulus_factor"
    assert "contact.loss" in doc["exceeded"]
    assert "exceeds --max-failure-probability 0.05" in p.stderr and len(p.stderr.strip().splitlines()) == 1
    for name in ("samples.csv", "robustness.json", "robustness_margins.png", "robustness_scatter.png"):
        assert (tmp_path / "out" / name).stat().st_size > 0
    # a bound that holds: exit 0
    cli(PROVEN, "--dispersions", breaking_file, "--samples", 5, "--jobs", 1, *CHEAP,
        "--max-failure-probability", 1.0, check_rc=0)


def test_bad_input_is_one_line_and_exit_2(breaking_file, tmp_path):
    doc = breaking_doc()
    doc["parameters"]["bulk_modulus_factor"]["low"] = -1.0
    bad = tmp_path / "bad.toml"
    bad.write_text(tomli_w.dumps(doc))
    p = cli(PROVEN, "--dispersions", bad, "--samples", 3, "--jobs", 1, check_rc=2)
    assert p.stderr.count("\n") == 1
    assert "parameters.bulk_modulus_factor.low = -1: must lie in the accepted range (0, 10] x nominal" in p.stderr
    p = cli(PROVEN, "--dispersions", breaking_file, "--criteria", "contact,nonsense", "--jobs", 1, check_rc=2)
    assert "--criteria = 'nonsense': unknown evaluation" in p.stderr
    p = cli(PROVEN, "--resume", "--jobs", 1, check_rc=2)
    assert "--resume" in p.stderr


def test_results_file_is_never_overwritten_nor_resumed_by_another_sweep(breaking_file, tmp_path):
    res = tmp_path / "r.csv"
    cli(PROVEN, "--dispersions", breaking_file, "--samples", 4, "--jobs", 1, *CHEAP, "--results", res, check_rc=0)
    before = res.read_bytes()
    p = cli(PROVEN, "--dispersions", breaking_file, "--samples", 4, "--jobs", 1, *CHEAP, "--results", res, check_rc=2)
    assert "exists: continue it with --resume" in p.stderr
    p = cli(PROVEN, "--dispersions", breaking_file, "--samples", 4, "--seed", 9, "--jobs", 1, *CHEAP,
            "--results", res, "--resume", check_rc=2)
    assert "belongs to another sweep: its seed is 0, this sweep's 9" in p.stderr
    assert res.read_bytes() == before
    other = tmp_path / "other.csv"
    other.write_text("not ours\n")
    p = cli(PROVEN, "--dispersions", breaking_file, "--samples", 4, "--jobs", 1, *CHEAP, "--results", other,
            "--resume", check_rc=2)
    assert "is not a robustness results file" in p.stderr and other.read_text() == "not ours\n"


def _rows(path):
    try:
        return max(0, path.read_bytes().count(b"\n") - 2)
    except FileNotFoundError:
        return 0


def test_killed_half_way_then_resumed_gives_the_uninterrupted_result(breaking_file, tmp_path):
    n = 36
    args = [PROVEN, "--dispersions", breaking_file, "--samples", n, "--jobs", 1, "--batch-size", 3, *CHEAP, "--json"]
    whole = json.loads(cli(*args, "--results", tmp_path / "whole.csv", check_rc=0).stdout)
    part = tmp_path / "part.csv"
    cmd = [sys.executable, "-m", "umbilical_design.app.cli", "robustness", *map(str, args), "--results", str(part)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while _rows(part) < n // 2:
        assert proc.poll() is None, "the sweep finished before it could be killed"
        assert time.monotonic() < deadline
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    kept = _rows(part)
    assert n // 2 <= kept < n
    with open(part, "ab") as fh:              # as if killed in the middle of a write
        fh.write(b"61,0.5,0.")
    p = cli(*args, "--results", part, "--resume", check_rc=0)
    resumed = json.loads(p.stdout)
    assert resumed["run"]["evaluated_this_run"] == n - kept
    assert _stable(resumed) == _stable(whole)
    rows = sorted(part.read_text().splitlines()[2:])
    assert rows == sorted((tmp_path / "whole.csv").read_text().splitlines()[2:])


def test_help_and_the_runtime_load_no_dask():
    probe = ("import sys\nimport umbilical_design.runtime\nfrom umbilical_design.app.cli import main\n"
             "try:\n    main(['robustness', '--help'])\nexcept SystemExit:\n    pass\n"
             "print('LOADED:' + ','.join(m for m in ('dask', 'distributed') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "LOADED:"
