"""The dispersion file: strict parsing (every bad field named with its value and range),
the distributions against scipy's and closed forms, and index-keyed sampling."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from umbilical_design.core.errors import ParameterError
from umbilical_design.robustness.dispersions import (Distribution, dispersions_from_dict, load_dispersions,
                                                     shipped_dispersion_bytes)
from umbilical_design.robustness.parameters import BY_NAME, PARAMETERS
from umbilical_design.robustness.sampling import noise_seed, sample_values, uniform_variates

from tests.robustness.conftest import REPO, breaking_doc


def test_shipped_file_parses_and_the_example_copy_is_identical():
    d = load_dispersions()
    assert (REPO / "examples" / "dispersions.toml").read_bytes() == shipped_dispersion_bytes()
    # the list: bulk modulus, masses and inertia, leakage, valve, friction, port, noise, latency, sway
    for name in ("bulk_modulus_factor", "platform_mass_factor", "payload_mass_factor", "platform_inertia_factor",
                 "internal_leakage_factor", "valve_frequency_factor", "viscous_friction_factor", "coulomb_friction_n",
                 "port_stiffness_factor", "port_position_error_m", "force_noise_factor", "position_noise_factor",
                 "vision_latency_s", "sway_amplitude_m", "sway_speed_m_s"):
        assert name in d.distributions
    assert {d.distributions[n].kind for n in d.names} == {"uniform", "log-uniform", "truncated-normal"}


BAD = [
    (("schema",), "umbilical-plant/1", "schema"),
    (("parameters", "bulk_modulus_factor", "low"), -0.5, "parameters.bulk_modulus_factor.low"),
    (("parameters", "bulk_modulus_factor", "high"), math.inf, "parameters.bulk_modulus_factor.high"),
    (("parameters", "bulk_modulus_factor", "high"), "1.0", "parameters.bulk_modulus_factor.high"),
    (("parameters", "bulk_modulus_factor", "high"), 0.2, "parameters.bulk_modulus_factor.high"),
    (("parameters", "bulk_modulus_factor", "distribution"), "gamma", "parameters.bulk_modulus_factor.distribution"),
    (("parameters", "bulk_modulus_factor", "mean"), 1.0, "parameters.bulk_modulus_factor.mean"),
    (("parameters", "bulk_modulus_factor", "low"), 50.0, "parameters.bulk_modulus_factor.low"),
    (("parameters", "bulk_modulus", ), {"distribution": "uniform", "low": 1, "high": 2}, "parameters.bulk_modulus"),
    (("criteria", "force_error_max_fraction"), 0.0, "criteria.force_error_max_fraction"),
    (("criteria", "extra"), 1.0, "criteria.extra"),
    (("extra",), 1, "extra"),
]


@pytest.mark.parametrize("path, value, field", BAD)
def test_a_bad_field_is_named_with_its_value_and_range(path, value, field):
    doc = copy.deepcopy(breaking_doc())
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(ParameterError) as exc:
        dispersions_from_dict(doc)
    assert exc.value.field == field
    assert "\n" not in str(exc.value) and str(exc.value).startswith(field)


def test_missing_keys_are_named():
    doc = breaking_doc()
    del doc["parameters"]["bulk_modulus_factor"]["high"]
    with pytest.raises(ParameterError, match=r"parameters.bulk_modulus_factor.high.*missing"):
        dispersions_from_dict(doc)
    doc = breaking_doc()
    del doc["criteria"]
    with pytest.raises(ParameterError, match="criteria"):
        dispersions_from_dict(doc)


def test_normal_must_stay_inside_the_accepted_range_and_log_uniform_positive():
    doc = breaking_doc()
    doc["parameters"]["bulk_modulus_factor"] = {"distribution": "normal", "mean": 1.0, "std": 0.2}
    with pytest.raises(ParameterError, match=r"mean \+- 9 std .* accepted range \(0, 10\]"):
        dispersions_from_dict(doc)
    doc["parameters"]["bulk_modulus_factor"] = {"distribution": "normal", "mean": 1.0, "std": 0.1}
    assert dispersions_from_dict(doc).distributions["bulk_modulus_factor"].kind == "normal"
    doc["parameters"]["port_position_error_m"] = {"distribution": "log-uniform", "low": -0.01, "high": 0.01}
    with pytest.raises(ParameterError, match="log-uniform"):
        dispersions_from_dict(doc)


U = np.linspace(0.001, 0.999, 999)


def test_quantile_functions_against_scipy_and_closed_forms():
    from scipy import stats

    u = Distribution("uniform", low=2.0, high=5.0).ppf(U)
    assert np.allclose(u, 2.0 + 3.0 * U, rtol=0, atol=1e-15)
    lu = Distribution("log-uniform", low=0.1, high=10.0).ppf(U)
    assert np.allclose(np.log10(lu), -1.0 + 2.0 * U, atol=1e-12)     # uniform in log10 over two decades
    n = Distribution("normal", mean=1.0, std=0.1).ppf(U)
    assert np.allclose(stats.norm.cdf(n, 1.0, 0.1), U, atol=1e-12)
    t = Distribution("truncated-normal", mean=0.0, std=1.0, low=-1.0, high=2.0).ppf(U)
    # closed form of the truncated normal's CDF: (Phi(x) - Phi(a)) / (Phi(b) - Phi(a))
    phi = stats.norm.cdf
    assert np.allclose((phi(t) - phi(-1.0)) / (phi(2.0) - phi(-1.0)), U, atol=1e-10)
    assert t.min() >= -1.0 and t.max() <= 2.0


def test_samples_depend_on_the_index_only():
    d = dispersions_from_dict(breaking_doc())
    batch = sample_values(d, 11, range(50))
    alone = np.array([sample_values(d, 11, [i])[0] for i in (49, 3, 17)])
    assert np.array_equal(alone, batch[[49, 3, 17]])
    assert not np.array_equal(sample_values(d, 12, [3]), batch[[3]])
    # each parameter has its own variate slot: adding a parameter changes no other's draws
    doc = breaking_doc()
    doc["parameters"]["sway_speed_m_s"] = {"distribution": "uniform", "low": 0.0, "high": 0.001}
    wider = sample_values(dispersions_from_dict(doc), 11, range(50))
    assert np.array_equal(wider[:, :3], batch)
    assert len(uniform_variates(11, 0)) == len(PARAMETERS)
    assert noise_seed(11, 3) == noise_seed(11, 3) != noise_seed(11, 4)


def test_sampled_values_follow_their_distribution():
    d = dispersions_from_dict(breaking_doc())
    v = sample_values(d, 0, range(4000))[:, 0]                 # bulk modulus, uniform [0.3, 1.0]
    assert v.min() >= 0.3 and v.max() <= 1.0
    # mean 0.65, std 0.7/sqrt(12) = 0.202: the sample mean within 4 standard errors
    assert abs(v.mean() - 0.65) < 4 * 0.202 / math.sqrt(4000)


def test_every_parameter_range_text_names_its_unit():
    assert BY_NAME["bulk_modulus_factor"].range_text() == "(0, 10] x nominal"
    assert BY_NAME["port_position_error_m"].range_text() == "[-0.05, 0.05] m"
