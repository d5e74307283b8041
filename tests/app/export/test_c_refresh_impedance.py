"""`export --format c`: the generated refresh of D(q) (``ud_refresh``) and the docking force sample
of the Cartesian impedance around the estimator (``ud_impedance_step``) compile with the system
compiler and give the Python runtime's D, D^-1 and impedance state, on chosen cases (poses across
the workspace; forces over the limit, the pins in the chamfers and in the bores, the search on and
off, the port unknown; the engaged admittance and the search switched off) and on a whole docking
run (tests/app/export/test_c_core.py); a perturbed number is seen; a non-finite result keeps the
state."""

from __future__ import annotations

import math
import random
import re
import shutil
from dataclasses import replace

import numpy as np
import pytest

from umbilical_design.runtime.activation import decoupling_from, impedance_from

from tests.app.export import c_golden
from tests.app.export.test_c_core import (CC, FLOOR_OF_SCALE, REL_TOL, cfg, compile_driver,  # noqa: F401
                                          disagreement, exported)

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler 'cc' on PATH: the generated C cannot be compiled")


def python_refresh(cfg, poses):
    """(ok, D and D^-1 row by row) of the runtime's own refresh at each pose."""
    dec = decoupling_from(cfg)
    oks, out = [], []
    for q in poses:
        oks.append(dec.refresh([float(v) for v in q]))
        out.append([v for r in dec.rows for v in r] + [v for r in dec.inv_rows for v in r])
    return np.array(oks), np.array(out)


def poses(cfg, n=300, seed=7):
    """Home and poses about it: +-0.1 m, +-0.2 rad on every axis."""
    rng = random.Random(seed)
    home = list(decoupling_from(cfg).stewart.home)
    return np.array([home] + [[home[i] + rng.uniform(-0.1, 0.1) * (1.0 if i < 3 else 2.0) for i in range(6)]
                              for _ in range(n)])


def test_the_refresh_gives_the_runtimes_d_across_the_workspace(exported, cfg):
    _, exe = exported
    q = poses(cfg)
    ok, want = python_refresh(cfg, q)
    rc, got = c_golden.replay_refresh(exe, q)
    assert ok.all() and set(rc) == {0}
    assert c_golden.matrix_disagreement(got, want, REL_TOL, FLOOR_OF_SCALE).size == 0
    d = got[:, :36].reshape(-1, 6, 6) @ got[:, 36:].reshape(-1, 6, 6)       # D D^-1 = I (an independent check)
    assert np.max(np.abs(d - np.eye(6))) < 1e-12


def test_a_pose_without_a_finite_d_keeps_d(exported, cfg):
    _, exe = exported
    bad = np.array([[math.nan, 0.0, 1.0, 0.0, 0.0, 0.0], [0.0, 0.0, math.inf, 0.0, 0.0, 0.0]])
    ok, _ = python_refresh(cfg, bad)
    rc, got = c_golden.replay_refresh(exe, bad)
    assert not ok.any() and list(rc) == [1, 1]
    assert np.all(got == -1.0)          # (the driver's marker: D and D^-1 as they were)


def impedance_cases(cfg, n=600, seed=13):
    """States and samples that reach every branch of the docking step: forces to 1.5 times the
    contact-force limit, pushes below the gate, below the insertion force and above, the port's
    face ahead and behind, the pins short of the bores and in them, the port unknown (NaN)."""
    rng = random.Random(seed)
    est, imp = impedance_from(cfg)
    lo, hi = cfg.adaptive_stiffness_min_n_per_m, cfg.adaptive_stiffness_max_n_per_m
    limit, gap = imp.force_limit, imp.bore_gap
    rows = []
    for k in range(n):
        x0 = rng.uniform(1.0, 1.3)
        state = ([x0] + [rng.uniform(-0.02, 0.02) for _ in range(5)] + [rng.gauss(0, 0.05) for _ in range(6)]
                 + [x0 + rng.uniform(-0.01, 0.01)] + [rng.uniform(-0.02, 0.02) for _ in range(5)]
                 + [rng.gauss(0, 0.05) for _ in range(6)] + [x0 - rng.uniform(0.0, 0.1)]
                 + [rng.uniform(-50, 50) for _ in range(6)] + [rng.gauss(0, 0.05) for _ in range(6)])
        k_est = rng.uniform(lo, hi)
        f0 = rng.choice((0.0, 0.5 * imp.gate, rng.uniform(0, imp.insert_force), rng.uniform(imp.insert_force, limit),
                         rng.uniform(limit, 1.5 * limit)))
        force = [f0] + [rng.uniform(-60, 60) for _ in range(2)] + [rng.uniform(-5, 5) for _ in range(3)]
        pose_x = x0 + rng.gauss(0, 0.002)
        port_x = pose_x + rng.choice((-0.01, 0.5 * gap, gap + 0.01, 2 * gap))
        if k % 17 == 0:
            port_x = math.nan
        rows.append(state + [k_est, k_est * rng.uniform(0.0, 0.15)] + force
                    + [pose_x, port_x, rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01)]
                    + [rng.uniform(-0.01, 0.01) for _ in range(3)] + [rng.gauss(0, 0.02) for _ in range(3)])
    return np.array(rows)


def python_impedance(cfg, rows):
    """The runtime's own docking step from each record's state."""
    est, imp = impedance_from(cfg)
    out = []
    for r in rows:
        r = [float(v) for v in r]
        c_golden.set_impedance_state(imp.state, r[:37])
        est.state.k_est, est.state.kx_est = r[37], r[38]
        imp.step(r[39:45], r[45], r[47], r[48], tuple(r[49:52]), True, r[46], tuple(r[52:55]))
        out.append(c_golden.impedance_state(imp.state) + [est.state.k_est, est.state.kx_est])
    return np.array(out)


def test_the_docking_step_is_the_runtimes(exported, cfg):
    _, exe = exported
    rows = impedance_cases(cfg)
    want = python_impedance(cfg, rows)
    rc, got = c_golden.replay_impedance(exe, rows)
    assert set(rc) == {0}
    assert disagreement(got, want).size == 0
    _, imp = impedance_from(cfg)
    over = np.sum(rows[:, 39:42] ** 2, axis=1) > imp.force_limit ** 2
    assert over.any() and np.array_equal(want[over, 25:31], rows[over, 25:31])      # the last drive kept
    gap = rows[:, 46] - rows[:, 45]
    assert np.any(gap <= imp.bore_gap) and np.any(gap > imp.bore_gap) and np.any(np.isnan(gap))
    search = want[:, 18] - rows[:, 52]                  # v_d x less the port's speed: the search's
    assert np.any(search == imp.search_speed) and np.any(search == 0.0)


def _variant(folder, tmp_path, **values):
    for name in ("ud_core.h", "ud_core.c", "ud_core_gen.c"):
        shutil.copy(folder / name, tmp_path / name)
    text = (folder / "ud_config.c").read_text()
    for name, value in values.items():
        text, n = re.subn(rf"\.{name} = [^,]+,", f".{name} = {value!r},", text)
        assert n == 1, name
    (tmp_path / "ud_config.c").write_text(text)
    return compile_driver(tmp_path)


def test_the_engaged_admittance_and_the_search_switch_off(tmp_path, exported, cfg):
    folder, _ = exported
    exe = _variant(folder, tmp_path, latched=0.0, search_speed_m_s=0.0)
    rows = impedance_cases(cfg, n=200, seed=17)
    want = python_impedance(replace(cfg, engaged_admittance=False, search_speed_m_s=0.0), rows)
    rc, got = c_golden.replay_impedance(exe, rows)
    assert set(rc) == {0} and disagreement(got, want).size == 0
    assert disagreement(got, python_impedance(cfg, rows)).size > 0


def test_a_perturbed_impedance_gain_disagrees(tmp_path, exported, cfg):
    folder, _ = exported
    _, imp = impedance_from(cfg)
    exe = _variant(folder, tmp_path, u_gain=imp.u_gain * (1 + 1e-6))
    rows = impedance_cases(cfg, n=50)
    _, got = c_golden.replay_impedance(exe, rows)
    assert disagreement(got, python_impedance(cfg, rows)).size > 0


def test_a_non_finite_sample_keeps_the_impedance_state(exported, cfg):
    _, exe = exported
    rows = impedance_cases(cfg, n=3)
    rows[1, 39] = math.nan               # a NaN force below nothing: the drive is NaN
    rc, got = c_golden.replay_impedance(exe, rows)
    assert list(rc) == [0, 1, 0]
    assert np.array_equal(got[1], rows[1, :39])
