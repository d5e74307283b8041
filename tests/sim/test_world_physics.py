"""The docking world's physics (sim.world): the energy balance of the whole plant, the pin on the
chamfer against a hand computation, the step halved, the chamber model against the p_L model's
stiffness in the small-signal limit, static equilibrium under gravity (leg forces = J^-T G) and
the force plate's reading (Newton-Euler on the part in front of it), the latch, and the
[docking] section refused when missing."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest

from umbilical_design.laws.hydraulic.chamber_legs import ChamberLegs
from umbilical_design.laws.hydraulic.legs import leg_stiffness_n_per_m
from umbilical_design.core.errors import ParameterError
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.laws.hydraulic.valve import ValveModel
from umbilical_design.laws.impedance.contact import TIP, PinHoleContact
from umbilical_design.plant.file import plant_and_defaults, plant_from_dict
from umbilical_design.sim.port import SinusoidalPort, StaticPort
from umbilical_design.sim.world import DockingWorld, WorldSettings

from tests.conftest import REPO

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps


@pytest.fixture(scope="module")
def gains():
    return load_gainfile(REPO / "examples" / "gains.toml")


def _face_x(world) -> float:
    """x of the connector's face at the start pose (the pins stand 97 mm ahead of it)."""
    return float(world.stewart.home[0] + world.plant.docking.connector_face_m[0])


def _port_ahead(plant, *, gap_m: float, dy: float = 0.0, dz: float = 0.0):
    """A port pose whose face is ``gap_m`` ahead of the pins' tips at home (negative: the tips in)."""
    from umbilical_design.laws.platform.stewart import Stewart

    home = Stewart.from_plant(plant).home
    d = plant.docking
    return np.array([home[0] + d.connector_face_m[0] + d.pin_length_m + gap_m, dy, dz, 0.0, 0.0, 0.0])


def drive(world, seconds: float, *, speed_m_s: float = 0.02, travel_m: float = 0.125, kp: float = 100.0,
          follow_port: bool = False, record=None):
    """A plain leg-space P law (u = hold + kp (l_ref - l), kp in V/m, slow enough for the coupled
    platform) moving the reference from the start pose along +x: the driven motion of the tests."""
    st = world.stewart
    start, t0 = world.truth().pose.copy(), world.truth().t_s
    u0 = world.hold_command()
    rows = []
    for _ in range(int(round(seconds / world.dt_s))):
        tr = world.truth()
        ref = start.copy()
        ref[0] += math.copysign(min(abs(speed_m_s) * (tr.t_s - t0), travel_m), speed_m_s)
        if follow_port:
            ref[1:3] = world.port_motion(tr.t_s)[0][1:3]
        world.step(u0 + kp * (st.inverse(ref) - tr.leg_lengths_m))
        if record is not None:
            rows.append(record(world.truth()))
    return np.array(rows)


# -- the pin on the chamfer, by hand -------------------------------------------------------------------

def test_pin_on_the_chamfer_matches_a_hand_computation(plant):
    """A tip 5 mm into a 30 deg chamfer, 6 mm off the hole's axis towards +y: the rim (6 + 10 mm
    from the axis) is inside the cone, whose radius there is 18.5 - 5 tan 30 = 15.613 mm; the
    penetration along the cone's normal is 5 sin 30 + (16 - 18.5) cos 30 = 0.33494 mm, so
    F_n = k delta = 334.94 N along -(sin 30, cos 30): F_x = -167.47 N (out of the hole), F_y =
    -290.06 N (towards the axis), F_y / F_x = cot 30 = 1.732."""
    c = PinHoleContact(pin_radius_m=0.010, bore_radius_m=0.0105, chamfer_width_m=0.008,
                       chamfer_angle_rad=math.radians(30.0), stiffness_n_per_m=1.0e6, damping_n_s_per_m=0.0,
                       friction_coefficient=0.0, slip_velocity_m_s=1e-3)
    fx, fy, fz, delta, stored, loss = c.point(0.005, 0.006, 0.0, 0.0, 0.0, 0.0, TIP)
    assert delta == pytest.approx(0.00033494, abs=1e-8)
    assert (fx, fy, fz) == (pytest.approx(-167.47, abs=0.01), pytest.approx(-290.06, abs=0.01), 0.0)
    assert fy / fx == pytest.approx(1.0 / math.tan(math.radians(30.0)), rel=1e-9)
    assert stored == pytest.approx(0.5 * 1.0e6 * 0.00033494**2, rel=1e-4) and loss == 0.0
    # the same offset towards -z pushes towards +z; friction opposes a slide into the hole
    _, fy2, fz2, *_ = c.point(0.005, 0.0, -0.006, 0.0, 0.0, 0.0, TIP)
    assert fy2 == pytest.approx(0.0, abs=1e-9) and fz2 == pytest.approx(290.06, abs=0.01)
    cf = dataclasses.replace(c, friction_coefficient=0.2)
    slide = 0.1 * np.array([math.cos(math.radians(30.0)), -math.sin(math.radians(30.0))])   # along the cone, inwards
    fxf, fyf, _, _, _, lossf = cf.point(0.005, 0.006, 0.0, slide[0], slide[1], 0.0, TIP)
    assert fxf < -167.47 and fyf > -290.06           # friction pulls back along the surface
    assert lossf == pytest.approx(0.2 * 334.94 * 0.1, rel=1e-3)
    # in the bore (past the chamfer) the wall pushes purely sideways; on the face only along -x
    fxb, fyb, _, db, *_ = c.point(0.05, 0.001, 0.0, 0.0, 0.0, 0.0, TIP)
    assert db == pytest.approx(0.0005, abs=1e-9) and fxb == 0.0 and fyb == pytest.approx(-500.0, abs=1e-6)
    fxf2, fyf2, *_ = c.point(0.001, 0.02, 0.0, 0.0, 0.0, 0.0, TIP)
    assert fxf2 == pytest.approx(-1000.0, abs=1e-6) and fyf2 == 0.0


def test_world_reports_the_hand_computed_chamfer_force_on_the_connector(plant, gains):
    """Both pins 5 mm into their chamfers, the port 6 mm towards +y of them (so each pin sits 6 mm
    towards -y of its hole's axis): the connector is pushed back (-x) and towards +y with twice
    the one-pin hand figures (plant's own k, angle, radii; damping acts on no motion at t = 0)."""
    d = plant.docking
    world = DockingWorld(plant, gains, port=StaticPort(tuple(_port_ahead(plant, gap_m=-0.005, dy=0.006))))
    w = world.truth().contact_wrench
    a = math.radians(d.chamfer_angle_deg)
    mouth = d.bore_radius_m + d.chamfer_width_m
    delta = 0.005 * math.sin(a) + (0.006 + d.pin_radius_m - mouth) * math.cos(a)
    f_n = d.contact_stiffness_n_per_m * delta
    assert delta > 0
    assert w[0] == pytest.approx(-2 * f_n * math.sin(a), rel=1e-6)
    assert w[1] == pytest.approx(2 * f_n * math.cos(a), rel=1e-6)
    assert abs(w[2]) < 1e-6
    assert world.truth().pin_depth_m == pytest.approx(0.005, abs=1e-9)


# -- energy ----------------------------------------------------------------------------------------------

def test_energy_balance_of_the_whole_plant_over_driven_docking(plant, gains):
    """3 s of the platform driven into a swaying port with a lateral offset (the pins ride the
    chamfers into the bores): the supply's energy plus the port mount's work equals the change of
    kinetic and potential energy plus everything dissipated (valves, leakage, friction, contact,
    mount) and the compressibility term, to 1e-6 of the energy that went through (measured 6e-8)."""
    port = SinusoidalPort(tuple(_port_ahead(plant, gap_m=0.01, dy=0.004, dz=-0.002)),
                          (0.0, 0.002, 0.002, 0.0, 0.0, 0.0), (0.0, 0.5, 0.4, 0.0, 0.0, 0.0))
    world = DockingWorld(plant, gains, port=port)
    drive(world, 3.0)
    e = world.truth().energy
    through = e.hydraulic_in_j + abs(e.port_work_j)
    assert through > 1000.0                                       # something happened
    for cause in ("valve", "leakage", "friction", "contact", "mount"):
        assert e.dissipated_by[cause] > 0.0, cause
    assert abs(e.port_work_j) > 1e-3
    assert abs(e.compressibility_j) < 0.01 * through              # the p / (2 beta) term is small
    assert abs(e.residual_j) < 1e-6 * through
    assert world.truth().pin_depth_m > 0.02                       # the pins are in


def test_energy_balance_through_the_end_cushions(plant, gains):
    """Driven down at 0.1 m/s into the retracted end: the cushions store and dissipate energy, and
    the balance still holds to 1e-6 (measured 5e-9)."""
    world = DockingWorld(plant, gains, port=StaticPort((5.0, 0, 0, 0, 0, 0)))
    drive(world, 2.5, speed_m_s=-0.1, travel_m=0.30)
    e = world.truth().energy
    assert e.dissipated_by["cushion"] > 1.0
    assert min(world.truth().leg_lengths_m) < world.stewart.length_min_m
    assert abs(e.residual_j) < 1e-6 * e.hydraulic_in_j


# -- the integrator ----------------------------------------------------------------------------------------

def test_halving_the_step_gives_the_same_trajectory(plant, gains):
    """The same 1.5 s of driven docking (chamfer contact included, ~30 N) with 4 and 8 RK4 steps
    per 2 ms tick: poses within 0.5 um and 1e-6 rad, chamber pressures within 1 kPa (of ~10 MPa),
    the contact force within 1 N (measured: 0.035 um, 6e-8 rad, 120 Pa, 0.48 N)."""
    port = StaticPort(tuple(_port_ahead(plant, gap_m=0.005, dy=0.003)))

    def rec(tr):
        return np.concatenate([tr.pose, tr.chamber_pressures_pa.ravel(), tr.contact_wrench[:3]])

    runs = [drive(DockingWorld(plant, gains, port=port, settings=WorldSettings(substeps=n)), 1.5, record=rec)
            for n in (4, 8)]
    diff = np.abs(runs[0] - runs[1])
    assert np.max(np.abs(runs[0][:, 18:21])) > 20.0               # contact happened
    print("halved-step differences: pose", np.max(diff[:, :3]), np.max(diff[:, 3:6]), "pressure", np.max(diff[:, 6:18]),
          "contact", np.max(diff[:, 18:21]))
    assert np.max(diff[:, :3]) < 5e-7
    assert np.max(diff[:, 3:6]) < 1e-6
    assert np.max(diff[:, 6:18]) < 1e3
    assert np.max(diff[:, 18:21]) < 1.0


# -- the chamber model against the p_L model -------------------------------------------------------------

def test_chamber_legs_reduce_to_the_single_rod_stiffness_and_eq20(plant):
    """With the ports blocked (spool at null) and no leakage, d/dt (A1 p1 - A2 p2) = -K l' with
    K = beta (A1^2/V1 + A2^2/V2), the p_L model's stiffness (dynamics.legs, the erratum to eq. 19);
    at mid-stroke with A1 = A2 it is eq. 26's 4 beta A^2 / V_t. And with p1 + p2 = p_s the mean of
    the chamber flows is eq. 20's load flow."""
    tight = plant.replace(cylinder=dataclasses.replace(plant.cylinder, internal_leakage_m3_per_s_pa=0.0,
                                                       external_leakage_m3_per_s_pa=0.0))
    st_min = 1.2125
    legs = ChamberLegs(tight, st_min)
    lengths = st_min + np.array([0.02, 0.1, 0.196, 0.25, 0.3, 0.37])
    rate = np.full(6, 1e-3)
    r = legs.rates(lengths, rate, np.zeros(6), np.full(6, 7e6), np.full(6, 5e6), 10.0)
    k = -(legs.a1 * r.p1_rate_pa_s - legs.a2 * r.p2_rate_pa_s) / rate
    assert np.allclose(k, leg_stiffness_n_per_m(tight, lengths - st_min, "asymmetric"), rtol=1e-12)
    sym = tight.replace(cylinder=dataclasses.replace(tight.cylinder, rod_diameter_m=1e-6))
    legs_s = ChamberLegs(sym, st_min)
    mid = np.full(6, st_min + sym.cylinder.stroke_m / 2)
    rs = legs_s.rates(mid, rate, np.zeros(6), np.full(6, 7e6), np.full(6, 7e6), 10.0)
    ks = -(legs_s.a1 * rs.p1_rate_pa_s - legs_s.a2 * rs.p2_rate_pa_s) / rate
    v1, v2 = legs_s.volumes(mid)
    assert np.allclose(ks, 4 * sym.fluid.bulk_modulus_pa * legs_s.a1**2 / (v1 + v2), rtol=1e-6)
    valve = ValveModel.from_plant(plant)
    ps = plant.supply.supply_pressure_pa
    for x_v, p_l in ((2e-4, 3e6), (-1e-4, 3e6), (3e-4, -5e6)):
        p1 = (ps + p_l) / 2
        q1, q2, *_ = valve.chamber_flows_array(np.array([x_v]), np.array([p1]), np.array([ps - p1]))
        assert 0.5 * (q1[0] + q2[0]) == pytest.approx(valve.load_flow(x_v, p_l), rel=1e-12)


# -- statics ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("offset", [(0, 0, 0, 0, 0, 0), (0.03, -0.05, 0.04, 0.02, -0.03, 0.04)])
def test_static_equilibrium_under_gravity(plant, gains, offset):
    """At rest at a pose with the hold command, the legs' forces are J^-T G (J^T f = G to 1e-9 of
    the weight) and the platform stays within 1 um over 0.5 s; the force plate reads the front
    part's weight, m_f |g| up, and its moment (r_f - r_plate) x (-m_f g)."""
    home = np.array(DockingWorld(plant, gains, port=StaticPort((5.0, 0, 0, 0, 0, 0))).stewart.home)
    pose = home + np.array(offset)
    world = DockingWorld(plant, gains, port=StaticPort((5.0, 0, 0, 0, 0, 0)),
                         settings=WorldSettings(start_pose=tuple(pose)))
    u = world.hold_command()
    for _ in range(250):
        world.step(u)
    tr = world.truth()
    j = world.stewart.jacobian(tr.pose)
    g = world.dyn.gravity_force(tr.pose)
    weight = plant.body.mass_kg * 9.81
    assert np.max(np.abs(j.T @ tr.leg_forces_n - g)) < 1e-9 * weight + 1e-6
    assert np.allclose(tr.leg_forces_n, world.dyn.static_leg_forces(tr.pose), rtol=1e-6, atol=1e-3)
    assert np.max(np.abs(tr.pose[:3] - pose[:3])) < 1e-6 and np.max(np.abs(tr.twist)) < 1e-5
    b = plant.body
    gvec = np.array(b.gravity_m_s2)
    from umbilical_design.laws.platform.stewart import rotation
    r = rotation(*tr.pose[3:])
    lever = r @ (np.array(b.front_cog_m) - np.array(b.force_plate_m))
    assert np.allclose(tr.plate_wrench[:3], -b.front_mass_kg * gvec, atol=1e-3)
    assert np.allclose(tr.plate_wrench[3:], np.cross(lever, -b.front_mass_kg * gvec), atol=1e-3)


def test_plate_reads_the_inertial_force_of_the_front_part(plant, gains):
    """Driven along x without contact: the plate's x force is m_f a_x (Fig. 19c), with a_x from
    finite differences of the platform's velocity (the front part's rotation is tiny here)."""
    world = DockingWorld(plant, gains, port=StaticPort((5.0, 0, 0, 0, 0, 0)))
    rows = drive(world, 0.6, speed_m_s=0.05, record=lambda tr: np.r_[tr.t_s, tr.twist, tr.plate_wrench])
    acc = np.gradient(rows[:, 1], rows[:, 0])
    m_f = plant.body.front_mass_kg
    inner = slice(20, -20)
    assert np.max(np.abs(m_f * acc[inner])) > 20.0                 # it accelerates
    assert np.max(np.abs(rows[inner, 7] - m_f * acc[inner])) < 0.05 * np.max(np.abs(m_f * acc[inner])) + 1.0


# -- the latch ---------------------------------------------------------------------------------------------

def test_full_insertion_latches_and_release_lets_go(plant, gains):
    """Pushed from 3 mm short of full insertion: the face meets the port's face, the latch engages
    (the latch's energy accounted), holds the connector to the port as the port sways, and after
    release the platform backs off free."""
    port = SinusoidalPort(tuple(_port_ahead(plant, gap_m=-plant.docking.pin_length_m + 0.003)),
                          (0.0, 0.0, 0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    world = DockingWorld(plant, gains, port=port)
    drive(world, 1.0, speed_m_s=0.01, travel_m=0.005)
    assert world.truth().latched
    assert world.truth().face_gap_m < plant.docking.latch_tolerance_m
    world.release_latch()
    assert not world.truth().latched
    drive(world, 1.5, speed_m_s=-0.05, travel_m=0.05)
    tr = world.truth()
    assert not tr.latched and tr.pin_depth_m < plant.docking.pin_length_m - 0.02
    assert abs(tr.energy.residual_j) < 1e-5 * tr.energy.hydraulic_in_j


# -- the plant file --------------------------------------------------------------------------------------

def test_a_plant_without_docking_takes_the_declared_defaults_and_says_so(plant_doc):
    full = plant_from_dict(copy.deepcopy(plant_doc))
    del plant_doc["docking"]
    plant, defaulted = plant_and_defaults(plant_doc)
    assert plant.docking == full.docking            # the shipped rig's values are the declared defaults
    assert defaulted and all(k.startswith("docking.") for k in defaulted)


def test_pins_closer_than_a_hole_mouth_are_refused(plant_doc):
    plant_doc["docking"]["pin_positions_m"] = [0.01, 0.0, -0.01, 0.0]
    with pytest.raises(ParameterError, match="docking.pin_positions_m"):
        plant_from_dict(plant_doc)


def test_the_virtual_machine_and_the_compiled_plant_agree(plant, gains, monkeypatch, tmp_path):
    """The same tick through CasADi's virtual machine (no C compiler) and the compiled library:
    the same state to 1e-9 relative (the compiled library is only a faster evaluation)."""
    from umbilical_design.laws.hydraulic.chamber_legs import ChamberLegs as Legs
    from umbilical_design.laws.platform.rigid_body import PlatformDynamics
    from umbilical_design.sim import world_sx as wsx
    from umbilical_design.sim.docking_device import DockingDevice
    from umbilical_design.sim.port import PortMount

    world = DockingWorld(plant, gains, port=StaticPort(tuple(_port_ahead(plant, gap_m=-0.005, dy=0.006))))
    assert world.functions.compiled
    dyn = PlatformDynamics.from_plant(plant)
    monkeypatch.setenv("UMBILICAL_DESIGN_NO_COMPILE", "1")
    vm = wsx.build_functions(plant, dt_s=world.dt_s, substeps=4, dyn=dyn, legs=Legs(plant, dyn.stewart.length_min_m),
                             device=DockingDevice(plant), mount=PortMount(plant))
    assert not vm.compiled and vm.library is None
    z = world._step.inp.copy()
    z[0:45], z[45:51], z[57:63] = world.x, world.spool, world.hold_command() + 1.0
    z[63:69], z[75:81] = world._base[0], world._base[0]
    world._step.inp[:] = z
    fast = world._step().copy()
    slow = np.asarray(vm.step(z)).ravel()
    assert np.allclose(fast, slow, rtol=1e-9, atol=1e-9)
