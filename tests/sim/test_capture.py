"""The pins' capture by the chamfers (sim.capture): each tip's depth past the port's face and its
lateral offset from its hole's axis against hand computations and against the docking world's
own contact geometry, the capture width from the plant file, and the entry into the chamfers
interpolated to the face."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.plant.file import default_plant
from umbilical_design.sim.capture import PinGeometry, chamfer_entry

PINS = PinGeometry(face_m=(0.0, 0.0, 0.0), roots_m=((0.0, 0.1, 0.0), (0.0, -0.1, 0.0)), length_m=0.097,
                   capture_width_m=0.0085)


def test_the_capture_width_is_the_bores_clearance_plus_the_chamfers_width():
    d = default_plant().docking
    g = PinGeometry.from_docking(d)
    assert g.capture_width_m == pytest.approx(0.0005 + 0.008, abs=1e-15)     # the shipped rig: 8.5 mm
    assert g.length_m == 0.097 and g.roots_m == ((0.0, 0.1, 0.0), (0.0, -0.1, 0.0))


def test_an_offset_port_gives_its_offset_and_the_gap():
    """Platform at x = 1 m, port face at x = 1.1 m, 3 mm and -4 mm off: the tips 3 mm short of the
    face (1 + 0.097 = 1.097 m), 5 mm off their holes' axes (3-4-5)."""
    (d1, d2), (l1, l2) = PINS.tips([1.0, 0.0, 0.0, 0.0, 0.0, 0.0], [1.1, 0.003, -0.004, 0.0, 0.0, 0.0])
    assert d1 == pytest.approx(-0.003, abs=1e-12) and d2 == pytest.approx(-0.003, abs=1e-12)
    assert l1 == pytest.approx(0.005, abs=1e-12) and l2 == pytest.approx(0.005, abs=1e-12)


def test_a_rolled_port_moves_each_hole_by_the_chord():
    """The port rolled by phi about its face's centre: each hole (100 mm out) moves on a circle,
    off its pin by the chord 2 (0.1 m) sin(phi / 2); the face's plane does not move."""
    phi = 0.02
    (d1, d2), (l1, l2) = PINS.tips([1.0, 0.0, 0.0, 0.0, 0.0, 0.0], [1.1, 0.0, 0.0, phi, 0.0, 0.0])
    chord = 2.0 * 0.1 * math.sin(phi / 2.0)
    assert l1 == pytest.approx(chord, abs=1e-12) and l2 == pytest.approx(chord, abs=1e-12)
    assert d1 == pytest.approx(-0.003, abs=1e-12) and d2 == pytest.approx(-0.003, abs=1e-12)


def test_a_pitched_platform_tilts_the_pins():
    """The platform pitched by theta: each tip at L cos(theta) ahead and L sin(theta) below its root
    (R_y turns x into (cos, 0, -sin)); the holes straight ahead."""
    th = 0.01
    (d1, _), (l1, _) = PINS.tips([1.0, 0.0, 0.0, 0.0, th, 0.0], [1.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert d1 == pytest.approx(0.097 * math.cos(th) - 0.1, abs=1e-12)
    assert l1 == pytest.approx(0.097 * math.sin(th), abs=1e-12)


def test_the_entry_is_interpolated_to_the_face_per_pin():
    t = np.array([0.0, 0.002, 0.004, 0.006])
    depth = np.array([[-0.003, -0.004], [-0.001, -0.002], [0.001, -0.001], [0.002, 0.0]])
    lateral = np.array([[0.002, 0.009], [0.004, 0.009], [0.008, 0.009], [0.008, 0.007]])
    (t1, e1), (t2, e2) = chamfer_entry(t, depth, lateral)
    assert t1 == pytest.approx(0.003) and e1 == pytest.approx(0.006)      # half-way from 4 to 8 mm
    assert t2 == pytest.approx(0.006) and e2 == pytest.approx(0.007)      # at the face on the tick


def test_no_entry_without_a_crossing():
    t = np.arange(3) * 0.002
    short = np.full((3, 1), -0.01)
    assert chamfer_entry(t, short, np.zeros((3, 1))) == [None]                  # never reached the face
    assert chamfer_entry(t, np.full((3, 1), 0.01), np.zeros((3, 1))) == [None]  # in from the start: not seen
    assert chamfer_entry(t, np.full((3, 1), np.nan), np.zeros((3, 1))) == [None]  # no pins modelled


@pytest.mark.slow
def test_the_depths_agree_with_the_docking_worlds_geometry():
    """The world's own pin depth (the shallower tip, from its CasADi contact geometry) at a port
    rolled, yawed and offset: the same as the shallower of PinGeometry's."""
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.sim.port import StaticPort
    from umbilical_design.sim.world import DockingWorld
    from tests.conftest import REPO

    gains = load_gainfile(REPO / "examples" / "gains.toml")
    plant = gains.plant
    world = DockingWorld(plant, gains, port=StaticPort((0.0,) * 6))
    home = world.truth().pose
    port = (home[0] + plant.docking.pin_length_m + 0.004, home[1] + 0.002, home[2] - 0.003, 0.01, 0.0, 0.02)
    world = DockingWorld(plant, gains, port=StaticPort(port))
    truth = world.truth()
    (d1, d2), _ = PinGeometry.from_docking(plant.docking).tips(truth.pose, truth.port_pose)
    assert min(d1, d2) == pytest.approx(truth.pin_depth_m, abs=1e-9)
    assert min(d1, d2) < -0.003                    # the yaw takes one tip 2 mm nearer: the other is the shallower
