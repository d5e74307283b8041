"""design's docking force figure draws the force the runtime judged beside the raw plate."""

from __future__ import annotations

import numpy as np

from umbilical_design.app.reports.docking_plots import _EVERY, docking_force_figure
from umbilical_design.sim.docking_result import COLUMNS

from tests.sim.docking.test_docking_result import _run


def test_the_judged_force_is_drawn_beside_the_plate():
    rng = np.random.default_rng(0)
    run = _run(np.zeros(1000))
    c = {n: i for i, n in enumerate(COLUMNS)}
    run.data[:, c["judged_fx_n"]:c["judged_fz_n"] + 1] = rng.normal(0.0, 20.0, (1000, 3))
    run.data[:, c["plate_fx_n"]] = rng.normal(0.0, 200.0, 1000)
    fig = docking_force_figure(run)
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    judged = lines["|F| judged by the runtime (compensated)"].get_ydata()
    want = np.linalg.norm(run.data[::_EVERY, c["judged_fx_n"]:c["judged_fz_n"] + 1], axis=1)
    np.testing.assert_allclose(judged, want, rtol=1e-12)
    np.testing.assert_array_equal(lines["force plate F_x, raw"].get_ydata(), run.data[::_EVERY, c["plate_fx_n"]])
