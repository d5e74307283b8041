"""An output path never destroys an input or what is not a file: `report --out` and
`design --report` refuse the gain file and the plant file they read, and every atomic write
refuses a device, a pipe or a folder's entry instead of renaming over it (one line, exit 2,
before any computation)."""

from __future__ import annotations

import os
import shutil

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.core.atomic import WriteError, write_text_atomic

from tests.conftest import REPO

GAINS = REPO / "examples" / "gains.toml"
PLANT = REPO / "examples" / "plant.toml"


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.mark.parametrize("which", ["gain file", "plant file"])
def test_report_refuses_to_write_over_its_inputs(tmp_path, which):
    gains, plant = tmp_path / "gains.toml", tmp_path / "plant.toml"
    shutil.copy(GAINS, gains)
    shutil.copy(PLANT, plant)
    target = gains if which == "gain file" else plant
    before = target.read_bytes()
    r = run("report", gains, "--plant", plant, "--out", target)
    assert r.exit_code == 2, r.output
    assert f"is the {which} itself" in r.output and len(r.output.strip().splitlines()) == 1, r.output
    assert target.read_bytes() == before


def test_design_refuses_a_report_over_the_gain_file_before_designing(tmp_path):
    gains = tmp_path / "g.toml"
    r = run("design", "--quiet", "--out", tmp_path / "o", "--gains", gains, "--report", gains)
    assert r.exit_code == 2, r.output
    assert "--report" in r.output and "is the gain file itself" in r.output, r.output
    assert not gains.exists()


def test_an_atomic_write_refuses_a_pipe_and_leaves_it_a_pipe(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(WriteError, match="is not a regular file"):
        write_text_atomic(fifo, "x")
    assert fifo.is_fifo()
    r = run("export", GAINS, "--format", "json", "--plant", PLANT, "--out", fifo)
    assert r.exit_code == 2 and "is not a regular file" in r.output, r.output
    assert fifo.is_fifo() and not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
