"""Impedance control (paper §4): the laws -- the target-impedance step (eq. 45), contact models
(eq. 55), the adaptive estimator (eqs. 64-82) -- and THE axis-impedance type (``params``)
exported here; the contact-stability verdicts (``stability``, eqs. 52-54), the steady-state
force error (``force_error``, eqs. 55-63) and the impedance-check job (``check``) are imported
from their modules."""

from .adaptive import ORIGIN, AdaptiveEstimator, AdaptiveParams, adaptive_update, desired_position, lyapunov
from .contact import spring_damper_force
from ...plant.sections.impedance import AxisImpedance
from .target import ImpedanceFilter, impedance_drive, impedance_filter, impedance_step, target_impedance_zoh

__all__ = ["ORIGIN", "AdaptiveEstimator", "AdaptiveParams", "AxisImpedance", "ImpedanceFilter", "adaptive_update", "desired_position",
           "impedance_drive", "impedance_filter", "impedance_step", "lyapunov", "spring_damper_force",
           "target_impedance_zoh"]
