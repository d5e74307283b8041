"""The PID valve command u = C/(1 + C G) r against python-control."""

from __future__ import annotations

import control
import numpy as np

from umbilical_design.design.servo.pid import ziegler_nichols_pid
from umbilical_design.design.servo.flow_gain import placed_servo_model


def test_command_step_matches_python_control(plant):
    s = placed_servo_model(plant)
    p = ziegler_nichols_pid(s)
    t = np.linspace(0.0, 0.05, 501)
    nc, dc = p.controller_tf()
    ng, dg = s.transfer_coefficients()
    ref = control.step_response(control.feedback(control.tf(nc, dc), control.tf(ng, dg)), t).outputs
    got = p.command_step(s, t)
    # u(0+) = C(inf) = kp + kd/tf (the derivative's high-frequency gain); then exact partial fractions
    assert got[0] == np.float64(got[0]) and abs(got[0] - (p.kp + p.kd / p.tf_s)) < 1e-9 * abs(got[0])
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9 * np.max(np.abs(ref)))
