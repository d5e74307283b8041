"""Shared fixtures: the shipped rig and helpers to write variant plant files."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
import tomli_w

from umbilical_design.plant.file import default_plant, shipped_plant_bytes

REPO = Path(__file__).resolve().parents[1]
# The counter-example: the shipped rig designed per leg for 100 kg without decoupling (its gains
# pass every per-leg criterion and fail the coupled proof). Tests about that per-leg design as
# such use it, not the shipped rig.
UNDECOUPLED = REPO / "examples" / "undecoupled"


@pytest.fixture(scope="session")
def plant():
    return default_plant()


@pytest.fixture(scope="session")
def undecoupled_plant():
    """examples/undecoupled/plant.toml: m_l = 100 kg, decoupling 'none' (the per-leg design)."""
    from umbilical_design.plant.file import load_plant

    return load_plant(UNDECOUPLED / "plant.toml").plant


@pytest.fixture()
def plant_doc():
    """The shipped plant file as a mutable dict."""
    return tomllib.loads(shipped_plant_bytes().decode())


@pytest.fixture()
def write_plant(tmp_path):
    """Write a plant dict to a file and return its path."""
    def _write(doc, name="plant.toml") -> Path:
        p = tmp_path / name
        p.write_text(tomli_w.dumps(doc))
        return p
    return _write


@pytest.fixture(scope="session")
def paper_run(plant):
    """The paper scenario, hydraulic servo, noise-free (session-wide: used by several tests)."""
    from umbilical_design.design.impedance.check import hydraulic_servo
    from umbilical_design.design.single_axis.adaptive_job import SCENARIOS, run_adaptive

    servo, _, _ = hydraulic_servo(plant, None)
    x = plant.impedance
    return run_adaptive(SCENARIOS["paper"], m_d=x.mass[0], b_d=x.damping[0], k_d=x.stiffness[0], servo=servo,
                        adaptive=plant.adaptive, dt_s=1e-3, seed=0, force_noise_n=0.0, position_noise_m=0.0)


@pytest.fixture(scope="session")
def designed(tmp_path_factory):
    """A gain file from `design --no-prove-docking` on the shipped rig: every design section, no
    [docking] (the docking proof's tests use ``docked``): (path, parsed TOML dict)."""
    from umbilical_design.app.pipeline import run_design
    from umbilical_design.gainfile.file import write_gainfile
    from umbilical_design.plant.file import load_plant

    result = run_design(load_plant(None), command="umbilical-design design", tool_version="0.1.0",
                        created_utc="2026-01-01T00:00:00Z", prove_docking=False)
    path = tmp_path_factory.mktemp("designed") / "gains.toml"
    write_gainfile(path, result.gainfile)
    return path, tomllib.loads(path.read_text())


def gentle_scenario():
    """A stand-in for the proof's ``inserting`` that any working design passes (the docking
    proof's mechanism is tested apart from the verdict on the shipped design): track a port
    standing 200 mm ahead (z 80 mm: inside the shipped rig's proven workspace with the fit's 10 mm
    margin, so the proof's fit leaves it as it is), undock at 4 s, return home; 10 s."""
    from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides

    return with_overrides(SCENARIOS["tracking"], name="inserting", sway_speed_m_s=(0.0, 0.0, 0.0), undock_t_s=4.0,
                          port_start_m=(0.2, 0.0, 0.08),
                          duration_s=10.0, description="tests: track a standing port, undock at 4 s, return home")


def quiet_plant_doc() -> dict:
    """The shipped plant file without LVDT noise (a test assumption: the shipped noise drives the
    plate residual over the force limit today, and these tests are about the proof's mechanism)."""
    doc = tomllib.loads(shipped_plant_bytes().decode())
    set_lvdt_noise(doc, 0.0)
    return doc


def set_lvdt_noise(plant_doc: dict, value_m: float) -> None:
    """Set the LVDT noise [m] of a plant-file dict ([sensors], or before it [simulation])."""
    if "sensors" in plant_doc:
        plant_doc["sensors"]["lvdt_noise_m"] = value_m
    else:
        plant_doc["simulation"]["position_noise_m"] = value_m


@pytest.fixture()
def proof_scenario(monkeypatch):
    """The proof's scenario replaced by :func:`gentle_scenario` for one test (``docked``'s file
    was proven on it: check-gains' scenario check then holds)."""
    from umbilical_design.verify.docking_scenarios import SCENARIOS

    monkeypatch.setitem(SCENARIOS, "inserting", gentle_scenario())
    return SCENARIOS["inserting"]


@pytest.fixture(scope="session")
def docked(tmp_path_factory):
    """A complete gain file from `design` (with the docking proof, on :func:`gentle_scenario`) of
    the shipped rig without LVDT noise: (path, parsed TOML dict, plant path)."""
    from umbilical_design.app.pipeline import run_design
    from umbilical_design.gainfile.file import write_gainfile
    from umbilical_design.plant.file import load_plant
    from umbilical_design.verify.docking_scenarios import SCENARIOS

    folder = tmp_path_factory.mktemp("docked")
    plant_path = folder / "plant.toml"
    plant_path.write_text(tomli_w.dumps(quiet_plant_doc()))
    with pytest.MonkeyPatch.context() as mp:
        mp.setitem(SCENARIOS, "inserting", gentle_scenario())
        result = run_design(load_plant(plant_path), command="umbilical-design design", tool_version="0.1.0",
                            created_utc="2026-01-01T00:00:00Z")
    path = folder / "gains.toml"
    write_gainfile(path, result.gainfile)
    return path, tomllib.loads(path.read_text()), plant_path
