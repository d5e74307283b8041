"""The runtime's force-plate compensation with the front part's accelerometer
(``[sensors] front_accelerometer``, ``runtime.plate``): the accelerometer is a sensor like the
others -- a non-finite reading stops the docking safely -- and the contact moment is reported
about the connector face, as the contact sensor and the rotational impedance have it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller, Measurement, Phase
from umbilical_design.runtime.plate import PlateCompensation
from umbilical_design.sim.reference_plant import ReferencePlant

from tests.conftest import REPO
from tests.runtime.face_contact import face_contact_gains

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps


@pytest.fixture(scope="module")
def gains():
    # sim.reference_plant's plant: a port face and no guide pins (face_contact)
    return face_contact_gains(load_gainfile(REPO / "examples" / "gains.toml"))


def _ticks(c, plant, n, *, accel, request_at=1):
    m = Measurement()
    cmd = None
    for k in range(n):
        plant.measure(m)               # the reference plant's force is the contact force: the front part at rest
        m.front_accel_m_s2[:] = accel
        m.request = "dock" if k == request_at else ""
        cmd = c.tick(m)
        plant.step(cmd.valve_v)
    return m, cmd


def test_a_non_finite_accelerometer_reading_stops_the_docking_when_one_is_fitted(gains):
    assert gains.plant.sensors.front_accelerometer
    c = Controller(gains, plant=gains.plant, force_sensor="plate", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.05, 0.0, 0.0]))
    rest = -np.array(gains.plant.body.gravity_m_s2)           # a - g at rest: -g
    _, cmd = _ticks(c, plant, 100, accel=rest)
    assert cmd.phase == Phase.APPROACH
    ref = cmd.pose_reference.copy()
    for bad in (np.nan, np.inf):
        m = Measurement()
        plant.measure(m)
        m.front_accel_m_s2[:] = rest
        m.front_accel_m_s2[1] = bad
        cmd = c.tick(m)
        assert cmd.phase == Phase.SAFE_STOP and "accelerometer" in cmd.fault
        assert np.max(np.abs(cmd.pose_reference[:3] - ref[:3])) <= gains.limits.approach_speed_max_m_s * 0.002 * 1.01
        ref = cmd.pose_reference.copy()


def test_without_an_accelerometer_its_reading_is_not_used(gains):
    plant_file = gains.plant.replace(sensors=dataclasses.replace(gains.plant.sensors, front_accelerometer=False))
    c = Controller(dataclasses.replace(gains, plant=plant_file), force_sensor="plate", unverified_for_tests=True)
    assert c.plate is not None and not c.plate.accelerometer
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.05, 0.0, 0.0]))
    _, cmd = _ticks(c, plant, 100, accel=np.nan)
    assert cmd.phase == Phase.APPROACH


def test_the_contact_moment_is_about_the_connector_face(gains):
    """At rest, a lateral contact force F at the connector face ({P} origin on the shipped rig),
    read by the plate 0.2 m ahead of it as the moment (r_face - r_plate) x F about its own origin:
    the compensation reports (F, 0), the wrench about the face; a moment at the face passes as it is."""
    body = gains.plant.body
    face = gains.plant.docking.connector_face_m
    pose = [float(v) for v in np.r_[1.3, 0.0, 0.0, 0.0, 0.0, 0.0]]
    comp = PlateCompensation(body, gains.hydraulic.poles_re, gains.hydraulic.poles_im, 0.002, pose,
                             anti_alias_hz=0.0, accelerometer=True, face_m=face)
    f = np.array([5.0, 40.0, -25.0])
    m_face = np.array([1.5, -2.0, 0.5])
    lever = np.array(face) - np.array(body.force_plate_m)
    reading = np.r_[f, m_face + np.cross(lever, f)]
    rest = (-np.array(body.gravity_m_s2)).tolist()
    out = comp(0.01, reading.tolist(), rest)
    assert out[:3] == pytest.approx(f.tolist(), abs=1e-9)
    assert out[3:] == pytest.approx(m_face.tolist(), abs=1e-9)
    assert abs(np.cross(lever, f)[2]) > 7.9          # the 0.2 m x 40 N the plate's origin would have added
