"""The scenarios of ``simulate-docking`` (paper §5.2, §5.3, and the faults the runtime must
survive). Positions are relative to the platform's home pose (the paper's "initial zero
position"), in {B}, SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..core.errors import ParameterError

__all__ = ["DockingScenario", "SCENARIOS", "with_overrides"]


@dataclass(frozen=True, kw_only=True)
class DockingScenario:
    """One docking experiment.

    Attributes
    ----------
    name, description
        Its name (``--scenario``) and what it is.
    mode
        'dock': the full §5.3 sequence (dock request, approach, contact, insertion, latch,
        following, undock, return); 'track': §5.2, the approach's tracking only (the runtime's
        'track' request: y and z follow the port, no forward motion), then undock and return.
    duration_s
        Simulated time [s].
    port_start_m
        The port's start (the triangle waves' midpoint) relative to home, x, y, z [m].
    sway_amplitude_m, sway_speed_m_s
        The target simulator's triangle waves per axis [m], [m/s].
    sway_accel_m_s2
        The target simulator's slideways' acceleration at each reversal [m/s^2] (1.0; inf: ideal
        triangle waves). The paper's slideways are stepper-driven: a stepper cannot step its
        carriage's velocity, so the waves' corners are parabolas (``sim.target_simulator``); 1 m/s^2
        (an assumption, the paper gives none) reverses §5.2's 100 mm/s in 0.2 s and rounds each
        corner by v^2 / (2 a) = 5 mm. The ideal wave (inf) puts a velocity step into the mount's
        base at every corner: the port's mount then rings (3.5 Hz) and no causal tracker on 25 Hz
        vision 20 ms late can follow the corner within 7 mm at 50 mm/s.
    sway_hold_s
        The port stands still until this time [s].
    sway_after_latch_s
        If finite: the port stands still until the connector is latched and the waves start this
        long after [s] (``sway_hold_s`` is then not used) -- a latched-following experiment, the
        target simulator started once the latch has closed; NaN: ``sway_hold_s`` alone.
    follow_s
        Latched this long [s], then the docking device unlatches and undock is requested.
    undock_t_s
        'track': undock requested at this time [s] (then the return home).
    force_criterion_n
        The contact-force criterion [N] (Fig. 20c: 150 N).
    fault
        '', 'vision-lost', 'force-spike' or 'stuck-valve'.
    fault_t_s, fault_duration_s
        When the fault starts [s] and how long it lasts (vision-lost) [s].
    expect_safe_stop
        A fault scenario: the run passes when the runtime reaches its safe stop, safely.
    """

    name: str
    description: str
    mode: str = "dock"
    duration_s: float = 70.0
    port_start_m: tuple[float, float, float] = (0.133, -0.026, -0.093)
    sway_amplitude_m: tuple[float, float, float] = (0.0, 0.1, 0.1)
    sway_speed_m_s: tuple[float, float, float] = (0.0, 0.05, 0.04)
    sway_accel_m_s2: float = 1.0
    sway_hold_s: float = 0.0
    sway_after_latch_s: float = math.nan
    follow_s: float = 10.0
    undock_t_s: float = math.inf
    force_criterion_n: float = 150.0
    fault: str = ""
    fault_t_s: float = math.inf
    fault_duration_s: float = 1.0
    expect_safe_stop: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration_s) and 0.0 < self.duration_s <= 3600.0):
            raise ParameterError("duration_s", self.duration_s, "a time in (0, 3600] s")
        for name in ("port_start_m", "sway_amplitude_m", "sway_speed_m_s"):
            v = getattr(self, name)
            if len(v) != 3 or not all(math.isfinite(float(x)) for x in v):
                raise ParameterError(name, list(v), "three finite numbers (x, y, z)")
        if not self.sway_accel_m_s2 > 0.0:
            raise ParameterError("sway_accel_m_s2", self.sway_accel_m_s2, "> 0 m/s^2 (inf: ideal triangle waves)")
        if not (math.isnan(self.sway_after_latch_s) or 0.0 <= self.sway_after_latch_s <= 3600.0):
            raise ParameterError("sway_after_latch_s", self.sway_after_latch_s, "NaN, or a time in [0, 3600] s")
        if self.mode not in ("dock", "track"):
            raise ParameterError("mode", self.mode, "'dock' or 'track'")


_INSERT = ("§5.3: the port sways +-100 mm at 50 mm/s in y and 40 mm/s in z from P1 = [133, -26, -93] mm; "
           "track, approach while the y, z errors are under 10 mm (7 mm within 150 mm), contact, insert, "
           "latch, follow 10 s, undock, return home")

SCENARIOS: dict[str, DockingScenario] = {s.name: s for s in (
    DockingScenario(name="tracking", mode="track", duration_s=30.0, port_start_m=(0.2, 0.0, 0.12),
                    sway_speed_m_s=(0.0, 0.1, 0.08), undock_t_s=25.0,
                    description="§5.2: the port sways +-100 mm at 100 mm/s in y and 80 mm/s in z about "
                                "y = 0, z = 120 mm, 200 mm ahead (assumption: the paper's x = 0 is the "
                                "simulator's own origin); track only, undock at 25 s, return home"),
    DockingScenario(name="inserting", description=_INSERT),
    DockingScenario(name="following", duration_s=45.0, port_start_m=(0.125, 0.0, 0.0),
                    sway_amplitude_m=(0.01, 0.1, 0.1), sway_speed_m_s=(0.01, 0.1, 0.08), sway_after_latch_s=0.5,
                    follow_s=25.0, force_criterion_n=300.0,
                    description="latched following (§5.2's speeds): the port 125 mm ahead on the axis "
                                "(the 97 mm pins' tips 28 mm short of it) until 0.5 s after the latch closes, "
                                "then swaying "
                                "+-10 mm at 10 mm/s in x and +-100 mm at 100 and 80 mm/s in y and z; the contact "
                                "force within 300 N (the conclusions' limit); undock after 25 s latched, "
                                "return home (45 s: the relax before the latch opens takes up to 4.4 s "
                                "at these speeds)"),
    DockingScenario(name="latched-stop", duration_s=20.0, port_start_m=(0.125, 0.0, 0.0),
                    sway_amplitude_m=(0.01, 0.1, 0.1), sway_speed_m_s=(0.01, 0.1, 0.08), sway_after_latch_s=0.5,
                    follow_s=60.0, force_criterion_n=300.0, fault="force-spike", fault_t_s=12.0,
                    expect_safe_stop=True,
                    description="following, with one force-plate sample of twice the contact-force limit at 12 s "
                                "while latched and the port swaying at §5.2's speeds: the runtime stops "
                                "safely and, latched, stays compliant (the true contact force within 300 N)"),
    DockingScenario(name="vision-lost", description="inserting, with no camera frame from 4 s to 5 s (during the "
                    "approach): the runtime must stop safely", duration_s=12.0, fault="vision-lost",
                    fault_t_s=4.0, fault_duration_s=1.0, expect_safe_stop=True),
    DockingScenario(name="force-spike", description="inserting, with one force-plate sample of twice the contact-force "
                    "limit at 4 s: the runtime must stop safely", duration_s=12.0, fault="force-spike",
                    fault_t_s=4.0, expect_safe_stop=True),
    DockingScenario(name="stuck-valve", description="inserting, with leg 1's valve stuck at its command of 4 s: the "
                    "runtime must detect it and stop", duration_s=12.0, fault="stuck-valve", fault_t_s=4.0,
                    expect_safe_stop=True),
)}
"""The scenarios by name."""


def with_overrides(sc: DockingScenario, **overrides) -> DockingScenario:
    """``sc`` with every override that is not None applied (validated again)."""
    return replace(sc, **{k: v for k, v in overrides.items() if v is not None})
