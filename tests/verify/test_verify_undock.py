"""check-gains' undock checks (``verify.undock``): each fails on a setting that breaks it, with
the value and the limit it names; the shipped file passes them."""

from __future__ import annotations

import dataclasses
import math

import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.verify.checks import Checks
from umbilical_design.verify.undock import relax_time_s, release_strike_n, reversal_interval_s, verify_undock

from tests.conftest import REPO


@pytest.fixture(scope="module")
def gains():
    return load_gainfile(REPO / "examples" / "gains.toml")


def _checks(gains, **changes):
    p = gains.plant
    gf = dataclasses.replace(gains, plant=dataclasses.replace(p, compliance=dataclasses.replace(p.compliance, **changes)))
    c = Checks()
    verify_undock(gf, c)
    return {ch.name: ch for ch in c.items}


def test_the_shipped_file_passes_every_undock_check(gains):
    checks = _checks(gains)
    assert set(checks) == {"undock.relaxed_force", "undock.release_strike", "undock.withdraw_speed",
                           "undock.relaxed_hold", "undock.relax_corner", "undock.relaxes_between_reversals",
                           "undock.relax_timeout", "undock.latch_open_timeout"}
    assert all(ch.ok for ch in checks.values()), [ch.message for ch in checks.values() if not ch.ok]


@pytest.mark.parametrize("change, name", [
    (dict(undock_relaxed_force_n=300.0), "undock.relaxed_force"),          # = the contact-force limit
    (dict(undock_relaxed_hold_s=0.01), "undock.relaxed_hold"),             # one force period
    (dict(undock_relax_corner_rad_s=8.0), "undock.relax_corner"),          # above sqrt(4e3 / 80) = 7.07
    (dict(undock_relax_corner_rad_s=0.5), "undock.relaxes_between_reversals"),   # ln(16) / 0.5 = 5.5 s > 2 s
    (dict(undock_relax_timeout_s=2.0), "undock.relax_timeout"),            # < 2 + 0.92 + 0.2 s
    (dict(undock_relaxed_force_n=25.0), "undock.release_strike"),          # 331 N at 4e3 N/m: over 300 N
    (dict(withdraw_speed_m_s=0.3), "undock.withdraw_speed"),               # over the reference's 0.2 m/s
    (dict(latch_open_timeout_s=0.003), "undock.latch_open_timeout"),       # < two 2 ms ticks
])
def test_a_setting_that_breaks_a_check_fails_it(gains, change, name):
    checks = _checks(gains, **change)
    assert not checks[name].ok, checks[name].message
    assert checks["undock.relaxed_force"].ok or name == "undock.relaxed_force"


def test_the_release_strike_against_a_hand_computed_case(gains):
    """10 N released on the 1e4 N/m mount: 1 mm of deflection, the whole 1 mm of clearance (2 x
    0.5 mm) crossed: v^2 = (4 x 0.0005 / 20) (10 - 0.0005 x 1e4) = 5e-4, v = 22.4 mm/s, met with
    v (sqrt(1e6 x 20) + 2000) = 144.7 N and no mount force left (1 mm - 1 mm); the strike grows as
    the mount softens; a load the clearance holds strikes nothing beyond itself."""
    p = gains.plant
    v = math.sqrt(4 * 0.0005 / 20.0 * (10.0 - 0.0005 * 1e4))
    assert release_strike_n(10.0, p, 1e4) == pytest.approx(v * (math.sqrt(1e6 * 20.0) + 2000.0), rel=1e-12)
    assert release_strike_n(10.0, p, 4e3) > release_strike_n(10.0, p, 1e4) > release_strike_n(10.0, p, 1.5e4)
    assert release_strike_n(4.0, p, 1e4) == 4.0


def test_the_relax_arithmetic_against_its_closed_form(gains):
    """y: a reversal of 100 mm/s costs 2 b_f v = 160 N, under 10 N after ln(16) / 3 s; the
    reversals come every 2 A / v = 2 s (y), 2.5 s (z). Only the lateral axes count (the runtime
    judges the lateral force): x's drag at 3000 N s/m would take ln(6) / 3 s, and its reversals
    alone (every 1 s at +-10 mm and 20 mm/s) set no interval."""
    c = gains.plant.compliance
    assert relax_time_s(c) == pytest.approx(math.log(2 * 800.0 * 0.1 / 10.0) / 3.0, rel=1e-12)
    assert reversal_interval_s(c) == pytest.approx(2.0, rel=1e-12)
    fast_x = dataclasses.replace(c, latched_port_speed_m_s=(0.02, 0.1, 0.08), latched_damping=(3.0e4, 800.0, 800.0))
    assert relax_time_s(fast_x) == relax_time_s(c) and reversal_interval_s(fast_x) == reversal_interval_s(c)
