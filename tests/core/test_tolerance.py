"""The stored-vs-recomputed tolerances: numbers that moved in their last digits agree, real changes do not."""

import math
import shutil
from dataclasses import replace
from pathlib import Path

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.gainfile.update import merge_section
from umbilical_design.core.tolerance import REL_CLOSED_FORM, close, values_agree

from tests.conftest import REPO


def test_close_is_relative_or_absolute_and_never_for_nan():
    assert close(1.0, 1.0 + 1e-12, 1e-9)
    assert not close(1.0, 1.0 + 1e-8, 1e-9)
    assert close(0.0, 1e-13, 1e-9, 1e-12) and not close(0.0, 1e-13, 1e-9)
    assert not close(math.nan, math.nan, 1.0) and not close(math.inf, math.inf, 1.0)


def test_values_agree_within_the_last_digits_only():
    a = {"k": 1664.6445097628816, "poles_im": (0.0, -107.68842608553334, 107.68842608553334), "s": "x"}
    # the drift a newer numpy gives (~1e-15 relative), and a pole's zero imaginary part as 1e-14
    b = {"k": 1664.6445097628830, "poles_im": (1e-14, -107.68842608553330, 107.68842608553339), "s": "x"}
    assert values_agree(a, b)
    assert not values_agree(a, {**b, "k": 1664.6445097628816 * (1 + 10 * REL_CLOSED_FORM)})
    assert not values_agree(a, {**b, "poles_im": (1e-6, -107.68842608553330, 107.68842608553339)})
    assert not values_agree(a, {**b, "s": "y"}) and not values_agree(a, {**b, "extra": 1})
    assert not values_agree((1.0, 2.0), (1.0, 2.0, 3.0))
    assert not values_agree(True, 1) and not values_agree(1, 1.5)
    assert values_agree(math.inf, math.inf) and not values_agree(math.inf, 1e308)


@pytest.fixture(scope="module")
def shipped():
    return load_gainfile(REPO / "examples" / "gains.toml")


def _nudged(section, rel):
    """``section`` with every float field scaled by (1 + rel)."""
    changes = {k: v * (1 + rel) for k, v in vars(section).items() if isinstance(v, float)}
    return replace(section, **changes)


def test_a_section_recomputed_with_last_digit_drift_keeps_its_dependents(shipped):
    old = dict(shipped.sections)
    new, removed, _ = merge_section(old, "hydraulic", _nudged(shipped.hydraulic, 3e-15), shipped.plant)
    assert removed == () and new["hydraulic"] is old["hydraulic"]


def test_a_section_that_really_changed_removes_its_dependents(shipped):
    old = dict(shipped.sections)
    new, removed, _ = merge_section(old, "hydraulic", _nudged(shipped.hydraulic, 1e-6), shipped.plant)
    assert "impedance" in removed and "docking" in removed and new["hydraulic"] is not old["hydraulic"]


def test_rewriting_an_identical_section_leaves_the_file_byte_for_byte(tmp_path):
    g = tmp_path / "g.toml"
    shutil.copy(REPO / "examples" / "gains.toml", g)
    r = CliRunner().invoke(main, ["place-poles", "--gains", str(g)])
    assert r.exit_code == 0 and "removed" not in r.output, r.output
    assert g.read_bytes() == (REPO / "examples" / "gains.toml").read_bytes()
