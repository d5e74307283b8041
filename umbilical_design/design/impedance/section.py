"""The gain file's [impedance] and [following] sections of the impedance design: the target
impedance per axis with its verdicts' evidence, and the port motion it was designed to follow."""

from __future__ import annotations

from ...gainfile.following import LAWS, FollowingSection, criteria_text
from ...gainfile.sections import ImpedanceSection
from ...plant.sections.impedance import columns_of
from .check import ImpedanceCheck
from .following import AXIS_CRITERIA
from .following_check import FollowingImpedanceCheck

__all__ = ["following_section_from_check", "impedance_section_from_check"]


def impedance_section_from_check(check: ImpedanceCheck) -> ImpedanceSection:
    """The [impedance] section of an :class:`~umbilical_design.design.impedance.check.ImpedanceCheck`
    made with ``servo_mode = 'both'`` that passed."""
    a = check.axes

    def col(fn):
        return tuple(float(fn(v)) for v in a)

    return ImpedanceSection(
        servo_check=check.servo_mode, servo_omega_nc_rad_s=float(check.servo_omega_nc_rad_s),
        **columns_of((v.spec.impedance for v in a), for_section=ImpedanceSection),
        stiffness_min=col(lambda v: v.spec.k_e_min), stiffness_max=col(lambda v: v.spec.k_e_max), environment_damping=col(lambda v: v.spec.b_e),
        environment_mass=col(lambda v: v.spec.m_e), desired_force=col(lambda v: v.spec.f_r),
        zeta_d=col(lambda v: v.zeta_d), bound_min_zeta_d=col(lambda v: v.bound_min_zeta_d),
        frequency_margin=col(lambda v: v.frequency_margin),
        contact_min_ideal=col(lambda v: v.contact_min_ideal),
        contact_min_hydraulic=col(lambda v: v.contact_min_hydraulic),
        suggested=bool(check.suggested), suggest_margin=float(check.margin))


def following_section_from_check(check: FollowingImpedanceCheck) -> FollowingSection:
    """The [following] section of a passing :class:`~umbilical_design.design.impedance.following_check.FollowingImpedanceCheck`."""
    c, f = check.case, check.following
    scales = tuple(float(s.k_d_scale) for s in check.suggestions) if check.suggestions else (1.0,) * 6
    return FollowingSection(
        law=LAWS[0], port_speed=tuple(float(v) for v in c.speed), port_accel=tuple(float(v) for v in c.accel),
        vision_period_s=float(c.vision_period_s), vision_latency_s=float(c.vision_latency_s),
        tracker_discount=float(c.theta), gamma2_1_per_s=float(c.gamma2), contact_gate_n=float(c.contact_gate_n),
        force_budget_n=float(c.force_budget_n), lag_limit_m=float(c.lag_limit_m),
        criteria=criteria_text(AXIS_CRITERIA, [a.axis for a in f]),
        following_lag_m=tuple(float(a.lag_m) for a in f), following_force_n=tuple(float(a.force_n) for a in f),
        contact_min_force_n=float(f[0].contact_min_force_n), k_d_scale=scales)
