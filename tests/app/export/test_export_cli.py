"""`umbilical-design export --format ros2-admittance`: exit 0 with a file the consumer's rules
accept, 1 with the numbers and nothing written, 2 for bad input; one-line errors, no
traceback, atomic writes."""

from __future__ import annotations

import hashlib
import subprocess
import sys
import tomllib

import pytest
import tomli_w
from click.testing import CliRunner

from umbilical_design.core import atomic
from umbilical_design.app.cli import main
from umbilical_design.app.export.ros2_rules import validate_yaml_text

from tests.conftest import REPO

SHIPPED = REPO / "examples" / "gains.toml"


def run(*args):
    return CliRunner().invoke(main, ["export", *map(str, args)])


@pytest.mark.parametrize("rate", [1000, 500])
def test_the_shipped_gains_export_at_a_passing_rate(tmp_path, rate):
    out = tmp_path / "admittance.yaml"
    r = run(SHIPPED, "--format", "ros2-admittance", "--update-rate", rate, "--out", out)
    assert r.exit_code == 0, r.output
    text = out.read_text()
    assert validate_yaml_text(text, "admittance_controller") == []
    assert f"update_rate: {rate}\n" in text
    assert hashlib.sha256(SHIPPED.read_bytes()).hexdigest() in text
    for words in ("adaptive estimator", "phase machine", "leg servos", "flow compensation", "safety gates",
                  "x: f_r = 10 N, reference offset 5 mm", "PLACEHOLDERS"):
        assert words in text, words
    assert "lowest passing update rate: 475 Hz" in r.output and f"wrote {out}" in r.output


def test_without_out_the_file_is_stdout_and_the_report_stderr():
    r = CliRunner().invoke(main, ["export", str(SHIPPED), "--format", "ros2-admittance",
                                                  "--update-rate", "1000"])
    assert r.exit_code == 0, r.stderr
    assert validate_yaml_text(r.stdout, "admittance_controller") == []
    assert "spectral radius" in r.stdout and "rho free" in r.stderr


def test_a_failing_rate_exits_1_with_the_numbers_and_writes_nothing(tmp_path):
    out = tmp_path / "admittance.yaml"
    out.write_text("previous\n")
    r = CliRunner().invoke(main, ["export", str(SHIPPED), "--format", "ros2-admittance",
                                                  "--update-rate", "100", "--out", str(out)])
    assert r.exit_code == 1
    err = r.stderr.strip().splitlines()[-1]
    assert err.startswith("Error: ") and "x (spectral radius 8.31491 free" in err
    assert "the lowest update rate that passes is 475 Hz; nothing written" in err
    assert out.read_text() == "previous\n" and sorted(p.name for p in tmp_path.iterdir()) == ["admittance.yaml"]


def write_gains(tmp_path, edit):
    doc = tomllib.loads(SHIPPED.read_text())
    edit(doc)
    p = tmp_path / "gains.toml"
    p.write_text(tomli_w.dumps(doc))
    return p


def _no_impedance(doc):
    del doc["impedance"], doc["provenance"]["impedance"]


def _zero_stiffness(doc):
    doc["impedance"]["stiffness"][4] = 0.0


@pytest.mark.parametrize("args,words", [
    (["--format", "ros2-admittance"], "--update-rate: required"),
    (["--format", "ros2-admittance", "--update-rate", "0"], "'--update-rate': 0 is not in the range"),
    (["--format", "ros2-admittance", "--update-rate", "500.5"], "'--update-rate'"),
    (["--format", "json", "--update-rate", "500"], "--update-rate 500: only for --format ros2-admittance"),
    (["--format", "ros2-admittance", "--update-rate", "500", "--force-sensor", "plate"],
     "--force-sensor plate: only for --format json"),
    (["--format", "yaml"], "'--format'"),
])
def test_bad_options_exit_2_in_one_line(args, words):
    r = run(SHIPPED, *args)
    assert r.exit_code == 2 and words in r.output and len(r.output.strip().splitlines()) == 1, r.output


@pytest.mark.parametrize("make,words", [
    (lambda tmp: tmp / "missing.toml", "missing.toml: cannot be read"),
    (lambda tmp: (tmp / "bad.toml").write_text("schema = [") and tmp / "bad.toml", "bad.toml"),
    (lambda tmp: write_gains(tmp, _no_impedance), "impedance = None: missing section"),
    # k_d = 0 never reaches the export from a file: the gain file's own schema refuses it
    (lambda tmp: write_gains(tmp, _zero_stiffness), "impedance.stiffness"),
])
def test_bad_gain_files_exit_2_in_one_line(tmp_path, make, words):
    r = run(make(tmp_path), "--format", "ros2-admittance", "--update-rate", "500")
    assert r.exit_code == 2 and words in r.output and len(r.output.strip().splitlines()) == 1, r.output


@pytest.mark.slow
def test_a_number_the_controller_would_refuse_exits_1(tmp_path):
    def heavy(doc):
        doc["impedance"]["mass"][3] = 2.0e6        # the gain file takes it; the controller's bound is 1e6
    r = run(write_gains(tmp_path, heavy), "--format", "ros2-admittance", "--update-rate", "1000",
            "--out", tmp_path / "f.yaml")
    assert r.exit_code == 1 and not (tmp_path / "f.yaml").exists()
    assert "would refuse admittance_controller.ros__parameters.admittance.mass" in r.output
    assert "element_bounds<>: every element in [0.0001, 1e+06]; 2000000.0 is not" in r.output


def test_a_bad_out_target_is_refused_before_anything_is_computed(tmp_path):
    for target, words in ((tmp_path, "is a directory"), (tmp_path / "no" / "f.yaml", "does not exist"),
                          (SHIPPED, "is the gain file itself")):
        r = run(SHIPPED, "--format", "ros2-admittance", "--update-rate", "500", "--out", target)
        assert r.exit_code == 2 and words in r.output and "rho" not in r.output, r.output


def test_an_interrupted_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    out = tmp_path / "admittance.yaml"
    out.write_text("previous\n")

    def full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "fsync", full)
    r = run(SHIPPED, "--format", "ros2-admittance", "--update-rate", "500", "--out", out)
    assert r.exit_code == 2 and "No space left on device" in r.output
    assert out.read_text() == "previous\n" and [p.name for p in tmp_path.iterdir()] == ["admittance.yaml"]


def test_no_traceback_from_the_installed_command(tmp_path):
    for rate, code in (("100", 1), ("x", 2)):
        p = subprocess.run([sys.executable, "-m", "umbilical_design.app.cli", "export", str(SHIPPED), "--format",
                            "ros2-admittance", "--update-rate", rate, "--out", str(tmp_path / "f.yaml")],
                           capture_output=True, text=True, timeout=300)
        assert p.returncode == code, p.stderr
        assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
        assert not (tmp_path / "f.yaml").exists()
