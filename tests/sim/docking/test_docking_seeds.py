"""``sim.docking_seeds`` and ``simulate-docking --seeds``: the seeds' forms, the Wilson interval
against scipy's, a tiny sweep, and bad input in one line with exit 2."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.core.errors import ParameterError
from umbilical_design.sim.docking_seeds import parse_seeds, run_seeds, wilson_interval
from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides

from tests.sim.docking.conftest import WORLD


def test_the_seeds_forms():
    assert parse_seeds("4") == (0, 1, 2, 3)
    assert parse_seeds("7-9") == (7, 8, 9)
    assert parse_seeds(" 3 - 3 ") == (3,)


@pytest.mark.parametrize("text", ["5-2", "x", "0", "-1", "1-", "1.5", "2-a", ""])
def test_bad_seeds_name_the_option(text):
    with pytest.raises(ParameterError, match="--seeds"):
        parse_seeds(text)


@pytest.mark.parametrize("k, n", [(88, 100), (0, 10), (10, 10), (1, 2), (97, 100), (3, 7)])
def test_wilson_interval_matches_scipy(k, n):
    from scipy.stats import binomtest

    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    lo, hi = wilson_interval(k, n)
    assert lo == pytest.approx(ci.low, abs=1e-9) and hi == pytest.approx(ci.high, abs=1e-9)


def test_a_tiny_sweep(gains):
    """Two seeds of a short force-spike run on the reference plant: one outcome per seed, in
    order, the interval the closed form's."""
    sc = with_overrides(SCENARIOS["force-spike"], duration_s=0.8, fault_t_s=0.4)
    res = run_seeds(gains, sc, (3, 4), world=WORLD, force_sensor="contact")
    assert [o.seed for o in res.outcomes] == [3, 4] and res.n == 2
    assert res.interval == wilson_interval(res.passed, 2)
    assert all(o.safe_stop is not None and "contact force" in o.safe_stop for o in res.outcomes)
    doc = res.to_json()
    assert doc["n"] == 2 and doc["seeds"] == [3, 4] and len(doc["outcomes"]) == 2
    assert f"{res.passed} / 2 seeds pass" in res.summary()


@pytest.mark.parametrize("args, words", [
    (["--seeds", "5-2"], "--seeds"),
    (["--seeds", "x"], "--seeds"),
    (["--seeds", "2", "--seed", "1"], "--seed"),
    (["--jobs", "2"], "--jobs"),
    (["--seeds", "2", "--write"], "--write"),
])
def test_bad_seeds_input_is_one_line_and_exit_2(args, words, gains_path):
    res = CliRunner().invoke(main, ["simulate-docking", "--gains", str(gains_path), *args])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and words in lines[0], res.output
