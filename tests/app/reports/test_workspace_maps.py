"""The workspace maps pass through the pose the proof judges and show the quantity it judges."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile

from .conftest import SHIPPED


@pytest.fixture(scope="module")
def study():
    from umbilical_design.laws.platform.decoupling import LegSpaceDecoupling
    from umbilical_design.design.coupled.sampled import runtime_sampling
    from umbilical_design.design.coupled.study import run_workspace

    gf = load_gainfile(SHIPPED["table1"][0])
    h, plant = gf.hydraulic, gf.plant
    return run_workspace(plant, (h.k_df, h.k_vf, h.k_af), gains_source="test", compensated=h.compensated,
                         resolution=5, sampled=runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, plant, h.observer_pole),
                         decoupling=LegSpaceDecoupling(plant, omega_nom_rad_s=h.omega_h_rad_s, k_sh=h.k_sh))


def test_every_slice_holds_the_worst_pose_and_its_judged_damping(study):
    g = study.grid
    worst = g.offsets[g.worst_index]
    for sl in study.slices:
        np.testing.assert_array_equal(sl.through, worst)
        i = int(np.flatnonzero(sl.u == worst[sl.axes[0]])[0])
        j = int(np.flatnonzero(sl.v == worst[sl.axes[1]])[0])
        # the same pose through the same model: equal up to the batched eigensolver's last bits
        assert sl.maps["sampled_least_damping"][i, j] == pytest.approx(g.min_least_damping, rel=1e-9)
        assert np.nanmin(sl.maps["sampled_least_damping"]) <= g.min_least_damping * (1 + 1e-9)
        # the continuous loop is the higher one here: a map of it alone would not show the verdict
        assert np.min(sl.maps["least_damping"]) > g.min_least_damping


def test_the_figure_labels_the_judged_quantity_and_hz(study):
    from umbilical_design.app.reports.workspace_plots import workspace_slice_figure

    fig = workspace_slice_figure(study, study.slices[0])
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titles[0] == "least damping, sampled loop (judged)"
    assert "lowest leg f_h = omega_h/2pi" in titles
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert "lowest leg f_h = omega_h/2pi [Hz]" in labels       # the colour bar says the unit
    marker = fig.axes[0].get_lines()[-1]
    sl = study.slices[0]
    assert (marker.get_xdata()[0], marker.get_ydata()[0]) == pytest.approx(
        (sl.through[sl.axes[0]] * 1e3, sl.through[sl.axes[1]] * 1e3))
