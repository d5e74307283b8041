"""The force loop closed around the plate's residual (dynamics.plate_loop, check-gains'
coupled.plate_loop): the lifted plant's frequency response against an aliasing sum of the
servo-rate blocks built with python-control, the closed loop's spectral radius against a
tick-by-tick simulation of the linear loop through the runtime's own filter classes
(ModelRates, the impedance step, the reference's follow), and the verdict on the shipped rig,
without its accelerometer, and with the old rotational impedance."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from umbilical_design.design.coupled.plate_loop import Impedance, lifted_plant, plate_loop_at, reference_response
from umbilical_design.design.coupled.plate_residual import residual_wrench_map
from umbilical_design.design.coupled.sampled import runtime_sampling
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.laws.impedance.plate_inertia import ModelRates, anti_alias_poles
from umbilical_design.laws.impedance.target import impedance_drive, impedance_filter, impedance_step
from umbilical_design.verify.coupled import coupled_model
from umbilical_design.verify.plate_loop import PLATE_LOOP_MARGIN, plate_loop_checks, plate_loop_impedances


@pytest.fixture(scope="module")
def rig():
    gf = load_gainfile("examples/gains.toml")
    h, s = gf.hydraulic, gf.plant.sensors
    observer, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, gf.plant, h.observer_pole)
    re, im = anti_alias_poles(s.force_filter_hz)
    return SimpleNamespace(gf=gf, cm=coupled_model(gf), observer=observer, dt=dt,
                           aa=ModelRates(re, im, dt).sections,
                           model=ModelRates((*h.poles_re, *re), (*h.poles_im, *im), dt).sections,
                           period=int(round(gf.rates.servo_hz / gf.rates.force_hz)),
                           latency=int(round(s.force_latency_s / dt)))


def _sections_tf(sections, dt):
    import control

    out = control.tf([1.0], [1.0], dt)
    for b0, b1, b2, a0, a1, a2 in sections:
        if a2 == 0.0 and b2 == 0.0 and b1 == 0.0:      # the first-order form: b0 (1 + z^-1)
            out = out * control.tf([b0, b0], [a0, a1], dt)
        else:
            out = out * control.tf([b0, b1, b2], [a0, a1, a2], dt)
    return out


def test_lifted_plant_is_the_aliasing_sum_of_the_servo_rate_blocks(rig):
    """P(e^jW) of the lifted plant equals (1/N) sum_k H(e^j th_k) Hold(e^j th_k), th_k = (W + 2 pi
    k) / N, with H the servo-rate chain built independently from python-control blocks: the
    reference's first-order follow, the coupled loop (control.ss), the low-pass and the latency
    on the true path, the model (its Tustin sections, differenced twice, one tick late) -- to
    1e-6, on x without the accelerometer and on pitch with it, at a tilted pose."""
    import control

    cm, dt, n = rig.cm, rig.dt, rig.period
    pose = cm.stewart.home + np.array([0.03, 0.05, -0.05, 0.03, -0.02, 0.04])
    phi, b, c = reference_response(cm, pose, rig.observer, dt)
    f = 1.0 / n
    ref = control.tf([f, 0.0], [1.0, -(1.0 - f)], dt)                 # r_m = (1 - f) r_{m-1} + f v_m
    diff = control.tf([1.0, -1.0], [dt, 0.0], dt)                     # (1 - z^-1) / dt
    hold = control.tf([1.0] * n, [1.0] + [0.0] * (n - 1), dt)         # sum_{m < N} z^-m
    latency = control.tf([1.0], [1.0] + [0.0] * rig.latency, dt)
    model = _sections_tf(rig.model, dt) * diff * diff * control.tf([1.0], [1.0, 0.0], dt)
    omega = np.array([0.3, 1.1, 2.0, 2.9])
    zz = np.exp(1j * (omega[:, None] + 2.0 * np.pi * np.arange(n)[None]) / n).ravel()

    def ev(sys):
        return np.asarray(sys(zz), dtype=complex).reshape(len(omega), n)

    for axis, measured in ((0, False), (4, True)):
        w = residual_wrench_map(rig.gf.plant.body, pose, measured_force=measured)
        true = control.ss(phi, b[:, axis:axis + 1], (w[axis] @ c)[None], 0.0, dt)
        h = (ev(true) * ev(_sections_tf(rig.aa, dt)) * ev(latency) - w[axis, axis] * ev(model)) * ev(ref * hold)
        expect = h.mean(axis=1)
        pf, gf, cf = lifted_plant(phi, b[:, axis], c, w[axis], float(w[axis, axis]), aa_sections=rig.aa,
                                  model_sections=rig.model, latency_ticks=rig.latency, force_period=n, dt_s=dt)
        got = np.array([cf @ np.linalg.solve(np.exp(1j * om) * np.eye(len(gf)) - pf, gf) for om in omega])
        assert np.max(np.abs(got - expect)) <= 1e-6 * np.max(np.abs(expect)), (got, expect)


def _simulate(rig, pose, axis, imp: Impedance, measured: bool, ticks: int):
    """The linear loop tick by tick as the runtime and the simulated plate run it: the plate's
    low-pass (ModelRates) on the true residual every servo tick, sampled every period, arriving
    ``latency`` ticks later; the model (ModelRates on the reference's difference, its
    acceleration as PlateCompensation keeps it: updated after the compensation used it); the
    impedance step (impedance_filter/impedance_step on -f) and the reference's follow."""
    cm, dt = rig.cm, rig.dt
    phi, b, c = reference_response(cm, pose, rig.observer, dt)
    w = residual_wrench_map(rig.gf.plant.body, pose, measured_force=measured)
    re, im = anti_alias_poles(rig.gf.plant.sensors.force_filter_hz)
    h = rig.gf.hydraulic
    plate = ModelRates(re, im, dt)
    model = ModelRates((*h.poles_re, *re), (*h.poles_im, *im), dt)
    flt = impedance_filter(imp.mass, imp.damping, imp.stiffness, rig.period * dt)
    zs, ref, ref_prev = np.zeros(phi.shape[0]), 0.0, 0.0
    xc, vc = 1e-6, 0.0                       # a 1 um kick of the impedance's state
    queue, frac = [], 1.0 / rig.period
    norms = []
    for k in range(ticks):
        true = float(w[axis] @ (c @ zs))
        y = plate.update([true, 0, 0, 0, 0, 0])[0]
        if k % rig.period == 0:
            queue.append((k + rig.latency, y))
        if queue and queue[0][0] <= k:
            _, sample = queue.pop(0)
            f = sample - w[axis, axis] * model.accelerations[0]
            xc, vc = impedance_step(flt, xc, vc, impedance_drive(imp.stiffness, 0.0, 0.0, f))
            norms.append(math.hypot(xc, vc * rig.period * dt))
        ref = ref + (xc - ref) * frac
        model.update([(ref - ref_prev) / dt, 0, 0, 0, 0, 0])
        ref_prev = ref
        zs = phi @ zs + b[:, axis] * ref
    return np.array(norms)


@pytest.mark.parametrize("axis, measured, imp", [
    (0, False, "docking"),            # x without the accelerometer: unstable
    (4, True, "docking"),             # pitch with it (m_d 20 kg m^2): stable
])
def test_spectral_radius_matches_the_simulated_loop(rig, axis, measured, imp):
    """The verdict's closed-loop spectral radius against the growth (or decay) per force period
    of the simulated loop's state over its last 2 s (0.2 %), and its sign of stability."""
    pose = rig.cm.stewart.home
    imps = plate_loop_impedances(rig.gf, rig.period * rig.dt)
    one = next(i for i in imps[axis] if i.name == imp)
    res = plate_loop_at(rig.cm, pose, rig.observer, rig.dt, imps, measured_force=measured, aa_sections=rig.aa,
                        model_sections=rig.model, latency_ticks=rig.latency, force_period=rig.period)
    loop = next(lp for lp in res.loops if lp.axis == axis and lp.impedance == imp)
    norms = _simulate(rig, pose, axis, one, measured, 4000 if loop.radius > 1 else 2500)
    k, win = 200, 50                     # the envelope: the largest over half a second (it oscillates)
    growth = (np.max(norms[-win:]) / np.max(norms[-win - k:-k])) ** (1.0 / k)
    assert growth == pytest.approx(loop.radius, rel=2e-3)
    assert (loop.radius > 1.0) == (not measured)
    if loop.radius > 1.0:
        assert loop.peak_gain > 1.0              # small gain fails where the loop is unstable


def test_shipped_rig_passes_and_fails_without_its_accelerometer_or_with_the_old_rotations(rig):
    """coupled.plate_loop: the shipped file holds with the required margin; the same file with
    front_accelerometer = false (the measured failure: every docking on the plate stopped) is
    unstable and the message names the axis; with the rotations' m_d 0.5 kg m^2 (b_d 464, the
    previous design) the pitch margin falls under the requirement."""
    gf = rig.gf
    ok = plate_loop_checks(gf)[0]
    assert ok.name == "coupled.plate_loop" and ok.ok and ok.value >= PLATE_LOOP_MARGIN, ok.message
    plant = gf.plant.__class__(**{**gf.plant.__dict__})
    sensors = gf.plant.sensors.__class__(**{**gf.plant.sensors.__dict__, "front_accelerometer": False})
    object.__setattr__(plant, "sensors", sensors)
    bare = SimpleNamespace(plant=plant, hydraulic=gf.hydraulic, impedance=gf.impedance)
    bad = plate_loop_checks(bare)[0]
    assert not bad.ok and "UNSTABLE" in bad.message and bad.value > 1.0, bad.message
    assert any(f"UNSTABLE: {a} " in bad.message for a in ("x", "y", "z")), bad.message
    imp = gf.impedance
    old = imp.__class__(**{**imp.__dict__, "mass": (*imp.mass[:3], 0.5, 0.5, 0.5),
                           "damping": (*imp.damping[:3], 464.0, 464.0, 464.0)})
    soft = plate_loop_checks(SimpleNamespace(plant=gf.plant, hydraulic=gf.hydraulic, impedance=old))[0]
    assert not soft.ok and soft.value < PLATE_LOOP_MARGIN and "pitch" in soft.message, soft.message
    assert " Hz " in soft.message
