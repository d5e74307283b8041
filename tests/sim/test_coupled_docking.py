"""The docking plant on the coupled dynamics, driving the runtime Controller in closed loop:
the verdicts of the sampled coupled analysis (dynamics.sampled) hold on the nonlinear plant."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from umbilical_design.design.servo.section import hydraulic_section_from_design
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.design.servo.place import OmegaRequest, run_place_poles
from umbilical_design.plant.file import LoadedPlant
from umbilical_design.runtime import Controller, Measurement
from umbilical_design.sim.reference_plant import ReferencePlant

from tests.conftest import REPO, UNDECOUPLED
from tests.runtime.face_contact import face_contact_gains, unproven

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps


@pytest.fixture(scope="module")
def shipped():
    # sim.reference_plant's plants: a port face and no guide pins (tests/runtime/face_contact.py)
    return face_contact_gains(load_gainfile(REPO / "examples" / "gains.toml"))


@pytest.fixture(scope="module")
def undecoupled():
    """The counter-example: per-leg gains for 100 kg, no decoupling (fails the coupled proof)."""
    return load_gainfile(UNDECOUPLED / "per_leg_only.toml")


def _with_hydraulic(gf, *, load_mass_kg, ratio):
    p = gf.plant
    p2 = p.replace(cylinder=dataclasses.replace(p.cylinder, load_mass_kg=load_mass_kg),
                   design=dataclasses.replace(p.design, omega_nc_ratio=ratio, cylinder_model="asymmetric"))
    d = run_place_poles(LoadedPlant(plant=p2, source="<test>", sha256="0" * 64), OmegaRequest()).design
    return unproven(gf, sections={**gf.sections, "hydraulic": hydraulic_section_from_design(d, p)})


def _hold(gf, seconds):
    # the counter-example fails the coupled proof and a [hydraulic] placed for another design
    # mass than its file's [plant] says fails hydraulic.model: the runtime would refuse both,
    # so its re-verification is skipped here (the shipped file passes it)
    c = Controller(gf, unverified_for_tests=True, force_sensor="contact")
    plant = ReferencePlant(gains=gf, port_m=c.stewart.home[:3] + np.array([0.05, 0.0, 0.0]))
    m = Measurement()
    dev = []
    for _ in range(int(seconds * 500)):
        plant.measure(m)
        cmd = c.tick(m)
        plant.step(cmd.valve_v)
        dev.append(float(np.max(np.abs(plant.pose[:3] - c.stewart.home[:3]))))
        if cmd.fault:
            break
    return cmd, plant, np.array(dev)


def test_undecoupled_gains_diverge_on_the_coupled_platform(undecoupled):
    """The gains shipped before the decoupling hold six independent 100 kg legs; on the 600 kg
    platform the runtime meets a growing oscillation and stops on it within a second (the
    coupled proof's verdict, on the nonlinear plant; 1.34 s with this plant's eq. 20 legs at half
    the single-rod flow gain the per-leg law is placed for, dynamics.flow_gain)."""
    cmd, plant, dev = _hold(undecoupled, 2.0)
    assert cmd.fault and plant.t_s < 2.0
    assert dev[-1] > 10 * dev[50]                 # it grew


def test_shipped_gains_hold_the_platform(shipped):
    """The shipped (decoupled) gains hold the platform at home on the nonlinear plant for 2 s:
    no fault, at rest within 2 mm."""
    cmd, plant, dev = _hold(shipped, 2.0)
    assert not cmd.fault
    assert dev[-1] < 2e-3 and np.max(np.abs(plant.x[6:12])) < 1e-4


def test_worst_modal_mass_design_holds_the_platform(undecoupled):
    """The design the sampled coupled analysis proves without decoupling (m_l = 800 kg,
    omega_nc = 22.4 rad/s) holds the platform at home on the nonlinear plant: no fault, at rest
    within 2 mm (the legs' leakage needs a small command, which the law without integral action
    pays in position: 2.8 mm with k_df placed for the legs' largest single-rod flow gain, this
    plant's eq. 20 legs having about half of it, and the slower loop at rest after 4 s)."""
    cmd, plant, dev = _hold(_with_hydraulic(undecoupled, load_mass_kg=800.0, ratio=0.3), 4.0)
    assert not cmd.fault
    assert dev[-1] < 4e-3 and np.max(np.abs(plant.x[6:12])) < 1e-4


def test_substeps_halved_agree(shipped):
    """Integration accuracy: 4 against 8 RK4 substeps a tick, a 0.1 V valve pulse on one leg."""
    out = []
    for n in (4, 8):
        p = ReferencePlant(gains=shipped, port_m=np.array([5.0, 0.0, 0.0]), substeps=n)
        u = p.x[18:24].copy()
        for k in range(250):
            v = u.copy()
            if k < 5:
                v[0] += 0.1
            p.step(v)
        out.append(p.pose)
    assert np.max(np.abs(out[0] - out[1])) < 1e-8


def test_shipped_design_docks_on_the_coupled_platform(shipped):
    """examples/gains.toml (the legs decoupled through M_l(q), omega_nc = 124 rad/s):
    the runtime docks on the nonlinear 600 kg platform -- approach to a port 30 mm ahead and
    8 / 4 mm aside, contact, the force settling at f_r = 10 N -- with no fault; its D is
    refreshed as the pose moves, and the observer is fed v (not the valves' u)."""
    c = Controller(shipped, plant=shipped.plant, force_sensor="contact", allow_unproven=True)
    dec = c.legs.decoupling
    assert dec is not None
    home = c.stewart.home
    plant = ReferencePlant(gains=shipped, port_m=home[:3] + np.array([0.03, 0.008, -0.004]),
                                port_stiffness_n_per_m=1.5e4, force_noise_n=0.05)
    m = Measurement()
    forces, fed_v = [], []
    d_home = [list(r) for r in dec.rows]
    for k in range(int(5.0 * 500)):
        plant.measure(m)
        m.request = "dock" if k == 10 else ""
        cmd = c.tick(m)
        assert not cmd.fault, cmd.fault
        if k > 20 and not any(abs(u) >= shipped.hydraulic.input_max_v for u in c.legs.drive):
            fed_v.append(max(abs(a - b) for a, b in zip(c.legs.u, c.legs.drive)))
        plant.step(cmd.valve_v)
        forces.append(plant.contact_force())
    f = np.array(forces)
    assert abs(f[-1] - 10.0) < 0.2 and np.max(f) < 0.5 * shipped.limits.contact_force_limit_n
    assert dec.pose_at is not None and np.max(np.abs(np.array(dec.pose_at) - home)) > 0.02   # refreshed on the way
    assert np.max(np.abs(np.array(dec.rows) - np.array(d_home))) > 1e-3
    assert max(fed_v) > 1e-3               # the valves got u = l'/k_sh + D (v - l'/k_sh), the observer v


def test_the_coupled_plant_feeds_raw_camera_and_lasers(shipped):
    """raw_vision: the coupled plant reports the camera and lasers (vision.synthetic) of the
    true port; the runtime's port estimate from them (eqs. 1-10, the FK pose) is the true port
    (measured 1.5e-10 m), and over 0.6 s of tracking and approach the references stay those of
    the processed offset (measured 1.7e-6 m at worst: the FK pose's rotation enters the raw
    chain, the processed offset has none)."""
    runs = []
    for raw in (True, False):
        c = Controller(shipped, unverified_for_tests=True, force_sensor="contact")
        # 80 mm ahead: the approach (its y, z converged within 0.2 s since the port following) is
        # still short of contact at 0.6 s (from 30 mm it docked)
        port = c.stewart.home[:3] + np.array([0.08, 0.008, -0.004])
        plant = ReferencePlant(gains=shipped, port_m=port)
        plant.raw_vision, plant.target_roll_rad = raw, 0.3
        m = Measurement()
        refs = []
        for k in range(300):
            plant.measure(m)
            if raw:
                m.port_offset_m[:] = 5.0           # garbage: the raw data must win
            m.request = "dock" if k == 10 else ""
            cmd = c.tick(m)
            assert not cmd.fault, cmd.fault
            refs.append(cmd.pose_reference.copy())
            plant.step(cmd.valve_v)
        runs.append((c, plant, np.array(refs)))
    (c, plant, refs), (_, _, refs2) = runs
    assert np.isfinite(plant.raw).all() and c.machine.phase.name == "APPROACH"
    np.testing.assert_allclose(c.port, plant.port_m, rtol=0, atol=1e-8)
    np.testing.assert_allclose(refs, refs2, rtol=0, atol=1e-5)
