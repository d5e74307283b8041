"""check-gains' coupled proof (on by default): the stored gains on the coupled platform over the
workspace grid. The per-leg designs without decoupling are placed on the counter-example rig
(examples/undecoupled/plant.toml: decoupling 'none'); the shipped rig is the decoupled design."""

from __future__ import annotations

import dataclasses

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.design.servo.section import hydraulic_section_from_design
from umbilical_design.gainfile.file import build_gainfile, write_gainfile
from umbilical_design.design.servo.place import OmegaRequest, run_place_poles
from umbilical_design.plant.file import LoadedPlant
from umbilical_design.verify import check_files, verify_gainfile

from tests.conftest import REPO, UNDECOUPLED


def _hydraulic_only(plant, *, load_mass_kg, ratio):
    """A gain file with only [hydraulic], placed per leg for ``load_mass_kg`` at omega_nc =
    ratio x omega_h (every per-leg criterion of check-gains holds for it)."""
    p = plant.replace(cylinder=dataclasses.replace(plant.cylinder, load_mass_kg=load_mass_kg),
                      design=dataclasses.replace(plant.design, omega_nc_ratio=ratio, cylinder_model="asymmetric"))
    loaded = LoadedPlant(plant=p, source="<test>", sha256="0" * 64)
    place = run_place_poles(loaded, OmegaRequest())
    assert place.feasible
    return build_gainfile(loaded, {"hydraulic": hydraulic_section_from_design(place.design, p)},
                          command="test", tool_version="test")


def _by_name(checks):
    return {c.name: c for c in checks}


def test_stable_per_leg_unstable_coupled_fails_the_default_check_naming_pose_and_pole(undecoupled_plant):
    gf = _hydraulic_only(undecoupled_plant, load_mass_kg=300.0, ratio=1.0)
    plain = _by_name(verify_gainfile(gf, coupled=False, require_docking=False))
    assert plain["hydraulic.routh"].ok and plain["hydraulic.valve_loop_damping"].ok     # fine per leg
    # a hand-made file of [hydraulic] alone: only the missing sections fail per leg
    assert [n for n, c in plain.items() if not c.ok] == ["sections.complete"]
    assert not any(n.startswith("coupled.") for n in plain)
    checks = _by_name(verify_gainfile(gf))                                              # the default
    c = checks["coupled.damping"]
    assert not c.ok and c.value < 0
    assert "UNSTABLE" in c.message and "rad/s" in c.message and " mm" in c.message and "pole" in c.message
    assert checks["coupled.reach"].ok and checks["coupled.gravity_load"].ok


def test_worst_modal_mass_design_holds_over_the_workspace(undecoupled_plant):
    """The search's choice for the rig without decoupling (m_l = 800 kg, omega_nc = 0.3 omega_h =
    22.4 rad/s, single-rod model) keeps the declared 0.15 at every one of the 217 poses,
    continuous and as the runtime samples it with its leg observer."""
    gf = _hydraulic_only(undecoupled_plant, load_mass_kg=800.0, ratio=0.3)
    c = _by_name(verify_gainfile(gf))["coupled.damping"]
    assert c.ok and c.limit == undecoupled_plant.workspace.min_coupled_damping and 0.15 <= c.value < 0.2


def test_continuous_proof_is_not_enough(undecoupled_plant):
    """m_l = 1003 kg at 0.55 omega_h keeps 0.17 in the continuous loop (true l, l', l'' fed back)
    but the runtime's observer, built on the per-leg model, mis-estimates l'' on the platform:
    the 500 Hz loop is unstable -- and the coupled docking plant confirms it (tests/sim)."""
    gf = _hydraulic_only(undecoupled_plant, load_mass_kg=1003.0, ratio=0.55)
    c = _by_name(verify_gainfile(gf))["coupled.damping"]
    assert not c.ok and c.value < 0 and "sampled with the leg observer" in c.message


def test_the_undecoupled_counter_example_fails_only_the_coupled_proof():
    """examples/undecoupled/per_leg_only.toml (the gains shipped before the decoupling: 100 kg a
    leg, omega_nc = 278 rad/s, sent to the valves as they are) passes every per-leg criterion and
    fails the default check on the coupled proof alone: coupled.damping (-0.325 at a corner),
    coupled.decay_rate (a pole that grows) and coupled.flow_gain (the single-rod legs extending or
    retracting) -- and, never docked (it cannot be, the runtime refuses it), docking.proven."""
    path = str(UNDECOUPLED / "per_leg_only.toml")
    rep = check_files([path], plant_path=str(UNDECOUPLED / "plant.toml"))
    failed = [c for c in rep.files[0].checks if not c.ok]
    assert rep.exit_code == 1 and [c.name for c in failed] == ["docking.proven", "coupled.damping",
                                                               "coupled.decay_rate", "coupled.flow_gain"]
    failed = failed[1:]
    assert "it fails coupled.damping, coupled.decay_rate, coupled.flow_gain" in rep.files[0].docking["status"]
    assert failed[0].value < -0.3 and "x +50 mm" in failed[0].message and "UNSTABLE" in failed[0].message
    assert failed[1].value < 0 and "UNSTABLE" in failed[1].message
    assert failed[2].value < -0.3
    assert check_files([path], coupled=False, require_docking=False).exit_code == 0      # check-gains --no-coupled


def test_the_runtime_refuses_the_undecoupled_counter_example():
    """Controller.from_gain_file re-runs check-gains' default criteria: coupled.damping refuses it."""
    from umbilical_design.core.errors import GainFileError
    from umbilical_design.runtime import Controller

    with pytest.raises(GainFileError, match="coupled.damping"):
        Controller.from_gain_file(UNDECOUPLED / "per_leg_only.toml", plant=UNDECOUPLED / "plant.toml")


def test_cli_check_gains_fails_a_hand_made_file_by_default(tmp_path, undecoupled_plant):
    path = tmp_path / "hand.toml"
    write_gainfile(path, _hydraulic_only(undecoupled_plant, load_mass_kg=300.0, ratio=1.0))
    r = CliRunner().invoke(main, ["check-gains", str(path)])
    assert r.exit_code == 1
    assert "FAIL  coupled.damping  least damping of the coupled loop (sampled)  " in r.output and "pole" in r.output and "UNSTABLE" in r.output
    r = CliRunner().invoke(main, ["check-gains", "--coupled", str(path)])
    assert r.exit_code == 1
    r = CliRunner().invoke(main, ["check-gains", "--no-coupled", str(path)])
    # per leg only the missing sections of a file of [hydraulic] alone fail
    assert r.exit_code == 1 and "FAIL  sections.complete  every design section present: " in r.output and "coupled." not in r.output


def test_shipped_design_holds_and_without_its_decoupling_fails():
    """examples/gains.toml on the shipped rig (the legs decoupled through M_l(q), m_l = 500 kg,
    omega_nc = 124 rad/s) keeps the declared damping at every one of the 217 grid poses,
    continuous AND sampled with the observer, and its command budget through D; the same gains
    sent to the valves as they are (decoupling 'none') fail the same check."""
    from umbilical_design.design.coupled.sampled import runtime_sampling
    from umbilical_design.design.coupled.workspace import analyse_workspace
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.verify.coupled import coupled_model

    path = REPO / "examples" / "gains.toml"
    rep = check_files([str(path)], plant_path=str(REPO / "examples" / "plant.toml"))
    assert rep.exit_code == 0
    gf = load_gainfile(path)
    h, p = gf.hydraulic, gf.plant
    assert p.design.decoupling == h.decoupling == "leg-space-mass" and p.cylinder.load_mass_kg == 500.0
    assert h.omega_nc_rad_s > 100.0
    checks = _by_name(rep.files[0].checks)
    assert checks["coupled.damping"].ok and checks["coupled.damping"].value >= p.workspace.min_coupled_damping
    assert checks["coupled.command_range"].ok and checks["coupled.command_range"].value > 3.0 * h.peak_command_v * 0.9
    # the proof recomputed here through the single-pose model, pose by pose
    res = analyse_workspace(p, (h.k_df, h.k_vf, h.k_af), model=coupled_model(gf),
                            sampled=runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, p, h.observer_pole))
    need = p.workspace.min_coupled_damping
    assert len(res.records) == 217
    assert all(r.least_damping >= need and r.sampled_least_damping >= need for r in res.records)
    assert min(r.damping for r in res.records) == pytest.approx(checks["coupled.damping"].value, rel=1e-12)
    undecoupled = dataclasses.replace(gf, sections={**gf.sections, "hydraulic": dataclasses.replace(h, decoupling="none")},
                                      plant=p.replace(design=dataclasses.replace(p.design, decoupling="none")))
    c = _by_name(verify_gainfile(undecoupled))["coupled.damping"]
    assert not c.ok and c.value < 0


def test_decoupling_must_match_the_plant():
    from umbilical_design.gainfile.file import load_gainfile

    gf = load_gainfile(REPO / "examples" / "gains.toml")
    bad = dataclasses.replace(gf, sections={**gf.sections, "hydraulic": dataclasses.replace(gf.hydraulic, decoupling="none")})
    c = _by_name(verify_gainfile(bad, coupled=False))["hydraulic.decoupling"]
    assert not c.ok and "leg-space-mass" in c.message


def test_kept_verdicts_are_those_of_a_fresh_computation():
    """The coupled verdicts kept by value (verify.coupled, dynamics.workspace.prove_workspace)
    equal a recomputation with the caches emptied, and an equal-valued copy of the file hits
    them while a changed gain does not."""
    from umbilical_design.design.coupled import workspace
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.verify import coupled

    gf = load_gainfile(REPO / "examples" / "gains.toml")
    first = coupled.coupled_checks(gf)
    coupled._coupled_checks.cache_clear()
    workspace._prove_workspace.cache_clear()
    fresh = coupled.coupled_checks(load_gainfile(REPO / "examples" / "gains.toml"))   # equal, not identical
    assert [(c.name, c.ok, c.value, c.message) for c in first] == [(c.name, c.ok, c.value, c.message) for c in fresh]
    hits = coupled._coupled_checks.cache_info().hits
    coupled.coupled_checks(load_gainfile(REPO / "examples" / "gains.toml"))
    assert coupled._coupled_checks.cache_info().hits == hits + 1
    h = gf.hydraulic
    other = dataclasses.replace(gf, sections={**gf.sections, "hydraulic": dataclasses.replace(h, k_df=h.k_df * 1.3)})
    changed = _by_name(coupled.coupled_checks(other))["coupled.damping"].value
    assert changed != _by_name(first)["coupled.damping"].value


def test_design_verifies_on_the_coupled_platform_and_refuses_the_undecoupled_rig():
    """`design` holds the coupled platform before it writes: on the counter-example rig (per-leg
    design, no decoupling) no omega_nc of step 1's back-off holds the coupled criteria, and the
    refusal names the coupled one that binds."""
    from umbilical_design.app.pipeline import DesignError, run_design
    from umbilical_design.plant.file import load_plant

    with pytest.raises(DesignError, match=r"step 1 .*coupled\.(damping|decay_rate)"):
        run_design(load_plant(UNDECOUPLED / "plant.toml"), command="test", tool_version="test",
                   created_utc="2026-01-01T00:00:00Z")
