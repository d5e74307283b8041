"""The controller that runs a gain file on the machine.

Imports numpy and the package's own laws only (no sympy, matplotlib, click, scipy, casadi or
python-control).
"""

from .controller import Command, Controller, Measurement
from .phases import Phase

__all__ = ["Command", "Controller", "Measurement", "Phase"]
