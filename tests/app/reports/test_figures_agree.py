"""Each figure of the sign-off report shows the number its verdict judges: the figure's data are
held to the gate's check (or to the stored evidence the gate re-derived), with the tolerance stated."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.sim.docking_proof import RERUN_ABS, RERUN_REL

pytestmark = pytest.mark.slow      # every figure of both rigs drawn: the quick run leaves it to the full one


def _figures(report):
    return {f.key: f.data for f in report.figures}


def _check(report, name):
    return next(c for c in report.checks if c.name == name)


def test_every_figure_is_there(shipped_report):
    _, _, _, report = shipped_report
    assert set(_figures(report)) == {"servo_step", "servo_bode", "workspace_damping", "workspace_decay", "docking_force",
                                        "docking_error"}


def test_workspace_figure_marks_the_least_damping_coupled_damping_judges(shipped_report):
    _, _, _, report = shipped_report
    data, check = _figures(report)["workspace_damping"], _check(report, "coupled.damping")
    # the same proof (dynamics.workspace.prove_workspace, one cached result): equal, not close
    assert data.least == check.value
    assert data.required == check.limit
    assert data.least in (data.continuous[data.worst_index], data.sampled[data.worst_index])
    # the sampled loop is drawn, and here it is the one that judges (the continuous is higher)
    assert np.all(np.isfinite(data.sampled)) and np.nanmin(data.sampled) < np.min(data.continuous)


def test_decay_figure_marks_the_slowest_pole_coupled_decay_rate_judges(shipped_report):
    _, _, _, report = shipped_report
    data, check = _figures(report)["workspace_decay"], _check(report, "coupled.decay_rate")
    # the same cached proof as the gate's: equal, not close
    assert data.least == check.value
    assert data.required == check.limit
    assert data.least in (data.continuous[data.worst_index], data.sampled[data.worst_index])
    assert np.all(data.continuous > 0) and np.all(np.isfinite(data.sampled))


def test_step_figure_shows_the_overshoot_the_gate_re_derived(shipped_report):
    _, gains, _, report = shipped_report
    gf = load_gainfile(gains)
    assert _check(report, "hydraulic.evidence").ok          # the stored overshoot is the recomputed one
    data = _figures(report)["servo_step"]
    # the peak of a curve sampled every dt misses the true peak by at most y''/2 (dt/2)^2 with
    # |y''| <= omega_nc^2 x the peak: 0.5 x 124^2 x (0.02 ms)^2 = 3e-6 of the step = 3e-4 points;
    # the stored figure's own sampling adds as much: 1e-3 percentage points
    assert data.overshoot_pct == pytest.approx(gf.hydraulic.overshoot_pct, abs=1e-3)
    assert data.peak_command_v == pytest.approx(_check(report, "hydraulic.command_range").value, rel=1e-6)
    assert data.settling_time_s == gf.hydraulic.settling_time_s


def test_bode_figure_crosses_minus_3_db_at_the_stated_bandwidth(shipped_report):
    _, gains, _, report = shipped_report
    gf = load_gainfile(gains)
    data = _figures(report)["servo_bode"]
    # 2000 log-spaced points over 2000x: a ratio of 1.0038 between points; the log-linear
    # interpolation of a smooth magnitude is far inside 1e-3 of the frequency
    assert data.bandwidth_hz * 2 * math.pi == pytest.approx(gf.hydraulic.bandwidth_rad_s, rel=1e-3)
    # eq. 42 is third-order Butterworth: the bandwidth is omega_nc
    assert data.bandwidth_hz * 2 * math.pi == pytest.approx(gf.hydraulic.omega_nc_rad_s, rel=1e-3)


def test_docking_force_figure_shows_the_judged_force_and_the_contact_peak(shipped_report):
    _, gains, _, report = shipped_report
    gf = load_gainfile(gains)
    assert _check(report, "docking.rerun").ok
    data = _figures(report)["docking_force"]
    tol = dict(rel=RERUN_REL, abs=RERUN_ABS)       # the gate's tolerance of a re-run
    assert data.contact_peak_n == pytest.approx(gf.docking.peak_contact_force_n, **tol)
    assert data.criterion_n == gf.docking.force_criterion_n
    assert data.safe_stop_limit_n == gf.limits.contact_force_limit_n
    # the compensated force is drawn, it is not the raw plate, and it stayed under the limit the
    # runtime holds it to (the run's no_safe_stop criterion passed)
    assert np.all(np.isfinite(data.judged_norm_n)) and data.judged_peak_n < data.safe_stop_limit_n
    assert not np.allclose(np.abs(data.plate_fx_n), data.judged_norm_n)


def test_docking_error_figure_shows_the_judged_maxima(shipped_report):
    _, gains, _, report = shipped_report
    gf = load_gainfile(gains)
    data = _figures(report)["docking_error"]
    tol = dict(rel=RERUN_REL, abs=RERUN_ABS)
    for i, axis in enumerate("yz"):
        judged = [v for v in data.maxima_m[axis].values() if v is not None]
        assert max(judged) == pytest.approx(gf.docking.tracking_error_max_m[i], **tol)
    assert data.window_s[0] == pytest.approx(gf.docking.converged_t_s, abs=1e-9)
    assert (data.far_m, data.near_m) == (gf.limits.tracking_error_far_m, gf.limits.tracking_error_near_m)


def test_criteria_table_is_the_gate_s_report(shipped_report):
    """Every row is a check of the gate, in its order, with its verdict: check-gains --full's count."""
    from umbilical_design.verify.criteria import criterion_rows

    _, _, _, report = shipped_report
    rows = criterion_rows(report.checks)
    assert [r.name for r in rows] == [c.name for c in report.checks]
    assert [r.ok for r in rows] == [c.ok for c in report.checks]
    assert report.checks[-1].name == "docking.rerun"
    for r in rows:
        assert r.name in report.html
