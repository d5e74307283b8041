"""``umbilical-design``: thin commands over the library, one module per command.

Each command module imports only click and the CLI plumbing at import time; a command's heavy
dependencies (numpy, scipy, casadi, matplotlib, sympy) are imported inside it, so ``--help``
stays fast.
"""

from __future__ import annotations

import click

from .. import __version__
from .._cli_support import OneLineErrorsGroup
from .check_gains import check_gains
from .design import design
from .flow_compensation import flow_compensation
from .impedance_check import impedance_check
from .place_poles import place_poles
from .robustness import robustness
from .simulate_adaptive import simulate_adaptive
from .simulate_docking import simulate_docking
from .workspace import workspace


@click.group(cls=OneLineErrorsGroup,
             context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(__version__, prog_name="umbilical-design")
def main() -> None:
    """Control design for a hydraulic Stewart-platform rocket umbilical.

    Design the servo, impedance and adaptive gains for a rig, prove them, and write the gain
    file the runtime controller runs. Every command runs with no arguments on the rig shipped
    with the package (the paper's Table 1 cylinder, 14 MPa supply).
    """


for _command in (place_poles, flow_compensation, impedance_check, simulate_adaptive, design, check_gains, workspace):
    main.add_command(_command)
main.add_command(robustness)
main.add_command(simulate_docking)

__all__ = ["main"]
