"""Output at the edges: tables whose columns hold any value, and numeric trouble
reported as one line or a named failure, never as a numpy warning."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from click.testing import CliRunner

from umbilical_design.core.table import format_table, num
from umbilical_design.app.cli import main


def run(*args):
    with warnings.catch_warnings():
        warnings.simplefilter("error")      # any warning that escapes fails the test
        return CliRunner().invoke(main, list(args))


def _columns_align(lines):
    """Right-aligned last column: every line as long as the header; every data row with as
    many cells, and each gap of the header (two spaces) blank in every row."""
    assert len({len(line) for line in lines}) == 1, lines
    assert len({len(line.split()) for line in lines[1:]}) == 1, lines
    gaps = [i for i in range(1, len(lines[0])) if lines[0][i - 1:i + 1] == "  "]
    for line in lines[1:]:
        assert all(line[i - 1] == " " or lines[0][i] == " " for i in gaps), line


def test_format_table_columns_hold_any_value():
    rows = [["a", num(1e-20), num(float("inf"))], ["bbbbbb", num(123456789012.0, 5), num(None)]]
    lines = format_table(["name", "value", "other"], rows)
    _columns_align(lines)
    assert "1e-20" in lines[1] and "1.2346e+11" in lines[2] and lines[2].endswith("-")
    with pytest.raises(ValueError):
        format_table(["one", "two"], [["x"]])


def test_place_poles_table_at_a_tiny_omega_nc():
    r = run("place-poles", "--omega-nc-hz", "1e-6")
    assert r.exit_code == 1                          # refused by the valve-loop damping
    lines = r.output.splitlines()
    i = next(k for k, line in enumerate(lines) if "bandwidth [Hz]" in line)
    table = lines[i:i + 3]
    assert len(table[1].split()) == 5 and len(table[2].split()) == 6, table   # a name + 4 numbers
    # the rise time [ms] of a 1e-6 Hz loop in its column: what --json says, in 4 significant figures
    out = run("place-poles", "--omega-nc-hz", "1e-6", "--json").output     # the JSON, then the refusal
    rise = json.JSONDecoder().raw_decode(out)[0]["rise_time_s"]
    assert f"{rise * 1e3:.4g}" == table[1].split()[3], (rise, table)
    assert "0.00 rad/s" not in r.output             # the request is shown in significant figures


def test_impedance_check_table_with_a_huge_damping():
    r = run("impedance-check", "--bd", "1e12", "--servo", "ideal")
    # every contact verdict holds; such a damper cannot follow the port (the following verdicts)
    fails = [ln for ln in r.output.splitlines() if ln.startswith("FAIL")]
    assert r.exit_code == 1 and fails and all("follow" in ln or "recedes" in ln or "budget" in ln for ln in fails), r.output
    lines = r.output.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("axis"))
    _columns_align(lines[i:i + 7])
    assert "1e+12" in lines[i + 1] and "5e+09" in lines[i + 1]


def test_overflowing_parameters_fail_by_name_without_warnings(tmp_path):
    r = run("impedance-check", "--md", "1e300", "--out", str(tmp_path / "out"))
    assert r.exit_code == 1
    assert "non-finite result" in r.output and "RuntimeWarning" not in r.output


def test_zero_stiffness_estimate_is_one_line_exit_2():
    r = run("impedance-check", "--ke-range", "1000", "1000")
    assert r.exit_code == 2
    msg = r.output.strip().splitlines()[-1]
    assert "stiffness estimate" in msg and "must be > 0" in msg and "Traceback" not in r.output


def test_servo_contact_overflow_is_not_stable_and_not_a_warning():
    from umbilical_design.design.impedance import servo_contact as sc
    from umbilical_design.design.impedance.stability import ServoTF

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        stable, margin = sc.contact_margins(ServoTF.butterworth3(278.05), 1e305, 1e305, 2000.0, np.array([1e3, 1e5]))
    assert not stable.any() and np.isnan(margin).all()


def test_flow_compensation_table_holds_extreme_frequencies():
    r = run("flow-compensation", "--quiet", "--frequency-hz", "1e-9", "--frequency-hz", "200")
    assert r.exit_code == 0, r.output
    lines = r.output.splitlines()
    table = lines[lines.index(next(line for line in lines if line.startswith("f [Hz]"))):][:3]
    assert table[1].split()[0] == "1e-09" and table[2].split()[0] == "200"
    _columns_align([line.rjust(len(table[0])) for line in table])


@pytest.mark.parametrize("option,value", [("--omega-nc-ratio", "1e-300"), ("--omega-nc-rad-s", "1e300"),
                                          ("--omega-nc-hz", "1e-120")])
def test_an_omega_nc_request_beyond_any_rig_is_one_line_exit_2(option, value):
    r = run("place-poles", option, value)
    assert r.exit_code == 2, r.output
    assert r.output.count("\n") == 1 and option in r.output and "x omega_h" in r.output
