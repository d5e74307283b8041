"""`umbilical-design export --format c`: the generated C of the leg servos' core and of the adaptive
estimator (the refresh of D(q) and the impedance: also test_c_refresh_impedance.py) compiles with
the system compiler under -std=c99 -Wall -Werror -O2 and gives the Python runtime's commands,
states and estimates, on chosen cases (saturation, missing readings and pressures, the flags off;
the contact gate and the stiffness bounds) and on every servo tick, force sample and refresh of D
of a whole docking run; a perturbed number is seen; bad input exits 2."""

from __future__ import annotations

import math
import random
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime.activation import legs_from
from umbilical_design.runtime.config import RuntimeConfig

from tests.app.export import c_golden
from tests.conftest import REPO

SHIPPED = REPO / "examples" / "gains.toml"
PLANT = REPO / "examples" / "plant.toml"
CC = shutil.which("cc")
CFLAGS = ["-std=c99", "-Wall", "-Werror", "-O2"]
REL_TOL = 1e-9
"""Agreement required of the C core with the Python tick (relative). The absolute floor for values
near zero is FLOOR_OF_SCALE times the largest magnitude of that output over the cases: one
part in 1e12 of the quantity's own range (a valve command of 10 V: 1e-11 V)."""
FLOOR_OF_SCALE = 1e-12

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler 'cc' on PATH: the generated C cannot be compiled")


def compile_driver(folder: Path) -> Path:
    (folder / "driver.c").write_text(c_golden.DRIVER)
    exe = folder / "driver"
    done = subprocess.run([CC, *CFLAGS, "-o", str(exe), "driver.c", "ud_core.c", "ud_core_gen.c", "ud_config.c",
                           "-lm"], cwd=folder, capture_output=True, text=True)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    return exe


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The shipped gain file exported by the command, and the replay driver compiled with it."""
    folder = tmp_path_factory.mktemp("c_core")
    r = CliRunner().invoke(main, ["export", str(SHIPPED), "--format", "c", "--plant", str(PLANT), "--out", str(folder)])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in folder.iterdir()) == ["ud_config.c", "ud_core.c", "ud_core.h", "ud_core_gen.c"]
    return folder, compile_driver(folder)


@pytest.fixture(scope="module")
def cfg():
    return RuntimeConfig.from_gain_file(load_gainfile(SHIPPED))


def python_core(cfg, rows, *, decoupled=True, compensated=True):
    """The runtime's own leg servos run on each record (the same fields as the C's output)."""
    _, legs = legs_from(cfg)
    if not compensated:
        legs.comp = None
    if not decoupled:
        legs.decoupling = None
    ws = legs.state
    out = []
    for r in rows:
        r = list(map(float, r))
        ws.x.length_m[:], ws.x.velocity_m_s[:], ws.x.accel_m_s2[:], ws.u[:] = r[0:6], r[6:12], r[12:18], r[18:24]
        if ws.decoupling is not None:
            ws.decoupling.rows = [r[24 + 6 * i:30 + 6 * i] for i in range(6)]
            ws.decoupling.inv_rows = [r[60 + 6 * i:66 + 6 * i] for i in range(6)]
        legs.predict(None)
        legs.command(r[102:108], r[96:102], r[108:114])
        drive = ws.drive if legs.decoupling is not None else ws.u     # (without D the valves get v itself)
        out.append(list(ws.valve) + list(drive) + list(ws.x.length_m) + list(ws.x.velocity_m_s)
                   + list(ws.x.accel_m_s2) + list(ws.u))
    return np.array(out)


def cases(cfg, n=400, seed=3):
    """States and inputs that reach every branch: saturated and unsaturated legs, readings
    missing or implausible, pressures missing or beyond the supply, commands in the deadband."""
    from umbilical_design.runtime.activation import decoupling_from

    rng = random.Random(seed)
    dec = decoupling_from(cfg)
    d = [v for row in dec.rows for v in row]
    di = [v for row in dec.inv_rows for v in row]
    mid = 0.5 * (cfg.lvdt_plausible_low_m + cfg.lvdt_plausible_high_m)
    rows = []
    for k in range(n):
        step = 10.0 ** rng.uniform(-9, -2)
        x = ([mid + rng.uniform(-0.1, 0.1) for _ in range(6)] + [rng.gauss(0, 0.05) for _ in range(6)]
             + [rng.gauss(0, 2.0) for _ in range(6)])
        legs = [x[i] + rng.gauss(0, 1e-4) for i in range(6)]
        if k % 7 == 0:
            legs[k % 6] = math.nan
        if k % 11 == 0:
            legs[(k + 1) % 6] = cfg.lvdt_plausible_high_m + 0.01
        ref = [x[i] + rng.choice((1.0, -1.0)) * step for i in range(6)]
        pressures = [rng.uniform(-1.2, 1.2) * cfg.supply_pressure_pa for _ in range(6)]
        if k % 5 == 0:
            pressures[k % 6] = math.nan
        rows.append(x + [rng.gauss(0, 1.0) for _ in range(6)] + d + di + legs + ref + pressures)
    return c_golden.Golden(np.array(rows), np.zeros((n, c_golden.OUT_WIDTH)), np.zeros(n, dtype=int))


def disagreement(got, want):
    """The records and fields outside the tolerance (REL_TOL, the stated floor)."""
    floor = FLOOR_OF_SCALE * np.max(np.abs(want), axis=0)
    return np.argwhere(~(np.abs(got - want) <= REL_TOL * np.abs(want) + floor))


def test_the_generated_files_compile_clean_and_hold_no_allocation(exported):
    folder, _ = exported
    text = "".join((folder / n).read_text() for n in ("ud_core.c", "ud_core_gen.c"))
    for word in ("malloc", "calloc", "realloc", "free("):
        assert word not in text, word
    header = (folder / "ud_core.h").read_text()
    assert "int ud_step(const ud_config *cfg, ud_state *st, const ud_input *in, ud_output *out);" in header
    assert "double k_df;" in header


def test_chosen_cases_match_the_python_servos(exported, cfg):
    _, exe = exported
    g = cases(cfg)
    want = python_core(cfg, g.inputs)
    rc, got = c_golden.replay(exe, g)
    assert set(rc) == {0}
    assert disagreement(got, want).size == 0
    drive = want[:, 6:12]
    assert np.any(np.abs(drive) >= cfg.input_max_v) and np.any(np.abs(drive) < cfg.compensation_deadband_v)


@pytest.mark.parametrize("decoupled, compensated", [(False, True), (True, False), (False, False)])
def test_the_flags_of_the_config_switch_the_laws_off(tmp_path, exported, cfg, decoupled, compensated):
    folder, _ = exported
    for name in ("ud_core.h", "ud_core.c", "ud_core_gen.c"):
        shutil.copy(folder / name, tmp_path / name)
    text = (folder / "ud_config.c").read_text()
    text = text.replace(".decoupled = 1,", f".decoupled = {float(decoupled)},")
    text = text.replace(".compensated = 1,", f".compensated = {float(compensated)},")
    (tmp_path / "ud_config.c").write_text(text)
    g = cases(cfg, n=150, seed=5)
    rc, got = c_golden.replay(compile_driver(tmp_path), g)
    assert disagreement(got, python_core(cfg, g.inputs, decoupled=decoupled, compensated=compensated)).size == 0


def test_a_perturbed_gain_disagrees(tmp_path, exported, cfg):
    folder, _ = exported
    for name in ("ud_core.h", "ud_core.c", "ud_core_gen.c"):
        shutil.copy(folder / name, tmp_path / name)
    text = (folder / "ud_config.c").read_text()
    exact = f".k_df = {cfg.k_df:.17g},"
    assert exact in text
    (tmp_path / "ud_config.c").write_text(text.replace(exact, f".k_df = {cfg.k_df * (1 + 1e-6):.17g},"))
    g = cases(cfg, n=50)
    _, got = c_golden.replay(compile_driver(tmp_path), g)
    assert disagreement(got, python_core(cfg, g.inputs)).size > 0


def test_a_non_finite_result_closes_the_valves_and_keeps_the_state(exported, cfg):
    _, exe = exported
    g = cases(cfg, n=2)
    g.inputs[1, 102] = math.nan          # a leg reference of NaN: no finite command
    rc, got = c_golden.replay(exe, g, mode="chain")
    assert list(rc) == [0, 1]
    assert np.all(got[1, 0:12] == 0.0) and np.array_equal(got[1, 12:], got[0, 12:])


def python_estimator(cfg, rows):
    """The runtime's own estimator stepped from each record's estimates."""
    from umbilical_design.laws.impedance.adaptive import AdaptiveEstimator, AdaptiveParams

    est = AdaptiveEstimator(AdaptiveParams(
        gamma1=cfg.adaptive_gamma1, gamma2=cfg.adaptive_gamma2, stiffness_min=cfg.adaptive_stiffness_min_n_per_m,
        stiffness_max=cfg.adaptive_stiffness_max_n_per_m, contact_gate_n=cfg.adaptive_contact_gate_n,
        freeze_out_of_contact=cfg.adaptive_freeze_out_of_contact), k_e_initial=cfg.k_e_initial_n_per_m,
        x_e_initial=cfg.x_e_initial_m, f_r=cfg.desired_force_n)
    out = []
    for k, kx, x, f in rows:
        est.state.k_est, est.state.kx_est = float(k), float(kx)
        x_d = est.update(float(x), float(f), cfg.force_period_s)
        out.append([est.state.k_est, est.state.kx_est, x_d])
    return np.array(out)


def test_the_estimator_steps_as_the_python_one(exported, cfg):
    """In and out of contact (the gate), the stiffness bounds reached, from the initial estimates."""
    _, exe = exported
    rng = random.Random(11)
    lo, hi = cfg.adaptive_stiffness_min_n_per_m, cfg.adaptive_stiffness_max_n_per_m
    rows = [[rng.uniform(lo, hi), rng.uniform(-1e4, 1e4), rng.uniform(-0.05, 0.1),
             rng.choice((0.0, cfg.adaptive_contact_gate_n, rng.uniform(0, 300.0), rng.uniform(1e4, 1e6)))]
            for _ in range(300)]
    gate = cfg.adaptive_contact_gate_n
    rows += [[lo, -1e9, 0.1, gate + 50.0], [hi, 1e9, 0.1, gate + 50.0]]     # pushed beyond each bound
    want = python_estimator(cfg, rows)
    rc, got = c_golden.replay_estimator(exe, np.array(rows))
    assert set(rc) == {0} and disagreement(got, want).size == 0
    assert want[-2, 0] == lo and want[-1, 0] == hi
    assert np.any(want[:, 0] == np.array(rows)[:, 0])            # frozen at or below the gate


@pytest.mark.slow
def test_a_whole_docking_run_replays_tick_for_tick(exported):
    """Every servo tick of the shipped gains' inserting run (preparation, approach, docking,
    following, returning), each from the recorded state and chained on the C's own state; every
    force sample of the estimator, every refresh of D(q), every docking step of the impedance."""
    from umbilical_design.runtime.cartesian import DOCK
    from umbilical_design.runtime.phases import Phase
    from umbilical_design.verify.docking_scenarios import SCENARIOS

    _, exe = exported
    g = c_golden.record(load_gainfile(SHIPPED), SCENARIOS["inserting"])
    assert {int(p) for p in (Phase.PREPARATION, Phase.APPROACH, Phase.DOCKING, Phase.FOLLOWING,
                             Phase.RETURNING)} <= set(g.phases.tolist())
    for mode in ("reset", "chain"):
        rc, got = c_golden.replay(exe, g, mode)
        assert set(rc) == {0}
        assert disagreement(got, g.outputs).size == 0, mode
    assert len(g.estimator_inputs) > 100              # the docking's force samples
    rc, got = c_golden.replay_estimator(exe, g.estimator_inputs)
    assert set(rc) == {0} and disagreement(got, g.estimator_outputs).size == 0
    # the refreshes of D(q) along the run (every phase the legs move in) and D's agreement
    assert len(g.refresh_poses) > 100 and g.refresh_ok.all()
    rc, got = c_golden.replay_refresh(exe, g.refresh_poses)
    assert set(rc) == {0}
    assert c_golden.matrix_disagreement(got, g.refresh_outputs, REL_TOL, FLOOR_OF_SCALE).size == 0
    # every docking force sample of the impedance (the other modes are the host's)
    dock = g.impedance_modes == DOCK
    assert dock.sum() > 100 and set(g.impedance_phases[dock].tolist()) == {int(Phase.DOCKING)}
    rc, got = c_golden.replay_impedance(exe, g.impedance_inputs[dock])
    assert set(rc) == {0} and disagreement(got, g.impedance_outputs[dock]).size == 0


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    missing = tmp_path / "nowhere"
    for args, words in ((["--plant", str(PLANT), "--out", str(missing)], "no such folder"),
                        ([], "--out: required for --format c"),
                        (["--out", str(tmp_path), "--update-rate", "500"], "only for --format ros2-admittance")):
        r = CliRunner().invoke(main, ["export", str(SHIPPED), "--format", "c", *args])
        assert r.exit_code == 2, r.output
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and words in lines[0] and "Traceback" not in r.output
    assert list(tmp_path.iterdir()) == []
    r = CliRunner().invoke(main, ["export", str(tmp_path / "none.toml"), "--format", "c", "--plant", str(PLANT),
                                  "--out", str(tmp_path)])
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1 and list(tmp_path.iterdir()) == []
