"""Stability margins against python-control."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from umbilical_design.numerics import lti
from umbilical_design.numerics.margins import stability_margins


@pytest.mark.parametrize("num,den", [
    ([50.0], [1.0, 6.0, 11.0, 6.0]),                    # (s+1)(s+2)(s+3), K = 50
    ([4.0, 8.0], [1.0, 3.0, 2.0, 0.0]),                  # an integrator and a zero
    ([2.0e4], [1.0, 12.0, 900.0, 0.0]),                  # a lightly damped resonance
])
def test_margins_match_python_control(num, den):
    gm_ref, pm_ref, wpc_ref, wgc_ref = control.margin(control.tf(num, den))
    m = stability_margins(lambda w: lti.tf_freq_response(np.array(num), np.array(den), w), 1e-3, 1e4)
    if math.isfinite(gm_ref):
        assert m.gain_margin_db == pytest.approx(20 * math.log10(gm_ref), abs=1e-6)
        assert m.phase_crossover_rad_s == pytest.approx(wpc_ref, rel=1e-6)
    assert m.phase_margin_deg == pytest.approx(pm_ref, abs=1e-6)
    assert m.gain_crossover_rad_s == pytest.approx(wgc_ref, rel=1e-6)


def test_no_crossing_gives_infinite_margins():
    m = stability_margins(lambda w: 0.1 / (1j * w + 1.0), 1e-3, 1e3)
    assert m.gain_margin_db == math.inf and m.phase_margin_deg == math.inf
