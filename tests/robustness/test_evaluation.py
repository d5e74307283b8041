"""A sample evaluates the stored gains on the perturbed truth: at the nominal truth it
reproduces check-gains' own figures; the perturbations do what they say (closed forms); a
dispersion that breaks the design shows failures and names its driver."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.robustness.parameters import BY_NAME
from umbilical_design.robustness.truth import make_truth, perturbed_body

from tests.robustness.conftest import context

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps


def nominal_truth(plant, **values):
    return make_truth(plant, 0, values, noise_seed=0)


def test_the_nominal_truth_is_the_rig(proven):
    t = nominal_truth(proven.plant)
    assert t.plant == proven.plant
    assert t.servo_mass_factor == 1.0
    assert t.values == {n: p.nominal for n, p in BY_NAME.items()}


def _rest(body):
    """Mass, centre and inertia about it of the body less its front part (composite-body algebra)."""
    from umbilical_design.plant.sections.body import inertia_matrix

    m, c, i = body.mass_kg, np.array(body.cog_m), inertia_matrix(body.inertia_kg_m2)
    mf, cf, i_f = body.front_mass_kg, np.array(body.front_cog_m), inertia_matrix(body.front_inertia_kg_m2)

    def shift(mass, d):
        return mass * (d @ d * np.eye(3) - np.outer(d, d))

    mr = m - mf
    cr = (m * c - mf * cf) / mr
    ir = i - shift(mf, cf - c) - i_f - shift(mr, cr - c)
    return mr, cr, ir


def test_payload_changes_only_the_front_part_and_platform_mass_scales_all(proven):
    body = proven.plant.body
    heavy = perturbed_body(body, platform_mass=1.0, payload_mass=1.5, inertia=1.0)
    assert heavy.front_mass_kg == pytest.approx(1.5 * body.front_mass_kg)
    assert heavy.mass_kg == pytest.approx(body.mass_kg + 0.5 * body.front_mass_kg)
    # the rest of the body (platform and force plate) is the same rigid body before and after
    for a, b in zip(_rest(body), _rest(heavy)):
        assert np.allclose(a, b, rtol=1e-12, atol=1e-9)
    scaled = perturbed_body(body, platform_mass=1.2, payload_mass=1.0, inertia=1.0)
    assert scaled.mass_kg == pytest.approx(1.2 * body.mass_kg) and scaled.cog_m == pytest.approx(body.cog_m)
    assert np.allclose(scaled.inertia_kg_m2, np.array(body.inertia_kg_m2) * 1.2, rtol=1e-12)


def test_factors_scale_their_plant_fields(proven):
    p = proven.plant
    t = nominal_truth(p, bulk_modulus_factor=0.5, valve_frequency_factor=0.8, internal_leakage_factor=3.0,
                      viscous_friction_factor=2.0, port_stiffness_factor=1.5)
    assert t.plant.fluid.bulk_modulus_pa == pytest.approx(0.5 * p.fluid.bulk_modulus_pa)
    assert t.plant.valve.natural_frequency_hz == pytest.approx(0.8 * p.valve.natural_frequency_hz)
    assert t.plant.cylinder.internal_leakage_m3_per_s_pa == pytest.approx(3.0 * p.cylinder.internal_leakage_m3_per_s_pa)
    assert t.plant.cylinder.viscous_friction_n_s_per_m == pytest.approx(2.0 * p.cylinder.viscous_friction_n_s_per_m)
    assert t.plant.environment.stiffness_max == pytest.approx(tuple(1.5 * k for k in p.environment.stiffness_max))


def test_the_truth_servo_at_nominal_is_the_stored_one(proven, small_plant, breaking):
    from umbilical_design.robustness.evaluations import truth_servo

    ctx = context(proven, proven.plant, breaking)
    h = proven.hydraulic
    from umbilical_design.design.impedance.stability import ServoTF

    stored = ServoTF.three_state(h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af)
    got = truth_servo(ctx, nominal_truth(proven.plant))
    assert np.allclose(got.den, stored.den, rtol=1e-9) and np.allclose(got.num, stored.num, rtol=1e-9)
    # eq. 26: omega_h^2 is proportional to beta_e / m -- half the bulk modulus, the same as twice the mass
    # (the constant term of the closed loop's denominator is k_df k_sh omega_h^2)
    soft = truth_servo(ctx, nominal_truth(proven.plant, bulk_modulus_factor=0.5))
    heavy = truth_servo(ctx, nominal_truth(proven.plant, platform_mass_factor=2.0))
    assert soft.den[3] / got.den[3] == pytest.approx(0.5, rel=1e-12)
    # ... but twice the mass also moves the legs' holding pressures, and with them the single-rod
    # flow gain the servo model takes (dynamics.flow_gain; the oil's stiffness does not)
    from umbilical_design.design.servo.flow_gain import design_flow_gain_factor

    t_heavy = nominal_truth(proven.plant, platform_mass_factor=2.0)
    comp = proven.hydraulic.compensated
    ratio = design_flow_gain_factor(t_heavy.plant, comp) / design_flow_gain_factor(proven.plant, comp)
    assert heavy.den[3] == pytest.approx(soft.den[3] * ratio, rel=1e-12)


def test_nominal_sample_reproduces_check_gains_figures(proven):
    """coupled least damping = verify.coupled's; contact margins = the stored [impedance]
    evidence; the adaptive run near the stored proof's final force."""
    from umbilical_design.robustness.dispersions import dispersions_from_dict
    from umbilical_design.robustness.evaluate import evaluate_sample
    from umbilical_design.verify.coupled import coupled_checks

    from tests.robustness.conftest import breaking_doc

    doc = breaking_doc()
    doc["parameters"] = {"bulk_modulus_factor": {"distribution": "uniform", "low": 1.0 - 1e-15, "high": 1.0}}
    ctx = context(proven, proven.plant, dispersions_from_dict(doc), names=("coupled", "contact", "adaptive"))
    rec = evaluate_sample(ctx, 0, values=[1.0])
    col = dict(zip(ctx.columns, rec.results))
    z = next(c.value for c in coupled_checks(proven) if c.name == "coupled.damping")
    assert col["coupled.damping.least_damping"] == pytest.approx(z, rel=1e-9)
    imp = proven.impedance
    assert col["contact.loss.min_penetration_ratio"] == pytest.approx(
        min(min(imp.contact_min_ideal), min(imp.contact_min_hydraulic)), rel=1e-6)
    assert col["contact.eq54.margin"] == pytest.approx(
        min(a - b for a, b in zip(imp.zeta_d, imp.bound_min_zeta_d)), rel=1e-9)
    a = proven.adaptive
    assert col["adaptive.force_error.final_force_error_n"] == pytest.approx(abs(a.final_force_n - a.desired_force_n),
                                                                            abs=0.05)  # another noise draw
    assert all(col[f"{c}.ok"] == 1.0 for c in ctx.criterion_names)


def test_bulk_modulus_down_to_a_third_breaks_the_design_and_is_named(proven, small_plant, breaking):
    from umbilical_design.robustness.job import SweepRequest, run_sweep

    ctx = context(proven, small_plant, breaking, names=("coupled", "contact", "adaptive"))
    # 60 samples: with the design placed for the single-rod legs' largest flow gain the margin is
    # smaller (least damping 0.163 against the 0.15 required), failures reach further up the bulk
    # modulus's range, and 40 left the driver's p-value at 0.011
    res = run_sweep(ctx, SweepRequest(samples=60), identity={"evaluations": ["coupled", "contact", "adaptive"]})
    stats = {s.name: s for s in res.stats}
    assert stats["coupled.damping"].failures > 0 and stats["contact.loss"].failures > 0
    assert stats["any"].failures < 60
    for name in ("coupled.damping", "contact.loss", "any"):
        top = res.drivers[name][0]
        assert top.parameter == "bulk_modulus_factor" and top.significant, (name, top)
    # failures sit at the low end of the bulk modulus
    b = res.values[:, res.names.index("bulk_modulus_factor")]
    assert b[res.failed("any")].max() < b[~res.failed("any")].max()
    assert "drivers of any: bulk_modulus_factor" in res.summary()


def test_a_non_finite_margin_is_a_failure():
    from umbilical_design.robustness.criteria import Outcome

    assert not Outcome.judge(math.nan).ok and not Outcome.judge(-math.inf).ok
    assert Outcome.judge(0.0).ok and not Outcome.judge(-1e-12).ok


def test_cheap_selects_every_available_evaluation_but_the_coupled_grid():
    from umbilical_design.robustness.context import select_evaluations
    from umbilical_design.robustness.criteria import registry

    names = [e.name for e in select_evaluations(("cheap",))]
    assert "coupled" not in names and {"contact", "adaptive"} <= set(names)
    assert all(registry()[n].cheap for n in names)
    assert [e.name for e in select_evaluations(None)][:3] == ["coupled", "contact", "adaptive"]
