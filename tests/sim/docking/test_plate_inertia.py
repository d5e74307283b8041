"""The force plate's inertial wrench (impedance.plate_inertia, Fig. 19c) against DockingWorld's
truth, and the runtime's model of the platform's rates (ModelRates) against scipy.signal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.laws.impedance.plate_inertia import ModelRates, PlateInertia
from umbilical_design.laws.platform.stewart import rotation
from umbilical_design.sim.port import SinusoidalPort
from umbilical_design.sim.world import _OUT_SLICES, DockingWorld

from tests.sim.test_world_physics import _port_ahead, drive


def _into_the_chamfers(plant, gains):
    """A world with the port 3 mm ahead of the pins' tips, 4 mm off the axis and swaying; the
    inertia law tared at its first truth: (world, law, that truth, the plate's tare)."""
    port = SinusoidalPort(tuple(_port_ahead(plant, gap_m=0.003, dy=0.004, dz=-0.002)),
                          (0.0, 0.002, 0.002, 0.0, 0.0, 0.0), (0.0, 0.5, 0.4, 0.0, 0.0, 0.0))
    world = DockingWorld(plant, gains, port=port)
    law = PlateInertia.from_body(plant.body)
    tr0 = world.truth()
    law.tare(tr0.pose.tolist())
    return world, law, tr0, tr0.plate_wrench.copy()


def test_plate_reading_minus_the_inertial_wrench_is_the_contact_wrench(plant, gains):
    """0.8 s of the platform driven along +x into a swaying port 4 mm off its axis (the pins ride
    the chamfers: contact forces of hundreds of N, the platform accelerating): at every tick the
    tared plate reading minus (W(q, q', q'') - W_rest(q_0)), W from the pose, twist and
    acceleration of the truth, equals the contact wrench on the connector, forces to 1e-6 N and
    moments (about the plate's origin) to 1e-6 N m."""
    world, law, tr0, tare = _into_the_chamfers(plant, gains)
    b, face = plant.body, np.array(plant.docking.connector_face_m)
    worst_f = worst_m = peak = peak_acc = 0.0

    def check(tr):
        nonlocal worst_f, worst_m, peak, peak_acc
        qdd = world._o[_OUT_SLICES["qdd"]]
        c = np.array(law.contact_wrench((tr.plate_wrench - tare).tolist(), tr.pose.tolist(), tr.twist.tolist(),
                                        qdd.tolist()))
        r = rotation(*tr.pose[3:])
        f_c, m_c = tr.contact_wrench[:3], tr.contact_wrench[3:]
        lever = r @ (face - np.array(b.force_plate_m))
        expected_m = -(m_c + np.cross(lever, f_c))
        worst_f = max(worst_f, float(np.abs(c[:3] + f_c).max()))
        worst_m = max(worst_m, float(np.abs(c[3:] - expected_m).max()))
        peak = max(peak, float(np.abs(f_c).max()))
        peak_acc = max(peak_acc, float(np.abs(qdd).max()))
        return 0.0

    drive(world, 0.8, speed_m_s=0.05, record=check)
    assert peak > 50.0 and peak_acc > 0.05          # a contact and an accelerating platform: not trivial
    assert worst_f < 1e-6 and worst_m < 1e-6


def test_plate_inertia_by_hand_rotating_and_accelerating():
    """A point-like front part (no inertia of its own) 0.45 m ahead of the platform's origin and
    0.25 m ahead of the plate, yawing at 1 rad/s with no angular acceleration: its centripetal
    acceleration is -omega^2 rho, so F_x = -m omega^2 0.45 and F_z = -m g (the weight), whose
    moment about the plate is (0.25, 0, 0) x (0, 0, 981) = (0, -245.25, 0) N m."""
    law = PlateInertia(100.0, (0.45, 0.0, 0.0), (1e-9, 1e-9, 1e-9, 0.0, 0.0, 0.0), (0.20, 0.0, 0.0), (0.0, 0.0, -9.81))
    w = law.wrench([0.0] * 6, [0.0, 0.0, 0.0, 0.0, 0.0, 1.0], [0.0] * 6)
    assert w[0] == pytest.approx(-100.0 * 0.45, rel=1e-12)
    assert w[1] == pytest.approx(0.0, abs=1e-12) and w[2] == pytest.approx(981.0, rel=1e-12)
    # the weight's moment about the plate: (0.25, 0, 0) x (0, 0, 981) = (0, -245.25, 0)
    assert w[4] == pytest.approx(-0.25 * 981.0, rel=1e-12)
    # pitch acceleration 2 rad/s^2 with I_yy = 3: the moment gets I alpha + the lever's m a_z
    law3 = PlateInertia(100.0, (0.45, 0.0, 0.0), (1.0, 3.0, 3.0, 0.0, 0.0, 0.0), (0.20, 0.0, 0.0), (0.0, 0.0, 0.0))
    w3 = law3.wrench([0.0] * 6, [0.0] * 6, [0.0, 0.0, 0.0, 0.0, 2.0, 0.0])
    a_z = -2.0 * 0.45                                # alpha_y x rho: (0, 2, 0) x (0.45, 0, 0) = (0, 0, -0.9)
    assert w3[2] == pytest.approx(100.0 * a_z, rel=1e-12)
    assert w3[4] == pytest.approx(3.0 * 2.0 - 0.25 * 100.0 * a_z, rel=1e-12)


def test_model_rates_is_the_closed_loop_discretised_by_tustin():
    """The reference's rate through the loop's poles, step by step, equals scipy.signal's
    bilinear discretisation of w^3 / ((s + w)(s^2 + w s + w^2)) to 1e-12, and its steady rate is
    the reference's."""
    sg = pytest.importorskip("scipy.signal")
    w0, dt = 124.3, 0.002
    pair = complex(-0.5 * w0, 0.5 * math.sqrt(3.0) * w0)
    mr = ModelRates((-w0, pair.real, pair.real), (0.0, -pair.imag, pair.imag), dt)
    u = np.r_[np.zeros(5), np.ones(200) * 0.05, np.linspace(0.05, -0.02, 100)]
    bz, az = sg.bilinear([w0 ** 3], np.polymul([1.0, w0], [1.0, w0, w0 * w0]), fs=1.0 / dt)
    expected = sg.lfilter(bz, az, u)
    got = []
    for v in u:
        got.append(mr.update([v, 0.0, 0.0, 0.0, 0.0, 0.0])[0])
    assert np.abs(np.array(got) - expected).max() < 1e-12
    assert mr.accelerations[0] == pytest.approx((got[-1] - got[-2]) / dt, rel=1e-12)


def test_the_accelerometer_measures_what_the_plate_reads_of_the_front_part(plant, gains):
    """The same 0.8 s into the chamfers: the world's accelerometer output (the front part's
    specific force a_f - g at its centre of gravity, {B}) times m_front is the plate's force less
    the contact's (Newton on the front part: F_plate = m (a_f - g) - F_c) to 1e-6 N, and
    PlateInertia.contact_wrench_measured -- the runtime's compensation with the accelerometer --
    gives the contact wrench from the tared reading and that specific force to 1e-6 N and 1e-6 N m,
    the model's rates entering only through the front part's own rotational inertia."""
    world, law, tr0, tare = _into_the_chamfers(plant, gains)
    m = plant.body.front_mass_kg
    assert np.allclose(tr0.front_specific_force, -np.array(plant.body.gravity_m_s2), atol=1e-9)   # at rest: -g
    face = np.array(plant.docking.connector_face_m)
    worst_newton = worst_f = worst_m = peak_s = 0.0

    def check(tr):
        nonlocal worst_newton, worst_f, worst_m, peak_s
        s = tr.front_specific_force
        worst_newton = max(worst_newton, float(np.abs(m * s - tr.plate_wrench[:3] - tr.contact_wrench[:3]).max()))
        qdd = world._o[_OUT_SLICES["qdd"]]
        c = np.array(law.contact_wrench_measured((tr.plate_wrench - tare).tolist(), s.tolist(), tr.pose.tolist(),
                                                 tr.twist.tolist(), qdd.tolist()))
        r = rotation(*tr.pose[3:])
        f_c, m_c = tr.contact_wrench[:3], tr.contact_wrench[3:]
        expected_m = -(m_c + np.cross(r @ (face - np.array(plant.body.force_plate_m)), f_c))
        worst_f = max(worst_f, float(np.abs(c[:3] + f_c).max()))
        worst_m = max(worst_m, float(np.abs(c[3:] - expected_m).max()))
        peak_s = max(peak_s, float(np.abs(s + np.array(plant.body.gravity_m_s2)).max()))
        return 0.0

    drive(world, 0.8, speed_m_s=0.05, record=check)
    assert peak_s > 0.05                             # the front part accelerates: not trivial
    assert worst_newton < 1e-6 and worst_f < 1e-6 and worst_m < 1e-6


def test_measured_compensation_moves_a_force_difference_into_the_moment_by_its_lever():
    """By hand: with the specific force measured Delta above what the model's accelerations give,
    the force taken out grows by m Delta and the moment about the plate by lever x m Delta
    (lever = r_f - r_p = (0.25, 0, 0) at the level pose)."""
    law = PlateInertia(100.0, (0.45, 0.0, 0.0), (1.0, 3.0, 3.0, 0.0, 0.0, 0.0), (0.20, 0.0, 0.0), (0.0, 0.0, -9.81))
    q, qd, qdd = [0.0] * 6, [0.0] * 6, [0.0, 0.0, 0.0, 0.0, 0.5, 0.0]
    law.tare(q)
    model = list(law.contact_wrench([0.0] * 6, q, qd, qdd))
    a_model = (0.0, 0.0, -0.5 * 0.45)                # alpha_y x rho
    s_model = [a_model[0], a_model[1], a_model[2] + 9.81]
    same = law.contact_wrench_measured([0.0] * 6, s_model, q, qd, qdd)
    assert same == pytest.approx(model, abs=1e-12)
    delta = (0.2, -0.1, 0.3)
    got = law.contact_wrench_measured([0.0] * 6, [s + d for s, d in zip(s_model, delta)], q, qd, qdd)
    dm = np.cross((0.25, 0.0, 0.0), 100.0 * np.array(delta))
    assert got[:3] == pytest.approx([model[i] - 100.0 * delta[i] for i in range(3)], abs=1e-12)
    assert got[3:] == pytest.approx([model[3 + i] - dm[i] for i in range(3)], abs=1e-12)
