"""The simulated sensors of a docking run (:class:`SensorSettings`): the rig's ``[sensors]`` and
what a scenario adds. Defined here, below the runtime, because the docking proof binds their
digest (``verify.docking``: ``docking.sensors``), which the runtime's activation checks as
check-gains does; ``sim.sensors`` simulates them."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from ..core.errors import ParameterError
from ..plant.sections.sensors import Sensors

__all__ = ["SensorSettings"]


@dataclass(frozen=True, kw_only=True)
class SensorSettings(Sensors):
    """The simulated sensors of one run: the rig's ``[sensors]`` as the plant file declares them
    (every field of :class:`~umbilical_design.plant.sections.sensors.Sensors`, with its unit,
    meaning and bounds: noise, bias, latency and dropouts, and which sensors are fitted) and what
    a scenario adds, which is no fact of the rig. Build it with :meth:`for_plant`.

    Attributes
    ----------
    vision_outage_s
        (start, end) [s]: no frame arrives in this window (the vision-lost fault); None: none.
    force_spike
        (time [s], Fx [N]): one force sample replaced by this Fx (the force-spike fault); None.
    force_reads
        'plate': what the force plate measures (contact plus the inertial force and weight of
        what is in front of it, tared); 'contact': an idealised sensor reading the contact
        wrench alone -- a diagnostic, to see what the runtime does past the plate's inertia.
    """

    vision_outage_s: tuple[float, float] | None = None
    force_spike: tuple[float, float] | None = None
    force_reads: str = "plate"

    @classmethod
    def for_plant(cls, plant, **overrides) -> "SensorSettings":
        """The plant file's ``[sensors]`` with ``overrides`` (None: keep; the CLI's
        ``--vision-noise-px`` etc., a test's quiet sensor, a scenario's fault)."""
        kw = {f.name: getattr(plant.sensors, f.name) for f in fields(Sensors)}
        kw.update({k: v for k, v in overrides.items() if v is not None})
        return cls(**kw)

    def __post_init__(self) -> None:
        super().__post_init__()          # the [sensors] bounds, named sensors.FIELD
        for name in ("vision_outage_s", "force_spike"):
            v = getattr(self, name)
            if v is not None and not (len(v) == 2 and all(math.isfinite(float(x)) for x in v)):
                raise ParameterError(name, v, "two finite numbers, or None")
        if self.force_reads not in ("plate", "contact"):
            raise ParameterError("force_reads", self.force_reads, "'plate' or 'contact'")
