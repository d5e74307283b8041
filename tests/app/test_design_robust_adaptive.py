"""design --robust's adaptive gains: the margins it grades, the choice against the plant's
gains on the design set, and the nominal design left as it was."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import pytest

from umbilical_design.app.design_robust.adaptive import STEP_GAIN_LIMIT, _normalised
from umbilical_design.app.pipeline import DesignResult, _simulate_adaptive
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.plant.file import load_plant
from umbilical_design.robustness.criteria import Outcome

ROOT = Path(__file__).resolve().parents[2]
CRIT = SimpleNamespace(force_error_max_fraction=0.10, settling_time_max_s=4.0)


def _outcomes(settle_s: float, err_n: float, physics_n: float = 1.0, peak_n: float = 10.0):
    band = 0.10 * 10.0
    return {"adaptive.settling": Outcome.judge(4.0 - settle_s, {"settling_time_s": settle_s}),
            "adaptive.force_error": Outcome.judge(band - err_n, {"final_force_error_n": err_n}),
            "adaptive.physics": Outcome(ok=physics_n >= 0, margin=physics_n, metrics={"peak_force_n": peak_n})}


def test_margins_are_normalised_and_an_unsettled_run_is_graded_by_its_final_error():
    m = _normalised(_outcomes(3.0, 0.5), "s", CRIT, 10.0, 5.0)
    assert m.settling == pytest.approx(0.25) and m.force_error == pytest.approx(0.5)
    assert m.physics == pytest.approx(0.1) and m.failures == () and m.touched
    # a run ending just outside the band grades as one settling at the run's end (continuous)
    edge = _normalised(_outcomes(math.inf, 1.0 + 1e-9), "s", CRIT, 10.0, 5.0)
    assert edge.settling == pytest.approx((4.0 - 5.0) / 4.0, abs=1e-8)
    worse = _normalised(_outcomes(math.inf, 3.0), "s", CRIT, 10.0, 5.0)
    assert worse.settling == pytest.approx(-0.25 - 2.0) and worse.binding == "adaptive.settling"
    assert set(worse.failures) == {"adaptive.settling", "adaptive.force_error"}
    # never in contact: no peak force (the estimator frozen throughout: no gain moves it)
    assert not _normalised(_outcomes(math.inf, 10.0, -math.inf, 0.0), "s", CRIT, 10.0, 5.0).touched


def _step2_result(loaded, gf):
    from umbilical_design.design.impedance.stability import ServoTF

    h, a = gf.hydraulic, gf.adaptive
    spec = SimpleNamespace(m_d=a.impedance_m_d, b_d=a.impedance_b_d, k_d=a.impedance_k_d)
    return DesignResult(loaded=loaded, servo=ServoTF.three_state(h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df,
                                                                  h.k_vf, h.k_af),
                        impedance=SimpleNamespace(axes=(SimpleNamespace(spec=spec),)))


def test_the_nominal_design_keeps_the_plant_gains_and_its_shipped_evidence():
    loaded = load_plant(None)
    gf = load_gainfile(ROOT / "examples" / "gains.toml")
    r = _simulate_adaptive(_step2_result(loaded, gf), {"choices": None})
    assert r.adaptive_choice is None
    p = r.adaptive.model.adaptive
    assert (p.gamma1, p.gamma2) == (loaded.plant.adaptive.gamma1, loaded.plant.adaptive.gamma2)
    assert r.adaptive.metrics.final_force_n == pytest.approx(gf.adaptive.final_force_n, rel=1e-6)
    assert r.adaptive.metrics.settling_time_s == pytest.approx(gf.adaptive.settling_time_s, abs=1e-9)


@pytest.mark.slow
def test_the_robust_choice_beats_the_plant_gains_on_the_design_set_and_reaches_the_section():
    from umbilical_design.app.design_robust.design_set import draw_design_set
    from umbilical_design.design.servo.place import OmegaRequest, run_place_poles
    from umbilical_design.design.single_axis.section import adaptive_section_from_run
    from umbilical_design.robustness.dispersions import load_dispersions

    loaded = load_plant(None)
    gf = load_gainfile(ROOT / "examples" / "gains.toml")
    d = load_dispersions(None)
    r0 = _step2_result(loaded, gf)
    r0 = DesignResult(**{**r0.__dict__, "place": run_place_poles(loaded, OmegaRequest())})
    r = _simulate_adaptive(r0, {"choices": SimpleNamespace(dispersions=d, design_set=draw_design_set(d),
                                                      observer_pole=loaded.plant.runtime.observer_pole)})
    c = r.adaptive_choice
    assert c is not None and not c.kept_plant
    # the plant's gains on the shipped nominal design (b_d = 4640 N s/m on x): worst normalised
    # margin -1.78 (settling, random 24); chosen -0.68: at least a third of a band better
    assert c.before.worst.least == pytest.approx(-1.781, abs=0.02)
    assert c.after.worst.least >= c.before.worst.least + 0.33
    assert c.subset_margin_after > c.subset_margin_before
    # no criterion fails more often; 7 -> 4 force-error and 14 -> 11 settling failures measured
    assert all(c.after.failures[k] <= c.before.failures[k] for k in c.before.failures)
    assert sum(c.after.failures.values()) <= sum(c.before.failures.values()) - 3
    # the never-touching scenarios are named, and they are the same for any gains
    assert c.after.never_touched == c.before.never_touched and c.after.never_touched
    # the check-gains bound and the nominal proof hold at the choice; it is what the section states
    x_max, dt = loaded.plant.cylinder.stroke_m, 1.0 / loaded.plant.rates.force_hz
    p = c.params
    assert (p.gamma1 * x_max ** 2 + p.gamma2) * dt <= STEP_GAIN_LIMIT
    assert r.adaptive.metrics.settling_time_s is not None
    assert r.adaptive.lyapunov_final <= r.adaptive.lyapunov_initial
    s = adaptive_section_from_run(r.adaptive)
    assert (s.gamma1, s.gamma2) == (p.gamma1, p.gamma2)
    assert "step_gain" in c.bounds["gamma2"]
