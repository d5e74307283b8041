"""`umbilical-design report`: exit codes, one-line errors, the page written whole or not at all."""

from __future__ import annotations

import tomllib

import tomli_w
from click.testing import CliRunner

from umbilical_design.app.cli import main

from .conftest import SHIPPED


def test_unreadable_gain_file_exits_2_with_one_line(tmp_path):
    out = tmp_path / "r.html"
    res = CliRunner().invoke(main, ["report", str(tmp_path / "missing.toml"), "--out", str(out)])
    assert res.exit_code == 2, res.output
    assert len(res.output.strip().splitlines()) == 1 and "missing.toml" in res.output
    assert not out.exists()


def test_a_plant_file_given_as_gains_exits_2(tmp_path):
    out = tmp_path / "r.html"
    _, plant = SHIPPED["table1"]
    res = CliRunner().invoke(main, ["report", str(plant), "--out", str(out)])
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and not out.exists()


def test_a_failing_file_is_reported_and_exits_1(tmp_path):
    """A gain file edited by hand: the page is written, shows the failed criterion, exit 1."""
    gains, plant = SHIPPED["table1"]
    doc = tomllib.loads(gains.read_text())
    doc["hydraulic"]["k_df"] *= 1.01                         # no longer eq. 43's gain for the stored omega_nc
    edited = tmp_path / "edited.toml"
    edited.write_text(tomli_w.dumps(doc))
    out = tmp_path / "sub" / "r.html"
    res = CliRunner().invoke(main, ["report", str(edited), "--plant", str(plant), "--out", str(out)])
    assert res.exit_code == 1, res.output
    assert "hydraulic.gains" in res.output
    html = out.read_text()
    assert 'class="fail"' in html and "FAIL" in html
    assert "the runtime refuses it" in html                  # so no docking run, and the page says so
