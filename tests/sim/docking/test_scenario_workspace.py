"""A docking scenario against the rig's proven workspace (``verify.scenario_workspace``): the port
path docked, the fit that moves it inside with a margin, the criterion in the run and the CLI's
options. Every expected number is worked out by hand in the comments (mm, from home)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.plant.sections.body import Workspace
from umbilical_design.core.errors import ParameterError
from umbilical_design.plant.file import load_plant
from umbilical_design.sim.docking_proof import proof_scenario, scenario_sha256
from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides
from umbilical_design.verify.scenario_workspace import (default_margin_m, docking_x_minimum, fit_scenario, port_path,
                                                     travelled)

from tests.conftest import REPO

SHIPPED = load_plant(None).plant
SECTION5 = load_plant(REPO / "examples" / "section5" / "plant.toml").plant
INSERTING = SCENARIOS["inserting"]


def _with_box(plant, lo, hi):
    """``plant`` with a proven box of translations ``lo``..``hi`` [m] (rotations as they were)."""
    return plant.replace(workspace=dataclasses.replace(plant.workspace, translation_min_m=tuple(lo),
                                                       translation_max_m=tuple(hi)))


PAPER_BOX = _with_box(SECTION5, (-0.25, -0.38, -0.38), (0.25, 0.38, 0.38))
"""The §5 rig with section 5.1's +-250 / +-380 mm as if it were proven (its file proves x -20 ... +155,
y and z +-130 mm from home)."""

MID_STROKE_BOX = _with_box(SHIPPED, (-0.05, -0.10, -0.10), (0.05, 0.10, 0.10))
"""The shipped rig's box as it was while home stood at mid-stroke (+-50, +-100, +-100 mm): no docking
lies in it (the rig now puts home 80 mm back, [stewart] home_offset_m, and proves x -20 ... +150 mm)."""


def _axes(path):
    return {a.axis: a for a in path.axes}


def test_the_section_5_3_path_leaves_the_shipped_rigs_box_in_y_and_z_only():
    # docked the platform's origin is the port (connector_face_m = 0): x 0..133, y -26 +- 100, z -93 +- 100;
    # the shipped box is x -20 ... +150, y and z +-100 mm: x lies inside (17 mm short of its end), y and z leave
    path = port_path(SHIPPED, INSERTING)
    a = _axes(path)
    assert (a["x"].low_m, a["x"].high_m) == pytest.approx((0.0, 0.133))
    assert (a["x"].bound_low_m, a["x"].bound_high_m) == pytest.approx((-0.02, 0.15))
    assert (a["y"].low_m, a["y"].high_m) == pytest.approx((-0.126, 0.074))
    assert (a["z"].low_m, a["z"].high_m) == pytest.approx((-0.193, 0.007))
    assert not path.within and [x.axis for x in path.outside] == ["y", "z"]
    assert path.excess_m == pytest.approx(0.093)        # z: -193 against -100
    text = path.text()
    assert "z reaches -193 mm, the proven workspace ends at -100 mm" in text and "x reaches" not in text


def test_the_section_5_3_path_left_the_mid_stroke_box_on_every_axis():
    path = port_path(MID_STROKE_BOX, INSERTING)
    assert [x.axis for x in path.outside] == ["x", "y", "z"] and path.excess_m == pytest.approx(0.093)
    assert "x reaches +133 mm, the proven workspace ends at +50 mm" in path.text()


def test_the_section_5_3_path_lies_in_the_paper_box_and_in_the_section5_files_mission_box():
    assert port_path(PAPER_BOX, INSERTING).within
    assert port_path(PAPER_BOX, INSERTING).excess_m == pytest.approx(0.133 - 0.25)   # the closest: x, 117 mm inside
    # the file proves the mission's box (verify.mission_workspace): x -10 ... +147, y -136 ... +110,
    # z -203 ... +230 mm; section 5.3's path (y -126 ... +74, z -193 ... +7) lies 10 mm inside it
    path = port_path(SECTION5, INSERTING)
    assert path.within and path.excess_m == pytest.approx(-0.010)


def test_the_connector_face_offset_shifts_the_docked_pose():
    # the face 30 mm ahead of {P} and 5 mm up: docked, {P} stands 30 mm short of the port and 5 mm below it
    plant = SHIPPED.replace(docking=dataclasses.replace(SHIPPED.docking, connector_face_m=(0.03, 0.0, 0.005)))
    a = _axes(port_path(plant, INSERTING))
    assert a["x"].high_m == pytest.approx(0.103) and a["z"].low_m == pytest.approx(-0.198)
    assert docking_x_minimum(plant) == pytest.approx(0.03 + 0.097 + 0.02)


def test_a_tracking_scenario_keeps_x_at_home_and_an_axis_without_speed_does_not_sway():
    a = _axes(port_path(SHIPPED, SCENARIOS["tracking"]))     # port 200 mm ahead, z 120 +- 100: x is not followed
    assert (a["x"].low_m, a["x"].high_m) == (0.0, 0.0)
    assert (a["z"].low_m, a["z"].high_m) == pytest.approx((0.02, 0.22))
    still = with_overrides(SCENARIOS["tracking"], sway_speed_m_s=(0.0, 0.1, 0.0))
    assert (_axes(port_path(SHIPPED, still))["z"].low_m, _axes(port_path(SHIPPED, still))["z"].high_m) == \
        pytest.approx((0.12, 0.12))


def test_docking_x_minimum_is_the_pins_and_the_contact_window():
    assert docking_x_minimum(SHIPPED) == pytest.approx(0.097 + 0.020)
    assert default_margin_m(SHIPPED) == SHIPPED.limits.tracking_error_far_m == pytest.approx(0.010)


def test_a_path_inside_the_box_with_the_margin_is_left_unchanged():
    sc = with_overrides(INSERTING, port_start_m=(0.133, 0.01, -0.02), sway_amplitude_m=(0.0, 0.05, 0.06))
    fit = fit_scenario(PAPER_BOX, sc)
    assert fit.fitted is sc and not fit.changed and fit.fits and fit.changes == () and fit.shrunk == ()
    assert "unchanged" in fit.text()


def test_a_path_outside_is_moved_the_least_into_the_box_with_the_margin():
    # section5's +-129 mm box, 10 mm margin: the port's z in [-119, 119]; -93 +- 100 -> start -19 (-119..81)
    sc = with_overrides(INSERTING, port_start_m=(0.133, -0.026, -0.093))
    box = _with_box(SECTION5, (-0.085, -0.129, -0.129), (0.25, 0.129, 0.129))      # x reaches the dock here
    fit = fit_scenario(box, sc)
    assert fit.fits and fit.shrunk == ()
    assert fit.fitted.port_start_m == pytest.approx((0.133, -0.019, -0.019))         # y: -26 - 100 = -126 < -119
    assert fit.fitted.sway_amplitude_m == sc.sway_amplitude_m and fit.fitted.sway_speed_m_s == sc.sway_speed_m_s
    assert fit.fitted.duration_s == sc.duration_s and fit.fitted.name == sc.name
    path = port_path(box, fit.fitted)
    assert path.within and path.excess_m == pytest.approx(-0.010)                     # exactly the margin
    doc = fit.to_json()
    assert doc["original"]["port_start_m"] == list(sc.port_start_m) and doc["fitted"]["port_start_m"] == \
        pytest.approx([0.133, -0.019, -0.019]) and doc["amplitude_shrunk"] == [] and doc["margin_m"] == 0.01


def test_the_amplitude_shrinks_only_when_larger_than_half_the_box():
    # shipped y, z box +-100, margin 10: half-width 90 mm < the 100 mm amplitude -> 90 mm about 0
    fit = fit_scenario(SHIPPED, INSERTING)
    assert fit.shrunk == ("y", "z")
    assert fit.fitted.sway_amplitude_m == pytest.approx((0.0, 0.09, 0.09))
    assert fit.fitted.port_start_m[1:] == pytest.approx((0.0, 0.0))
    assert "amplitude 100 -> 90 mm" in fit.text()
    # with a 5 mm margin, 95 mm: an amplitude of 95 mm is not shrunk, only moved
    sc = with_overrides(INSERTING, sway_amplitude_m=(0.0, 0.095, 0.02))
    fit = fit_scenario(SHIPPED, sc, margin_m=0.005)
    assert fit.shrunk == () and fit.fitted.sway_amplitude_m == sc.sway_amplitude_m
    assert fit.fitted.port_start_m[1:] == pytest.approx((0.0, -0.075))              # z: -93 - 20 < -95: -95 + 20
    with pytest.raises(ParameterError, match="sway_amplitude_m.*y: at most 0.09 m"):
        fit_scenario(SHIPPED, INSERTING, keep_amplitude=True)


def test_x_cannot_fit_a_docking_in_the_mid_stroke_box_and_is_left_as_it_was():
    # the pins need the port at 117 mm or more; the box ends at 50 mm (40 with the margin)
    fit = fit_scenario(MID_STROKE_BOX, INSERTING)
    assert not fit.fits and fit.fitted.port_start_m[0] == INSERTING.port_start_m[0]
    assert len(fit.unfittable) == 1 and fit.unfittable[0].startswith("x: a docking needs the port at +117 mm")
    assert [a.axis for a in port_path(MID_STROKE_BOX, fit.fitted).outside] == ["x"]


@pytest.mark.parametrize("plant, margin_x", [(SHIPPED, 0.150 - 0.133), (SECTION5, 0.147 - 0.133)])
def test_the_shipped_rigs_fit_every_docking_scenario(plant, margin_x):
    # x: P1's 133 mm lies 10 mm or more inside both boxes' forward end (+150, +147): left as it is
    fit = fit_scenario(plant, INSERTING)
    assert fit.fits and fit.unfittable == () and fit.fitted.port_start_m[0] == 0.133
    path = port_path(plant, fit.fitted)
    assert path.within and path.excess_m == pytest.approx(-0.010)
    assert _axes(path)["x"].bound_high_m - _axes(path)["x"].high_m == pytest.approx(margin_x)
    # following: the port 125 +- 10 mm; the nearest, 115, is raised to the pins' 117 + 10 mm: start 127,
    # its farthest 137 mm stays 10 mm or more short of the box's end
    fol = fit_scenario(plant, SCENARIOS["following"])
    assert fol.fits and fol.fitted.port_start_m[0] == pytest.approx(0.127)
    assert port_path(plant, fol.fitted).within


def test_a_docking_x_is_kept_clear_of_the_pins_and_inside_the_box():
    box = _with_box(SECTION5, (-0.1, -0.2, -0.2), (0.2, 0.2, 0.2))
    near = with_overrides(INSERTING, port_start_m=(0.100, 0.0, 0.0), sway_amplitude_m=(0.01, 0.0, 0.0),
                          sway_speed_m_s=(0.01, 0.0, 0.0))
    assert fit_scenario(box, near).fitted.port_start_m[0] == pytest.approx(0.117 + 0.01)    # pins clear at the nearest
    far = with_overrides(near, port_start_m=(0.25, 0.0, 0.0))
    assert fit_scenario(box, far).fitted.port_start_m[0] == pytest.approx(0.2 - 0.01 - 0.01)  # box - margin - amplitude


def test_a_track_scenarios_x_is_never_moved():
    fit = fit_scenario(SHIPPED, SCENARIOS["tracking"])
    assert fit.fits and fit.fitted.port_start_m[0] == 0.2 and port_path(SHIPPED, fit.fitted).within


@pytest.mark.parametrize("margin", [-0.001, math.nan, 0.085, 1.0])
def test_a_margin_that_leaves_no_room_is_refused(margin):
    # half the shipped box's narrowest range, x -20 ... +150 mm: 85 mm
    with pytest.raises(ParameterError, match=r"margin_m.*\[0, 0.085\) m"):
        fit_scenario(SHIPPED, INSERTING, margin_m=margin)


def test_travelled_judges_where_the_platform_went():
    path = port_path(SHIPPED, INSERTING)
    run = travelled(path, [[0.0, 0.0, 0.0], [0.02, -0.05, 0.08], [np.nan, 0.5, 0.5]])     # the NaN row ignored
    a = _axes(run)
    assert run.within and a["y"].low_m == pytest.approx(-0.05) and a["z"].high_m == pytest.approx(0.08)
    assert run.excess_m == pytest.approx(0.08 - 0.1)
    assert not travelled(path, [[0.0, 0.0, -0.11]]).within


def test_the_proofs_scenario_is_fitted_to_the_plant_and_its_digest_covers_the_fit():
    fit = proof_scenario(SHIPPED)
    assert fit.fitted.sway_amplitude_m == pytest.approx((0.0, 0.09, 0.09))
    assert scenario_sha256(fit.fitted) != scenario_sha256(INSERTING)
    assert proof_scenario(PAPER_BOX).fitted == INSERTING            # inside: the shipped scenario itself


def _invoke(*args):
    return CliRunner().invoke(main, ["simulate-docking", *map(str, args)])


@pytest.mark.parametrize("args, words", [
    (("--fit-margin-mm", "5"), "--fit-margin-mm is the margin of --fit-workspace"),
    (("--fit-workspace", "--port-start-mm", "133,0,0"), "give --port-start-mm or --fit-workspace, not both"),
    (("--fit-workspace", "--fit-margin-mm", "90"), "margin_m = 0.09: a distance in [0, 0.085) m"),
    (("--fit-workspace", "--sway-amplitude-mm", "0,100,20"), "y: at most 0.09 m"),
    (("--fit-workspace", "--fit-margin-mm", "nan"), "--fit-margin-mm"),
])
def test_bad_fit_combinations_give_one_line_and_exit_2(gains_path, args, words):
    res = _invoke("--gains", gains_path, "--duration", "0.1", "--quiet", *args)
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and words in lines[0] and "Traceback" not in res.output


def test_write_takes_no_fit_margin(gains_path, tmp_path):
    res = _invoke("--gains", gains_path, "--write", "--fit-workspace", "--fit-margin-mm", "5", "--quiet")
    assert res.exit_code == 2 and "--fit-margin-mm is not for the proof" in res.output


def test_the_run_carries_the_criterion_and_a_fault_scenario_is_judged_where_it_went():
    from tests.sim.docking.test_docking_result import _run

    run = dataclasses.replace(_run(np.zeros(50)), port_path=port_path(SHIPPED, INSERTING))
    crit = {c.name: c for c in run.criteria()}
    c = crit["port_path_within_workspace"]
    assert not c.ok and c.value == pytest.approx(0.093) and c.limit == 0.0
    assert "LEAVES the proven workspace" in run.summary()
    fault = dataclasses.replace(run, scenario=SCENARIOS["force-spike"])       # platform at home throughout
    crit = {c.name: c for c in fault.criteria()}
    assert "port_path_within_workspace" not in crit and crit["platform_within_workspace"].ok
    assert run.to_json()["port_path"]["within"] is False and run.to_json()["scenario_fitted"] is None


def test_the_cli_fits_and_records_it_in_the_json(gains_path):
    import json

    from tests.sim.docking.conftest import WORLD

    res = _invoke("--gains", gains_path, "--duration", "0.3", "--world", WORLD, "--quiet", "--json", "--fit-workspace")
    assert res.exit_code == 1, res.output          # 0.3 s: not latched, not home (the workspace criterion holds)
    doc = json.loads(res.stdout)
    fitted = doc["scenario_fitted"]
    assert fitted["original"]["port_start_m"] == [0.133, -0.026, -0.093]
    assert fitted["fitted"]["port_start_m"] == pytest.approx([0.133, 0.0, 0.0])
    assert fitted["fitted"]["sway_amplitude_m"] == pytest.approx([0.0, 0.09, 0.09])
    assert fitted["amplitude_shrunk"] == ["y", "z"] and fitted["fits"]
    crit = {c["name"]: c for c in doc["criteria"]}
    assert crit["port_path_within_workspace"]["ok"] and crit["port_path_within_workspace"]["value"] == \
        pytest.approx(-0.010)                      # y, z: 90 mm about 0 in +-100, exactly the margin
    assert "cannot fit" not in res.stderr


def test_the_path_says_what_the_fit_can_do():
    assert port_path(MID_STROKE_BOX, INSERTING).hint().startswith("--fit-workspace cannot fit it: x: a docking needs")
    mission = "; `workspace --from-mission` derives the box the mission's scenarios need, the legs' reach permitting"
    assert port_path(SHIPPED, INSERTING).hint() == "--fit-workspace moves the port into it" + mission
    assert port_path(SHIPPED, SCENARIOS["tracking"]).hint() == "--fit-workspace moves the port into it" + mission
    assert port_path(PAPER_BOX, INSERTING).unfittable == ()
    tiny = _with_box(SHIPPED, (-0.005, -0.005, -0.005), (0.005, 0.005, 0.005))      # narrower than 2 x 10 mm
    assert port_path(tiny, INSERTING).unfittable[0].startswith("no fit at the default margin: margin_m = 0.01")
