"""``umbilical-design``: thin commands over the library, one module per command.

Each command module imports only click and the CLI plumbing at import time; a command's heavy
dependencies (numpy, scipy, casadi, matplotlib, sympy) are imported inside it, so ``--help``
stays fast.
"""

from __future__ import annotations

import click

from ...core.version import __version__
from .support import LazyCommands, OneLineErrorsGroup

# name -> the command's module and attribute, imported when the command is looked up (start-up:
# `check-gains FILE` imports the check-gains module alone); a command may also be added eagerly
# below with main.add_command
COMMANDS = {
    "init": "umbilical_design.app.cli.init:init",
    "place-poles": "umbilical_design.app.cli.place_poles:place_poles",
    "flow-compensation": "umbilical_design.app.cli.flow_compensation:flow_compensation",
    "impedance-check": "umbilical_design.app.cli.impedance_check:impedance_check",
    "simulate-adaptive": "umbilical_design.app.cli.simulate_adaptive:simulate_adaptive",
    "design": "umbilical_design.app.cli.design:design",
    "check-gains": "umbilical_design.app.cli.check_gains:check_gains",
    "workspace": "umbilical_design.app.cli.workspace:workspace",
    "robustness": "umbilical_design.app.cli.robustness:robustness",
    "simulate-docking": "umbilical_design.app.cli.simulate_docking:simulate_docking",
    "report": "umbilical_design.app.cli.report:report",
    "export": "umbilical_design.app.cli.export:export",
    "certify": "umbilical_design.app.cli.certify:certify",
    "keygen": "umbilical_design.app.cli.keygen:keygen",
}


@click.group(cls=OneLineErrorsGroup, commands=LazyCommands(COMMANDS),
             context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(__version__, prog_name="umbilical-design")
def main() -> None:
    """Control design for a hydraulic Stewart-platform rocket umbilical.

    Design the servo, impedance and adaptive gains for a rig, prove them, and write the gain
    file the runtime controller runs. Every command runs with no arguments on the rig shipped
    with the package (the paper's Table 1 cylinder, 14 MPa supply).
    """


__all__ = ["main"]
