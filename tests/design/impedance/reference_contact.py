"""The hydraulic contact verdict as it was computed before the batched version (commit
b8d9bd9): one environment at a time through :class:`umbilical_design.numerics.lti.ModalStep`. Kept only
as a test oracle, so the vectorised verdict can be held to the same numbers (1e-9)."""

from __future__ import annotations

import math

import numpy as np

from umbilical_design.numerics import lti
from umbilical_design.design.impedance import stability as st


def contact_margin_reference(servo, m_d, b_d, k_d, k_e, b_e=0.0, m_e=0.0) -> float:
    """Least p(t)/dx after the first swing, -inf if the closed loop is unstable (old algorithm)."""
    num, den = st.servo_contact_tf(servo, m_d, b_d, k_d, k_e, b_e, m_e)
    poles = np.roots(den)
    if not np.all(poles.real < 0):
        return -math.inf
    modal = lti.ModalStep.from_tf(num, den, poles)
    assert modal is not None, "the oracle covers distinct poles only"
    t_grid, y_grid, _ = modal.samples()
    above = np.nonzero(y_grid >= 0.5 * modal.y_inf)[0]
    t_half = float(t_grid[above[0]]) if len(above) else modal.horizon()
    early = modal.minimum(0.0, t_half)
    times, _ = modal.extrema()
    swing = times[times > t_half]
    late = modal.minimum(float(swing[0])) if len(swing) else modal.y_inf
    return late if early >= -st.CONTACT_TOLERANCE else early


def hydraulic_contact_reference(spec, servo, b_d=None, points=9):
    """(worst margin, its k_e) over the spec's range, one k_e at a time (old check.hydraulic_contact)."""
    b = spec.b_d if b_d is None else b_d
    grid = (np.array([spec.k_e_min]) if spec.k_e_min == spec.k_e_max
            else np.geomspace(spec.k_e_min, spec.k_e_max, points))
    worst, worst_ke = math.inf, spec.k_e_max
    for ke in grid:
        r = contact_margin_reference(servo, spec.m_d, b, spec.k_d, float(ke), spec.b_e, spec.m_e)
        if r < worst:
            worst, worst_ke = r, float(ke)
    return worst, worst_ke
