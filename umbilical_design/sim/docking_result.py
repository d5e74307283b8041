"""What a docking run shows: the time series, the phases, the figures of paper §5 (convergence,
the y and z tracking errors after it, the §5.3 gate's holds, contact, the pins' capture by the
chamfers, insertion, latch, the peak contact force, the return home) and the criteria that pass
or fail the run.

Errors are TRUE relative errors (the port minus the connector, from the world's truth), not
what the runtime believes; the runtime's port estimate is in the time series beside them.

A docking run ('dock') is judged on what docking needs: every value finite, the port's path in
the proven workspace, no safe stop, the pins captured by the chamfers (each pin's lateral offset
from its hole's axis when its tip reaches the port's face within the capture width,
``sim.capture``), latched, the peak contact force within the scenario's limit, home at the end.
§5.3's 10 mm and "7 mm within 150 mm" are not among them: they are the gate that lets the
runtime's approach advance (``runtime.phases.PhaseMachine.forward_allowed``): while the tracked
error is above it the advance holds, and how long it held (:attr:`DockingRun.gate_hold_s`) and
the time to dock are figures of the run. A tracking run ('track', §5.2: no advance, no contact)
is judged on its tracking errors against the thresholds, computed as §5.3 states them: each
axis on its own ("both less than"), the threshold chosen by the TRUE face-to-face distance, at
every tick from convergence to the end of the tracking (:attr:`DockingRun.tracking_window`).
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..runtime import Phase
from .capture import chamfer_entry
from .docking_criteria import CRITERIA, Criterion
from ..verify.docking_scenarios import DockingScenario
from ..verify.scenario_workspace import travelled
from .docking_text import RunText
from .safe_stop_hold import AT_HOME, reference_after_stop

__all__ = ["COLUMNS", "CRITERIA", "Criterion", "DockingRun"]

COLUMNS = ("t_s", "phase", "x_m", "y_m", "z_m", "port_x_m", "port_y_m", "port_z_m", "ref_x_m", "ref_y_m",
           "ref_z_m", "port_estimate_x_m", "port_estimate_y_m", "port_estimate_z_m", "contact_fx_n",
           "contact_fy_n", "contact_fz_n", "contact_mx_n_m", "contact_my_n_m", "contact_mz_n_m", "plate_fx_n",
           "pin_depth_m", "latched", "judged_fx_n", "judged_fy_n", "judged_fz_n", "advance_held", "pin1_depth_m",
           "pin1_lateral_m", "pin2_depth_m", "pin2_lateral_m")
"""The time series' columns (SI; phase is the runtime's Phase number). ``contact_*`` is the world's
truth (the connector on the port); ``plate_fx_n`` the force plate's true wrench (contact plus the
front part's inertia and weight); ``judged_*`` the contact force the runtime's measurement screen
held to ``[limits] contact_force_limit_n`` at that tick (the plate reading with its inertial part
taken out, ``runtime.plate``; the plate's sign); ``advance_held`` 1 where the runtime's §5.3 gate
held the approach's advance (``Command.advance_held``); ``pinN_depth_m``, ``pinN_lateral_m`` each
guide pin's tip depth past the port's face and its axis' offset from its hole's (``sim.capture``,
NaN where the plant declares no pins)."""

CONVERGENCE_HOLD_S = 1.0
"""Convergence: both y and z errors under the threshold that applies where the connector is (§5.3:
10 mm, 7 mm within ``near_distance_m`` of the port) for this long [s] (or to the end of the
tracking), so that a trajectory crossing the port on its way is not convergence."""

HOME_TOLERANCE_M = 0.005
"""|pose - home| [m] within which the platform counts as back home at the end."""


@dataclass(frozen=True)
class DockingRun(RunText):
    """A finished run. ``data`` is (ticks, len(COLUMNS)), one row per servo tick."""

    scenario: DockingScenario
    columns: tuple
    data: np.ndarray
    transitions: tuple
    home: np.ndarray
    limits: object
    wall_s: float
    tick_s: float
    servo_hz: float
    frames: tuple
    seed: int
    world: str
    reference_step_max_m: float
    insertion_depth_m: float | None = None
    chamfer_depth_m: float | None = None  # the pins' depth past the port's face where the bores begin [m]
    cpu_s: float = math.nan
    port_path: object | None = None       # verify.scenario_workspace.PortPath: the path against the proven box
    scenario_fit: object | None = None    # verify.scenario_workspace.ScenarioFit: when the scenario was fitted
    capture_width_m: float | None = None  # the chamfers' capture width (sim.capture); None: no pins declared

    def col(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]

    # -- the figures -----------------------------------------------------------------------
    @cached_property
    def phase_times(self) -> dict:
        """First entry time [s] of each phase name (lower case)."""
        out: dict = {}
        for tr in self.transitions:
            out.setdefault(tr.target.name.lower(), tr.t_s)
        return out

    @property
    def errors(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """True relative errors: port minus connector in x, y, z [m]."""
        return (self.col("port_x_m") - self.col("x_m"), self.col("port_y_m") - self.col("y_m"),
                self.col("port_z_m") - self.col("z_m"))

    @cached_property
    def tracking_window(self) -> tuple[int, int]:
        """Ticks [start, end) of the tracking: from the first approach tick to the first tick at
        which the guide pins touch the port (their tips past its face, ``pin_depth_m`` > 0, or a
        contact force) or the runtime is in neither the approach nor the docking.

        §5.3's thresholds guard the forward motion until the pins meet the port ("which will
        guarantee docking security"): the runtime's docking phase begins when vision puts the
        pins' tips ``contact_window_m`` short of the face, and until they touch it the connector
        still moves forward on the tracked y, z: those ticks are tracking too. From the touch
        on, the chamfers and bores hold the pins, and the docking's own limits (the runtime's
        off-axis stop, the contact force) judge it."""
        phase = self.col("phase")
        idx = np.flatnonzero(phase == int(Phase.APPROACH))
        if idx.size == 0:
            return 0, 0
        start = int(idx[0])
        tail = phase[start:]
        f = self.data[start:, self.columns.index("contact_fx_n"):self.columns.index("contact_fz_n") + 1]
        touched = (self.col("pin_depth_m")[start:] > 0.0) | np.any(f != 0.0, axis=1)    # (NaN depth: False)
        end = ((tail != int(Phase.APPROACH)) & (tail != int(Phase.DOCKING))) | touched
        after = np.flatnonzero(end)
        return start, start + int(after[0]) if after.size else len(phase)

    @cached_property
    def converged_index(self) -> int | None:
        """The first approach tick from which both y and z errors stay under the threshold that
        applies there for ``CONVERGENCE_HOLD_S`` (or to the end of the tracking): §5.3's "errors
        both less than 10 mm" that let the advance start, 7 mm within ``near_distance_m`` of the
        port -- where the §5.3 run starts (133 mm), so convergence there is into 7 mm; judged by
        the far threshold alone, the tail of the convergence above 7 mm counted as a tracking error
        after it."""
        a, b = self.tracking_window
        ex, ey, ez = self.errors
        lim = self.limits
        limit = np.where(ex[a:b] < lim.near_distance_m, lim.tracking_error_near_m, lim.tracking_error_far_m)
        inside = np.maximum(np.abs(ey[a:b]), np.abs(ez[a:b])) < limit
        hold = int(round(CONVERGENCE_HOLD_S * self.servo_hz))
        # run length of the inside stretch starting at each tick, from the end backwards
        run = np.zeros(len(inside) + 1, dtype=np.int64)
        for j in range(len(inside) - 1, -1, -1):
            run[j] = run[j + 1] + 1 if inside[j] else 0
        ok = np.flatnonzero((run[:-1] >= hold) | ((run[:-1] > 0) & (run[:-1] == len(inside) - np.arange(len(inside)))))
        return int(a + ok[0]) if ok.size else None

    def tracking_errors(self) -> dict:
        """RMS and max |error| in y and z [m] from convergence to the end of the tracking."""
        i = self.converged_index
        _, b = self.tracking_window
        if i is None or b <= i:
            return {"rms": {"y": None, "z": None}, "max": {"y": None, "z": None}}
        _, ey, ez = self.errors
        y, z = ey[i:b], ez[i:b]
        return {"rms": {"y": float(np.sqrt(np.mean(y * y))), "z": float(np.sqrt(np.mean(z * z)))},
                "max": {"y": float(np.max(np.abs(y))), "z": float(np.max(np.abs(z)))}}

    def advance_errors(self) -> dict:
        """From convergence until the pins touch the port, split by what the runtime did: the
        largest true |error| per axis [m] at the ticks at which the connector moved forward (its
        reference's x rose), and how long [s] the forward motion stood (the runtime's gate
        closed on its own estimate, or the approach at its goal). Not a criterion (the
        thresholds hold at every tick: :meth:`threshold_excess`): it tells an advance made
        while truly misaligned -- the estimate's lag hid the error -- from a pause the gate
        made in time. None without samples."""
        i = self.converged_index
        _, b = self.tracking_window
        if i is None or b <= i + 1:
            return {"moving_max_m": {"y": None, "z": None}, "standing_s": None}
        _, ey, ez = self.errors
        rising = np.diff(self.col("ref_x_m")[i:b]) > 0.0          # tick k -> k + 1 moved forward
        out = {}
        for axis, e in (("y", ey), ("z", ez)):
            seg = np.abs(e[i:b - 1])[rising]
            out[axis] = float(seg.max()) if seg.size else None
        return {"moving_max_m": out, "standing_s": float(np.count_nonzero(~rising)) / self.servo_hz}

    def threshold_excess(self) -> dict:
        """Per axis and per threshold (far: 10 mm beyond ``near_distance_m``; near: 7 mm within
        it), the largest |error| [m] after convergence during the tracking, None without samples."""
        i = self.converged_index
        _, b = self.tracking_window
        ex, ey, ez = self.errors
        out = {}
        near = np.zeros(0, dtype=bool) if i is None else ex[i:b] < self.limits.near_distance_m
        for axis, e in (("y", ey), ("z", ez)):
            seg = np.zeros(0) if i is None else np.abs(e[i:b])
            out[axis] = {"far": float(seg[~near].max()) if np.any(~near) else None,
                         "near": float(seg[near].max()) if np.any(near) else None}
        return out

    @cached_property
    def capture(self) -> dict:
        """The pins' entry into the chamfers (``sim.capture.chamfer_entry``): per pin the time
        [s] and lateral offset [m] at which its tip reached the port's face (None: never), the
        larger offset of the pins that entered (``lateral_m``), and the capture width [m]."""
        i1, i2 = self.columns.index("pin1_depth_m"), self.columns.index("pin2_depth_m")
        depth = self.data[:, [i1, i2]]
        lat = self.data[:, [i1 + 1, i2 + 1]]
        entries = chamfer_entry(self.col("t_s"), depth, lat)
        seen = [e[1] for e in entries if e is not None]
        return {"entry_t_s": [None if e is None else e[0] for e in entries],
                "entry_lateral_m": [None if e is None else e[1] for e in entries],
                "lateral_m": max(seen) if seen else None, "capture_width_m": self.capture_width_m}

    @property
    def captured(self) -> bool:
        """Both pins' tips reached the port's face within the capture width."""
        c = self.capture
        return (self.capture_width_m is not None and all(v is not None for v in c["entry_lateral_m"])
                and c["lateral_m"] <= self.capture_width_m)

    @property
    def time_to_dock_s(self) -> float | None:
        """From the dock request (the approach's start) to the latch [s]; None: never latched."""
        t0 = self.phase_times.get("approach")
        k = np.flatnonzero(self.col("latched") > 0.5)
        return None if t0 is None or not k.size else float(self.col("t_s")[k[0]]) - t0

    @property
    def gate_hold_s(self) -> float:
        """How long [s] the runtime's §5.3 gate held the approach's advance in this run (its
        tracked y, z error at or above the threshold, or no port seen yet)."""
        return float(np.count_nonzero(self.col("advance_held") > 0.5)) / self.servo_hz

    @cached_property
    def contact(self) -> dict:
        f = self.data[:, self.columns.index("contact_fx_n"):self.columns.index("contact_fz_n") + 1]
        mag = np.sqrt(np.sum(f * f, axis=1))
        k = int(np.argmax(mag)) if mag.size and np.any(mag > 0) else None
        touched = np.flatnonzero(mag > 0.0)
        w0 = self.columns.index("contact_fx_n")
        return {"peak_n": float(mag[k]) if k is not None else 0.0,
                "wrench": self.data[k, w0:w0 + 6].tolist() if k is not None else [0.0] * 6,
                "t_s": float(self.col("t_s")[touched[0]]) if touched.size else None}

    @property
    def inserted(self) -> bool:
        """The pin reached full insertion (``insertion_depth_m``; the latch, where the world
        does not say its depth)."""
        if self.insertion_depth_m is None:
            return self.latched
        depth = self.col("pin_depth_m")
        return bool(np.nanmax(depth, initial=-math.inf) >= self.insertion_depth_m - 1e-6)

    @property
    def latched(self) -> bool:
        return bool(np.any(self.col("latched") > 0.5))

    @property
    def final_phase(self) -> str:
        return Phase(int(self.col("phase")[-1])).name.lower() if len(self.data) else "preparation"

    @property
    def returned_home(self) -> bool:
        home_reached = any(tr.target == Phase.PREPARATION and tr.source == Phase.RETURNING for tr in self.transitions)
        last = self.data[-1, 2:5] - self.home[:3] if len(self.data) else np.zeros(3)
        return home_reached and self.final_phase == "preparation" and float(np.max(np.abs(last))) < HOME_TOLERANCE_M

    @property
    def realtime_factor(self) -> float:
        """Simulated time over wall-clock time [1]."""
        return (len(self.data) / self.servo_hz) / self.wall_s if self.wall_s > 0 else math.inf

    @property
    def cpu_realtime_factor(self) -> float:
        """Simulated time over the process's CPU time [1] (what a shared machine's load leaves out)."""
        return (len(self.data) / self.servo_hz) / self.cpu_s if self.cpu_s > 0 else math.nan

    @property
    def safe_stop(self):
        """The first transition into the safe stop, or None."""
        return next((tr for tr in self.transitions if tr.target == Phase.SAFE_STOP), None)

    # -- the verdicts ------------------------------------------------------------------------
    def criteria(self) -> list[Criterion]:
        sc, lim = self.scenario, self.limits
        out = [Criterion("finite", bool(np.all(np.isfinite(self.data[:, :11]))), None, None)]
        if self.port_path is not None:     # the scenario on this rig: the coupled proof covers only its box
            path = self.platform_path if sc.expect_safe_stop else self.port_path
            out.append(Criterion("platform_within_workspace" if sc.expect_safe_stop else "port_path_within_workspace",
                                 path.within, path.excess_m, 0.0))
        stop = self.safe_stop
        peak = self.contact["peak_n"]
        if sc.expect_safe_stop:
            out.append(Criterion("safe_stop_reached", stop is not None and stop.t_s >= sc.fault_t_s - 1e-9,
                                 stop.reason if stop else None, f"a safe stop after the {sc.fault} at {sc.fault_t_s:g} s"))
            # the scenario's own contact-force budget (the docking's 150 N, Fig. 20c; latched 300 N):
            # a fault is no licence to strike the port harder than the docking may
            out.append(Criterion("peak_contact_force", peak <= sc.force_criterion_n, peak, sc.force_criterion_n))
            out.append(Criterion("reference_rate", self.max_reference_step() <= self._step_limit(),
                                 self.max_reference_step(), self._step_limit()))
            held = self.reference_after_stop
            if held is not None and not (held["latched"] or held["pins_in_bores"]):
                # the safe stop's reference comes to rest and holds (latched or the pins in the
                # bores, the port carries the connector and the compliant stop follows it)
                out.append(Criterion("reference_held", held["last_s_m"] <= AT_HOME, held["last_s_m"], AT_HOME))
            return out
        out.append(Criterion("no_safe_stop", stop is None, stop.reason if stop else None, "no safe stop"))
        if sc.mode == "dock":
            # what docking needs; §5.3's thresholds are the runtime's gate on the advance (a figure)
            if self.capture_width_m is not None:
                cap = self.capture
                out.append(Criterion("pins_captured", self.captured, cap["lateral_m"], self.capture_width_m))
            out.append(Criterion("latched", self.latched, self.latched, True))
            out.append(Criterion("peak_contact_force", peak <= sc.force_criterion_n, peak, sc.force_criterion_n))
        else:
            i = self.converged_index
            out.append(Criterion("converged", i is not None, None if i is None else float(self.col("t_s")[i]),
                                 f"y and z errors under {lim.tracking_error_far_m:g} m ({lim.tracking_error_near_m:g} m "
                                 f"within {lim.near_distance_m:g} m)"))
            exc = self.threshold_excess()
            for axis in ("y", "z"):
                for which, limit in (("far", lim.tracking_error_far_m), ("near", lim.tracking_error_near_m)):
                    v = exc[axis][which]
                    if v is not None:
                        out.append(Criterion(f"tracking_error_{axis}_{which}", v <= limit, v, limit))
        out.append(Criterion("returned_home", self.returned_home, self.final_phase, "preparation, home reached"))
        return out

    @cached_property
    def reference_after_stop(self) -> dict | None:
        """The reference after the first safe stop (``sim.safe_stop_hold.reference_after_stop``)."""
        stop = self.safe_stop
        return None if stop is None else reference_after_stop(self.data, self.columns, stop.t_s, self.chamfer_depth_m)

    @property
    def platform_path(self):
        """Where the platform went in this run against the proven workspace (``port_path``'s
        bounds; ``verify.scenario_workspace.travelled``), None without ``port_path``."""
        if self.port_path is None:
            return None
        i = self.columns.index("x_m")
        return travelled(self.port_path, self.data[:, i:i + 3] - self.home[:3])

    def _step_limit(self) -> float:
        return self.reference_step_max_m * (1 + 1e-6)

    def max_reference_step(self) -> float:
        r = self.data[:, self.columns.index("ref_x_m"):self.columns.index("ref_z_m") + 1]
        d = np.abs(np.diff(r, axis=0))
        return float(np.nanmax(d)) if d.size else 0.0

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.criteria())

    def to_json(self, timing: bool = True) -> dict:
        """Exactly the fields of ``simulate-docking --json`` (SI). ``timing`` False: the one
        wall-clock figure, ``realtime_factor``, is None, so one seed gives one document, byte for byte."""
        t = self.col("t_s")
        i = self.converged_index
        e = self.tracking_errors()
        c = self.contact
        return {"scenario": self.scenario.name,
                "phases": [{"phase": tr.target.name.lower(), "t_s": tr.t_s, "reason": tr.reason}
                           for tr in self.transitions],
                "converged_t_s": None if i is None else float(t[i]),
                "tracking_error_rms_m": e["rms"], "tracking_error_max_m": e["max"],
                "tracking_while_advancing": self.advance_errors(),
                "gate_hold_s": self.gate_hold_s, "capture": self.capture, "time_to_dock_s": self.time_to_dock_s,
                "contact_t_s": c["t_s"], "inserted": self.inserted, "latched": self.latched,
                "peak_contact_force_n": c["peak_n"], "peak_contact_wrench": c["wrench"],
                "final_phase": self.final_phase, "returned_home": self.returned_home,
                "realtime_factor": self.realtime_factor if timing else None,
                "port_path": None if self.port_path is None else self.port_path.to_json(),
                "platform_path": None if self.port_path is None else self.platform_path.to_json(),
                "scenario_fitted": None if self.scenario_fit is None else self.scenario_fit.to_json(),
                "reference_after_stop": self.reference_after_stop,
                "criteria": [x.to_json() for x in self.criteria()]}

    def csv(self, every: int = 5) -> str:
        """The time series as CSV, every ``every``-th tick (5: the force rate at 500 Hz)."""
        buf = io.StringIO()
        buf.write(",".join(self.columns) + "\n")
        np.savetxt(buf, self.data[::every], delimiter=",", fmt="%.9g")
        return buf.getvalue()

    @property
    def tick_share(self) -> float:
        return self.tick_s / self.wall_s if self.wall_s > 0 else 0.0
