"""The time-domain contact verdict (eq. 52) through a real position servo, for many
environments and impedances at once.

For each case, H(s) = G_p G_d / (G_d + G_p G_e) (see :mod:`.stability`) and the end-effector's
penetration after a unit step of x_d into the surface is the exact step response of H,
p(t) = p(inf) + sum_i k_i exp(p_i t). The margin is the least p(t) after the first swing (the
first extremum past half the final value), found exactly at the response's extrema -- p(inf)
if the approach is monotone; a dip below zero before then is reported instead. An unstable
closed loop has margin -inf.

Exact per case: the extrema are the zeros of p'(t), bracketed on a grid that resolves every
mode and refined by safeguarded Newton to machine precision (:mod:`umbilical_design.numerics.lti_batch`),
all cases in one vectorised pass.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from ...numerics import lti, lti_batch

Array = npt.NDArray[np.float64]

CONTACT_TOLERANCE = 1e-9
"""p(t)/step below -CONTACT_TOLERANCE counts as contact lost (round-off allowance)."""


def _conv_rows(a: Array, b: Array) -> Array:
    """Row-wise polynomial product of a (m, p) with a fixed b (q,)."""
    m, p = a.shape
    out = np.zeros((m, p + len(b) - 1))
    for j, bj in enumerate(b):
        out[:, j:j + p] += a * bj
    return out


def contact_tfs(servo: Any, m_d, b_d, k_d, k_e, b_e=0.0, m_e=0.0) -> tuple[Array, Array]:
    """Rows of H(s) = N_p G_d / (G_d D_p + N_p G_e) for broadcast parameter arrays (flattened):
    num (m, 3 + deg N_p), den (m, 3 + deg D_p), descending powers."""
    m_d, b_d, k_d, k_e, b_e, m_e = (np.ravel(v) for v in np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (m_d, b_d, k_d, k_e, b_e, m_e))))
    gd = np.stack([m_d, b_d, k_d], axis=1)
    ge = np.stack([m_e, b_e, k_e], axis=1)
    num_p, den_p = np.asarray(servo.num, float), np.asarray(servo.den, float)
    num = _conv_rows(gd, num_p)
    a, b = _conv_rows(gd, den_p), _conv_rows(ge, num_p)
    den = np.zeros((len(gd), max(a.shape[1], b.shape[1])))
    den[:, den.shape[1] - a.shape[1]:] += a
    den[:, den.shape[1] - b.shape[1]:] += b
    lead = np.nonzero(np.any(den != 0.0, axis=0))[0]
    return num, den[:, lead[0]:] if len(lead) else den


def _sampled_margin(num: Array, den: Array, poles) -> float:
    """Repeated poles (no partial fractions): the margin read off a fine sampled grid."""
    t = np.linspace(0.0, 12.0 / float(np.min(-poles.real)), 40001)
    y = lti.tf_step_response(num, den, t)
    final = float(np.polyval(num, 0.0) / np.polyval(den, 0.0))
    i = int(np.argmax(y >= 0.5 * final))
    early, late = float(np.min(y[: i + 1])), float(np.min(y[i:]))
    return late if early >= -CONTACT_TOLERANCE else early


def _margins(step: lti_batch.BatchStep, rows: npt.NDArray[np.intp]) -> Array:
    """The margin (module docstring) of the closed-form systems ``rows`` of ``step``."""
    m = len(step.y_inf)
    ex = step.extrema(rows)
    n = len(ex.t)
    # t_half: the first sample at or past half the final value (the horizon if none)
    hit = np.where(ex.y >= 0.5 * step.y_inf[ex.sid], np.arange(n), n)
    first = lti_batch.segment_min(m, ex.sid, hit.astype(float), float(n)).astype(np.intp)
    t_half = step.horizon()
    found = first < n
    t_half[found] = ex.t[first[found]]
    t_half = t_half[rows]
    zero = np.zeros(len(rows))
    early = np.minimum(step.value(rows, zero), step.value(rows, t_half))
    # per-system reductions over the extrema, indexed back to positions in ``rows``
    pos = np.full(m, -1, dtype=np.intp)
    pos[rows] = np.arange(len(rows))
    ep = pos[ex.ext_sid]
    before = ex.ext_t <= t_half[ep]
    early = np.minimum(early, lti_batch.segment_min(len(rows), ep[before], ex.ext_y[before]))
    after = ex.ext_t > t_half[ep]
    swing_t = lti_batch.segment_min(len(rows), ep[after], ex.ext_t[after])
    y_inf = step.y_inf[rows]
    has = np.isfinite(swing_t)
    late = y_inf.copy()
    late[has] = np.minimum(late[has], step.value(rows[has], swing_t[has]))
    tail = ex.ext_t >= swing_t[ep]
    late = np.minimum(late, lti_batch.segment_min(len(rows), ep[tail], ex.ext_y[tail]))
    return np.where(early >= -CONTACT_TOLERANCE, late, early)


def _poles(servo: Any, *params):
    """(num, den, poles, finite rows) of every case; rows whose coefficients overflow get
    poles NaN (and are neither stable nor passing)."""
    with np.errstate(over="ignore", invalid="ignore"):
        num, den = contact_tfs(servo, *params)
    finite = np.all(np.isfinite(den), axis=1) & np.all(np.isfinite(num), axis=1) & (den[:, 0] != 0.0)
    poles = np.full((len(den), den.shape[1] - 1), np.nan + 0j)
    if np.any(finite):
        poles[finite] = lti_batch.roots_rows(den[finite])
    return num, den, poles, finite


def contact_margins(servo: Any, m_d, b_d, k_d, k_e, b_e=0.0, m_e=0.0
                    ) -> tuple[npt.NDArray[np.bool_], Array]:
    """(closed loop stable, least penetration p/dx after the first swing) for every case of the
    broadcast parameters; both arrays have the broadcast shape. -inf where unstable."""
    shape = np.broadcast_shapes(*(np.shape(v) for v in (m_d, b_d, k_d, k_e, b_e, m_e)))
    num, den, poles, finite = _poles(servo, m_d, b_d, k_d, k_e, b_e, m_e)
    stable = finite & np.all(poles.real < 0.0, axis=1)
    out = np.where(finite, -math.inf, math.nan)   # nan: the parameters overflow double precision
    if np.any(stable):
        idx = np.nonzero(stable)[0]
        step = lti_batch.BatchStep.from_tf(num[idx], den[idx], poles[idx])
        exact = np.nonzero(step.closed_form)[0]
        if len(exact):
            out[idx[exact]] = _margins(step, exact)
        for j in np.nonzero(~step.closed_form)[0]:  # pragma: no cover - repeated poles
            out[idx[j]] = _sampled_margin(num[idx[j]], den[idx[j]], poles[idx[j]])
    return stable.reshape(shape), out.reshape(shape)


def contact_ok(servo: Any, m_d, b_d, k_d, k_e, b_e=0.0, m_e=0.0) -> npt.NDArray[np.bool_]:
    """The verdict: stable and the margin >= -CONTACT_TOLERANCE, elementwise -- the same
    verdict as :func:`contact_margins` gives, for less work.

    With p(inf) > 0 the verdict is "p(t) >= -tol at every extremum and p(inf) >= -tol" (before
    t_half p stays above its early minimum, between t_half and the first swing p is monotone).
    Once the envelope sum |k_i| exp(Re p_i t) is below p(inf), p cannot fall below zero, so the
    extrema are searched only up to then (never past the horizon the margin uses)."""
    shape = np.broadcast_shapes(*(np.shape(v) for v in (m_d, b_d, k_d, k_e, b_e, m_e)))
    num, den, poles, finite = _poles(servo, m_d, b_d, k_d, k_e, b_e, m_e)
    stable = finite & np.all(poles.real < 0.0, axis=1)
    out = np.zeros(len(den), dtype=bool)
    idx = np.nonzero(stable)[0]
    if len(idx):
        step = lti_batch.BatchStep.from_tf(num[idx], den[idx], poles[idx])
        short = np.nonzero(step.closed_form & (step.y_inf > 0.0))[0]
        if len(short):
            t_end = np.minimum(step.settled_after(short), step.horizon()[short])
            ex = step.extrema(short, t_end)
            low = np.minimum(step.y_inf, step.value(np.arange(len(idx)), np.zeros(len(idx))))
            low = lti_batch.segment_min(len(idx), ex.ext_sid, ex.ext_y, low)
            out[idx[short]] = low[short] >= -CONTACT_TOLERANCE
        rest = np.nonzero(~(step.closed_form & (step.y_inf > 0.0)))[0]
        if len(rest):  # pragma: no cover - repeated poles or p(inf) <= 0: the full margin
            m = contact_margins(servo, *(np.ravel(np.broadcast_to(np.asarray(v, float), shape))[idx[rest]]
                                         for v in (m_d, b_d, k_d, k_e, b_e, m_e)))[1]
            out[idx[rest]] = m >= -CONTACT_TOLERANCE
    return out.reshape(shape)
