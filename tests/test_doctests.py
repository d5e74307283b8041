"""The Examples of the law modules and the runtime's parts run (they are documentation that
could rot)."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = ["umbilical_design.hydraulic.command", "umbilical_design.hydraulic.observer",
           "umbilical_design.hydraulic.valve", "umbilical_design.impedance.target",
           "umbilical_design.impedance.contact", "umbilical_design.impedance.adaptive", "umbilical_design.vision.pose", "umbilical_design.runtime.io",
           "umbilical_design.runtime.screen", "umbilical_design.runtime.legs", "umbilical_design.runtime.pose",
           "umbilical_design.runtime.reference", "umbilical_design.runtime.cartesian",
           "umbilical_design.runtime.controller", "umbilical_design.runtime.phases",
           "umbilical_design.vision.chain", "umbilical_design.vision.synthetic", "umbilical_design.kinematics.stewart",
           "umbilical_design.hydraulic.servo", "umbilical_design.parameters",
           "umbilical_design.impedance.params"]


@pytest.mark.parametrize("name", MODULES)
def test_examples_run(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
