"""The undock's settings (``[plant.compliance] undock_*``, ``latch_open_timeout_s``; the
runtime's ``runtime.undock``): consistent with the force limit, the force rate, the latched
admittance and the latched port motion they must relax against.

The relaxation's arithmetic (``runtime.cartesian`` ``RELAX``): a reversal of the latched port's
triangle wave on axis i changes its speed by 2 v_i, which the relaxed damper meets with about
b_f,i 2 v_i and then forgets at the relax corner w_r: under the relaxed force F after
ln(2 b_f,i v_i / F) / w_r. That plus the hold must fit between two reversals of one axis
(2 A_i / v_i), and the timeout must allow a reversal, that decay and the hold.

What the latch may release (:func:`release_strike_n`): the relaxed force F still holds the port's
mount deflected by F / k; opened, the port springs back across the pins' bore clearance c and
strikes a pin. From rest at the deflection, crossing the whole clearance 2c (the pins bearing
on the far side: the worst case), it arrives at v^2 = (4 c / m) (F - c k) (none if F <= c k), and
the stiff contact (k_c, b_c: ``[docking]``) meets it with about v (sqrt(k_c m) + b_c) plus the
mount's force left, k (F / k - 2c): below the contact-force limit (a strike beyond it stops the
undock in the safe stop) at the softest mount the latched design holds
(``latched_stiffness_min_n_per_m``: the strike grows as the mount softens). Measured: 20 N released
struck with 248 N (simulate-docking, the relax ending at 19.4 N; the model: 250 N on the 1e4 N/m
mount).
"""

from __future__ import annotations

import math

from ..gainfile.file import GainFile
from .checks import Checks

__all__ = ["relax_time_s", "release_strike_n", "verify_undock"]


def release_strike_n(force_n: float, plant, stiffness_n_per_m: float) -> float:
    """The strike [N] of the port on a pin when the latch releases ``force_n`` [N] with the port's
    mount at ``stiffness_n_per_m`` [N/m] (module docstring; the lateral axes' port mass and the
    contact of ``plant.docking``).

    Examples
    --------
    >>> from umbilical_design.plant.file import load_plant
    >>> round(release_strike_n(10.0, load_plant(None).plant, 1.0e4), 1)      # the shipped rig's mount
    144.7
    """
    d = plant.docking
    c, m = d.hole_clearance_m, min(d.port_mass[1], d.port_mass[2])
    k = stiffness_n_per_m
    v2 = 4.0 * c / m * (force_n - c * k)
    if v2 <= 0.0:
        return force_n
    v = math.sqrt(v2)
    return v * (math.sqrt(d.contact_stiffness_n_per_m * m) + d.contact_damping_n_s_per_m) + max(0.0, force_n - 2.0 * c * k)


def relax_time_s(compliance) -> float:
    """The longest time [s] after a reversal of the latched port motion until the relaxed drag
    is under ``undock_relaxed_force_n`` (module docstring), over the lateral axes y, z that move
    (the runtime judges the relaxation on the lateral force, ``runtime.undock``).

    Examples
    --------
    >>> from umbilical_design.plant.sections.compliance import DEFAULT_COMPLIANCE as c
    >>> round(relax_time_s(c), 3)             # y: ln(2 x 800 x 0.1 / 10) / 3
    0.924
    """
    c = compliance
    worst = 0.0
    for b, v in zip(c.latched_damping[1:], c.latched_port_speed_m_s[1:]):
        peak = 2.0 * b * v
        if peak > c.undock_relaxed_force_n:
            worst = max(worst, math.log(peak / c.undock_relaxed_force_n) / c.undock_relax_corner_rad_s)
    return worst


def reversal_interval_s(compliance) -> float:
    """The shortest time [s] between two reversals of one lateral axis (y, z) of the latched port
    motion (2 A / v; inf when nothing moves)."""
    c = compliance
    return min((2.0 * a / v for a, v in zip(c.latched_port_amplitude_m[1:], c.latched_port_speed_m_s[1:])
                if v > 0 and a > 0), default=math.inf)


def verify_undock(gf: GainFile, c: Checks) -> None:
    """The undock's checks (module docstring); nothing without the pin-aware runtime."""
    comp, plant = gf.plant.compliance, gf.plant
    if not comp.enabled:
        return
    lim = gf.limits.contact_force_limit_n if gf.limits is not None else plant.limits.contact_force_limit_n
    f = comp.undock_relaxed_force_n
    c.add("undock.relaxed_force", f < lim, f, lim,
          f"the latch opens with at most {f:g} N on it, below the contact-force limit {lim:g} N")
    k_lo = comp.latched_stiffness_min_n_per_m
    strike = release_strike_n(f, plant, k_lo)
    c.add("undock.release_strike", strike < lim, strike, lim,
          f"released at {f:g} N the port springs back across the pins' {plant.docking.hole_clearance_m * 1e3:g} mm "
          f"clearance and strikes a pin with about {strike:.4g} N (mount {k_lo:g} N/m, the softest held): must be "
          f"below the contact-force limit {lim:g} N")
    v_max = min(plant.cylinder.max_speed_m_s, gf.runtime.reference_speed_max_m_s if gf.runtime is not None
                else plant.runtime.reference_speed_max_m_s)
    c.add("undock.withdraw_speed", comp.withdraw_speed_m_s <= v_max, comp.withdraw_speed_m_s, v_max,
          f"the pins withdraw at {comp.withdraw_speed_m_s:g} m/s: must be within the legs' and the reference's "
          f"speed limits ({v_max:g} m/s)")
    rates = gf.rates if gf.rates is not None else plant.rates
    two = 2.0 / rates.force_hz
    c.add("undock.relaxed_hold", comp.undock_relaxed_hold_s >= two, comp.undock_relaxed_hold_s, two,
          f"relaxed for {comp.undock_relaxed_hold_s:g} s: at least two force periods ({two * 1e3:g} ms)")
    m_p = plant.docking.port_mass[:3]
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
