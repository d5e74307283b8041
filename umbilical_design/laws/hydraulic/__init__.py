"""Hydraulic servo (paper §3): the laws -- valve flow and compensation (eqs. 15-24), the linear
servo model (eqs. 25-34), the three-state command (eq. 36), the leg-state observer -- exported
here; the design jobs (``three_state``, ``place``, ``pid``, ``flow_study``, ``symbolic``) are
imported from their modules."""

from .command import ThreeStateGains, saturate, three_state_commands
from .observer import (LegStates, ObserverCoefficients, SampledLoop, observer_coefficients, observer_correct,
                       observer_gain, observer_predict, sampled_loop)
from .servo import ServoModel, servo_model
from .valve import FlowCompensation, ValveModel

__all__ = ["FlowCompensation", "LegStates", "ObserverCoefficients", "SampledLoop", "ServoModel", "ThreeStateGains",
           "ValveModel", "observer_coefficients", "observer_correct", "observer_gain", "observer_predict",
           "sampled_loop", "saturate", "servo_model", "three_state_commands"]
