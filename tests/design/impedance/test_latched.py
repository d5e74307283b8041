"""The engaged admittance's verdicts (``impedance.latched``) against closed forms and against a
second method (python-control's block algebra and its own time response)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from umbilical_design.design.impedance import latched as L
from umbilical_design.design.impedance.check import hydraulic_servo
from umbilical_design.design.impedance.stability import ServoTF
from umbilical_design.plant.file import default_plant

IDEAL = ServoTF(np.array([1.0]), np.array([1.0]))


@pytest.fixture(scope="module")
def plant():
    return default_plant()


@pytest.fixture(scope="module")
def servo(plant):
    return hydraulic_servo(plant, None)[0]


def test_constant_speed_costs_b_f_v(servo):
    """Final value: F/B'(0) = -Z(0) = -b_f, whatever the servo, the port and the washout."""
    for b_f, b_h in ((800.0, 0.0), (300.0, 2000.0)):
        num, den = L.latched_force_tf(servo, 60.0, b_f, b_h, 10.0, 20.0, 180.0, 1e4, 0.015)
        assert num[-1] / den[-1] == pytest.approx(-b_f, rel=1e-9)


def test_reversal_against_the_closed_form_of_two_masses_on_the_mount():
    """Ideal servo, no delay, no damping anywhere: a speed step dv of the rocket rings the mount
    against m_f + m_p; the force on the connector peaks at dv m_f sqrt(k / (m_f + m_p)). The
    triangle's first 0.8 period holds the start (a step v) and the reversal (a step -2v) of the
    same undamped ring, so its peak lies between 2 and 3 such steps' amplitude."""
    m_f, m_p, k, v = 60.0, 20.0, 1e4, 0.05
    num, den = L.latched_force_tf(IDEAL, m_f, 0.0, 0.0, 10.0, m_p, 0.0, k, 1e-9)
    one = v * m_f * math.sqrt(k / (m_f + m_p))
    peak = L._peak_force(num, den, 0.1, v, dt=2e-4)
    assert 2.0 * one * 0.98 <= peak <= 3.0 * one * 1.02


def test_peak_force_against_python_control(servo):
    """The same loop built from blocks with python-control (feedback of the servo, the Pade
    delay, the port and the admittance) and its own forced response: the peaks agree to 1 %."""
    import control

    m_f, b_f, m_p, b_m, k, T = 60.0, 800.0, 20.0, 180.0, 1e4, 0.015
    s = control.tf("s")
    g = control.tf(servo.num, servo.den)
    pn, pd = control.pade(T, 2)
    delay = control.tf(pn, pd)
    env = m_p * s * s + b_m * s + k
    loop = g * delay * env / (s * (m_f * s + b_f))
    f_per_bdot = -(b_m + k / s) * control.feedback(1, loop)
    amp, v = 0.1, 0.1
    t = np.arange(0.0, 0.8 * 4.0 * amp / v, 1e-3)
    bdot = np.diff(np.concatenate(([0.0], L.triangle(t + 1e-3, amp, v)))) / 1e-3
    resp = control.forced_response(control.ss(control.minreal(f_per_bdot, verbose=False)), t, bdot)
    ours = L._peak_force(*L.latched_force_tf(servo, m_f, b_f, 0.0, 10.0, m_p, b_m, k, T), amp, v, dt=1e-3)
    assert ours == pytest.approx(float(np.max(np.abs(resp.outputs))), rel=0.01)


def test_stability_margin_is_the_closed_loops_slowest_pole(servo):
    """The margin is -max Re of the poles of 1 + G e Z_env / (s Z) (python-control's poles)."""
    import control

    m_f, b_f, m_p, b_m, k, T = 60.0, 800.0, 20.0, 180.0, 2.5e4, 0.015
    num, den = L.latched_force_tf(servo, m_f, b_f, 0.0, 10.0, m_p, b_m, k, T)
    s = control.tf("s")
    pn, pd = control.pade(T, 2)
    loop = control.tf(servo.num, servo.den) * control.tf(pn, pd) * (m_p * s * s + b_m * s + k) / (s * (m_f * s + b_f))
    poles = control.poles(control.feedback(1, loop))
    assert float(np.max(np.roots(den).real)) == pytest.approx(float(np.max(poles.real)), rel=1e-6)


def test_the_shipped_rig_follows_latched_within_the_limit(plant, servo):
    verdicts = L.latched_verdicts(plant, servo)
    assert [v.spec.axis for v in verdicts] == ["x", "y", "z"]
    assert all(v.ok and v.stable for v in verdicts)
    y = verdicts[1]
    assert y.spec.speed == pytest.approx(0.1) and y.peak_force_n <= plant.limits.contact_force_limit_n
    assert y.steady_force_n == pytest.approx(y.spec.b_f * 0.1)
    assert y.peak_force_n > y.steady_force_n            # the reversals cost more than the speed


def test_a_light_admittance_is_refused_at_the_hard_seat(plant, servo):
    """40 kg, 400 N s/m laterally over the docking environment's 1e5 N/m: unstable, named."""
    c = replace(plant.compliance, latched_mass=(40.0, 40.0, 40.0), latched_damping=(400.0, 400.0, 400.0),
                latched_stiffness_min_n_per_m=1e3, latched_stiffness_max_n_per_m=1e5)
    verdicts = L.latched_verdicts(replace(plant, compliance=c), servo)
    assert not verdicts[1].ok and "unstable" in verdicts[1].failures[0] and "k = 1e+05" in verdicts[1].failures[0]


def test_a_stiff_damper_is_refused_for_the_force(plant, servo):
    """b_f = 4000 N s/m at 100 mm/s: 400 N at constant speed alone, over the 300 N limit."""
    c = replace(plant.compliance, latched_damping=(3000.0, 4000.0, 800.0))
    v = L.latched_verdicts(replace(plant, compliance=c), servo)[1]
    assert v.stable and not v.ok and v.peak_force_n >= 400.0 * (1 - 1e-6) and "300 N" in v.failures[0]
