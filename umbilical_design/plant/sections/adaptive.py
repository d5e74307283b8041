"""Parameter dataclasses of the laws, declared once with unit, meaning and bounds.

The bottom layer (with ``plant``): the plant file and the gain file compose these, the laws
take them. Nothing here imports a law.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...core.schema import check_bounds, derived, param
from ...core.errors import ParameterError

__all__ = ["AdaptiveParams"]


@dataclass(frozen=True, kw_only=True)
class AdaptiveParams:
    """Gains, bounds and gating of the estimator (eqs. 78-79; erratum to eq. 73 (docs/errata.md):
    frozen out of contact).

    Attributes
    ----------
    gamma1
        Stiffness adaptation gain [1/(m^2 s)] (eq. 78).
    gamma2
        Position adaptation gain [1/s] (eq. 79).
    stiffness_min, stiffness_max
        Bounds of k_e~ [N/m].
    contact_gate_n
        Measured force at or below which the estimator is frozen [N].
    freeze_out_of_contact
        Freeze it out of contact (eq. 73 holds only in contact).

    Examples
    --------
    >>> p = AdaptiveParams(gamma1=0.4, gamma2=2.0, stiffness_min=100.0, stiffness_max=1e5, contact_gate_n=0.5,
    ...                    freeze_out_of_contact=True)
    >>> p.stiffness_max > p.stiffness_min
    True
    """

    gamma1: float = param(unit="1/(m^2 s)", doc="stiffness adaptation gain gamma1 (eq. 78)", gt=0, default=400.0,
                          why="the paper's section 4.5 value")
    gamma2: float = param(unit="1/s", doc="position adaptation gain gamma2 (eq. 79)", gt=0, default=3.4,
                          why="the paper's section 4.5 value")
    stiffness_min: float = param(unit="N/m", doc="lower bound of k_e~", gt=0,
                                 default=derived("environment.stiffness_min[0] / 100 (two decades below the "
                                                 "environment range along x)",
                                                 'environment.stiffness_min',
                                                 compute=lambda k: k[0] / 100.0))
    stiffness_max: float = param(unit="N/m", doc="upper bound of k_e~", gt=0,
                                 default=derived("environment.stiffness_max[0] x 100 (two decades above the "
                                                 "environment range along x)",
                                                 'environment.stiffness_max',
                                                 compute=lambda k: k[0] * 100.0))
    contact_gate_n: float = param(unit="N", doc="measured force at or below which the estimator is frozen", ge=0, default=0.5,
                                  why="10 sigma of the shipped force plate's 0.05 N noise")
    freeze_out_of_contact: bool = param(unit="", doc="freeze the estimator out of contact (eq. 73 holds only in contact)", kind=bool, default=True,
                                        why='eq. 73 holds only in contact')

    def __post_init__(self) -> None:
        check_bounds(self, "adaptive.")
        if self.stiffness_min >= self.stiffness_max:
            raise ParameterError("adaptive.stiffness_min", self.stiffness_min,
                                 f"must be below adaptive.stiffness_max = {self.stiffness_max:g} N/m")
