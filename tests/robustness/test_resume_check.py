"""``robustness --resume`` verifies the rows it keeps: an edited results file is refused (exit 2,
one line naming the line, the sample and the column) and left as it was; an honest one resumes."""

from __future__ import annotations

import math

import pytest
import tomli_w

from .conftest import PROVEN, breaking_doc
from .test_cli import CHEAP, cli

SAMPLES = 8


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """A finished results file of the breaking sweep (some samples fail) and its arguments."""
    d = tmp_path_factory.mktemp("resume")
    doc = breaking_doc()
    doc["parameters"]["payload_mass_factor"] = {"distribution": "uniform", "low": 0.6, "high": 1.1}
    disp = d / "d.toml"
    disp.write_text(tomli_w.dumps(doc))
    args = [PROVEN, "--dispersions", disp, "--samples", SAMPLES, "--jobs", 1, "--batch-size", 4, *CHEAP, "--json"]
    res = d / "whole.csv"
    cli(*args, "--results", res, check_rc=0)
    lines = res.read_text().splitlines(keepends=True)
    return args, lines[:2], lines[2:], lines[1].strip().split(",")


def _resume(sweep, tmp_path, rows, check_rc=2):
    args, head, _, _ = sweep
    path = tmp_path / "edited.csv"
    path.write_text("".join(head + rows))
    before = path.read_bytes()
    r = cli(*args, "--results", path, "--resume", check_rc=check_rc)
    if check_rc == 2:
        assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
        assert path.read_bytes() == before          # refused: not truncated, nothing appended
    return r


def _edit(row, cols, **changes):
    parts = row.rstrip("\n").split(",")
    for col, value in changes.items():
        parts[cols.index(col)] = value
    return ",".join(parts) + "\n"


def _set(row, cols, pred, value):
    parts = row.rstrip("\n").split(",")
    return ",".join(value if pred(c) else p for c, p in zip(cols, parts)) + "\n"


def test_an_honest_file_resumes_and_a_truncated_one_is_completed(sweep, tmp_path):
    _, _, rows, _ = sweep
    r = _resume(sweep, tmp_path, rows[:5], check_rc=0)
    assert '"evaluated_this_run": 3' in r.stdout


def test_every_ok_set_to_1_is_refused(sweep, tmp_path):
    _, _, rows, cols = sweep
    assert any(_set(r, cols, lambda c: c.endswith(".ok"), "1.0") != r for r in rows), "the sweep has no failure"
    r = _resume(sweep, tmp_path, [_set(r, cols, lambda c: c.endswith(".ok"), "1.0") for r in rows])
    assert ".ok is 1 but " in r.stderr and ".margin is -" in r.stderr and "(sample " in r.stderr


def test_a_row_of_nan_results_is_refused(sweep, tmp_path):
    _, _, rows, cols = sweep
    nan_row = _set(rows[0], cols, lambda c: "." in c, "nan")
    r = _resume(sweep, tmp_path, [nan_row, *rows[1:]])
    assert "line 3 (sample " in r.stderr and ".ok is nan, must be 0 or 1" in r.stderr


def test_a_pass_with_a_nan_figure_is_refused(sweep, tmp_path):
    _, _, rows, cols = sweep
    passing = next(r for r in rows if float(r.split(",")[cols.index("adaptive.settling.ok")]) == 1.0)
    r = _resume(sweep, tmp_path, [_edit(passing, cols, **{"adaptive.settling.settling_time_s": "nan"})])
    assert "adaptive.settling.ok is 1 but adaptive.settling.settling_time_s is nan" in r.stderr


def test_a_failure_whose_margin_decides_a_pass_is_refused(sweep, tmp_path):
    _, _, rows, cols = sweep
    passing = next(r for r in rows if float(r.split(",")[cols.index("adaptive.force_error.ok")]) == 1.0)
    r = _resume(sweep, tmp_path, [_edit(passing, cols, **{"adaptive.force_error.ok": "0.0"})])
    assert "adaptive.force_error.ok is 0 but adaptive.force_error.margin is " in r.stderr


def test_index_minus_1_and_past_the_sweep_and_twice_are_refused(sweep, tmp_path):
    _, _, rows, cols = sweep
    r = _resume(sweep, tmp_path, [*rows[:-1], _edit(rows[0], cols, index="-1")])
    assert f"line {2 + len(rows)}: column index is -1, outside 0..{SAMPLES - 1}" in r.stderr
    r = _resume(sweep, tmp_path, [*rows, _edit(rows[0], cols, index=str(SAMPLES))])
    assert f"column index is {SAMPLES}, outside" in r.stderr
    r = _resume(sweep, tmp_path, [*rows[:3], rows[1]])
    assert "line 6 (sample " in r.stderr and "column index repeats line 4" in r.stderr


def test_a_value_outside_its_dispersion_is_refused(sweep, tmp_path):
    _, _, rows, cols = sweep
    r = _resume(sweep, tmp_path, [rows[0], _edit(rows[1], cols, payload_mass_factor="1000000.0"), *rows[2:]])
    assert "line 4 (sample " in r.stderr
    assert "column payload_mass_factor is 1000000.0, outside its dispersion [0.6, 1.1]" in r.stderr


def test_a_value_inside_its_dispersion_but_not_the_draw_is_refused(sweep, tmp_path):
    _, _, rows, cols = sweep
    k = cols.index("bulk_modulus_factor")
    drawn = float(rows[2].split(",")[k])
    moved = drawn * (1 + 1e-9)                      # 1000 x the tolerance, still in [0.3, 1.0]
    r = _resume(sweep, tmp_path, [_edit(rows[2], cols, bulk_modulus_factor=repr(moved))])
    assert f"column bulk_modulus_factor is {moved!r}, but sample " in r.stderr and " draws " in r.stderr


def test_a_value_within_the_stated_tolerance_is_accepted(sweep, tmp_path):
    from umbilical_design.robustness.resume_check import VALUE_RTOL

    _, _, rows, cols = sweep
    k = cols.index("bulk_modulus_factor")
    drawn = float(rows[2].split(",")[k])
    near = math.nextafter(drawn, 2.0)               # one ulp: a quantile rounded on another machine
    assert abs(near - drawn) < VALUE_RTOL * drawn
    _resume(sweep, tmp_path, [_edit(rows[2], cols, bulk_modulus_factor=repr(near))], check_rc=0)


def test_a_nan_verdict_counts_as_a_failure_in_the_result():
    from umbilical_design.robustness.evaluate import SampleRecord
    from umbilical_design.robustness.result import RobustnessResult
    from umbilical_design.robustness.runners import RunInfo

    recs = tuple(SampleRecord(i, (1.0,), (ok, 0.1)) for i, ok in enumerate((1.0, 0.0, math.nan)))
    res = RobustnessResult(names=("bulk_modulus_factor",), columns=("x.ok", "x.margin"), criteria=("x",),
                           records=recs, run=RunInfo("serial", 1, 1, 3, 1.0), interval_method="wilson",
                           identity={})
    assert res.failed("x").tolist() == [False, True, True]
