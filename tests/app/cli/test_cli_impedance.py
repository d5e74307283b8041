"""`umbilical-design impedance-check`: exit codes, JSON keys, suggestion, writing."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.gainfile.file import load_gainfile

AXIS_KEYS = {"zeta_d", "bound_min_zeta_d", "bound_ok", "frequency_ok", "min_real_part",
             "contact_ok_ideal_servo", "contact_ok_hydraulic_servo", "worst_ke_n_per_m", "force_error"}


def run(*args):
    return CliRunner().invoke(main, list(args))


def test_default_run_passes_with_the_json_interface():
    r = run("impedance-check", "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert set(doc["axes"]) == {"x", "y", "z", "roll", "pitch", "yaw"}
    for axis in doc["axes"].values():
        assert AXIS_KEYS <= set(axis)
        assert {"e_ss_n", "f_ss_n"} <= set(axis["force_error"])


def test_failing_design_exits_1_naming_axis_verdict_and_ke():
    r = run("impedance-check", "--bd", "300", "--servo", "ideal")
    assert r.exit_code == 1
    assert "x: eq. 54 bound fails at k_e = 100000: zeta_d = 1.5 < (sqrt(1 + k_e/k_d) - 1)/2 = 3.071" in r.output


@pytest.mark.parametrize("args", [
    ["--md", "0"], ["--md", "-5"], ["--bd", "-1"], ["--kd", "nan"], ["--kd", "1,2,3"],
    ["--ke-range", "1e5", "1e3"], ["--ke-range", "0", "1e3"], ["--be", "inf"], ["--me", "-1"],
    ["--fr", "nan"], ["--write"], ["--write", "--gains", "g.toml", "--servo", "ideal"],
])
def test_bad_input_exits_2(args):
    r = run("impedance-check", *args)
    assert r.exit_code == 2, r.output
    assert "Traceback" not in r.output


@pytest.mark.slow
def test_suggest_write_and_recheck(tmp_path):
    g = tmp_path / "gains.toml"
    assert run("place-poles", "--gains", str(g)).exit_code == 0
    r = run("impedance-check", "--gains", str(g), "--suggest", "--write", "--out", str(tmp_path / "out"))
    assert r.exit_code == 0, r.output
    imp = load_gainfile(g).impedance
    assert imp.suggested and imp.servo_check == "both"
    assert imp.damping[0] > 2000  # the hydraulic contact check, not eq. 54 (614), sets it
    assert (tmp_path / "out" / "stability_map_x.png").exists()
    assert (tmp_path / "out" / "force_error_map.png").exists()
    # re-checking the stored design from the gain file alone passes
    r = run("impedance-check", "--gains", str(g), "--json")
    assert r.exit_code == 0
    assert json.loads(r.stdout)["axes"]["x"]["b_d"] == imp.damping[0]


def test_failed_write_leaves_file_untouched(tmp_path):
    g = tmp_path / "gains.toml"
    assert run("place-poles", "--gains", str(g)).exit_code == 0
    before = g.read_bytes()
    r = run("impedance-check", "--gains", str(g), "--bd", "100", "--write")
    assert r.exit_code == 1 and "nothing was written" in r.output
    assert g.read_bytes() == before
