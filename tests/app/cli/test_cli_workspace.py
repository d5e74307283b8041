"""``umbilical-design workspace``: JSON fields a third party can recompute from, plots, exit codes."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.laws.platform.rigid_body import PlatformDynamics
from umbilical_design.gainfile.file import write_gainfile

from tests.conftest import REPO
from tests.verify.test_verify_coupled import _hydraulic_only


@pytest.mark.slow
def test_json_lets_a_third_party_recompute_the_modal_masses(plant, tmp_path):
    r = CliRunner().invoke(main, ["workspace", "--json", "--resolution", "3", "--quiet", "--out", str(tmp_path),
                                  "--decoupling", "none"])
    assert r.exit_code == 1                      # the shipped per-leg gains without their decoupling: unstable
    assert json.loads(r.output[: r.output.rindex("}") + 1])["loop"]["decoupling"] == "none"
    doc = json.loads(r.output[: r.output.rindex("}") + 1])
    assert set(doc["geometry"]) >= {"base_joints_m", "platform_joints_m", "home_pose", "pose_convention"}
    assert set(doc["body"]) >= {"mass_kg", "cog_m", "inertia_kg_m2", "gravity_m_s2"}
    pose_keys = {"pose", "leg_lengths_m", "leg_stiffness_n_per_m", "modal_masses_kg", "least_damping",
                 "max_real_part_rad_s"}
    assert all(set(p) >= pose_keys for p in doc["poses"]) and len(doc["poses"]) == 217
    assert doc["min_least_damping"] == min(min(p["least_damping"], p["sampled_least_damping"])
                                           for p in doc["poses"]) < 0
    assert len(doc["worst_pose"]) == 6
    # recompute M_l at a pose from the JSON alone: joints, body, the leg moving mass
    g, b = doc["geometry"], doc["body"]
    pose = np.array(doc["poses"][5]["pose"])
    from umbilical_design.laws.platform.stewart import Stewart

    st = Stewart(np.array(g["base_joints_m"]).T, np.array(g["platform_joints_m"]).T, length_min_m=1.0, length_max_m=2.0)
    dyn = PlatformDynamics(st, mass_kg=b["mass_kg"], cog_m=b["cog_m"], inertia_kg_m2=b["inertia_kg_m2"],
                           gravity_m_s2=b["gravity_m_s2"], leg_moving_mass_kg=b["leg_moving_mass_kg"])
    np.testing.assert_allclose(dyn.modal_masses(pose), doc["poses"][5]["modal_masses_kg"], rtol=1e-9)
    np.testing.assert_allclose(st.inverse(pose), doc["poses"][5]["leg_lengths_m"], rtol=1e-12)
    for name in ("xy", "xz", "roll_pitch"):
        assert (tmp_path / f"workspace_{name}.png").stat().st_size > 10_000
    assert json.loads((tmp_path / "workspace.json").read_text())["min_least_damping"] == doc["min_least_damping"]


def test_a_coupled_design_passes():
    r = CliRunner().invoke(main, ["workspace", "--gains", str(REPO / "examples" / "gains.toml"), "--resolution", "3",
                                  "--quiet"])
    assert r.exit_code == 0, r.output
    assert "ok" in r.output.splitlines()[-1] and "ok" in r.output.splitlines()[-2]


def test_a_slow_pole_fails_the_decay_bound_though_the_damping_holds(plant, tmp_path):
    """A design at 0.3 omega_h (800 kg) keeps every pole's damping above 0.15 but a real pole
    decays at about 0.2 rad/s, a 5 s time constant: the decay bound refuses it, by name."""
    path = tmp_path / "slow.toml"
    write_gainfile(path, _hydraulic_only(plant, load_mass_kg=800.0, ratio=0.3))
    r = CliRunner().invoke(main, ["workspace", "--gains", str(path), "--resolution", "3", "--quiet"])
    assert r.exit_code == 1, r.output
    damping = next(line for line in r.output.splitlines() if line.startswith("damping"))
    assert damping.endswith(": ok"), damping
    assert "its slowest pole decays at" in r.output and "below the required 4 rad/s" in r.output
    assert "least damping" not in r.output.splitlines()[-1]


def test_bad_input_is_one_line_exit_2(tmp_path):
    r = CliRunner().invoke(main, ["workspace", "--gains", str(tmp_path / "missing.toml")])
    assert r.exit_code == 2 and "Traceback" not in r.output
    assert len([ln for ln in r.output.splitlines() if ln.strip()]) == 1
