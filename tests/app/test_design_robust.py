"""design --robust's parts: the design set, the omega_nc back-off, the relief."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.app.design_robust.design_set import DESIGN_SEED, DESIGN_SET_SIZE, draw_design_set
from umbilical_design.app.design_robust.omega import Margin, choose_omega
from umbilical_design.app.design_robust.relief import find_relief
from umbilical_design.plant.file import load_plant
from umbilical_design.robustness.dispersions import load_dispersions


def test_design_set_is_reproducible_within_the_supports_and_not_the_validation_seed():
    d = load_dispersions(None)
    a, b = draw_design_set(d), draw_design_set(d)
    assert np.array_equal(a.values, b.values)
    assert DESIGN_SEED != 0                           # robustness' default (validation) seed
    assert a.random_size == DESIGN_SET_SIZE
    assert len(a.labels) == DESIGN_SET_SIZE + 2 * len(d.names)
    for k, name in enumerate(d.names):
        lo, hi = d.distributions[name].support
        col = a.values[:, k]
        assert np.all(col >= lo - 1e-15) and np.all(col <= hi + 1e-15)
        assert lo in col and hi in col                # the vertices reach both ends


def test_the_shipped_rig_keeps_its_request():
    loaded = load_plant(None)
    o = choose_omega(loaded)
    assert o.feasible and not o.backed_off
    assert o.omega_nc_rad_s == pytest.approx(o.requested_rad_s, rel=1e-12)


def test_backing_off_finds_the_edge_of_an_added_criterion():
    loaded = load_plant(None)
    limit = 110.0       # between 0.85 x and 1 x the request: the coupled proof holds there

    def cap(place):
        w = place.design.omega_nc_rad_s
        return (Margin("test.cap", w, limit, "rad/s", (limit - w) / limit, "<="),)

    o = choose_omega(loaded, extra=cap)
    assert o.feasible and o.backed_off
    assert o.omega_nc_rad_s <= limit
    assert o.omega_nc_rad_s >= 0.98 * limit            # brentq to 1 % of omega_nc
    assert o.active.name in ("test.cap", "coupled.damping")


def test_relief_proposes_the_change_that_closes_the_margin_and_rechecks_it():
    loaded = load_plant(None)
    m0 = loaded.plant.cylinder.load_mass_kg

    def margin_of(lp):       # holds from twice the design mass on, linear in ln(m)
        return math.log(lp.plant.cylinder.load_mass_kg / (2.0 * m0))

    base = margin_of(loaded)
    reliefs = find_relief(loaded, margin_of, base)
    best = reliefs[0]
    assert best.parameter == "cylinder.load_mass_kg"
    assert best.proposed == pytest.approx(2.0 * m0, rel=1e-9)
    assert best.relieves and best.achieved_margin == pytest.approx(0.0, abs=1e-9)
    assert all(r.proposed is None for r in reliefs[1:])      # nothing else moves it


def test_one_tick_of_compute_delay_only_changes_the_sampled_loop_and_costs_damping():
    from umbilical_design.design.coupled.workspace import prove_workspace
    from umbilical_design.app.design_robust.choices import delayed_proof
    from umbilical_design.design.servo.place import OmegaRequest, run_place_poles

    loaded = load_plant(None)
    place = run_place_poles(loaded, OmegaRequest())
    s = place.design.servo
    now = prove_workspace(loaded.plant, place.design.gains, compensated=s.compensated,
                          decoupling=loaded.plant.design.decoupling, omega_h_rad_s=s.omega_h_rad_s,
                          zeta_h=s.zeta_h, k_sh=s.k_sh, observer_pole=loaded.plant.runtime.observer_pole)
    undelayed = min(r.sampled_least_damping for r in now.records)
    delayed = delayed_proof(loaded, place, loaded.plant.runtime.observer_pole)
    assert undelayed == pytest.approx(0.163, abs=0.002)      # the shipped proof, as check-gains states it
    assert delayed < undelayed                                # a delay never helps here
    assert delayed == pytest.approx(0.0744, abs=0.002)        # measured: the figure the design reports


def test_delay_ticks_accepts_zero_or_one_only():
    from umbilical_design.design.coupled.sampled import sampled_matrices

    with pytest.raises(ValueError, match="delay_ticks"):
        sampled_matrices(None, np.zeros((1, 2, 2)), np.zeros((1, 2, 6)), np.zeros((1, 6, 6)), None, None, 0.002,
                         delay_ticks=2)


def test_combined_relief_splits_the_change_over_the_parameters_with_an_effect():
    from umbilical_design.app.design_robust.relief import combined_relief

    loaded = load_plant(None)
    p0 = loaded.plant

    def margin_of(lp):       # needs ln(m/m0) + ln(p_s/p_s0) >= ln 4: neither alone within x4 (capped)...
        c, s = lp.plant.cylinder.load_mass_kg / p0.cylinder.load_mass_kg, lp.plant.supply.supply_pressure_pa / p0.supply.supply_pressure_pa
        return math.log(c) + math.log(s) - math.log(6.0)

    base = margin_of(loaded)
    reliefs = find_relief(loaded, margin_of, base)
    assert [r.parameter for r in reliefs if r.proposed is not None] == ["cylinder.load_mass_kg",
                                                                       "supply.supply_pressure_pa"] or \
        {r.parameter for r in reliefs if r.proposed is not None} == {"cylinder.load_mass_kg", "supply.supply_pressure_pa"}
    both = combined_relief(loaded, margin_of, base, reliefs)
    assert both.relieves and both.achieved_margin == pytest.approx(0.0, abs=1e-9)
    factors = [p / v for _, _, v, p in both.changes]
    assert factors == pytest.approx([math.sqrt(6.0)] * 2, rel=1e-9)    # the least-norm split


def test_a_refusal_fits_on_its_line():
    from umbilical_design.app.design_robust.relief import CombinedRelief, Relief
    from umbilical_design.core.errors import MAX_LINE

    many = CombinedRelief(tuple((f"section.parameter_{i}_with_a_long_name_m3_per_s", "m^3/s", 1.234567e-4, 9.87654e-3)
                                for i in range(7)), -0.0123456)
    single = Relief("cylinder.piston_diameter_m", "m", 0.063, -1.0, 0.0386512345, -0.0205123)
    text = ("step 1 (place-poles) failed: no omega_nc in [61.35, 203.8] rad/s holds every criterion; least violated "
            "at 81.5 rad/s: coupled.damping = −1.00 (≥ 0.150, margin −1.15); relief (re-run): " + single.text() + "; " + many.text())
    assert len("Error: " + text) <= 600 and "..." not in text
    assert "and 4 smaller" in many.text()


@pytest.mark.slow          # a few hundred coupled eigen-analyses on pose subsets, two on the whole grid
def test_the_observer_search_improves_the_worst_coupled_margin_over_the_shipped_pole():
    """On the shipped rig's two worst coupled scenarios (bulk modulus x0.6, platform mass x1.15),
    the shipped choice (observer pole 0.65, omega_nc 124.35 rad/s) has the worst margin -0.0715
    (least damping 0.0785 at bulk x0.6); the joint search finds about -0.032 (least damping 0.118)
    near pole 0.68, omega_nc 82 rad/s, with the slowest decay just above sigma_min: the damping
    alone would have moved onto the edge where a real pole crosses zero. The reported margin is
    the whole grid's, re-evaluated here without the search's pose subsets."""
    from umbilical_design.app.design_robust.observer import choose_observer
    from umbilical_design.app.design_robust.omega import RATIO_FLOOR
    from umbilical_design.app.design_robust.choices import _Gains
    from umbilical_design.design.servo.place import OmegaRequest, run_place_poles
    from umbilical_design.design.servo.section import hydraulic_section_from_design
    from umbilical_design.robustness.context import SweepContext, select_evaluations
    from umbilical_design.robustness.evaluations import coupled_outcomes
    from umbilical_design.robustness.truth import make_truth

    loaded = load_plant(None)
    disp = load_dispersions(None)
    ds = draw_design_set(disp)
    rows = [ds.labels.index("bulk_modulus_factor = 0.6"), ds.labels.index("platform_mass_factor = 1.15")]
    place = run_place_poles(loaded, OmegaRequest())
    w_h = place.design.servo.omega_h_rad_s
    c = choose_observer(loaded, disp, ds, rows, omega_nc_rad_s=place.design.omega_nc_rad_s,
                        omega_bounds_rad_s=(RATIO_FLOOR * w_h, place.design.omega_nc_rad_s))
    assert c.plant.observer_pole == 0.65 and c.plant.margin == pytest.approx(-0.0715, abs=1e-3)
    assert c.plant.least_damping == pytest.approx(0.0785, abs=1e-3) and c.plant.scenario == "bulk_modulus_factor = 0.6"
    assert c.improves and c.best.margin > c.plant.margin + 0.03
    assert c.best.margin == pytest.approx(-0.032, abs=0.006) and not c.feasible
    assert 0.6 < c.best.observer_pole < 0.72 and 0.45 * w_h < c.best.omega_nc_rad_s < 0.85 * w_h
    assert c.best.decay_rate_rad_s >= 4.0 * (1.0 + c.best.margin) - 1e-9         # the decay bound holds it off the edge
    assert c.best.decay_rate_rad_s < 6.0
    # the whole grid at the chosen point, outside the search
    best = run_place_poles(loaded, OmegaRequest(rad_s=c.best.omega_nc_rad_s))
    ctx = SweepContext(gains=_Gains(loaded.plant, hydraulic_section_from_design(best.design, loaded.plant)),
                       plant=loaded.plant, dispersions=disp, seed=ds.seed, evaluations=select_evaluations(("coupled",)))
    worst = math.inf
    for i in rows:
        o, _ = coupled_outcomes(ctx, make_truth(loaded.plant, i, ds.scenario(i), 0), observer_pole=c.best.observer_pole)
        worst = min(worst, o["coupled.damping"].margin, o["coupled.decay_rate"].margin / 4.0)
    assert worst == pytest.approx(c.best.margin, abs=1e-9)


@pytest.mark.slow          # the observer search on the delayed loop: a few hundred pose-subset eigen-analyses
def test_the_delayed_observer_search_improves_the_worst_delayed_margin():
    """With one tick of compute delay the shipped pole (0.65 at 124 rad/s) leaves the two
    binding vertices at a margin of -0.708 (bulk modulus x0.6: slowest decay 1.17 rad/s against
    4); the search over (pole, omega_nc) on the delayed loop reaches -0.183 (measured: a deadbeat
    pole near 61 rad/s, still short of the decay bound: infeasible), and the point re-judged on
    the whole grid outside the search gives that margin."""
    from umbilical_design.app.design_robust.choices import _Gains
    from umbilical_design.app.design_robust.observer import choose_observer
    from umbilical_design.app.design_robust.omega import RATIO_FLOOR
    from umbilical_design.design.servo.place import OmegaRequest, run_place_poles
    from umbilical_design.design.servo.section import hydraulic_section_from_design
    from umbilical_design.robustness.context import SweepContext, select_evaluations
    from umbilical_design.robustness.evaluations import coupled_outcomes
    from umbilical_design.robustness.truth import make_truth

    loaded = load_plant(None)
    disp = load_dispersions(None)
    ds = draw_design_set(disp)
    rows = [ds.labels.index("bulk_modulus_factor = 0.6"), ds.labels.index("platform_mass_factor = 1.15")]
    place = run_place_poles(loaded, OmegaRequest())
    w_h = place.design.servo.omega_h_rad_s
    c = choose_observer(loaded, disp, ds, rows, omega_nc_rad_s=place.design.omega_nc_rad_s,
                        omega_bounds_rad_s=(RATIO_FLOOR * w_h, place.design.omega_nc_rad_s), delay_ticks=1)
    assert c.plant.margin == pytest.approx(-0.708, abs=0.01) and c.plant.binding == "coupled.decay_rate"
    assert c.improves and c.best.margin > c.plant.margin + 0.4 and not c.feasible
    assert c.best.margin == pytest.approx(-0.183, abs=0.03)
    best = run_place_poles(loaded, OmegaRequest(rad_s=c.best.omega_nc_rad_s))
    ctx = SweepContext(gains=_Gains(loaded.plant, hydraulic_section_from_design(best.design, loaded.plant)),
                       plant=loaded.plant, dispersions=disp, seed=ds.seed, evaluations=select_evaluations(("coupled",)))
    worst = math.inf
    for i in rows:
        o, _ = coupled_outcomes(ctx, make_truth(loaded.plant, i, ds.scenario(i), 0), observer_pole=c.best.observer_pole,
                                delay_ticks=1)
        worst = min(worst, o["coupled.damping"].margin, o["coupled.decay_rate"].margin / 4.0)
    assert worst == pytest.approx(c.best.margin, abs=1e-9)
