"""The undock's settings (``[plant.compliance] undock_*``, ``latch_open_timeout_s``; the
runtime's ``runtime.undock``): consistent with the force limit, the force rate, the latched
admittance and the latched port motion they must relax against.

The relaxation's arithmetic (``runtime.cartesian`` ``RELAX``): a reversal of the latched port's
triangle wave on axis i changes its speed by 2 v_i, which the relaxed damper meets with about
b_f,i 2 v_i and then forgets at the relax corner w_r: under the relaxed force F after
ln(2 b_f,i v_i / F) / w_r. That plus the hold must fit between two reversals of one axis
(2 A_i / v_i), and the timeout must allow a reversal, that decay and the hold.
"""

from __future__ import annotations

import math

from ..gainfile import GainFile
from .checks import Checks

__all__ = ["relax_time_s", "verify_undock"]


def relax_time_s(compliance) -> float:
    """The longest time [s] after a reversal of the latched port motion until the relaxed drag
    is under ``undock_relaxed_force_n`` (module docstring), over the translation axes that move.

    Examples
    --------
    >>> from umbilical_design.impedance.compliance_params import DEFAULT_COMPLIANCE as c
    >>> round(relax_time_s(c), 3)             # y: ln(2 x 800 x 0.1 / 20) / 3
    0.693
    """
    c = compliance
    worst = 0.0
    for b, v in zip(c.latched_damping, c.latched_port_speed_m_s):
        peak = 2.0 * b * v
        if peak > c.undock_relaxed_force_n:
            worst = max(worst, math.log(peak / c.undock_relaxed_force_n) / c.undock_relax_corner_rad_s)
    return worst


def reversal_interval_s(compliance) -> float:
    """The shortest time [s] between two reversals of one axis of the latched port motion
    (2 A / v; inf when nothing moves)."""
    c = compliance
    return min((2.0 * a / v for a, v in zip(c.latched_port_amplitude_m, c.latched_port_speed_m_s) if v > 0 and a > 0),
               default=math.inf)


def verify_undock(gf: GainFile, c: Checks) -> None:
    """The undock's checks (module docstring); nothing without the pin-aware runtime."""
    comp, plant = gf.plant.compliance, gf.plant
    if not comp.enabled:
        return
    lim = gf.limits.contact_force_limit_n if gf.limits is not None else plant.limits.contact_force_limit_n
    f = comp.undock_relaxed_force_n
    c.add("undock.relaxed_force", f < lim, f, lim,
          f"the latch opens with at most {f:g} N on it, below the contact-force limit {lim:g} N")
    rates = gf.rates if gf.rates is not None else plant.rates
    two = 2.0 / rates.force_hz
    c.add("undock.relaxed_hold", comp.undock_relaxed_hold_s >= two, comp.undock_relaxed_hold_s, two,
          f"relaxed for {comp.undock_relaxed_hold_s:g} s: at least two force periods ({two * 1e3:g} ms)")
    m_p = plant.docking.port_mass[:3]
    k_lo = comp.latched_stiffness_min_n_per_m
    w_res = min(math.sqrt(k_lo / (m + p)) for m, p in zip(comp.latched_mass, m_p))
    w_r = comp.undock_relax_corner_rad_s
    c.add("undock.relax_corner", w_r < w_res, w_r, w_res,
          f"the relax corner {w_r:g} rad/s is below the latched mount's resonance sqrt(k_min / (m_f + m_port)) = "
          f"{w_res:.3g} rad/s (at {k_lo:g} N/m), so the relaxed damper still damps it")
    t_relax = relax_time_s(comp) + comp.undock_relaxed_hold_s
    gap = reversal_interval_s(comp)
    c.add("undock.relaxes_between_reversals", t_relax < gap, t_relax, gap,
          f"after a reversal of the latched port motion the relaxed drag is under {f:g} N and held "
          f"{comp.undock_relaxed_hold_s:g} s within {t_relax:.3g} s, before the next reversal of that axis "
          f"({gap:.3g} s)")
    need = t_relax + (gap if math.isfinite(gap) else 0.0)
    c.add("undock.relax_timeout", comp.undock_relax_timeout_s >= need, comp.undock_relax_timeout_s, need,
          f"the relax timeout {comp.undock_relax_timeout_s:g} s allows a reversal, the decay and the hold "
          f"({need:.3g} s)")
    tick = 1.0 / rates.servo_hz
    c.add("undock.latch_open_timeout", comp.latch_open_timeout_s >= 2.0 * tick, comp.latch_open_timeout_s, 2.0 * tick,
          f"the latch has {comp.latch_open_timeout_s:g} s to report open: at least two servo ticks")
