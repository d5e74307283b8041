"""The runtime's contact gate and plate compensation are the gain file's: the gate's filter and
threshold ([runtime] contact_filter_s, contact_gate_n), the plate's anti-aliasing in the model
of the inertia it reads ([sensors] force_filter_hz)."""

from __future__ import annotations

import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.laws.impedance.plate_inertia import ModelRates, anti_alias_poles, low_pass_gain
from umbilical_design.runtime import Controller


@pytest.mark.parametrize("path", ["examples/gains.toml", "examples/section5/gains.toml"])
def test_gate_and_plate_come_from_the_gain_file(path):
    gf = load_gainfile(path)
    c = Controller(gf, plant=path.replace("gains.toml", "plant.toml"))     # (the rig's plant file, allow_unproven=True)
    rt, s = gf.runtime, gf.plant.sensors
    assert c.machine.gate == rt.contact_gate_n != gf.adaptive.contact_gate_n   # the estimator's freeze is apart
    assert c.gate_filter.alpha == pytest.approx(low_pass_gain(rt.contact_filter_s, 1.0 / gf.rates.force_hz), rel=1e-12)
    h = gf.hydraulic
    loop_only = ModelRates(h.poles_re, h.poles_im, 1.0 / gf.rates.servo_hz).sections
    aa = ModelRates(*anti_alias_poles(s.force_filter_hz), 1.0 / gf.rates.servo_hz).sections
    assert c.plate.model.sections == loop_only + aa
    # a single 20 N sample moves the gate's Fx by alpha x 20 N only; a sustained 10 N passes 3 N
    c.gate_filter.reset()
    assert c.gate_filter(0.0, 20.0) == pytest.approx(20.0 * c.gate_filter.alpha)
    assert c.gate_filter(0.01, 0.0) < rt.contact_gate_n
    n = 0
    while c.gate_filter(0.02 + 0.01 * n, 10.0) <= rt.contact_gate_n:
        n += 1
    assert n <= 4
