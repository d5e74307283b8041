"""Gain-file section ``[following]``: the port motion each axis' impedance was
designed to follow, what each axis was designed for (its criteria), and the evidence of the
following verdicts (``impedance.following``), which check-gains recomputes from the stored
inputs and the ``[impedance]`` section (``verify.following``).

Written by ``impedance-check --write`` and ``design`` beside ``[impedance]``; a change of
``[impedance]`` removes it (its proof used that impedance).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..core.schema import check_bounds, param
from ..core.errors import GainFileError

LAWS = ("eq45-port-motion",)
"""The runtime laws a following proof can be for: eq. 45 with the port's tracked motion."""


def _error(field: str, value: object, accepted: str) -> GainFileError:
    return GainFileError(field, value, accepted)


def _six(unit: str, doc: str, **bounds: float) -> Any:
    return param(unit=unit, doc=doc + " (x, y, z, roll, pitch, yaw)", kind=list, length=6, **bounds)


@dataclass(frozen=True, kw_only=True)
class FollowingSection:
    """The following proof of the target impedance (impedance-check's following verdicts)."""

    law: str = param(unit="", doc="the runtime law judged: eq. 45 with the port's tracked X_d' (runtime.cartesian)",
                     kind=str, choices=LAWS)
    port_speed: tuple[float, ...] = _six("m/s | rad/s", "port speed followed", ge=0)
    port_accel: tuple[float, ...] = _six("m/s^2 | rad/s^2", "port acceleration followed", ge=0)
    vision_period_s: float = param(unit="s", doc="port tracker's sample period (1 / rates.vision_hz)", gt=0)
    vision_latency_s: float = param(unit="s", doc="vision samples' age on arrival", ge=0)
    tracker_discount: float = param(unit="1", doc="theta of the port tracker", gt=0, lt=1)
    gamma2_1_per_s: float = param(unit="1/s", doc="the estimator's gamma2 (its x_e~ lag)", gt=0)
    contact_gate_n: float = param(unit="N", doc="least x force that keeps the estimator running", ge=0)
    force_budget_n: float = param(unit="N", doc="contact force the following may spend", gt=0)
    lag_limit_m: float = param(unit="m", doc="lateral lag allowed (limits.tracking_error_near_m)", gt=0)
    criteria: str = param(unit="", doc="what each axis was designed for: 'axis: criterion, ...; axis: ...'", kind=str)
    following_lag_m: tuple[float, ...] = _six("m | rad", "steady lag (lateral: no contact; x: softest k_e)", ge=0)
    following_force_n: tuple[float, ...] = _six("N | N m", "force to follow at the stiffest k_e", ge=0)
    contact_min_force_n: float = param(unit="N", doc="x: the least contact force while the port recedes")
    k_d_scale: tuple[float, ...] = _six("1", "k_d multiple --suggest needed to meet contact and following", gt=0)

    def __post_init__(self) -> None:
        check_bounds(self, "following.", _error)


def criteria_text(criteria: dict[str, tuple[str, ...]], axes) -> str:
    """The ``criteria`` string of the axes named in ``axes`` (file order)."""
    return "; ".join(f"{a}: {', '.join(criteria[a])}" for a in axes)


__all__ = ["FollowingSection", "LAWS", "criteria_text"]
