"""The contact gate is armed only within [runtime] contact_window_m of contact: further out a
force reading (the rest of the plate's inertial wrench) is no contact."""

from __future__ import annotations

import numpy as np

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller, Measurement, Phase
from umbilical_design.sim.reference_plant import ReferencePlant

from tests.conftest import REPO
import pytest

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps


def _approach_with_a_force(gap_m: float, force_n: float, seconds: float = 0.6):
    gains = load_gainfile(REPO / "examples" / "gains.toml")
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([gap_m, 0.0, 0.0]))
    m = Measurement()
    phases = []
    for k in range(int(seconds * 500)):
        plant.measure(m)
        m.request = "dock" if k == 10 else ""
        if k > 50:
            m.force_n[0] = force_n          # a reading that is no contact (the port is gap_m away)
        cmd = c.tick(m)
        plant.step(cmd.valve_v)
        phases.append(cmd.phase)
    return gains, phases


def test_a_force_far_from_the_port_is_no_contact():
    gains, phases = _approach_with_a_force(0.30, 20.0)
    assert gains.runtime.contact_window_m < 0.30
    assert Phase.APPROACH in phases and Phase.DOCKING not in phases and phases[-1] == Phase.APPROACH


def test_within_the_window_the_same_force_is_contact():
    gains, phases = _approach_with_a_force(0.5 * gains_window(), 20.0)
    assert Phase.DOCKING in phases


def gains_window() -> float:
    return load_gainfile(REPO / "examples" / "gains.toml").runtime.contact_window_m
