"""`umbilical-design simulate-adaptive`: JSON, files, bad input, writing."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.gainfile.file import load_gainfile

KEYS = {"final_force_n", "force_error_n", "settling_time_s", "peak_force_n", "k_e_estimate_n_per_m",
        "x_e_estimate_m", "lyapunov_initial", "lyapunov_final", "baseline"}


def run(*args):
    return CliRunner().invoke(main, list(args))


def test_paper_by_default(tmp_path):
    r = run("simulate-adaptive", "--json", "--out", str(tmp_path), "--quiet")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert KEYS <= set(doc)
    assert {"final_force_n", "force_error_n", "settling_time_s", "peak_force_n"} <= set(doc["baseline"])
    assert abs(doc["final_force_n"] - 10) < 0.05
    assert doc["scenario"]["name"] == "paper" and "origin" in doc["scenario"]
    for name in ("adaptive_paper.png", "adaptive_paper.csv", "adaptive_paper.json"):
        assert (tmp_path / name).exists()
    header = (tmp_path / "adaptive_paper.csv").read_text().splitlines()[0]
    assert header.startswith("t_s,x_e_m,k_e_n_per_m,x_m,force_n")


def test_same_seed_same_result():
    a = run("simulate-adaptive", "--json", "--seed", "7", "--duration", "1")
    b = run("simulate-adaptive", "--json", "--seed", "7", "--duration", "1")
    c = run("simulate-adaptive", "--json", "--seed", "8", "--duration", "1")
    assert a.output == b.output and a.output != c.output


@pytest.mark.parametrize("args", [
    ["--gamma1", "0"], ["--gamma2", "-1"], ["--ke0", "0"], ["--ke0", "-5"], ["--duration", "0"],
    ["--duration", "nan"], ["--xe", "inf"], ["--md", "0"], ["--bd", "-3"], ["--dt", "0"],
    ["--fr", "0"], ["--write"],
])
def test_bad_parameters_exit_2(args):
    r = run("simulate-adaptive", *args)
    assert r.exit_code == 2, r.output
    assert "Traceback" not in r.output


def test_write_adaptive_section(tmp_path):
    g = tmp_path / "g.toml"
    assert run("place-poles", "--gains", str(g)).exit_code == 0
    assert run("impedance-check", "--gains", str(g), "--write").exit_code == 0
    r = run("simulate-adaptive", "--gains", str(g), "--write", "--quiet")
    assert r.exit_code == 0, r.output
    a = load_gainfile(g).adaptive
    assert a.gamma1 == 400 and a.scenario == "paper" and a.lyapunov_final < a.lyapunov_initial


def test_unsettled_run_does_not_write(tmp_path):
    g = tmp_path / "g.toml"
    assert run("place-poles", "--gains", str(g)).exit_code == 0
    before = g.read_bytes()
    r = run("simulate-adaptive", "--gains", str(g), "--write", "--duration", "0.5", "--quiet")
    assert r.exit_code == 1 and "does not settle" in r.output
    assert g.read_bytes() == before
