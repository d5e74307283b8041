"""Fast paths stay fast: --help loads no numerical library."""

from __future__ import annotations

import subprocess
import sys

import pytest

HEAVY = ["sympy", "matplotlib", "control", "scipy", "casadi", "numpy"]

PROBE = """
import sys
from umbilical_design.app.cli import main
try:
    main({args!r})
except SystemExit:
    pass
print("LOADED:" + ",".join(m for m in {heavy!r} if m in sys.modules))
"""


def _commands():
    from umbilical_design.app.cli import main
    return [[name, "--help"] for name in main.commands]


@pytest.mark.parametrize("args", [["--help"], ["--version"], *_commands()])
def test_help_imports_no_numerical_library(args):
    out = subprocess.run([sys.executable, "-c", PROBE.format(args=args, heavy=HEAVY)],
                         capture_output=True, text=True, check=True).stdout.strip().splitlines()[-1]
    assert out == "LOADED:", f"{args} imported {out}"


def test_place_poles_json_avoids_control_sympy_matplotlib():
    probe = PROBE.format(args=["place-poles", "--json"], heavy=["sympy", "matplotlib", "control", "casadi", "scipy"])
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "LOADED:"
