"""The approach's y, z port following (runtime.reference.follow_port), the servo's ramp lag it
leads by, the port estimate from the pose at the frame's capture (runtime.pose), and the check-gains
criteria on [limits] tracking_accel_max_m_s2 -- each against a closed form or an independent
computation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime.phases import Phase
from umbilical_design.runtime.reference import ReferenceGenerator, ReferenceLimits, ramp_lag_s
from umbilical_design.runtime.config import RuntimeConfig

from tests.conftest import REPO

DT = 0.002
W = 41.0            # the shipped rig's triple pole: a third of the loop's 124 rad/s
A_MAX = 1.0          # the shipped [limits] tracking_accel_max_m_s2
V_MAX = 0.2


@pytest.fixture(scope="module")
def gains():
    return load_gainfile(REPO / "examples" / "gains.toml")


def _generator(lead_s: float = 0.0, w: float = W, a_max: float = A_MAX, dt: float = DT) -> ReferenceGenerator:
    lim = ReferenceLimits(dt, (0.1,) * 6, (0.5,) * 6, (V_MAX * dt,) * 6, 0.1, 0.5, 0.002, 0.002,
                          lateral_speed_m_s=V_MAX, lateral_accel_m_s2=a_max, lateral_bandwidth_rad_s=w, lead_s=lead_s)
    g = ReferenceGenerator(lim, (0.0,) * 6)
    g.start([0.0] * 6)
    return g


def _run(g, port_of_t, speed_of_t, seconds: float, dt: float = DT):
    """Tick k (time k dt) gives the reference for the next tick, as the runtime's approach does
    (its quintic is evaluated one servo period ahead): r[k] is the reference at (k + 1) dt."""
    n = int(round(seconds / dt))
    r, v, a = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        t = k * dt
        g.follow_port(1, port_of_t(t), speed_of_t(t))
        r[k], v[k], a[k] = g.ref[1], g.vel[1], g.acc[1]
    return r, v, a


def test_a_port_at_constant_speed_is_met_with_no_steady_error_led_by_the_servo_lag():
    """Ramp: the reference ends on the port plus speed x lead (the servo's lag), at its speed."""
    lead, v0 = 0.016, 0.05
    g = _generator(lead_s=lead)
    r, v, _ = _run(g, lambda t: 0.01 + v0 * t, lambda t: v0, 2.0)
    t_end = len(r) * DT
    assert abs(r[-1] - (0.01 + v0 * t_end + v0 * lead)) < 1e-9
    assert abs(v[-1] - v0) < 1e-7


@pytest.mark.parametrize("dt, rel", [(DT, 0.05), (DT / 20, 0.005)])
def test_a_speed_change_is_met_with_the_closed_form_lag(dt, rel):
    """A port at 50 mm/s changing to 60 mm/s (small: the linear regime): the lag is
    dv e^{-w t} (t + w t^2) (E / P = s^2 (s + 3w) / (s + w)^3), peaking at 0.840 dv / w at
    w t = (1 + sqrt 5) / 2. Tolerance 5 % at the servo's 2 ms (explicit steps at w dt = 0.08:
    3.3 % found), 0.5 % at 0.1 ms (the law converges to the closed form)."""
    v0, dv, t0 = 0.05, 0.01, 1.0
    g = _generator(dt=dt)
    port = lambda t: v0 * t + (dv * (t - t0) if t > t0 else 0.0)        # noqa: E731
    speed = lambda t: v0 + (dv if t > t0 else 0.0)                       # noqa: E731
    r, _, a = _run(g, port, speed, 2.0, dt)
    t = (np.arange(len(r)) + 1) * dt
    err = np.array([port(x) for x in t]) - r
    after = t > t0
    phi = (1 + math.sqrt(5)) / 2
    peak = dv / W * (phi + phi * phi) * math.exp(-phi)
    assert peak == pytest.approx(0.840 * dv / W, rel=1e-3)
    assert np.max(err[after]) == pytest.approx(peak, rel=rel)
    assert t[after][np.argmax(err[after])] - t0 == pytest.approx(phi / W, abs=3 * dt + 0.05 * phi / W)
    tau = t[after] - t0
    closed = dv * np.exp(-W * tau) * (tau + W * tau * tau)
    assert np.max(np.abs(err[after] - closed)) < 2 * rel * peak
    assert np.max(np.abs(a)) < A_MAX            # linear: the limit never reached


def test_a_large_offset_is_closed_without_overshoot_within_the_limits_and_continuously():
    """From rest 30 mm off a still port: no overshoot beyond 1 % of the offset, the acceleration
    within its limit and continuous (its change per tick at most 3 w x 2 a_max x dt), the speed
    within its limit, every tick's move within step_max; it ends on the port."""
    g = _generator()
    r, v, a = _run(g, lambda t: 0.03, lambda t: 0.0, 2.0)
    assert np.max(r) <= 0.03 * 1.01
    assert abs(r[-1] - 0.03) < 1e-6
    assert np.max(np.abs(a)) <= A_MAX * (1 + 1e-12)
    assert np.max(np.abs(np.diff(a))) <= 3 * W * 2 * A_MAX * DT * (1 + 1e-9)
    assert np.max(np.abs(v)) <= V_MAX * (1 + 1e-12)
    assert np.max(np.abs(np.diff(r))) <= V_MAX * DT * (1 + 1e-12)
    # the acceleration limit is what bounds it: the 30 mm take at least 2 sqrt(d / a) (bang-bang)
    reached = np.flatnonzero(r > 0.03 * 0.99)[0] * DT
    assert reached >= 2 * math.sqrt(0.03 / A_MAX)


def test_a_reversing_port_at_speed_never_steps_the_reference_or_its_rate():
    """A triangle at 100 mm/s (reversing instantly): the reference's speed stays within
    the limit, its acceleration within a_max and continuous; the lag at the reversal is at
    least (2v)^2 / (2 a_max) (the limit alone), the bound check-gains states."""
    v0 = 0.1
    g = _generator()
    tri = lambda t: v0 * t if t < 1.0 else v0 * (2.0 - t)                 # noqa: E731
    spd = lambda t: v0 if t < 1.0 else -v0                                # noqa: E731
    r, v, a = _run(g, tri, spd, 2.0)
    t = (np.arange(len(r)) + 1) * DT
    err = np.array([tri(x) for x in t]) - r
    assert np.max(np.abs(a)) <= A_MAX * (1 + 1e-12)
    assert np.max(np.abs(np.diff(a))) <= 3 * W * 2 * A_MAX * DT * (1 + 1e-9)
    assert np.max(np.abs(v)) <= V_MAX
    assert np.max(np.abs(err[t > 1.0])) >= (2 * v0) ** 2 / (2 * A_MAX)


def test_a_lost_port_decelerates_the_reference_to_rest():
    g = _generator()
    _run(g, lambda t: 0.05 * t, lambda t: 0.05, 1.0)
    r, v, a = _run(g, lambda t: math.nan, lambda t: math.nan, 1.0)
    assert abs(v[-1]) < 1e-6 and np.max(np.abs(a)) <= A_MAX
    assert r[-1] - np.max(r) > -1e-6            # it slows down, it does not turn back (1 um)


def test_ramp_lag_matches_the_loop_simulated_by_python_control(gains):
    """The lead: -G'(0) of the designed all-pole loop against python-control's ramp response."""
    import control

    h = gains.hydraulic
    poles = np.array(h.poles_re) + 1j * np.array(h.poles_im)
    den = np.real(np.poly(poles))
    sys = control.tf([den[-1]], den)
    t = np.linspace(0.0, 0.5, 5001)
    resp = control.forced_response(sys, t, 0.1 * t)
    lag = (0.1 * t[-1] - resp.outputs[-1]) / 0.1
    assert ramp_lag_s(h.poles_re, h.poles_im) == pytest.approx(lag, rel=1e-4)


def test_the_port_is_the_offset_added_to_the_pose_at_the_frames_capture(plant):
    """The connector moving at 100 mm/s in y, a fixed port, each frame's offset (port minus
    connector at capture) arriving 20 ms later: the port estimate is the true port (to 1e-12 m);
    added to the pose of the tick it arrives on it would be 2 mm off (the connector's motion over
    the latency)."""
    from umbilical_design.laws.platform.stewart import Stewart
    from umbilical_design.runtime.pose import PoseEstimator

    st = Stewart.from_plant(plant)
    home = st.home.tolist()
    port = [home[0] + 0.2, home[1] + 0.05, home[2]]
    est = {}
    for with_time in (True, False):
        pe = PoseEstimator(st, use_forward_kinematics=False, fault_ticks=3, port_speed_max_m_s=0.1,
                           off_axis_max_m=0.01, approach_speed_max_m_s=0.2, speed_window_s=0.2)
        pe.start(home)
        frames = []                                        # (arrival tick, capture time, offset)
        for k in range(200):
            t = k * DT
            pose = list(home)
            pose[1] += 0.1 * t
            if k % 20 == 0:
                frames.append((k + 10, t, [port[i] - pose[i] for i in range(3)]))
            stamp, off = -1.0, [math.nan] * 3
            for f in frames:
                if f[0] <= k:
                    stamp, off = f[1], f[2]
            pe.update(None, pose, off if stamp >= 0 else [math.nan] * 3, stamp if stamp >= 0 else math.nan,
                      Phase.PREPARATION, None, t if with_time else math.nan)
        est[with_time] = list(pe.port)
    assert np.max(np.abs(np.array(est[True]) - port)) < 1e-12
    assert est[False][1] - port[1] == pytest.approx(0.1 * 10 * DT, rel=1e-9)


def _check(gf, name):
    from umbilical_design.verify.checks import Checks
    from umbilical_design.verify.operating import verify_limits_rates, verify_runtime

    c = Checks()
    verify_limits_rates(gf, c)
    verify_runtime(gf, c)
    return next(x for x in c.items if x.name == name)


def test_check_gains_states_the_reversal_lag_and_the_plate_inertia_of_the_acceleration_limit(gains):
    """limits.tracking_accel: (2 x 50 mm/s)^2 / (2 a) against the 7 mm near threshold; 0.5 m/s^2
    (the approach's quintic limit, what the tracking used before) fails it. limits.tracking_accel_plate:
    with the front accelerometer what its sensitivity error leaves of the front mass x a, below the
    force limit; without it (the inertia modelled) the whole m a, and 1.5 m/s^2 (360 N on the 240 kg)
    fails it. The acceleration is the runtime's: the cap or the legs' capacity, the smaller."""
    ok = _check(gains, "limits.tracking_accel")
    a = RuntimeConfig.from_gain_file(gains).tracking_accel_max_m_s2
    assert a <= gains.limits.tracking_accel_max_m_s2
    assert ok.ok and ok.value == pytest.approx(0.1 ** 2 / (2 * a), rel=1e-12) and ok.limit == pytest.approx(0.007)
    plant = gains.plant
    assert plant.sensors.front_accelerometer
    plate = _check(gains, "limits.tracking_accel_plate")
    m = plant.body.front_mass_kg
    assert plate.ok and plate.value == pytest.approx(plant.sensors.accel_scale_error * m * a, rel=1e-12)
    modelled = plant.replace(sensors=dataclasses.replace(plant.sensors, front_accelerometer=False))
    one = dataclasses.replace(gains.limits, tracking_accel_max_m_s2=1.0)
    bare = dataclasses.replace(gains, plant=modelled, sections={**gains.sections, "limits": one})
    plate = _check(bare, "limits.tracking_accel_plate")
    assert plate.ok and plate.value == pytest.approx(m * 1.0, rel=1e-12)
    assert not _check(dataclasses.replace(gains, plant=modelled), "limits.tracking_accel_plate").ok   # m a > 300 N
    fast = dataclasses.replace(gains.limits, tracking_accel_max_m_s2=1.5)
    bad = _check(dataclasses.replace(bare, sections={**gains.sections, "limits": fast}), "limits.tracking_accel_plate")
    assert not bad.ok and bad.value == pytest.approx(m * 1.5, rel=1e-12)
    error = _check(dataclasses.replace(gains, sections={**gains.sections, "limits": fast}), "limits.tracking_accel_plate")
    assert error.ok and error.value == pytest.approx(plant.sensors.accel_scale_error * m * 1.5, rel=1e-12)
    slow = dataclasses.replace(gains.limits, tracking_accel_max_m_s2=0.5)
    bad = _check(dataclasses.replace(gains, sections={**gains.sections, "limits": slow}), "limits.tracking_accel")
    assert not bad.ok and bad.value == pytest.approx(0.01, rel=1e-12)


def test_check_gains_needs_a_reference_that_outpaces_the_section_5_2_port(gains):
    ok = _check(gains, "runtime.reference_outpaces_port")
    assert ok.ok and ok.limit == pytest.approx(0.1)
    slow = dataclasses.replace(gains.runtime, reference_speed_max_m_s=0.1)
    bad = _check(dataclasses.replace(gains, sections={**gains.sections, "runtime": slow}),
                 "runtime.reference_outpaces_port")
    assert not bad.ok


def test_track_settles_at_its_target_without_a_limit_cycle():
    """track() from 1 urad off on an angle (the start pose's FK residue): it comes to rest -- the
    square-root law alone limit-cycled at +-a dt / 2 = 1 mrad/s there, the home test's threshold --
    and from 50 mm it still keeps its acceleration limit and reaches the target."""
    g = _generator()
    target = [0.0, 0.0, 0.0, 1e-6, 0.0, 0.0]
    for _ in range(200):
        g.track(target)
    assert abs(g.vel[3]) < 1e-9 and abs(g.ref[3] - 1e-6) < 1e-12
    g = _generator()
    target = [0.05, 0.0, 0.0, 0.0, 0.0, 0.0]
    x = []
    for _ in range(1500):
        g.track(target)
        x.append(g.ref[0])
    assert np.max(np.abs(np.diff(x, 2))) <= 0.5 * DT * DT * (1 + 1e-9)     # track_accel 0.5 m/s^2
    assert abs(x[-1] - 0.05) < 1e-9 and abs(g.vel[0]) < 1e-9 and max(x) <= 0.05 + 1e-6


def test_runtime_takes_the_legs_lateral_capacity_under_the_cap(gains):
    """The runtime's lateral acceleration is the legs' (laws.platform.leg_capacity) when it is
    below [limits] tracking_accel_max_m_s2, the cap otherwise; check-gains' limits.lateral_capacity
    states the legs' figure and passes it when positive."""
    from umbilical_design.laws.platform.leg_capacity import lateral_limits

    legs = lateral_limits(gains.plant, pressure_fraction=1.0, speed_cap_m_s=gains.runtime.reference_speed_max_m_s)
    cfg = RuntimeConfig.from_gain_file(gains)
    assert cfg.tracking_accel_max_m_s2 == min(legs.accel_m_s2, gains.limits.tracking_accel_max_m_s2)
    cap = _check(gains, "limits.lateral_capacity")
    assert cap.ok and cap.value == pytest.approx(legs.accel_m_s2, rel=1e-12)
    high = dataclasses.replace(gains.limits, tracking_accel_max_m_s2=1e3)
    assert RuntimeConfig.from_gain_file(dataclasses.replace(
        gains, sections={**gains.sections, "limits": high})).tracking_accel_max_m_s2 == legs.accel_m_s2
