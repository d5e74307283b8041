"""The proven workspace derived from the mission's port envelope (verify.mission_workspace):
it holds every mission scenario's path with the margin, its rotations are the pins'
misalignment room, a rig that cannot reach it is clipped with the shortfall the kinematics
confirm, the §5 rig's numbers, and check-gains' workspace.mission."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from umbilical_design.laws.platform.stewart import Stewart
from umbilical_design.plant.file import LATER_KEYS, load_plant
from umbilical_design.plant.reach import reach_m
from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides
from umbilical_design.verify.mission_workspace import (MISSION, derive_workspace, mission_check,
                                                       rotation_margin_rad)
from umbilical_design.verify.scenario_workspace import fit_scenario, port_path

from tests.conftest import REPO

SECTION5 = REPO / "examples" / "section5" / "plant.toml"


@pytest.fixture(scope="module")
def s5():
    return load_plant(SECTION5).plant


@pytest.fixture(scope="module")
def shipped():
    return load_plant(None).plant


def _short_stroke(plant, stroke_m: float = 0.34, home_offset_m: float = -0.05):
    """The shipped rig on shorter legs (the same retracted length and cushion): a rig that
    cannot reach the mission's envelope."""
    c = plant.cylinder
    cyl = replace(c, stroke_m=stroke_m, extended_length_m=c.retracted_length_m + stroke_m + c.cushion_length_m,
                  design_position_m=stroke_m / 2)
    return plant.replace(cylinder=cyl, stewart=replace(plant.stewart, home_offset_m=home_offset_m))


def _least_stroke_margin(plant, workspace) -> float:
    """Independently of the module: every pose of the Workspace's own proof grid, through the
    inverse kinematics, the least distance of a leg from a stroke end [m]."""
    st = Stewart.from_plant(plant)
    lengths = np.array([st.inverse(np.asarray(st.home) + o) for o in workspace.offsets()])
    return float(min(np.min(lengths - st.length_min_m), np.min(st.length_max_m - lengths)))


def _contains(box, path, margin, docked):
    """Every axis of ``path`` (a PortPath) inside ``box`` (a Workspace) by ``margin`` [m] (x's
    far side of a docking by ``docked`` more)."""
    for i, a in enumerate(path.axes):
        far = margin + (docked if i == 0 and path.mode == "dock" else 0.0)
        if not (box.translation_min_m[i] <= a.low_m - margin + 1e-12 and a.high_m + far <= box.translation_max_m[i] + 1e-12):
            return False
    return True


@pytest.mark.parametrize("rig", ["s5", "shipped"])
def test_the_derived_box_holds_every_mission_scenario_with_the_margin(rig, request):
    plant = request.getfixturevalue(rig)
    d = derive_workspace(plant)
    assert d.reaches
    for name in MISSION:
        assert _contains(d.workspace, port_path(plant, SCENARIOS[name]), plant.limits.tracking_error_far_m,
                         plant.runtime.contact_depth_m), name
        plant_w = plant.replace(workspace=d.workspace)
        assert port_path(plant_w, SCENARIOS[name]).within
    # and the fit the docking proof applies leaves §5.3 as printed (following's x start is moved
    # by the pins' clearance rule, docking_x_minimum, whatever the box)
    assert not fit_scenario(plant.replace(workspace=d.workspace), SCENARIOS["inserting"]).changed


def test_property_any_set_of_scenarios_lies_in_its_derived_box(s5):
    """Random scenarios about the mission's (start within 60 mm, amplitudes up to 100 mm, either
    mode): where the legs reach, the box holds each path with the margin; where they do not,
    the shortfall is where the path (with the margin) goes beyond the box."""
    rng = np.random.default_rng(7)
    margin, docked = s5.limits.tracking_error_far_m, s5.runtime.contact_depth_m
    for _ in range(12):
        scs = []
        for _k in range(int(rng.integers(1, 4))):
            base = SCENARIOS[MISSION[int(rng.integers(0, 3))]]
            scs.append(with_overrides(base, port_start_m=tuple(np.array(base.port_start_m) + rng.uniform(-0.06, 0.06, 3)),
                                      sway_amplitude_m=tuple(rng.uniform(0.0, 0.1, 3)),
                                      mode=("dock", "track")[int(rng.integers(0, 2))]))
        d = derive_workspace(s5, tuple(scs))
        w = d.workspace
        if d.reaches:
            assert all(_contains(w, port_path(s5, sc), margin, docked) for sc in scs)
        for i, a in enumerate(d.axes[:3]):
            assert a.box_low >= a.low - 1e-12 and a.box_high <= a.high + 1e-12      # never wider than the envelope
            assert a.shortfall == pytest.approx(max(0.0, a.reach_low - a.low, a.high - a.reach_high), abs=1e-12)
        assert _least_stroke_margin(s5, w) >= s5.limits.stroke_margin_m - 1e-9


def test_the_rotations_are_the_pins_misalignment_room(s5):
    """(chamfer 8 mm - near error 7 mm) over the tips' lever: 100 mm (roll: the pins at y
    +-100 mm), 97 mm (pitch, yaw: the pins' length ahead of the face at {P}'s origin)."""
    r = rotation_margin_rad(s5)
    assert r == pytest.approx((0.001 / 0.100, 0.001 / 0.097, 0.001 / 0.097), rel=1e-12)
    w = derive_workspace(s5).workspace
    assert w.rotation_max_rad == pytest.approx(r, abs=1e-5) and w.rotation_min_rad == pytest.approx(
        tuple(-x for x in r), abs=1e-5)
    none = s5.replace(limits=replace(s5.limits, tracking_error_near_m=0.008, tracking_error_far_m=0.010))
    assert rotation_margin_rad(none) == (0.0, 0.0, 0.0)
    assert derive_workspace(none).workspace.rotation_points == 1


def test_a_rig_that_cannot_reach_is_clipped_with_the_shortfall_the_kinematics_confirm(shipped):
    plant = _short_stroke(shipped)
    d = derive_workspace(plant)
    assert not d.reaches
    need = plant.limits.stroke_margin_m
    w = d.workspace
    assert _least_stroke_margin(plant, w) >= need - 1e-9           # the clipped box is reached
    short = [a for a in d.axes[:3] if a.shortfall > 0]
    assert {a.axis for a in short} == {"x", "y", "z"}
    for i, a in enumerate(d.axes[:3]):
        assert 0.0 < a.reach_high <= reach_m(plant) and -reach_m(plant) <= a.reach_low < 0.0
        for side in (0, 1):
            env, reach, box = (a.low, a.reach_low, a.box_low) if side == 0 else (a.high, a.reach_high, a.box_high)
            if abs(reach) >= abs(env):
                continue
            # no side could go 0.1 mm further alone: the reach with the rest kept lies within the
            # 0.1 mm the box is written to, beyond the box
            assert -1e-5 - 1e-12 <= abs(reach) - abs(box) < 1e-4 + 1e-5      # (the reach bisected to 0.01 mm)
            # one bisection step plus the 0.1 mm rounding beyond the reach, the other axes at the box: a leg leaves
            lo, hi = list(w.translation_min_m), list(w.translation_max_m)
            (lo if side == 0 else hi)[i] = reach + math.copysign(2e-5, reach)
            assert _least_stroke_margin(plant, replace(w, translation_min_m=tuple(lo), translation_max_m=tuple(hi))) < need
    # the shortfall is the envelope beyond the reach, in the numbers the text gives
    for a in short:
        assert a.shortfall == pytest.approx(max(a.reach_low - a.low, a.high - a.reach_high), abs=1e-12)
        assert f"{a.shortfall * 1e3:.1f} mm SHORT" in d.text()
    assert "do NOT reach" in d.text()


def test_a_rig_whose_box_shrinks_to_home_is_refused(shipped):
    from umbilical_design.core.errors import ParameterError

    with pytest.raises(ParameterError, match="workspace.from_mission"):
        derive_workspace(_short_stroke(shipped, 0.30, -0.08))


def test_the_section5_rigs_derived_box(s5):
    d = derive_workspace(s5)
    w = d.workspace
    assert d.reaches and w.from_mission
    mm = pytest.approx
    assert np.array(w.translation_min_m) * 1e3 == mm([-10.0, -136.0, -203.0], abs=0.051)
    assert np.array(w.translation_max_m) * 1e3 == mm([147.0, 110.0, 230.0], abs=0.051)
    assert np.array(w.rotation_max_rad) * 1e3 == mm([10.0, 10.31, 10.31], abs=0.01)
    # the legs' reach with the other axes at the box (5 mm inside the stroke), to a few mm
    reach = [(a.reach_low * 1e3, a.reach_high * 1e3) for a in d.axes[:3]]
    assert reach == [mm((-46, 166), abs=3), mm((-200, 161), abs=3), mm((-257, 257), abs=3)]
    assert _least_stroke_margin(s5, w) * 1e3 == mm(20.4, abs=0.2)     # coupled.reach's figure
    # the plant file carries exactly this box
    assert s5.workspace == w
    assert d.section_toml().startswith("[workspace]\nfrom_mission = true\n")


def test_check_gains_refuses_a_from_mission_box_that_is_not_the_derivation(s5, shipped):
    ok, value, limit, msg = mission_check(s5)
    assert ok and value <= limit and "within the legs' reach" in msg
    w = s5.workspace
    edited = s5.replace(workspace=replace(w, translation_max_m=(w.translation_max_m[0], w.translation_max_m[1], 0.13)))
    ok, value, limit, msg = mission_check(edited)
    assert not ok and value > limit and "translation_max_m has 130.00 mm" in msg and "230.00 mm" in msg
    # a plant changed since the box was derived (a wider chamfer: more misalignment room)
    wider = s5.replace(docking=replace(s5.docking, chamfer_width_m=0.009))
    assert not mission_check(wider)[0]


def test_a_later_key_at_its_old_meaning_is_no_default_and_not_written(shipped):
    assert LATER_KEYS == {"workspace.from_mission": False}
    loaded = load_plant(None)
    assert "workspace.from_mission" not in loaded.defaulted and not loaded.plant.workspace.from_mission
    assert "from_mission" not in shipped.to_dict()["workspace"]
    s5 = load_plant(SECTION5).plant
    assert s5.to_dict()["workspace"]["from_mission"] is True


def test_workspace_from_mission_prints_the_section_it_proved(tmp_path):
    import tomllib

    from click.testing import CliRunner

    from umbilical_design.app.cli import main

    r = CliRunner().invoke(main, ["workspace", "--plant", str(SECTION5), "--from-mission", "--resolution", "3"])
    assert r.exit_code == 0, r.output
    assert "the legs reach the whole envelope" in r.output
    section = r.output[r.output.index("[workspace]"):]
    got = tomllib.loads(section)["workspace"]
    w = load_plant(SECTION5).plant.workspace
    assert got["from_mission"] is True
    assert tuple(got["translation_min_m"]) == pytest.approx(w.translation_min_m, abs=1e-12)
    assert tuple(got["rotation_max_rad"]) == pytest.approx(w.rotation_max_rad, abs=1e-12)
    assert "217 workspace poses" in r.output and "damping      least 0.23" in r.output
