"""simulate-adaptive's account of V in contact agrees with V(t), also when the port moves."""

from __future__ import annotations

import re

import numpy as np

from .test_single_axis import _run


def test_moving_port_summary_reports_the_rise_v_t_shows(plant):
    run = _run(plant, "moving-port", dt=2e-3)
    v = run.adaptive["lyapunov"]
    in_contact = run.adaptive["force_measured_n"][:-1] > plant.adaptive.contact_gate_n
    moved = (np.diff(run.adaptive.x_e_m) != 0) | (np.diff(run.adaptive.k_e_n_per_m) != 0)
    dv = np.diff(v)[in_contact & moved]
    assert dv.size and np.any(dv > 0)                 # V does rise in contact while the port moves
    # no tick in contact with the environment at rest: eq. 73's claim is not tested, not "0"
    if not np.any(in_contact & ~moved):
        assert run.lyapunov_max_increase_in_contact() is None
        assert "largest rise in contact" not in run.summary()
    got = run.lyapunov_rise_moving_environment()
    assert got["ticks"] == dv.size
    assert got["total_rise"] == float(dv[dv > 0].sum()) and got["max_rise"] == float(dv.max())
    line = next(ln for ln in run.summary().splitlines() if ln.startswith("Lyapunov"))
    total = float(re.search(r"V rose by ([0-9.e+-]+) in all", line).group(1))
    assert abs(total - got["total_rise"]) <= 5e-3 * got["total_rise"]    # printed to 3 figures
    assert run.to_json()["lyapunov_rise_moving_environment"] == got
