"""The following verdicts (impedance.following) against simulations at three speeds each:
the port tracker's steady errors against the tracker itself; the impedance's steady lag and
force against scipy.signal.lsim of the continuous loop; the lateral lag with the runtime's laws
(tracker at 25 Hz with latency, impedance step at 100 Hz); the insertion axis' contact force
against the design simulation (sim.single_axis, receding port, no feedforward) and against the
runtime's laws with the feedforward."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal as sig

from umbilical_design.design.impedance.check import AxisSpec
from umbilical_design.plant.sections.impedance import AxisImpedance
from umbilical_design.design.impedance.following import FollowingCase, damping_ceiling, follow_axis, residual_errors
from umbilical_design.laws.impedance.port_tracker import PortTracker, tracker_errors
from umbilical_design.sim.following_runs import lateral_lag, receding_contact, receding_contact_design_sim

T, L = 0.04, 0.04          # 25 Hz vision, one frame of latency


def _spec(axis="y", *, m_d=5.0, b_d=4000.0, k_d=4000.0, k_e=(1e3, 1e5), f_r=0.0):
    return AxisSpec(axis=axis, m_d=m_d, b_d=b_d, k_d=k_d, k_e_min=k_e[0], k_e_max=k_e[1],
                    k_e_nominal=k_e[0], b_e=0.0, m_e=0.0, f_r=f_r, dx_e=0.0, dk_e=0.0)


def _case(v, a, n, *, ff=True, **kw):
    speed = [0.0] * 6
    accel = [0.0] * 6
    speed[n], accel[n] = v, a
    args = dict(vision_period_s=T, vision_latency_s=L, theta=0.5, gamma2=3.4, contact_gate_n=0.5,
                force_budget_n=150.0, lag_limit_m=0.007, feedforward=ff)
    args.update(kw)
    return FollowingCase(speed=tuple(speed), accel=tuple(accel), **args)


@pytest.mark.parametrize("a", [0.01, 0.05, 0.2])
def test_tracker_errors_are_the_trackers(a):
    """Kalata's steady alpha-beta biases, and their growth with the sample's age, against the
    tracker stepped on p = v t + a t^2 / 2 (relative 1e-6 after 200 samples)."""
    tr = PortTracker(0.5, 100.0)
    v0 = 0.03
    p = lambda t: v0 * t + 0.5 * a * t * t   # noqa: E731
    for k in range(200):
        tr.sample(k * T, [0.0, p(k * T), 0.0])
    t_k = 199 * T
    for age in (0.0, 0.03, L + T):
        e_p, e_v = tracker_errors(a, T, age, 0.5)
        got_p = p(t_k + age) - tr.position(t_k + age)[1]
        got_v = (v0 + a * (t_k + age)) - tr.speed[1]
        assert got_p == pytest.approx(e_p, rel=1e-6) and got_v == pytest.approx(e_v, rel=1e-6)


@pytest.mark.parametrize("v", [0.02, 0.05, 0.10])
def test_steady_lag_and_force_match_lsim(v):
    """delta = -D / (k_d + k_e), D = m_d e_a + b_d e_v + k_d e_p: the continuous loop
    m_d x'' + b_d x' + k_d x = m_d a^ + b_d v^ + k_d p^ - k_e (x - p) (ideal servo) simulated by
    scipy.signal.lsim on a port at speed v and acceleration a = v^2 / 0.1 m with the law's set
    points lagging by the tracker's errors; lag with k_e = 0 and force at k_e_max to 1e-4."""
    a = v * v / 0.1
    spec = _spec()
    case = _case(v, a, 1)
    got = follow_axis(spec, 1, case)
    e_a, e_v, e_p, _ = residual_errors(case, 1)
    t = np.linspace(0.0, 40.0, 40001)
    p = v * t + 0.5 * a * t * t
    for k_e, want in ((0.0, got.lag_m), (spec.k_e_max, got.force_n / spec.k_e_max)):
        m, b, k = spec.impedance.m_d, spec.impedance.b_d, spec.impedance.k_d
        sys_ = sig.StateSpace([[0, 1], [-(k + k_e) / m, -b / m]], [[0], [1 / m]], [[1, 0]], [[0]])
        u = m * (a - e_a) + b * (v + a * t - e_v) + k * (p - e_p) + k_e * p
        _, x, _ = sig.lsim(sys_, u, t, X0=[0.0, v])
        lag = p[-1] - x[-1]
        assert lag == pytest.approx(want, rel=1e-4)


@pytest.mark.parametrize("v", [0.02, 0.05, 0.10])
@pytest.mark.parametrize("ff", [True, False])
def test_lateral_lag_against_the_runtimes_laws(v, ff):
    """The port at speed v decelerating at a = v^2 / 0.1 m (the worse sign): the verdict takes the
    oldest age a sample reaches (latency + one period), so it bounds the simulated lag from
    above (2 %: over the last vision period the speed is up to |a| T above v), and is within
    35 % of it (the sawtooth of the samples' age, smoothed by the impedance, stays below its
    peak)."""
    a = v * v / 0.1
    spec = _spec()
    want = follow_axis(spec, 1, _case(v, a, 1, ff=ff)).lag_m
    got = lateral_lag(spec.impedance, v, -a, feedforward=ff)           # decelerating: the worse sign
    assert got <= want * 1.02 and got >= 0.65 * want, (got, want)


@pytest.mark.parametrize("v", [0.0005, 0.001, 0.0015])
def test_receding_port_against_the_design_simulation(v):
    """x without the feedforward: the design simulation (sim.single_axis, the adaptive estimator,
    ideal servo, 100 Hz) with the port receding at v from 1 s on: its contact force at 40 s
    loses no more than f_r - k_e (b_d v + k_d v / gamma2) / (k_d + k_e) predicts (the verdict: the
    estimator's lag linearised without eq. 78's gamma1 path, which shrinks it) and at least 95 %
    of the damper's share k_e b_d v / (k_d + k_e): the verdict bounds the loss from above."""
    k_e = 1.0e4
    spec = _spec("x", m_d=5.0, b_d=4640.0, k_d=2000.0, k_e=(k_e, k_e), f_r=10.0)
    want = follow_axis(spec, 0, _case(v, 0.0, 0, ff=False)).contact_min_force_n
    f_end = receding_contact_design_sim(spec.impedance, v, k_e=k_e)
    damper_only = 10.0 - k_e * spec.impedance.b_d * v / (spec.impedance.k_d + k_e)
    assert want <= f_end and (10.0 - f_end) >= 0.95 * (10.0 - damper_only), (f_end, want, damper_only)


@pytest.mark.parametrize("v", [0.01, 0.05, 0.10])
def test_receding_port_with_the_feedforward_keeps_contact(v):
    """x with the runtime's Cartesian impedance (the estimator's origin advanced at the tracked
    speed, b_d X_d'; ideal servo):
    a port speeding up smoothly (at most 5 mm/s^2) to recede at 10-100 mm/s -- the old law loses
    contact above 2 mm/s here -- keeps contact: the least force stays above a quarter of the
    verdict's steady f_min at that acceleration (the onset of the acceleration and the estimator's
    k_e~ moving with it are a transient the steady verdict does not cover: simulate-docking's),
    and 7 s at constant speed later the force is back at f_r within 0.5 N
    (D = 0 for a port at constant speed)."""
    k_e, a_max = 1.0e4, 0.005
    spec = _spec("x", m_d=5.0, b_d=4640.0, k_d=2000.0, k_e=(k_e, k_e), f_r=10.0)
    verdict = follow_axis(spec, 0, _case(v, a_max, 0))
    assert verdict.ok and not follow_axis(spec, 0, _case(v, 0.0, 0, ff=False)).ok
    f_min, f_end = receding_contact(spec.impedance, v, a_max, k_e=k_e)
    assert f_min >= 0.25 * verdict.contact_min_force_n > 0.5, (f_min, verdict.contact_min_force_n)
    assert abs(f_end - 10.0) < 0.5


def test_damping_ceiling_is_where_the_verdict_turns():
    """The closed-form largest b_d: just below it every following criterion holds, just above one fails."""
    for n, axis, f_r in ((1, "y", 0.0), (0, "x", 10.0)):
        spec = _spec(axis, f_r=f_r)
        case = _case(0.05, 0.025, n) if n else _case(0.01, 0.005, 0)
        b, what = damping_ceiling(spec, n, case)
        assert math.isfinite(b) and b > 0 and what
        assert follow_axis(spec.with_impedance(b_d=b * 0.999), n, case).ok
        assert not follow_axis(spec.with_impedance(b_d=b * 1.001), n, case).ok
