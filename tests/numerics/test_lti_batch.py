"""Batched closed-form step responses against the one-system ModalStep and numpy.roots."""

from __future__ import annotations

import numpy as np

from umbilical_design.numerics import lti, lti_batch


def _systems(seed: int, m: int):
    rng = np.random.default_rng(seed)
    dens, nums = [], []
    for _ in range(m):
        pair = complex(-rng.uniform(1, 30), rng.uniform(1, 300))
        poles = [pair, pair.conjugate(), complex(-rng.uniform(1, 80)), complex(-rng.uniform(100, 400))]
        dens.append(np.real(np.poly(poles)))
        nums.append(np.array([rng.uniform(-1, 1), rng.uniform(0.5, 2.0) * dens[-1][-1]]))
    return np.array(nums), np.array(dens)


def test_roots_rows_are_numpy_roots():
    _, den = _systems(1, 20)
    got = lti_batch.roots_rows(den)
    for row, r in zip(den, got):
        np.testing.assert_allclose(np.sort_complex(r), np.sort_complex(np.roots(row)), rtol=1e-12)


def test_extrema_equal_modal_step_extrema():
    num, den = _systems(2, 25)
    b = lti_batch.BatchStep.from_tf(num, den)
    assert b.closed_form.all()
    ex = b.extrema(np.arange(len(den)))
    for s in range(len(den)):
        ms = lti.ModalStep.from_tf(num[s], den[s])
        t_ref, y_ref = ms.extrema()
        sel = ex.ext_sid == s
        assert sel.sum() == len(t_ref)
        np.testing.assert_allclose(ex.ext_t[sel], t_ref, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(ex.ext_y[sel], y_ref, rtol=0, atol=1e-12)
        # and the samples are the ModalStep grid
        np.testing.assert_allclose(ex.t[ex.sid == s], ms.grid(), rtol=1e-13, atol=1e-15)


def test_truncated_grid_keeps_the_brackets_before_its_end():
    num, den = _systems(3, 8)
    b = lti_batch.BatchStep.from_tf(num, den)
    rows = np.arange(len(den))
    t_end = 0.3 * b.horizon()
    full, cut = b.extrema(rows), b.extrema(rows, t_end)
    for s in rows:
        before = full.ext_t[(full.ext_sid == s) & (full.ext_t <= t_end[s])]
        got = cut.ext_t[cut.ext_sid == s]
        np.testing.assert_allclose(got[got <= t_end[s]], before, rtol=1e-12)
    # settled_after: past it the envelope is below |y_inf|
    t_s = b.settled_after(rows)
    env = (np.abs(b.coeffs) * np.exp(b.poles.real * t_s[:, None])).sum(axis=1)
    assert np.all(env <= np.abs(b.y_inf) * (1 + 1e-12))
