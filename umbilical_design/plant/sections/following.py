"""Plant-file section ``[following]``: the port's motion the target impedance must follow
(paper §5.2, §5.3), the port tracker that estimates it from vision, the force budget of the
docking, and the guide pin the return and the retract must clear. Declared once with unit,
meaning and bounds (loaded strictly by ``plant``).

The section is optional in a plant file: absent, :data:`DEFAULT_FOLLOWING` (the §5 values
below) applies, so plant files written before it keep loading. Axes: x (insertion), y, z [m,
m/s, m/s^2], then roll, pitch, yaw [rad, rad/s, rad/s^2].
"""

from __future__ import annotations

from dataclasses import dataclass

from ...core.schema import check_bounds, param


def _six(unit: str, doc: str, **bounds: float):
    return param(unit=unit, doc=doc + " (x, y, z [m...]; roll, pitch, yaw [rad...])", kind=list, length=6, **bounds)


@dataclass(frozen=True, kw_only=True)
class Following:
    """The port's motion per axis and what following it may cost (impedance-check's following
    verdicts, ``impedance.following``), the port tracker the runtime runs (``laws.impedance.port_tracker``)
    and the guide pin (the runtime's return and retract)."""

    port_speed_m_s: tuple[float, ...] = _six("m/s | rad/s", "port speed to follow; x: receding from the connector",
                                             ge=0, le=10)
    port_accel_m_s2: tuple[float, ...] = _six("m/s^2 | rad/s^2", "port acceleration to follow (sustained: a sway "
                                              "of amplitude A at speed v has a = v^2/A)", ge=0, le=100)
    vision_latency_s: float = param(unit="s", doc="age of a vision sample when it arrives (its stamp is the capture "
                                    "time; the tracker extrapolates by the age)", ge=0, lt=1)
    tracker_discount: float = param(unit="1", doc="theta of the port tracker (critically damped alpha-beta filter "
                                    "at the vision rate: alpha = 1 - theta^2, beta = (1 - theta)^2) while the port "
                                    "is held by the pins or the latch", gt=0, lt=1)
    free_tracker_discount: float = param(unit="1", doc="theta of the port tracker while the port moves free of the "
                                         "pins (the approach; docking or withdrawing with the pins' tips in the "
                                         "chamfers)", gt=0, lt=1)
    force_budget_n: float = param(unit="N", doc="contact force the following may spend at most (Fig. 20c: 150 N; "
                                  "below limits.contact_force_limit_n)", gt=0)
    pin_clear_margin_m: float = param(unit="m", doc="margin beyond the guide pin's length ([docking] pin_length_m) "
                                      "that counts as out of the hole: the return withdraws along -x this far past "
                                      "the pin before moving sideways", ge=0, lt=0.5)

    def __post_init__(self) -> None:
        check_bounds(self, "following.")


DEFAULT_FOLLOWING = Following(
    # §5.3: 50 mm/s in y, 40 mm/s in z (triangle waves of +-100 mm: a sustained sway of that amplitude
    # and speed has a = v^2/A = 0.025 and 0.016 m/s^2); x: the rocket receding at 10 mm/s (a = 1 mm/s^2),
    # which the paper does not give; rotations still
    port_speed_m_s=(0.01, 0.05, 0.04, 0.0, 0.0, 0.0),
    port_accel_m_s2=(0.001, 0.025, 0.016, 0.0, 0.0, 0.0),
    vision_latency_s=0.04,        # one 25 Hz frame
    tracker_discount=0.5,         # alpha = 0.75, beta = 0.25: settles in ~4 frames
    free_tracker_discount=0.05,   # alpha = 0.9975, beta = 0.9025: the newest frame and the last chord
    force_budget_n=150.0,         # Fig. 20c
    pin_clear_margin_m=0.01,
)
"""The §5 values a plant file without ``[following]`` gets."""
