"""The pins' capture judged in closed loop: the shipped design docked on a rig whose chamfers are
narrower than the error the pins arrive with fails ``pins_captured`` (and physically: the tips
land on the port's face), while on the shipped rig the same run is captured well inside."""

from __future__ import annotations

import dataclasses

import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.sim.docking_job import run_docking
from umbilical_design.sim.docking_proof import proof_scenario

from tests.conftest import REPO

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps


def test_a_chamfer_narrower_than_the_entry_error_fails_the_capture():
    gains = load_gainfile(REPO / "examples" / "gains.toml")
    plant = gains.plant
    sc = proof_scenario(plant).fitted
    narrow = dataclasses.replace(plant, docking=dataclasses.replace(plant.docking, chamfer_width_m=0.0005))
    run = run_docking(gains, sc, plant=narrow, seed=0)
    crit = {c.name: c for c in run.criteria()}
    cap = crit["pins_captured"]
    assert cap.limit == pytest.approx(0.001, abs=1e-15)                 # 0.5 mm clearance + 0.5 mm chamfer
    assert not cap.ok and cap.value > cap.limit and not run.ok
    assert not crit["latched"].ok                                       # the tips on the face: no insertion
    # the shipped chamfers (8.5 mm) capture the same approach: the entry error is the run's, not the rig's
    assert gains.docking.capture_width_m == pytest.approx(0.0085) and gains.docking.capture_error_m < 0.003
    assert cap.value == pytest.approx(gains.docking.capture_error_m, abs=2e-4)
