"""The coupled proof's decay-rate bound (``design.coupled.decay``) against closed forms, and the
gate refusing a loop whose slowest mode is a slow real pole the damping criterion reads as 1."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from umbilical_design.design.coupled.decay import decay_rate, required_decay_rate_rad_s, sampled_decay_rate
from umbilical_design.design.coupled.sampled import _result
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.numerics.zoh import zoh
from umbilical_design.plant.file import load_plant

from tests.conftest import REPO


def test_a_sampled_first_order_loop_decays_at_minus_ln_z_over_t():
    """x' = -a x + b u, u = -k x held over T: x_{k+1} = (e^{-aT} - (1 - e^{-aT}) b k / a) x_k."""
    a, b, k, dt = 3.0, 2.0, 5.0, 0.002
    phi, gam = zoh(np.array([[-a]]), np.array([[b]]), dt)
    z = phi[0, 0] - gam[0, 0] * k
    closed = math.exp(-a * dt) - (1.0 - math.exp(-a * dt)) * b * k / a
    assert z == pytest.approx(closed, rel=1e-12)
    # the continuous equivalent of the sampled pole: -ln z / T (-> a + b k as T -> 0)
    assert sampled_decay_rate(np.array([z]), dt) == pytest.approx(-math.log(closed) / dt, rel=1e-12)
    assert sampled_decay_rate(np.array([z]), dt) == pytest.approx(a + b * k, rel=0.02)


def test_a_second_order_pair_decays_at_zeta_omega_continuous_and_sampled():
    zeta, w, dt = 0.2, 80.0, 0.002
    s = -zeta * w + 1j * w * math.sqrt(1.0 - zeta**2)
    poles = np.array([s, s.conjugate(), -500.0])
    assert decay_rate(poles) == pytest.approx(zeta * w, rel=1e-12)
    z = np.exp(poles * dt)                          # the sampled pair: |z| = e^{-zeta w T}
    assert sampled_decay_rate(z, dt) == pytest.approx(zeta * w, rel=1e-12)
    loop = _result(z, dt)                           # the sampled loop's record agrees with its s-poles
    assert loop.decay_rate_rad_s == pytest.approx(float(np.min(-loop.s_poles.real)), rel=1e-12)


def test_growing_deadbeat_and_empty_poles():
    assert decay_rate(np.array([0.5 + 2j, -1.0])) == pytest.approx(-0.5)
    assert sampled_decay_rate(np.array([1.01, 0.3]), 0.002) == pytest.approx(-math.log(1.01) / 0.002)
    assert sampled_decay_rate(np.array([0.0, 0.0]), 0.002) == math.inf
    assert decay_rate(np.array([])) == math.inf


def test_the_requirement_is_the_watchdogs_averaging_time():
    plant = load_plant(None).plant
    assert required_decay_rate_rad_s(plant) == pytest.approx(1.0 / plant.runtime.watchdog_s, rel=1e-15)
    assert required_decay_rate_rad_s(plant) == pytest.approx(4.0)       # the shipped 0.25 s


def _checks(gf, pole):
    from umbilical_design.verify import coupled

    h = dataclasses.replace(gf.hydraulic, observer_pole=pole)
    return {c.name: c for c in coupled.coupled_checks(dataclasses.replace(gf, sections={**gf.sections, "hydraulic": h}))}


def test_the_shipped_file_decays_at_the_slowest_pole_of_its_records():
    """The check's value is the least of every pose's continuous -max Re(s) and sampled
    -ln(spectral radius) / T, recomputed here from the records."""
    from umbilical_design.design.coupled.workspace import prove_workspace

    gf = load_gainfile(REPO / "examples" / "gains.toml")
    h, p = gf.hydraulic, gf.plant
    res = prove_workspace(p, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=h.decoupling,
                          omega_h_rad_s=h.omega_h_rad_s, zeta_h=h.zeta_h, k_sh=h.k_sh, observer_pole=h.observer_pole)
    dt = 1.0 / p.rates.servo_hz
    direct = min(min(-r.max_real_part_rad_s, -math.log(r.sampled_radius) / dt) for r in res.records)
    c = _checks(gf, h.observer_pole)["coupled.decay_rate"]
    assert c.ok and c.value == pytest.approx(direct, rel=1e-12) and c.limit == pytest.approx(4.0)
    assert 12.0 < c.value < 17.0                    # 14.4 rad/s: a 70 ms time constant


def test_a_slow_real_pole_passes_the_damping_and_is_refused_by_the_decay_bound():
    """The shipped gains with the leg observer's pole at 0.685 (0.65 shipped): the least damping
    still reads 0.168 (>= 0.15) but a real pole decays at 2.2 rad/s (a 0.46 s time constant; at
    0.69 it is unstable): coupled.decay_rate refuses the file, naming the slow pole."""
    gf = load_gainfile(REPO / "examples" / "gains.toml")
    checks = _checks(gf, 0.685)
    damping, decay = checks["coupled.damping"], checks["coupled.decay_rate"]
    assert damping.ok and damping.value == pytest.approx(0.168, abs=0.002)
    assert not decay.ok and decay.value == pytest.approx(2.17, abs=0.05) and "too slow" in decay.message
    unstable = _checks(gf, 0.69)["coupled.decay_rate"]
    assert not unstable.ok and unstable.value < 0 and "UNSTABLE" in unstable.message
