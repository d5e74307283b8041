"""The runtime's contact, insertion and latched behaviour on plain floats:
``runtime.cartesian``'s engaged admittance, the insertion's search, the spike that stops it, and
``runtime.reference``'s slow last part of the approach -- each against a closed form."""

from __future__ import annotations

import math

import pytest

from umbilical_design.laws.impedance.adaptive import AdaptiveParams
from umbilical_design.laws.impedance.target import impedance_filter
from umbilical_design.runtime.cartesian import DOCK, FOLLOW, WITHDRAW, CartesianImpedance
from umbilical_design.runtime.reference import ReferenceGenerator, ReferenceLimits

DT = 0.01
M_F, B_F = (60.0, 60.0, 60.0), (3000.0, 800.0, 800.0)
K_D = (2000.0, 4000.0, 2000.0, 200.0, 200.0, 200.0)


def _imp(**kw) -> CartesianImpedance:
    from umbilical_design.laws.impedance.adaptive import AdaptiveEstimator

    est = AdaptiveEstimator(AdaptiveParams(gamma1=400.0, gamma2=3.4, stiffness_min=10.0, stiffness_max=1e7,
                                           contact_gate_n=0.5, freeze_out_of_contact=True),
                            k_e_initial=1e4, x_e_initial=0.048, f_r=10.0)
    filters = [impedance_filter(5.0, b, k, DT) for b, k in zip((4640.0, 4462.0, 4640.0, 464.0, 464.0, 464.0), K_D)]
    args = dict(damping=(4640.0, 4462.0, 4640.0, 464.0, 464.0, 464.0), latched=(M_F, B_F, (0.0,) * 3, 10.0),
                force_limit_n=300.0, search_speed_m_s=0.01, contact_gate_n=0.5, bore_gap_m=0.083,
                insertion_force_n=40.0)
    args.update(kw)
    return CartesianImpedance(filters, K_D, (10.0, 0, 0, 0, 0, 0), est, 1e4, 0.048, DT, **args)


def test_latched_a_steady_force_moves_the_connector_at_f_over_b_f():
    """FOLLOW: m_f x'' + b_f x' = -f; a constant f drives it at -f / b_f (1 - exp(-t b_f / m_f))."""
    imp = _imp()
    imp.start_at([1.3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0] * 6)
    f = [30.0, -40.0, 16.0, 0.0, 0.0, 0.0]
    for _ in range(100):                                   # 1 s: 13 time constants on y
        imp.step(f, 1.3, 0.0, 0.0, (0.0, 0.0, 0.0), FOLLOW, 1.45, (0.0, 0.05, 0.0))
    for i in range(3):
        t = 1.0
        expect = -f[i] / B_F[i] * (1.0 - math.exp(-t * B_F[i] / M_F[i]))
        assert imp.vc[i] == pytest.approx(expect, rel=1e-9)
    assert imp.vc[1] == pytest.approx(0.05, rel=1e-3)      # 40 N / 800 N s/m; vision's 0.05 m/s ignored


def test_a_spike_over_the_force_limit_is_no_drive():
    """The sample that stops the docking (600 N) is replaced by the last one within the limit."""
    a, b = _imp(), _imp()
    for imp in (a, b):
        imp.start_at([1.3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0] * 6)
    f, spike = [0.0, 20.0, 0.0, 0.0, 0.0, 0.0], [0.0, 600.0, 0.0, 0.0, 0.0, 0.0]
    for k in range(10):
        a.step(f, 1.3, 0.0, 0.0, (0.0, 0.0, 0.0), FOLLOW)
        b.step(spike if k == 5 else f, 1.3, 0.0, 0.0, (0.0, 0.0, 0.0), FOLLOW)
    assert b.xc == pytest.approx(a.xc, abs=1e-15) and b.vc == pytest.approx(a.vc, abs=1e-15)


def test_docking_out_of_contact_the_face_estimate_advances_at_the_insertion_speed():
    """No force (the pins in their bores): x_e~ moves on by the search speed times the time."""
    imp = _imp()
    imp.engage(1.3, [1.3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0] * 6)
    x0 = imp.x_e_estimate_m
    for _ in range(200):
        imp.step([0.0] * 6, 1.3, 0.0, 0.0, (0.0, 0.0, 0.0), DOCK, 1.45, (0.0, 0.0, 0.0))
    assert imp.x_e_estimate_m - x0 == pytest.approx(0.01 * 2.0, rel=1e-9)
    pushing = _imp()                                      # 60 N: over the insertion force, it holds
    pushing.engage(1.3, [1.3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0] * 6)
    origin = pushing.origin
    for _ in range(200):
        pushing.step([60.0, 0, 0, 0, 0, 0], 1.3, 0.0, 0.0, (0.0, 0.0, 0.0), DOCK, 1.45, (0.0, 0.0, 0.0))
    assert pushing.origin == origin
    old = _imp(search_speed_m_s=0.0)                      # the runtime before: it holds out of contact
    old.engage(1.3, [1.3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0] * 6)
    for _ in range(200):
        old.step([0.0] * 6, 1.3, 0.0, 0.0, (0.0, 0.0, 0.0), DOCK, 1.45, (0.0, 0.0, 0.0))
    assert old.x_e_estimate_m == pytest.approx(x0, abs=1e-12)


def test_docking_in_the_chamfers_follows_the_port_in_the_bores_the_pins_carry_it():
    """Pins short of the bores (gap 0.12 m > 0.083 m): with no force the lateral law settles on
    the tracked port moving at 50 mm/s, no lag (k_d's spring, X_d' fed forward); in the bores (gap
    0.05 m) the same inputs leave it at rest: only a force moves it."""
    free = _imp()
    free.engage(1.3, [1.3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0] * 6)
    for k in range(300):
        py = 0.05 * k * DT
        free.step([0.0] * 6, 1.3, py, 0.0, (0.0, 0.0, 0.0), DOCK, 1.42, (0.0, 0.05, 0.0))
    assert free.vc[1] == pytest.approx(0.05, rel=1e-3)
    # on the port: the set point held over each period lags its ramp by half a period
    assert free.xc[1] == pytest.approx(0.05 * 299 * DT + 0.5 * 0.05 * DT, abs=1e-6)
    held = _imp()
    held.engage(1.3, [1.3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0] * 6)
    for k in range(300):
        held.step([0.0] * 6, 1.3, 0.05 * k * DT, 0.0, (0.0, 0.0, 0.0), DOCK, 1.35, (0.0, 0.05, 0.0))
    assert held.xc[1] == 0.0 and held.vc[1] == 0.0


def test_withdrawing_the_pins_carry_the_connector_sideways():
    """In the bores (gap 0.05 m < 0.083 m) the force alone moves the connector sideways, not
    vision's port; x withdraws."""
    imp = _imp()
    imp.start_at([1.3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0] * 6)
    imp.withdraw(0.05)
    for _ in range(100):
        imp.step([0.0, 8.0, 0.0, 0.0, 0.0, 0.0], 1.3, 0.3, 0.0, (0.0, 0.0, 0.0), WITHDRAW, 1.35, (0.0, 0.1, 0.0))
    assert imp.vc[1] == pytest.approx(-8.0 / 800.0, rel=1e-3)      # the force alone, not vision's port
    assert imp.xc[0] < 1.3                                          # x withdraws


def test_withdrawing_with_the_pins_in_the_chamfers_follows_the_port():
    """Out of the bores (gap 0.12 m > 0.083 m: the pins' tips in the chamfers, the port free of
    them) the withdrawal's lateral law is the docking's in the chamfers: with no force it settles
    on the tracked port at its speed -- the port sprung from the bores or reversing meets a
    connector moving with it, not one coasting to rest at b_f / m_f."""
    imp = _imp()
    imp.start_at([1.3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0] * 6)
    imp.withdraw(0.05)
    for k in range(300):
        imp.step([0.0] * 6, 1.3, 0.05 * k * DT, 0.0, (0.0, 0.0, 0.0), WITHDRAW, 1.42, (0.0, 0.05, 0.0))
    assert imp.vc[1] == pytest.approx(0.05, rel=1e-3)
    assert imp.xc[1] == pytest.approx(0.05 * 299 * DT + 0.5 * 0.05 * DT, abs=1e-6)
    assert imp.xc[0] < 1.3


def _approach(limits, port_x, seconds, allowed=lambda: True):
    ref = ReferenceGenerator(limits, (1.3, 0.0, 0.0, 0.0, 0.0, 0.0))
    ref.start([1.3, 0.0, 0.0, 0.0, 0.0, 0.0])
    xs, vs = [], []
    for k in range(int(seconds / limits.servo_period_s)):
        ref.approach(k * limits.servo_period_s, list(ref.ref), [port_x, 0.0, 0.0], k * 0.04 // 0.04,
                     lambda lat, dist: allowed())
        xs.append(ref.ref[0])
        vs.append(ref.vel[0])
    return xs, vs


def test_the_approach_meets_the_pins_reach_at_rest_then_goes_on_at_the_insertion_speed():
    """The quintic ends where the pins' tips are two contact windows short of the port's face; from
    there x moves at the insertion speed (reached within the acceleration limit), never faster."""
    lim = ReferenceLimits(0.002, (0.1,) * 6, (0.5,) * 6, (4e-4,) * 6, 0.1, 0.5, 0.002, 0.002,
                          pin_reach_m=0.097, contact_window_m=0.02, insertion_speed_m_s=0.01)
    port = 1.6
    near = port - 0.097 - 2 * 0.02
    xs, vs = _approach(lim, port, 6.0)
    k_near = next(k for k, x in enumerate(xs) if x >= near - 0.002)
    assert max(vs[:k_near]) > 0.05                         # fast before
    assert max(vs[k_near + 50:]) <= 0.01 + 1e-12 and vs[-1] == pytest.approx(0.01)
    assert xs[-1] - xs[-501] == pytest.approx(0.01 * 1.0, rel=1e-6)


def test_the_creep_stops_while_the_lateral_error_is_too_large():
    lim = ReferenceLimits(0.002, (0.1,) * 6, (0.5,) * 6, (4e-4,) * 6, 0.1, 0.5, 0.002, 0.002,
                          pin_reach_m=0.097, contact_window_m=0.02, insertion_speed_m_s=0.01)
    xs, vs = _approach(lim, 1.3 + 0.1, 1.0, allowed=lambda: False)   # already within the pins' reach
    assert max(vs) == 0.0 and xs[-1] == 1.3
