"""The runtime controller: closed loop, phases, faults, garbage, imports."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller, Measurement, Phase
from umbilical_design.sim.reference_plant import ReferencePlant

from tests.runtime.face_contact import face_contact_gains

from tests.conftest import REPO

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps

GAINS = REPO / "examples" / "gains.toml"


@pytest.fixture(scope="module")
def gains():
    # this file's plants are sim.reference_plant's: a port face and no guide pins (face_contact)
    return face_contact_gains(load_gainfile(GAINS))


def _run(controller, plant, seconds, *, requests=None, latched_from=None, every=None):
    m = Measurement()
    log = []
    n = int(round(seconds * 500))
    for k in range(n):
        plant.measure(m)
        m.request = (requests or {}).get(k, "")
        m.latched = latched_from is not None and plant.t_s >= latched_from
        cmd = controller.tick(m)
        plant.step(cmd.valve_v)
        log.append((plant.t_s, cmd.phase, plant.contact_force(), cmd.pose_reference.copy()))
    return log


def test_closed_loop_docking_reproduces_the_design_force_convergence(gains):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    home = c.stewart.home
    plant = ReferencePlant(gains=gains, port_m=home[:3] + np.array([0.03, 0.008, -0.004]), force_noise_n=0.05)
    log = _run(c, plant, 8.0, requests={10: "dock"})
    phases = [p for _, p, _, _ in log]
    assert Phase.APPROACH in phases and phases[-1] == Phase.DOCKING
    t = np.array([x[0] for x in log])
    f = np.array([x[2] for x in log])
    contact = t[np.argmax(f > 0)]
    # the design simulation (simulate-adaptive, 100 Hz, same gain file) settles to within 1 %
    # of f_r = 10 N in about 2.9 s after the force loop engages; the runtime does the same
    settled = t[np.nonzero(np.abs(f - 10.0) > 0.1)[0][-1]]
    assert abs(f[-1] - 10.0) < 0.1
    assert settled - contact < 4.0
    assert np.max(f) < 0.5 * gains.limits.contact_force_limit_n
    # the connector tracked the port laterally within the §5.3 threshold
    assert abs(plant.pose[1] - plant.port_m[1]) < 0.007 and abs(plant.pose[2] - plant.port_m[2]) < 0.007
    assert "contact" in c.machine.log[-1].reason


def test_runtime_force_convergence_matches_the_design_simulation(gains):
    """The runtime on the coupled platform (its legs decoupled through D(q), so each sees the
    per-leg design model) against simulate-adaptive's single-axis loop (the same
    gain file: impedance, estimator, three-state servo; the same port stiffness), started
    where the runtime's force loop engages: same final force, same convergence."""
    from umbilical_design.laws.impedance.adaptive import AdaptiveParams
    from umbilical_design.design.impedance.stability import ServoTF
    from umbilical_design.design.single_axis.adaptive_job import Scenario, run_adaptive

    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.03, 0.0, 0.0]))
    m = Measurement()
    t, f, t_dock = [], [], None
    for k in range(500 * 6):
        plant.measure(m)
        m.request = "dock" if k == 10 else ""
        cmd = c.tick(m)
        if t_dock is None and cmd.phase == Phase.DOCKING:
            t_dock, origin = plant.t_s, c.origin
        plant.step(cmd.valve_v)
        t.append(plant.t_s)
        f.append(plant.contact_force())
    t, f = np.array(t), np.array(f)
    sel = t >= t_dock
    t_rt, f_rt = t[sel] - t_dock, f[sel]

    h, a, imp = gains.hydraulic, gains.adaptive, gains.impedance
    # ReferencePlant's legs have eq. 20's law (dynamics.nonlinear): eq. 24's no-load flow
    # gain, not the single-rod legs' largest the design is placed for (dynamics.flow_gain)
    from umbilical_design.design.servo.flow_gain import placed_servo_model

    legs_k_sh = placed_servo_model(gains.plant, cylinder_model=h.cylinder_model, compensated=h.compensated,
                            flow_gain="no-load").k_sh
    run = run_adaptive(
        Scenario(name="runtime", k_e_n_per_m=plant.port_stiffness_n_per_m, x_e_m=float(plant.port_m[0] - origin),
                 x_e_initial=a.x_e_initial, k_e_initial=a.k_e_initial, x_start_m=0.0, duration_s=float(t_rt[-1]),
                 f_r_n=a.desired_force_n),
        m_d=imp.mass[0], b_d=imp.damping[0], k_d=imp.stiffness[0],
        servo=ServoTF.three_state(h.omega_h_rad_s, h.zeta_h, legs_k_sh, h.k_df, h.k_vf, h.k_af),
        adaptive=AdaptiveParams(gamma1=a.gamma1, gamma2=a.gamma2, stiffness_min=a.stiffness_min,
                                stiffness_max=a.stiffness_max, contact_gate_n=a.contact_gate_n,
                                freeze_out_of_contact=a.freeze_out_of_contact),
        dt_s=1.0 / gains.rates.force_hz, seed=0, force_noise_n=0.0, position_noise_m=0.0)
    f_design = np.interp(t_rt, run.adaptive.t_s, run.adaptive["force_n"])
    settle_rt = t_rt[np.nonzero(np.abs(f_rt - 10.0) > 0.1)[0][-1]]
    assert run.metrics.settling_time_s is not None
    assert abs(f_rt[-1] - run.metrics.final_force_n) < 0.01
    assert abs(settle_rt - run.metrics.settling_time_s) < 0.3
    # after the entry transient (the runtime meets the port moving, the simulation at rest; on
    # the coupled platform with the shipped b_d it is 0.5 N at 1 s and 0.01 N at 2 s after the
    # force loop engages; its legs' eq. 20 flow gain is half the largest single-rod gain the
    # design is placed for, so the transient lasts longer: 0.12 N at 2 s) the two force histories
    # agree to 0.05 N
    late = t_rt >= 3.0
    assert np.max(np.abs(f_rt[late] - f_design[late])) < 0.05


def test_phases_latch_follow_undock_return(gains):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    home = c.stewart.home
    plant = ReferencePlant(gains=gains, port_m=home[:3] + np.array([0.02, 0.0, 0.0]))
    _run(c, plant, 3.0, requests={5: "dock"}, latched_from=2.0)
    assert c.machine.phase == Phase.FOLLOWING
    _run(c, plant, 4.0, requests={10: "undock"})
    assert c.machine.phase == Phase.PREPARATION   # returned home
    reasons = [tr.reason for tr in c.machine.log]
    assert reasons[0] == "dock requested, target in view"
    assert reasons[1].startswith("contact: ") and "latched" in reasons[2]
    assert "home reached" in reasons[-1]


def _steady(c, plant, ticks=50):
    _run(c, plant, ticks / 500)


@pytest.mark.parametrize("fault,expect", [
    ("nan_leg", "leg lengths"), ("inf_force", "force"), ("stale_force", "stale force"),
    ("lost_vision", "vision lost"), ("force_spike", "over the limit"), ("leg_out", "stroke limit"),
    ("nan_time", "time stamp"),
])
def test_faults_reach_the_safe_stop_within_one_tick(gains, fault, expect):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    home = c.stewart.home
    plant = ReferencePlant(gains=gains, port_m=home[:3] + np.array([0.05, 0.0, 0.0]))
    _run(c, plant, 0.2, requests={1: "dock"})
    assert c.machine.phase == Phase.APPROACH
    m = Measurement()
    plant.measure(m)
    ref_before = c.cmd.pose_reference.copy()
    if fault == "nan_leg":
        m.leg_lengths_m[2] = np.nan
    elif fault == "inf_force":
        m.force_n[0] = np.inf
    elif fault == "stale_force":
        m.force_t_s = m.t_s - 1.0
    elif fault == "lost_vision":
        m.vision_t_s = m.t_s - 1.0
    elif fault == "force_spike":
        m.force_n[0] = 1e4
    elif fault == "leg_out":
        m.leg_lengths_m[4] = c.stewart.length_max_m
    elif fault == "nan_time":
        m.t_s = np.nan
    cmd = c.tick(m)
    assert cmd.phase == Phase.SAFE_STOP and expect in cmd.fault
    assert np.all(np.abs(cmd.valve_v) <= gains.hydraulic.input_max_v)
    # the safe stop never commands a step: the reference moves by at most v_max dt
    assert np.max(np.abs(cmd.pose_reference[:3] - ref_before[:3])) <= gains.limits.approach_speed_max_m_s * 0.002 * 1.01
    # it stays there, holding smoothly, until a reset
    plant.step(cmd.valve_v)
    log = _run(c, plant, 0.5)
    assert all(p == Phase.SAFE_STOP for _, p, _, _ in log)
    refs = np.array([r for *_, r in log])
    assert np.max(np.abs(np.diff(refs[:, :3], axis=0))) <= gains.limits.approach_speed_max_m_s * 0.002 * 1.01


def test_a_million_ticks_of_garbage_raise_nothing(gains):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    m = Measurement()
    rng = np.random.default_rng(0)
    pool = np.array([np.nan, np.inf, -np.inf, 0.0, 1e308, -1e308, 1.4, 1.2, 5e-324, -1.0])
    requests = ["", "dock", "undock", "stop", "reset", "garbage"]
    n = 1_000_000
    choice = rng.integers(0, len(pool), size=(n // 1000, 1000, 4))
    for block in range(n // 1000):
        for i in range(1000):
            a, b, cc, d = choice[block, i]
            m.t_s = float(pool[a]) if a < 3 else float(block * 1000 + i) * 0.002
            m.leg_lengths_m[:] = pool[b] if b < 5 else 1.4085 + rng.normal(0, 0.05)
            m.force_n[0] = pool[cc]
            m.force_t_s = m.t_s if d % 2 else m.t_s - float(d)
            m.port_offset_m[:] = pool[d]
            m.vision_t_s = m.t_s - 0.01 * d
            m.request = requests[d % len(requests)]
            cmd = c.tick(m)
            assert cmd.valve_v.shape == (6,)
        assert np.all(np.abs(cmd.valve_v) <= gains.hydraulic.input_max_v + 1e-9)
        assert np.all(np.isfinite(cmd.valve_v))
    assert np.all(np.isfinite(c.legs.x)) and np.all(np.isfinite(c.ref))


def test_runtime_imports_nothing_heavy():
    probe = ("import sys; import umbilical_design.runtime as r; "
             "r.Controller.from_gain_file(sys.argv[1], plant=sys.argv[2]); "
             "print('LOADED:' + ','.join(m for m in ('sympy', 'matplotlib', 'click', 'casadi', 'control', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", probe, str(GAINS), str(GAINS.parent / "plant.toml")], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "LOADED:"


def test_incomplete_gain_file_is_refused(tmp_path, gains):
    import tomllib

    import tomli_w

    from umbilical_design.core.errors import GainFileError

    doc = tomllib.loads(GAINS.read_text())
    del doc["adaptive"]
    del doc["provenance"]["adaptive"]
    p = tmp_path / "g.toml"
    p.write_text(tomli_w.dumps(doc))
    with pytest.raises(GainFileError, match="adaptive"):
        Controller.from_gain_file(p, plant=GAINS.parent / "plant.toml")


def test_tick_memory_does_not_grow(gains):
    """The controller's own allocations over 9000 ticks of a docking stream. The stream comes
    from the independent-leg LinearLegsPlant (tests/runtime/linear_legs_plant.py): what is measured is the tick's memory, not the
    closed loop, and under tracemalloc the coupled plant's RK4 costs 90 s against 20 s."""
    import tracemalloc

    from tests.runtime.linear_legs_plant import LinearLegsPlant

    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = LinearLegsPlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.03, 0.0, 0.0]))
    m = Measurement()

    def run(n):
        for _ in range(n):
            plant.measure(m)
            c.tick(m)
            plant.step(c.cmd.valve_v)

    run(2000)
    tracemalloc.start()
    run(2000)
    a = tracemalloc.get_traced_memory()[0]
    run(5000)
    b = tracemalloc.get_traced_memory()[0]
    tracemalloc.stop()
    assert b - a < 20_000, f"memory grew by {b - a} bytes over 5000 ticks"


def test_approach_stops_forward_motion_smoothly_when_the_port_drifts_sideways(gains):
    """Forward motion is allowed only within the §5.3 lateral threshold; when the port jumps
    sideways mid-approach, x decelerates once to a stop, without reversing or stepping."""
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    home = c.stewart.home
    plant = ReferencePlant(gains=gains, port_m=home[:3] + np.array([0.08, 0.0, 0.0]))
    _run(c, plant, 0.4, requests={1: "dock"})
    assert c.machine.phase == Phase.APPROACH and c.vel[0] > 0.01
    plant.port_m[1] += 0.05                          # 50 mm sideways: far above 10 mm
    log = _run(c, plant, 0.6)
    x = np.array([r[0] for *_, r in log])
    assert np.all(np.diff(x) >= -1e-9), "x must not reverse"
    assert np.max(np.abs(np.diff(x, 2))) < gains.limits.approach_accel_max_m_s2 * 0.002**2 * 1.5
    assert x[-1] < home[0] + 0.08                    # it stopped short of the port


def _with_runtime(gains, **changes):
    import dataclasses

    from umbilical_design.design.coupled.deadband import with_derived_deadband

    rt = dataclasses.replace(gains.runtime, **changes)
    plant = dataclasses.replace(gains.plant, runtime=rt)
    # the compensation's deadband is re-derived from the noise path, which the observer pole shapes
    h = with_derived_deadband(plant, gains.hydraulic)
    return dataclasses.replace(gains, plant=plant, sections={**gains.sections, "runtime": rt, "hydraulic": h})


def test_retracting_safe_stop_backs_off_smoothly_unless_latched(gains):
    g = _with_runtime(gains, safe_stop="retract", retract_distance_m=0.12)     # the 97 mm pin + 10 mm, and more
    c = Controller(g, plant=g.plant, force_sensor="contact", allow_unproven=True)
    home = c.stewart.home
    plant = ReferencePlant(gains=g, port_m=home[:3] + np.array([0.08, 0.0, 0.0]))
    _run(c, plant, 0.4, requests={1: "dock"})
    assert c.machine.phase == Phase.APPROACH and c.vel[0] > 0.01
    x_fault = c.ref[0]
    log = _run(c, plant, 3.0, requests={0: "stop"})
    assert all(p == Phase.SAFE_STOP for _, p, _, _ in log)
    x = np.array([r[0] for *_, r in log])
    dt = 0.002
    # decelerates, reverses, backs off 120 mm from where the reference was, then holds there
    assert x[-1] == pytest.approx(x_fault - 0.12, abs=1e-4)
    assert np.max(np.abs(np.diff(x))) <= g.limits.approach_speed_max_m_s * dt * 1.0001
    assert np.max(np.abs(np.diff(x, 2))) <= g.limits.approach_accel_max_m_s2 * dt * dt * 1.0001
    assert abs(plant.pose[0] - (x_fault - 0.12)) < 1e-3         # the rig followed
    # latched: the same stop does not back off; it stays compliant (following the port
    # at zero force target, here a static one: it settles where the stop began) and says so
    c2 = Controller(g, plant=g.plant, force_sensor="contact", allow_unproven=True)
    plant2 = ReferencePlant(gains=g, port_m=home[:3] + np.array([0.08, 0.0, 0.0]))
    _run(c2, plant2, 0.4, requests={1: "dock"})
    x_stop = c2.ref[0]
    log = _run(c2, plant2, 1.0, requests={0: "stop"}, latched_from=0.0)
    x = np.array([r[0] for *_, r in log])
    assert np.min(x) > x_stop - 1e-3 and np.max(x) < x_stop + 5e-3 and abs(c2.vel[0]) < 1e-3
    assert any("compliant" in tr.reason for tr in c2.machine.log)


def test_settings_come_from_the_gain_file(gains):
    """The force staleness limit is [runtime] force_timeout_s: a 20 ms old sample is fresh at
    30 ms and stale at 15 ms."""
    for timeout, stale in ((0.03, False), (0.015, True)):
        g = _with_runtime(gains, force_timeout_s=timeout)
        c = Controller(g, plant=g.plant, force_sensor="contact", allow_unproven=True)
        plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.05, 0.0, 0.0]))
        _run(c, plant, 0.1)
        m = Measurement()
        plant.measure(m)
        m.force_t_s = m.t_s - 0.02
        assert ("stale force" in c.tick(m).fault) is stale
    # the observer pole too: 0.68 against the shipped 0.65 (the loop radius is the state
    # feedback's either way; the observer's own radius is the pole). (Faster poles are refused:
    # placed for the single-rod legs' largest flow gain the coupled loop keeps 0.131 at 0.6 and
    # 0.097 at 0.5, coupled.damping; a deadbeat one also passes the LVDT noise to the plate.)
    import dataclasses

    from umbilical_design.design.coupled.deadband import with_derived_deadband

    h = with_derived_deadband(gains.plant, dataclasses.replace(gains.hydraulic, observer_pole=0.68))
    g = dataclasses.replace(gains, sections={**gains.sections, "hydraulic": h})
    deadbeat = Controller(g, plant=g.plant, force_sensor="contact", allow_unproven=True)
    shipped = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    assert deadbeat.loop.observer_radius == pytest.approx(0.68, abs=1e-3) and shipped.loop.observer_radius == pytest.approx(0.65, abs=1e-3)
    assert deadbeat.loop.radius == pytest.approx(shipped.loop.radius)
    assert deadbeat.legs.obs[-3:] != shipped.legs.obs[-3:]


def test_flow_compensation_is_applied_where_pressures_are_fitted(gains):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    assert c.comp is not None
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.05, 0.0, 0.0]))
    _run(c, plant, 0.3, requests={1: "dock"})
    m = Measurement()
    plant.measure(m)
    p = np.array([2e6, -3e6, np.nan, 0.0, 8e6, np.nan])
    m.load_pressures_pa[:] = p
    cmd = c.tick(m)
    h, ps = gains.hydraulic, gains.plant.supply.supply_pressure_pa
    for i in range(6):
        u = c.legs.drive[i]          # the leg law's valve command (decoupled through D(q): not v)
        # eq. 23 with the guard the gain file's [hydraulic] stores, on the command beyond its
        # deadband d (u + (h - 1) sign(u) (|u| - d)), saturated (eq. 22)
        d = h.compensation_deadband_v
        if np.isnan(p[i]) or abs(u) <= d:
            expect = u
        else:
            gain = np.sqrt(ps / max(ps - np.sign(u) * p[i], h.compensation_guard_fraction * ps))
            expect = float(np.clip(u + (gain - 1) * np.sign(u) * (abs(u) - d), -h.input_max_v, h.input_max_v))
        assert cmd.valve_v[i] == pytest.approx(expect, rel=1e-12, abs=1e-15)
    assert any(abs(cmd.valve_v[i] - c.legs.drive[i]) > 1e-6 * max(abs(c.legs.drive[i]), 1e-9) for i in (0, 1, 4)
               if abs(c.legs.drive[i]) > c.comp.deadband_v)


def test_forward_kinematics_failing_ticks_running_is_a_fault(gains):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.08, 0.0, 0.0]))
    _run(c, plant, 0.3, requests={1: "dock"})
    assert c.machine.phase == Phase.APPROACH and c.pose_estimator.failures == 0
    c.pose_estimator.tracker.max_iter = 0                      # no Newton step: the moving legs never match
    m = Measurement()
    for k in range(3):
        assert c.machine.phase == Phase.APPROACH
        plant.measure(m)
        cmd = c.tick(m)
        plant.step(cmd.valve_v)
    assert cmd.phase == Phase.SAFE_STOP and "forward kinematics failed 3 ticks" in cmd.fault


def test_lvdt_noise_reaches_the_valves_as_the_observer_analysis_predicts(gains):
    """5 um RMS of LVDT noise on every leg, docked at 10 N on the coupled platform: the largest
    valve-command noise is what check-gains' coupled.command_noise computes for the coupled
    sampled loop with the observers and the leg law D(q) at that pose (dynamics.sampled), to
    15 %; the per-leg analysis (hydraulic.observer, runtime.sampled_loop) is below it by D's
    amplification."""
    from umbilical_design.design.coupled.sampled import command_noise_gain, runtime_sampling
    from umbilical_design.laws.hydraulic.observer import sampled_loop
    from umbilical_design.verify.coupled import coupled_model

    h = gains.hydraulic
    per_leg = 5e-6 * sampled_loop(h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af,
                                  1.0 / gains.rates.servo_hz, gains.hydraulic.observer_pole).command_noise_gain
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.03, 0.0, 0.0]))
    m = Measurement()
    rng = np.random.default_rng(2)
    u = []
    for k in range(500 * 6):
        plant.measure(m)
        m.leg_lengths_m += rng.normal(0.0, 5e-6, 6)
        m.request = "dock" if k == 10 else ""
        cmd = c.tick(m)
        plant.step(cmd.valve_v)
        u.append(cmd.valve_v.copy())
    assert c.machine.phase == Phase.DOCKING
    std = np.array(u)[-1500:].std(axis=0)
    predicted = 5e-6 * command_noise_gain(coupled_model(gains), plant.pose,
                                          *runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, gains.plant, h.observer_pole))
    assert np.max(std) == pytest.approx(predicted, rel=0.15)
    assert np.max(std) > 1.5 * per_leg                # D amplifies what the per-leg analysis predicts
    assert abs(plant.contact_force() - 10.0) < 0.2


def _plant_at(gains, c, offset, port=(0.08, 0.0, 0.0)):
    """A docking plant whose platform starts at home + offset, at rest."""
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array(port))
    plant.pose = c.stewart.home + np.array(offset)
    plant.legs[0] = c.stewart.inverse(plant.pose)
    return plant


def test_start_up_away_from_home_commands_no_step(gains):
    """Powered up 40 mm and 0.05 rad away from home: the first tick takes the measured pose as
    the reference (no step), then the preparation returns home within the speed limits."""
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    offset = [-0.04, 0.03, 0.0, 0.0, 0.05, 0.0]
    plant = _plant_at(gains, c, offset)
    m = Measurement()
    plant.measure(m)
    cmd = c.tick(m)
    # the reference starts at the measured pose, then moves one tick of the rate-limited
    # tracking towards home: a_max dt^2
    dt = 0.002
    step = np.abs(cmd.pose_reference - plant.pose)
    assert np.all(step[:3] <= gains.limits.approach_accel_max_m_s2 * dt * dt * 1.0001 + 1e-12)
    assert np.all(step[3:] <= gains.runtime.rotation_accel_max_rad_s2 * dt * dt * 1.0001 + 1e-12)
    assert np.max(np.abs(cmd.valve_v)) < 0.05     # k_df x 4 um: no step
    first = cmd.pose_reference.copy()
    plant.step(cmd.valve_v)
    log = _run(c, plant, 3.0)
    refs = np.array([first] + [r for *_, r in log])
    assert np.max(np.abs(np.diff(refs[:, :3], axis=0))) <= gains.limits.approach_speed_max_m_s * dt * 1.0001
    assert np.max(np.abs(np.diff(refs[:, 3:], axis=0))) <= gains.runtime.rotation_speed_max_rad_s * dt * 1.0001
    np.testing.assert_allclose(plant.pose, c.stewart.home, atol=2e-4)
    assert c.machine.phase == Phase.PREPARATION and not c.machine.log


def test_no_command_before_a_valid_measurement(gains):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    m = Measurement()
    m.leg_lengths_m[:] = np.nan
    for _ in range(5):
        cmd = c.tick(m)
        assert np.all(cmd.valve_v == 0.0) and "leg lengths" in cmd.fault and not c.started
    assert c.machine.phase == Phase.PREPARATION          # nothing moved: nothing to stop
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.05, 0.0, 0.0]))
    plant.measure(m)
    assert c.tick(m).fault == "" and c.started


def test_an_lvdt_glitch_is_ignored_and_a_persistent_one_stops(gains):
    def approach():
        c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
        plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.08, 0.0, 0.0]))
        _run(c, plant, 0.3, requests={1: "dock"})
        return c, plant

    clean, p_clean = approach()
    glitchy, p_glitchy = approach()
    m, mg = Measurement(), Measurement()
    for k in range(20):
        p_clean.measure(m)
        p_glitchy.measure(mg)
        if k in (3, 9, 10):                     # 15 mm spikes on leg 2, one and two ticks long
            mg.leg_lengths_m[1] += 0.015
        u_clean = clean.tick(m).valve_v.copy()
        u_glitchy = glitchy.tick(mg).valve_v.copy()
        p_clean.step(u_clean)
        p_glitchy.step(u_glitchy)
        assert glitchy.machine.phase == Phase.APPROACH
        # the prediction stood in: the observer's one-tick prediction on the per-leg model is not
        # the platform's exact motion, so the valves differ a little from the clean run -- by
        # well under 5 % of what the 15 mm spike itself would have commanded (k_df x 15 mm; the
        # per-leg model is placed for the legs' largest single-rod flow gain, these legs have eq.
        # 20's, about half of it: measured 2.7 %, 0.2 % with the model at the legs' own gain)
        assert np.max(np.abs(u_glitchy - u_clean)) < 5e-2 * gains.hydraulic.k_df * 0.015
    for k in range(3):
        p_glitchy.measure(mg)
        mg.leg_lengths_m[1] += 0.015
        cmd = glitchy.tick(mg)
        p_glitchy.step(cmd.valve_v)
    assert cmd.phase == Phase.SAFE_STOP and "leg 2 LVDT" in cmd.fault and "3 ticks" in cmd.fault


def _reset(c, plant):
    """The operator's reset from the safe stop (the controller then waits to start again);
    returns the next tick's measurement, filled."""
    m = Measurement()
    plant.measure(m)
    m.request = "reset"
    c.tick(m)
    assert c.machine.phase == Phase.RETURNING and not c.started
    plant.measure(m)
    m.request = ""
    return m


def test_reset_starts_again_from_where_the_rig_is(gains):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.08, 0.0, 0.0]))
    _run(c, plant, 0.3, requests={1: "dock"})
    _run(c, plant, 0.5, requests={0: "stop"})
    assert c.machine.phase == Phase.SAFE_STOP
    # while stopped the rig is moved (by hand, or it sagged): 20 mm in y
    plant.pose = plant.pose + np.array([0.0, 0.02, 0.0, 0.0, 0.0, 0.0])
    plant.legs[0] = c.stewart.inverse(plant.pose)
    plant.legs[1:] = 0.0
    m = _reset(c, plant)
    cmd = c.tick(m)
    np.testing.assert_allclose(cmd.pose_reference, plant.pose, atol=2e-4)   # taken from the legs
    assert cmd.fault == "" and np.max(np.abs(cmd.valve_v)) < 0.05


def test_lateral_tracking_does_not_overshoot_between_vision_samples(gains):
    """The port estimate is the connector pose plus the offset at the vision sample; adding a
    25 Hz offset to the 500 Hz pose instead moves the target with the connector (it overshot a
    30 mm lateral approach by 3.9 mm and ended 0.24 mm off)."""
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.10, 0.03, -0.02]))
    m = Measurement()
    y = []
    for k in range(1500):
        plant.measure(m)
        m.request = "dock" if k == 10 else ""
        cmd = c.tick(m)
        plant.step(cmd.valve_v)
        y.append(plant.pose[1] - plant.port_m[1])
    assert c.machine.phase == Phase.DOCKING
    assert max(y) < 0.5e-3                       # approached from -30 mm: no overshoot past the port
    assert abs(y[-1]) < 0.05e-3


def test_a_fault_while_restarting_after_a_reset_stops_again(gains):
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.08, 0.0, 0.0]))
    _run(c, plant, 0.2, requests={0: "stop"})
    m = _reset(c, plant)
    m.force_n[0] = np.nan
    cmd = c.tick(m)
    assert cmd.phase == Phase.SAFE_STOP and "force" in cmd.fault and np.all(cmd.valve_v == 0.0)


def test_docking_with_pressure_sensors_fitted(gains):
    """With chamber pressures measured the flow compensation acts on every leg, and the
    docking converges as without."""
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.03, 0.0, 0.0]), pressure_sensors=True)
    m = Measurement()
    plant.measure(m)
    assert np.all(np.isfinite(m.load_pressures_pa))
    _run(c, plant, 5.0, requests={10: "dock"})
    assert c.machine.phase == Phase.DOCKING and abs(plant.contact_force() - 10.0) < 0.05


def test_port_off_axis_while_docking_is_a_fault(gains):
    """§4.6: a relative position too large to dock. The port drifting 5 mm sideways (at
    20 mm/s) is followed compliantly; drifting on past the approach's 10 mm stops."""
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.03, 0.0, 0.0]))
    _run(c, plant, 2.0, requests={10: "dock"})
    assert c.machine.phase == Phase.DOCKING
    m = Measurement()
    off = []
    for k in range(250):                      # 0.02 m/s for 0.25 s, then held
        if k < 125:
            plant.port_m[1] += 0.02 * 0.002
        plant.measure(m)
        c.tick(m)
        plant.step(c.cmd.valve_v)
        off.append(abs(c.port[1] - c.pose[1]))
    assert c.machine.phase == Phase.DOCKING and max(off) < 0.01
    off = []
    for k in range(1000):                     # the port runs away sideways at 0.05 m/s: followed (eq. 45's X_d')
        plant.port_m[1] += 0.05 * 0.002
        plant.measure(m)
        cmd = c.tick(m)
        plant.step(cmd.valve_v)
        off.append(abs(plant.port_m[1] - plant.pose[1]))
    assert cmd.phase == Phase.DOCKING and max(off[500:]) < gains.limits.tracking_error_near_m
    plant.port_m[1] += 0.012                  # then jumps 12 mm aside: too far (and too fast) to dock
    for k in range(100):
        plant.measure(m)
        cmd = c.tick(m)
        plant.step(cmd.valve_v)
        if cmd.phase == Phase.SAFE_STOP:
            break
    assert "off the connector's axis" in cmd.fault or "port moving" in cmd.fault
