"""`init`: the starter plant file, never over an existing file without --force; and the newcomer's
path from it (init -> design -> report -> check-gains) in a fresh folder."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.app.init_plant import init_plant_file
from umbilical_design.plant.file import load_plant
from umbilical_design.plant.starter import starter_text


def run(*args):
    return CliRunner().invoke(main, list(args))


def test_init_writes_the_starter_and_makes_its_folder(tmp_path):
    out = tmp_path / "myrig" / "plant.toml"
    r = run("init", "--out", str(out))
    assert r.exit_code == 0, r.output
    assert out.read_text() == starter_text()
    assert "41 of 186" in r.output and "shipped rig" in r.output
    assert len(load_plant(out).defaulted) == 182 - 38


def test_init_refuses_an_existing_file_unless_forced(tmp_path):
    out = tmp_path / "plant.toml"
    out.write_text("mine\n")
    r = run("init", "--out", str(out))
    assert r.exit_code == 2
    assert r.output.count("\n") == 1 and "exists" in r.output and "--force" in r.output
    assert out.read_text() == "mine\n"                      # untouched
    r = run("init", "--out", str(out), "--force")
    assert r.exit_code == 0 and "replaced" in r.output
    assert out.read_text() == starter_text()


def test_init_refuses_a_folder_and_an_unmakeable_folder(tmp_path):
    r = run("init", "--out", str(tmp_path))
    assert r.exit_code == 2 and "is a folder" in r.output and r.output.count("\n") == 1
    blocker = tmp_path / "file"
    blocker.write_text("x")
    r = run("init", "--out", str(blocker / "plant.toml"))
    assert r.exit_code == 2 and r.output.count("\n") == 1 and "Traceback" not in r.output


def test_init_leaves_no_temporary_behind(tmp_path):
    result = init_plant_file(tmp_path / "plant.toml")
    assert result.keys_set == 41 and result.keys_total == 186 and not result.replaced
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plant.toml"]


@pytest.mark.slow
def test_the_newcomers_path_from_init_to_check_gains(tmp_path):
    """In a fresh folder, the commands a newcomer runs, as processes; each must succeed."""
    exe = [sys.executable, "-m", "umbilical_design.app.cli"]
    steps = [["init", "--out", "r/plant.toml"],
             ["design", "--plant", "r/plant.toml", "--out", "r/out", "--gains", "r/gains.toml", "--quiet"],
             ["report", "r/gains.toml", "--plant", "r/plant.toml", "--out", "r/report.html"],
             ["check-gains", "--plant", "r/plant.toml", "r/gains.toml"]]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    for step in steps:
        t0 = time.monotonic()
        p = subprocess.run(exe + step, cwd=tmp_path, env=env, capture_output=True, text=True)
        assert p.returncode == 0, f"{step[0]} failed ({time.monotonic() - t0:.1f} s): {p.stdout[-2000:]}{p.stderr[-2000:]}"
    assert "ok: " in p.stdout
    gains = (tmp_path / "r" / "gains.toml").read_text()
    assert "plant_defaults = [" in gains and '"docking.chamfer_width_m"' in gains
    assert (tmp_path / "r" / "report.html").stat().st_size > 0
