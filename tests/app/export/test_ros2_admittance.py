"""The parameter file's contents: every number from the gain file, the placeholders the header
lists, floats written so that ROS 2 and YAML 1.1 both read them as floats; the modules'
Examples run."""

from __future__ import annotations

import doctest
import hashlib
import importlib
import math

import numpy as np
import pytest
import yaml

from umbilical_design.app.export.ros2_admittance import (PLACEHOLDER_PREFIX, export_ros2_admittance, placeholders,
                                                         yaml_scalar)
from umbilical_design.app.export.ros2_rules import flatten
from umbilical_design.gainfile.file import load_gainfile

from tests.conftest import REPO

SHIPPED = REPO / "examples" / "gains.toml"


@pytest.fixture(scope="module")
def exported():
    gf = load_gainfile(SHIPPED)
    e = export_ros2_admittance(gf, source="gains.toml", sha256=hashlib.sha256(SHIPPED.read_bytes()).hexdigest(),
                               update_rate_hz=1000, tool_version="test")
    return gf, e


def test_every_number_comes_from_the_gain_file(exported):
    gf, e = exported
    assert e.ok, e.failures
    p = yaml.safe_load(e.text)["admittance_controller"]["ros__parameters"]
    imp, body = gf.impedance, gf.plant.body
    a = p["admittance"]
    assert a["mass"] == list(imp.mass) and a["stiffness"] == list(imp.stiffness)
    zeta = np.array(imp.damping) / (2 * np.sqrt(np.array(imp.mass) * np.array(imp.stiffness)))
    assert a["damping_ratio"] == list(zeta)                     # exactly: the same arithmetic, written in full
    assert a["selected_axes"] == [True] * 6 and a["joint_damping"] == 0.0
    assert p["ft_sensor"]["filter_coefficient"] == 1.0
    cog = p["gravity_compensation"]["CoG"]
    assert cog["pos"] == [c - o for c, o in zip(body.front_cog_m, body.force_plate_m)]
    assert cog["force"] == pytest.approx(body.front_mass_kg * math.sqrt(sum(g * g for g in body.gravity_m_s2)), rel=1e-15)
    numbers = [v for v in flatten(p).values() if isinstance(v, float) or (isinstance(v, list) and v and isinstance(v[0], float))]
    assert len(numbers) == 7                                     # and no other number is written


def test_the_header_lists_every_placeholder(exported):
    _, e = exported
    p = yaml.safe_load(e.text)["admittance_controller"]["ros__parameters"]
    strings = {n for n, v in flatten(p).items()
               if isinstance(v, str) or (isinstance(v, list) and v and isinstance(v[0], str))}
    names = set(placeholders(p))
    assert names == strings - {"command_interfaces", "state_interfaces"}
    for n in names:
        assert f"#   {n}: " in e.text
    assert all(PLACEHOLDER_PREFIX not in line for line in e.text.splitlines()
               if ("command_interfaces" in line or "state_interfaces" in line))


@pytest.mark.parametrize("value", [1e-05, 1e20, -2.5e-300, 0.0, 5.0, 23.19801989216667, 1.7976931348623157e308])
def test_floats_are_written_as_floats(value):
    text = yaml_scalar(value)
    assert "." in text.split("e")[0]                          # ROS 2 reads '5' as an integer
    parsed = yaml.safe_load(f"v: {text}")["v"]
    assert isinstance(parsed, float) and parsed == value


@pytest.mark.parametrize("name", ["umbilical_design.app.export.ros2_rules", "umbilical_design.app.export.ros2_discrete",
                                  "umbilical_design.app.export.ros2_admittance"])
def test_examples_run(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
