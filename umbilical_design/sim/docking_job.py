"""``simulate-docking``'s job: the runtime :class:`~umbilical_design.runtime.Controller`, built
from the gain file exactly as on the machine, ticking at its servo rate against the docking
world (the plant's physics), the target simulator and the sensors; the operator's requests and
the docking device's latch as the rig's supervisor sends them. The simulation never reaches
inside the controller: it reads only the :class:`~umbilical_design.runtime.io.Command` the tick
returns.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ..gainfile.file import GainFile
from ..runtime import Controller, Measurement, Phase
from .docking_result import COLUMNS, DockingRun
from ..verify.docking_scenarios import DockingScenario
from .target_simulator import TargetSimulator
from .sensors import SensorSettings, SensorSuite
from .world import DockingWorld
from .reference_plant import ReferenceWorld
from ..verify.scenario_workspace import port_path
from .capture import PinGeometry

__all__ = ["DockingRun", "HOME_HOLD_S", "SAFE_STOP_HOLD_S", "run_docking", "world_class"]

SAFE_STOP_HOLD_S = 2.0
"""A run ends this long [s] after the runtime enters its safe stop: it holds there until the
operator's reset, which the scenarios do not send."""

HOME_HOLD_S = 1.0
"""A run ends this long [s] after the runtime is back home once the undock was requested (its
return ended in the preparation phase): the scenario has nothing left to do, and the last second
shows the platform holding there (``returned_home`` judges the last tick). A 70 s ``inserting``
that is home at 20 s costs 21 s of simulation."""


def world_class(name: str):
    """The plant physics by name: 'world' (``sim.world.DockingWorld``: legs with chambers, the
    pin in the holes, the compliant port mount) or 'reference' (``sim.reference_plant.ReferenceWorld``:
    eq. 14 on legs in load pressure, a spring along x; the cross-check, proving nothing)."""
    if name == "reference":
        return ReferenceWorld
    return DockingWorld


@dataclass
class _Supervisor:
    """The rig's supervisor: the operator's dock/track request and the undock (the runtime relaxes,
    then commands the latch open: ``Command.release_latch``, which the device obeys between ticks)."""

    scenario: DockingScenario
    started: bool = False
    latched_t: float = math.nan
    undock_t: float = math.nan

    def request(self, t: float, phase: Phase, latched: bool) -> str:
        sc = self.scenario
        if phase == Phase.PREPARATION and not self.started:
            return "track" if sc.mode == "track" else "dock"
        if phase != Phase.PREPARATION:
            self.started = True
        if latched and math.isnan(self.latched_t):
            self.latched_t = t
        due = (t >= sc.undock_t_s if sc.mode == "track" else t >= self.latched_t + sc.follow_s)
        if due and phase in (Phase.APPROACH, Phase.DOCKING, Phase.FOLLOWING):
            if math.isnan(self.undock_t):
                self.undock_t = t
            return "undock"
        return ""


def runtime_for_run(gains: GainFile, *, plant=None, force_sensor: str = "plate") -> Controller:
    """The runtime a docking run drives: ``Controller`` on ``gains`` without its docking proof
    (``allow_unproven``; a [docking] section it carries is left out, not judged: the run is how a
    proof is made or re-made, and a stale one must not stop it), activated against ``plant`` (a
    plant file's path, a ``LoadedPlant`` or a ``Plant``; default the file's own ``[plant]``, the
    rig simulated). Every other check-gains criterion is checked: a file that fails one raises
    :class:`GainFileError`."""
    if gains.docking is not None:
        sections = {k: v for k, v in gains.sections.items() if k != "docking"}
        provenance = {k: v for k, v in gains.section_provenance.items() if k != "docking"}
        gains = replace(gains, sections=sections, section_provenance=provenance)
    return Controller(gains, plant=gains.plant if plant is None else plant, force_sensor=force_sensor,
                      allow_unproven=True)


def run_docking(gains: GainFile, scenario: DockingScenario, *, plant=None, sensors: SensorSettings | None = None,
                seed: int = 0, world: str = "world", progress: Callable[[int], None] | None = None,
                controller: Controller | None = None, end_on_safe_stop: bool = True,
                end_at_home: bool = True) -> DockingRun:
    """Run ``scenario`` with the runtime on ``gains`` in closed loop.

    Parameters
    ----------
    gains
        The gain file (it must pass check-gains: the controller refuses it otherwise).
    scenario
        :class:`~umbilical_design.verify.docking_scenarios.DockingScenario`.
    plant
        The rig's truth (the plant file); default: the gain file's copy.
    sensors
        :class:`~umbilical_design.sim.sensors.SensorSettings`; default: ``for_plant(plant)``.
    seed
        Seeds the world and every sensor.
    world
        'world' or 'reference' (:func:`world_class`).
    progress
        Called with the number of ticks done since the last call (every 500 ticks).
    controller
        A controller already built from ``gains`` (default: built here, verified).
    end_on_safe_stop
        End the run ``SAFE_STOP_HOLD_S`` after a safe stop (False: run the whole duration).
    end_at_home
        End the run ``HOME_HOLD_S`` after the runtime is home again after the undock (False: run
        the whole duration).

    Returns
    -------
    DockingRun
        The time series, the phases and the tick cost; it ends ``SAFE_STOP_HOLD_S`` after a safe
        stop, or ``HOME_HOLD_S`` after the return home (shorter than the scenario's duration then).

    Raises
    ------
    GainFileError
        The controller refuses the file (:func:`runtime_for_run`).
    """
    plant = gains.plant if plant is None else plant
    sensors = SensorSettings.for_plant(plant) if sensors is None else sensors
    reads = "contact" if sensors.force_reads == "contact" or world == "reference" else "plate"
    # the runtime activated against the rig it is simulated on: the file's own plant (the world's
    # ``plant`` may be another -- a dispersed sample, a study -- to see how the file fares there)
    ctl = runtime_for_run(gains, force_sensor=reads) if controller is None else controller
    home = np.array(ctl.home)
    sc = scenario
    port = TargetSimulator(start_m=tuple(home[:3] + np.array(sc.port_start_m)), amplitude_m=sc.sway_amplitude_m,
                           speed_m_s=sc.sway_speed_m_s, accel_m_s2=sc.sway_accel_m_s2,
                           hold_s=math.inf if math.isfinite(sc.sway_after_latch_s) else sc.sway_hold_s)
    if sc.fault == "vision-lost":
        sensors = _replace(sensors, vision_outage_s=(sc.fault_t_s, sc.fault_t_s + sc.fault_duration_s))
    elif sc.fault == "force-spike":
        sensors = _replace(sensors, force_spike=(sc.fault_t_s, 2.0 * gains.limits.contact_force_limit_n))
    rates = gains.rates
    suite = SensorSuite(plant.vision, servo_hz=rates.servo_hz, force_hz=rates.force_hz, vision_hz=rates.vision_hz,
                        settings=sensors, seed=seed)
    w = world_class(world)(plant, gains, port=port, seed=seed)
    sup = _Supervisor(sc)
    n = int(round(sc.duration_s * rates.servo_hz))
    rec = np.full((n, len(COLUMNS)), np.nan)
    m = Measurement()
    stuck_k = int(round(sc.fault_t_s * rates.servo_hz)) if sc.fault == "stuck-valve" else -1
    stuck_v = math.nan
    valve = np.zeros(6)
    tick_s = 0.0
    perf = time.perf_counter
    cpu0 = time.process_time()
    wall0 = perf()
    phase = Phase.PREPARATION
    hold_ticks = int(round(SAFE_STOP_HOLD_S * rates.servo_hz))
    home_ticks = int(round(HOME_HOLD_S * rates.servo_hz))
    stopped_k = home_k = -1
    pins = _pins(plant)
    for k in range(n):
        truth = w.truth()
        suite.measure(k, truth, m)
        latched = bool(truth.latched)
        m.latched = latched
        m.request = sup.request(m.t_s, phase, latched)
        if latched and port.hold_s == math.inf:
            port.start_waves(m.t_s + sc.sway_after_latch_s)   # the target simulator started after the latch
        t0 = perf()
        cmd = ctl.tick(m)
        tick_s += perf() - t0
        phase = cmd.phase
        valve[:] = cmd.valve_v
        if cmd.release_latch and latched:
            w.release_latch()              # the docking device opens the latch on the runtime's command only
        if k == stuck_k:
            stuck_v = valve[0]
        if k >= stuck_k >= 0:
            valve[0] = stuck_v             # leg 1's spool jammed where it was
        rec[k] = _row(truth, cmd, ctl, latched, pins)
        if phase == Phase.SAFE_STOP:
            stopped_k = k if stopped_k < 0 else stopped_k
            if end_on_safe_stop and k - stopped_k >= hold_ticks:
                rec = rec[:k + 1]              # the operator's reset is not simulated: the run ends
                break
        else:
            stopped_k = -1
        if phase == Phase.PREPARATION and not math.isnan(sup.undock_t):     # home after the undock
            home_k = k if home_k < 0 else home_k
            if end_at_home and k - home_k >= home_ticks:
                rec = rec[:k + 1]              # nothing left to do: the run ends
                break
        else:
            home_k = -1
        w.step(valve)
        if progress is not None and (k + 1) % 500 == 0:
            progress(500)
    wall = perf() - wall0
    cpu = time.process_time() - cpu0
    return DockingRun(scenario=sc, columns=COLUMNS, data=rec, transitions=tuple(ctl.machine.log), home=home,
                      limits=gains.limits, wall_s=wall, cpu_s=cpu, tick_s=tick_s, servo_hz=rates.servo_hz,
                      frames=(suite.frames_taken, suite.frames_dropped), seed=seed, world=world,
                      reference_step_max_m=gains.runtime.reference_speed_max_m_s / rates.servo_hz,
                      insertion_depth_m=_insertion_depth(plant), port_path=_port_path(plant, sc),
                      capture_width_m=None if pins is None else pins.capture_width_m,
                      chamfer_depth_m=_chamfer_depth(plant))


def _port_path(plant, sc: DockingScenario):
    """The scenario's path against the plant's proven workspace (``verify.scenario_workspace``)."""
    return port_path(plant, sc) if getattr(plant, "workspace", None) is not None else None


def _insertion_depth(plant) -> float | None:
    """The pin depth of full insertion [m]: the pin's length, less the latch's tolerance."""
    d = getattr(plant, "docking", None)
    return None if d is None else d.pin_length_m - d.latch_tolerance_m


def _pins(plant) -> PinGeometry | None:
    """The guide pins of the plant's ``[docking]`` (None without the section)."""
    d = getattr(plant, "docking", None)
    return None if d is None else PinGeometry.from_docking(d)


def _chamfer_depth(plant) -> float | None:
    """The pins' depth past the port's face where the chamfers end and the bores begin [m]."""
    d = getattr(plant, "docking", None)
    return None if d is None else d.chamfer_depth_m


def _replace(settings: SensorSettings, **kw) -> SensorSettings:
    from dataclasses import replace
    return replace(settings, **kw)


def _row(truth, cmd, ctl: Controller, latched: bool, pins: PinGeometry | None) -> list:
    """One time-series row (``docking_result.COLUMNS``): the contact wrench as the connector
    exerts it on the port (the world gives it on the connector), the force the runtime's
    screen judged at this tick, whether its gate held the advance, and where the pins' tips are
    relative to their holes (``sim.capture``)."""
    q, p, c, r = truth.pose, truth.port_pose, -truth.contact_wrench, cmd.pose_reference
    est, judged = ctl.port, ctl.screen.force
    (d1, d2), (l1, l2) = pins.tips(q, p) if pins is not None else ((math.nan,) * 2, (math.nan,) * 2)
    return [truth.t_s, int(cmd.phase), q[0], q[1], q[2], p[0], p[1], p[2], r[0], r[1], r[2],
            est[0], est[1], est[2], c[0], c[1], c[2], c[3], c[4], c[5], truth.plate_wrench[0],
            truth.pin_depth_m, 1.0 if latched else 0.0, judged[0], judged[1], judged[2],
            1.0 if cmd.advance_held else 0.0, d1, l1, d2, l2]
