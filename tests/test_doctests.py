"""The Examples of the law modules and the runtime's parts run (they are documentation that
could rot)."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = ["umbilical_design.laws.hydraulic.command", "umbilical_design.laws.hydraulic.observer",
           "umbilical_design.laws.hydraulic.jam", "umbilical_design.sim.docking_seeds",
           "umbilical_design.laws.hydraulic.valve", "umbilical_design.laws.impedance.target",
           "umbilical_design.laws.impedance.contact", "umbilical_design.laws.impedance.adaptive", "umbilical_design.laws.vision.pose", "umbilical_design.runtime.io",
           "umbilical_design.runtime.screen", "umbilical_design.runtime.legs", "umbilical_design.runtime.pose",
           "umbilical_design.runtime.reference", "umbilical_design.runtime.cartesian",
           "umbilical_design.runtime.controller", "umbilical_design.runtime.phases",
           "umbilical_design.laws.vision.chain", "umbilical_design.laws.vision.synthetic", "umbilical_design.laws.platform.stewart",
           "umbilical_design.laws.platform.decoupling_refresh",
           "umbilical_design.laws.hydraulic.servo", "umbilical_design.plant.sections.adaptive",
           "umbilical_design.plant.sections.impedance", "umbilical_design.runtime.config_spec",
           "umbilical_design.runtime.config_json", "umbilical_design.app.export.runtime_schema"]


@pytest.mark.parametrize("name", MODULES)
def test_examples_run(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
