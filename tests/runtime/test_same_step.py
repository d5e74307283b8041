"""The runtime's Cartesian impedance and the design simulation run the same step: driven by the
same contact (the same spring-damper port, the same gain file's impedance and estimator, an
ideal servo on both sides so that the position the estimator sees is the filter's own), their
force histories agree to 1e-9 N -- not a tolerance bridging two implementations: the
remaining difference is rounding (the runtime works in absolute coordinates, 1.3 m from the
simulation's origin).

With the six-leg plant in the loop the histories differ physically (the three-state servo with
its observer at 500 Hz against the servo transfer function at the force rate, the reference
met linearly between force samples); ``test_controller`` bounds that difference (final force
to 0.01 N, settling to 0.3 s)."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.laws.impedance.adaptive import AdaptiveEstimator, AdaptiveParams
from umbilical_design.laws.impedance.contact import spring_damper_force
from umbilical_design.laws.impedance.target import impedance_filter
from umbilical_design.runtime import CartesianImpedance
from umbilical_design.design.single_axis.single_axis import EnvironmentSeries, SingleAxisModel, simulate

from tests.conftest import REPO


@pytest.mark.parametrize("engine", ["python", "casadi"])
def test_runtime_impedance_and_design_simulation_force_histories_agree_to_1e_9_n(engine):
    g = load_gainfile(REPO / "examples" / "gains.toml")
    imp, ad = g.impedance, g.adaptive
    dt = 1.0 / g.rates.force_hz
    params = AdaptiveParams(gamma1=ad.gamma1, gamma2=ad.gamma2, stiffness_min=ad.stiffness_min,
                            stiffness_max=ad.stiffness_max, contact_gate_n=ad.contact_gate_n,
                            freeze_out_of_contact=ad.freeze_out_of_contact)
    k_e, x_e, b_e, n = 2.0e4, 0.004, 40.0, 600
    model = SingleAxisModel(m_d=imp.mass[0], b_d=imp.damping[0], k_d=imp.stiffness[0], f_r=imp.desired_force[0],
                            servo=None, dt_s=dt, adaptive=params, adaptive_on=True, k_e_initial=ad.k_e_initial,
                            x_e_initial=ad.x_e_initial, x_start_m=0.0, environment_damping=b_e)
    env = EnvironmentSeries(x_e_m=np.full(n, x_e), k_e_n_per_m=np.full(n, k_e), force_noise_n=np.zeros(n),
                            position_noise_m=np.zeros(n))
    design = simulate(model, env, engine=engine)["force_n"]

    est = AdaptiveEstimator(params, k_e_initial=ad.k_e_initial, x_e_initial=ad.x_e_initial, f_r=ad.desired_force_n)
    filters = [impedance_filter(imp.mass[i], imp.damping[i], imp.stiffness[i], dt) for i in range(6)]
    part = CartesianImpedance(filters, imp.stiffness, imp.desired_force, est, ad.k_e_initial, ad.x_e_initial, dt)
    origin = 1.3                                           # where the force loop engages, in {B}
    part.engage(origin, [origin, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0] * 6)
    force = [0.0] * 6
    runtime = np.empty(n)
    for k in range(n):
        x = part.xc[0]                                     # ideal servo: the connector is at x_c
        force[0] = runtime[k] = spring_damper_force(x - (origin + x_e), part.vc[0], k_e, b_e)
        part.step(force, x, 0.0, 0.0, (0.0, 0.0, 0.0), True)
    assert np.max(design) > 5.0 and abs(design[-1] - imp.desired_force[0]) < 0.5   # a real contact transient
    np.testing.assert_allclose(runtime, design, rtol=0, atol=1e-9)
