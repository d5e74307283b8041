"""The controller that runs a gain file on the machine, and its parts.

Imports numpy and the package's own laws and gain file only (no sympy, matplotlib, click,
scipy, casadi or python-control).
"""

from .cartesian import CartesianImpedance
from .config import RuntimeConfig
from .controller import Controller
from .io import REQUESTS, Command, Measurement
from .legs import LegServos, LegServoSettings
from .phases import Phase, PhaseMachine, Transition
from .pose import PoseEstimator
from .reference import ReferenceGenerator, ReferenceLimits
from .screen import MeasurementScreen, ScreenLimits
from .state import ControllerState, SubPhase

__all__ = ["REQUESTS", "CartesianImpedance", "Command", "Controller", "ControllerState", "LegServoSettings",
           "LegServos", "Measurement", "MeasurementScreen", "Phase", "PhaseMachine", "PoseEstimator",
           "ReferenceGenerator", "ReferenceLimits", "RuntimeConfig", "ScreenLimits", "SubPhase", "Transition"]
