"""The admittance_controller's tick per axis: the damping ratio against its closed form, the
transition matrix against a direct tick-by-tick simulation of the same update written here
from the controller's code, the closed-form stability boundary, convergence to the
continuous-time contact verdict, and the lowest passing rate as the boundary."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.app.export import ros2_discrete as rd
from umbilical_design.app.export.ros2_admittance import AxisColumns, ExportRefused, damping_ratios
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.design.impedance.stability import contact_min_ideal

from tests.conftest import REPO

SHIPPED = REPO / "examples" / "gains.toml"


def direct_ticks(axis: rd.ConsumerAxis, port: rd.Port, h: float, refs: list[float]) -> list[float]:
    """The measured penetration q_k at each tick, simulating the controller's update as written
    (AdmittanceRule::update / calculate_admittance_rule) with an ideal position servo: the pose
    measured at a tick is the previous tick's command. The connector rests on the port (q = 0)
    with the reference there before the first tick."""
    m, k = axis.mass, axis.stiffness
    d = axis.damping_ratio * 2 * math.sqrt(m * k)
    joint_pos = joint_vel = 0.0
    wrench = 0.0                              # the smoothed wrench, reset to zero
    command = 0.0                             # where the servo is
    history = [0.0, 0.0]                      # previous measured poses, newest first
    out = []
    for ref in refs:
        measured = command
        p, p1, p2 = measured, history[0], history[1]
        raw = -(port.stiffness * p + port.damping * (p - p1) / h + port.mass * (p - 2 * p1 + p2) / (h * h))
        wrench = axis.filter_coefficient * raw + (1 - axis.filter_coefficient) * wrench
        x = measured - ref                    # admittance offset: the measured pose from the reference
        acc = (wrench - d * joint_vel - k * x) / m
        acc -= axis.joint_damping * joint_vel
        joint_vel += acc * h
        joint_pos += joint_vel * h
        command = ref + joint_pos
        history = [measured, history[0]]
        out.append(measured)
    return out


def matrix_ticks(axis, port, h, refs):
    A, B = rd.transition(axis, h, port)
    s = np.zeros(6)
    out = []
    for r in refs:
        out.append(s[0] + s[5])              # q_k = x_k + r_k-1
        s = A @ s + B * r
    return out


@pytest.mark.parametrize("axis,port,h", [
    (rd.ConsumerAxis(mass=5.0, damping_ratio=23.2, stiffness=2000.0), rd.Port(stiffness=1e5), 1e-3),
    (rd.ConsumerAxis(mass=2.0, damping_ratio=0.7, stiffness=500.0, joint_damping=3.0, filter_coefficient=0.3),
     rd.Port(stiffness=4e3, damping=40.0, mass=0.5), 2e-3),
    (rd.ConsumerAxis(mass=20.0, damping_ratio=8.4, stiffness=200.0, filter_coefficient=0.05), rd.Port(), 1e-2),
])
def test_the_transition_matrix_is_the_controllers_update(axis, port, h):
    rng = np.random.default_rng(3)
    refs = list(np.concatenate([np.full(50, 0.01), 0.01 + 1e-3 * rng.standard_normal(150)]))
    direct = np.array(direct_ticks(axis, port, h, refs))
    ours = np.array(matrix_ticks(axis, port, h, refs))
    scale = np.max(np.abs(direct))
    assert scale > 0
    np.testing.assert_allclose(ours, direct, rtol=0, atol=1e-10 * scale)


def test_the_least_penetration_is_the_direct_simulations():
    axis = rd.ConsumerAxis(mass=2.0, damping_ratio=1.5, stiffness=500.0, filter_coefficient=0.5)
    port = rd.Port(stiffness=2e4, damping=10.0)
    h = 1e-3
    least, ticks = rd.step_penetration(axis, h, port)
    q = direct_ticks(axis, port, h, [1.0] * (ticks + 1))[1:]          # the ticks after the step
    assert ticks > 100
    assert least == pytest.approx(min(q), abs=1e-12)
    assert least < 0.0                                                  # this one loses contact


def test_the_damping_ratio_is_the_closed_form_and_the_controller_rebuilds_b_d():
    cols = AxisColumns((4.0, 5.0, 5.0, 20.0, 20.0, 20.0), (12.0, 4639.6, 10.0, 1066.3, 1.0, 0.0),
                       (9.0, 2000.0, 1.0, 200.0, 200.0, 200.0), (1e5,) * 6, (0.0,) * 6, (0.0,) * 6, (0.0,) * 6)
    z = damping_ratios(cols)
    assert z[0] == pytest.approx(1.0, rel=1e-15)                        # 12 / (2 sqrt(4 9)) = 1
    assert z[5] == 0.0
    for n in range(6):
        rebuilt = rd.ConsumerAxis(mass=cols.mass[n], damping_ratio=z[n], stiffness=cols.stiffness[n]).damping
        assert rebuilt == pytest.approx(cols.damping[n], rel=1e-14)
    imp = load_gainfile(SHIPPED).impedance
    np.testing.assert_allclose(damping_ratios(AxisColumns.from_section(imp)), imp.zeta_d, rtol=1e-14)


def test_zero_stiffness_on_a_selected_axis_is_refused_naming_the_axis():
    cols = AxisColumns((5.0,) * 6, (100.0,) * 6, (2000.0, 2000.0, 2000.0, 200.0, 0.0, 200.0),
                       (1e5,) * 6, (0.0,) * 6, (0.0,) * 6, (0.0,) * 6)
    with pytest.raises(ExportRefused, match=r"axis pitch = 0 N m/rad.*k_d > 0"):
        damping_ratios(cols)
    assert damping_ratios(cols, selected=(True, True, True, True, False, True))[4] == 0.0


@pytest.mark.parametrize("k_e", [0.0, 1e5])
def test_the_closed_form_stability_boundary(k_e):
    axis = rd.ConsumerAxis(mass=5.0, damping_ratio=4639.6 / (2 * math.sqrt(5 * 2000.0)), stiffness=2000.0)
    f = rd.closed_form_stable_rate_hz(axis, k_e)
    port = rd.Port(stiffness=k_e)
    above = rd.spectral_radius(rd.transition(axis, 1 / (f * (1 + 1e-6)), port)[0])
    below = rd.spectral_radius(rd.transition(axis, 1 / (f * (1 - 1e-6)), port)[0])
    assert above < 1.0 < below


def test_the_contact_verdict_converges_to_the_continuous_one():
    """First order in the period: halving it halves the error (within 15 %)."""
    axis = rd.ConsumerAxis(mass=1.0, damping_ratio=3.0, stiffness=100.0)
    port = rd.Port(stiffness=1e4)
    cont = float(contact_min_ideal(1.0, axis.damping, 100.0, 1e4))
    err = [abs(rd.step_penetration(axis, 1 / f, port)[0] - cont) for f in (2e4, 4e4)]
    assert err[1] < 5e-3
    assert err[0] / err[1] == pytest.approx(2.0, rel=0.15)


def shipped_axes():
    imp = load_gainfile(SHIPPED).impedance
    cols = AxisColumns.from_section(imp)
    z = damping_ratios(cols)
    return {n: (rd.ConsumerAxis(mass=cols.mass[i], damping_ratio=z[i], stiffness=cols.stiffness[i]),
                rd.Port(stiffness=cols.stiffness_max[i])) for i, n in enumerate("xyz")}


def test_the_lowest_passing_rate_is_the_boundary():
    axes = shipped_axes()
    low = rd.lowest_passing_rate(axes)
    assert low is not None
    assert rd.passes(axes, low) and rd.passes(axes, low + 1)
    assert not rd.passes(axes, low - 1)
    # on the shipped file the stability boundary at the stiffest port binds: x's, in closed form
    assert low == math.ceil(rd.closed_form_stable_rate_hz(*[(a, p.stiffness) for a, p in [axes["x"]]][0]))


def test_a_contact_loss_before_instability_sets_the_lowest_rate():
    """With heavy force smoothing the tick loses contact at rates where it is still stable."""
    axis = rd.ConsumerAxis(mass=5.0, damping_ratio=23.2, stiffness=2000.0, filter_coefficient=0.05)
    port = rd.Port(stiffness=1e5)
    axes = {"x": (axis, port)}
    low = rd.lowest_passing_rate(axes)
    assert low is not None
    just_below = rd.check_axis_rate("x", axis, port, low - 1)
    assert rd.passes(axes, low) and not just_below.ok
    assert just_below.contact_stable and just_below.contact_min < -rd.CONTACT_TOLERANCE
