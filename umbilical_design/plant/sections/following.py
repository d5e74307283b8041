"""Plant-file section ``[following]``: the port's motion the target impedance must follow
(paper §5.2, §5.3), the port tracker that estimates it from vision, the force budget of the
docking, and the guide pin the return and the retract must clear. Declared once with unit,
meaning and bounds (loaded strictly by ``plant``).

Every key has a declared default (the §5 values): a plant file may leave out any of them, or the
whole section (:data:`DEFAULT_FOLLOWING`). Axes: x (insertion), y, z [m,
m/s, m/s^2], then roll, pitch, yaw [rad, rad/s, rad/s^2].
"""

from __future__ import annotations

from dataclasses import dataclass

from ...core.schema import check_bounds, literal_defaults, param


def _six(unit: str, doc: str, **bounds: float):
    return param(unit=unit, doc=doc + " (x, y, z [m...]; roll, pitch, yaw [rad...])", kind=list, length=6, **bounds)


@dataclass(frozen=True, kw_only=True)
class Following:
    """The port's motion per axis and what following it may cost (impedance-check's following
    verdicts, ``impedance.following``), the port tracker the runtime runs (``laws.impedance.port_tracker``)
    and the guide pin (the runtime's return and retract)."""

    port_speed_m_s: tuple[float, ...] = _six("m/s | rad/s", "port speed to follow; x: receding from the connector",
                                             ge=0, le=10, default=(0.01, 0.05, 0.04, 0.0, 0.0, 0.0),
                                             why="section 5.3's 50 mm/s in y, 40 mm/s in z; x: the rocket receding at 10 mm/s")
    port_accel_m_s2: tuple[float, ...] = _six("m/s^2 | rad/s^2", "port acceleration to follow (sustained: a sway "
                                              "of amplitude A at speed v has a = v^2/A)", ge=0, le=100, default=(0.001, 0.025, 0.016, 0.0, 0.0, 0.0),
                                              why='a sustained +-100 mm sway at those speeds: a = v^2/A; x: 1 mm/s^2')
    vision_latency_s: float = param(unit="s", doc="age of a vision sample when it arrives (its stamp is the capture "
                                    "time; the tracker extrapolates by the age)", ge=0, lt=1, default=0.04,
                                    why='one 25 Hz frame')
    tracker_discount: float = param(unit="1", doc="theta of the port tracker (critically damped alpha-beta filter "
                                    "at the vision rate: alpha = 1 - theta^2, beta = (1 - theta)^2) while the port "
                                    "is held by the pins or the latch", gt=0, lt=1, default=0.5,
                                    why='alpha = 0.75, beta = 0.25: settles in about four frames')
    free_tracker_discount: float = param(unit="1", doc="theta of the port tracker while the port moves free of the "
                                         "pins (the approach; docking or withdrawing with the pins' tips in the "
                                         "chamfers)", gt=0, lt=1, default=0.05,
                                         why='alpha = 0.9975, beta = 0.9025: the newest frame and the last chord')
    force_budget_n: float = param(unit="N", doc="contact force the following may spend at most (Fig. 20c: 150 N; "
                                  "below limits.contact_force_limit_n)", gt=0, default=150.0,
                                  why='Fig. 20c: 150 N')
    pin_clear_margin_m: float = param(unit="m", doc="margin beyond the guide pin's length ([docking] pin_length_m) "
                                      "that counts as out of the hole: the return withdraws along -x this far past "
                                      "the pin before moving sideways", ge=0, lt=0.5, default=0.01,
                                      why='10 mm past the guide pin')

    def __post_init__(self) -> None:
        check_bounds(self, "following.")


DEFAULT_FOLLOWING = Following(**literal_defaults(Following))
"""The section a plant file without ``[following]`` gets: every field's declared default."""
