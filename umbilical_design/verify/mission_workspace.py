"""The proven workspace derived from the mission's port envelope, the legs' reach permitting
(``[workspace] from_mission``; ``umbilical-design workspace --from-mission`` prints it).

The envelope (SI, {B} axes, offsets from home, as ``verify.scenario_workspace``):

- translation: the union over the mission's scenarios (:data:`MISSION`: §5.2's tracking,
  §5.3's inserting, the latched following; their sway as the paper states it) of the
  platform's path (:func:`~.scenario_workspace.port_path`), widened on every side by
  ``[limits] tracking_error_far_m`` (:func:`~.scenario_workspace.default_margin_m`: the error
  the platform may lag or overshoot the port by while it follows it, the fit's margin too),
  and on the docked side of x by ``[runtime] contact_depth_m`` besides (the approach aims that
  far past the port, so that contact is made);
- rotation: no scenario rotates and the runtime's orientation reference is home's throughout;
  the platform turns only by its loop's error and the connector's compliance to the port. The
  range is the misalignment a docking survives: a rotation that moves a guide pin's tip
  sideways by more than the chamfer's width less the lateral error the approach admits near
  the port (``[docking] chamfer_width_m - [limits] tracking_error_near_m``) puts the tip
  beside its hole, and no docking happens there. Per axis, +-(that room) / (the farthest tip's
  lever about the axis, across the pin's axis).

The reach: every pose of the proof grid (``[workspace]``'s points per axis) keeps every leg
``[limits] stroke_margin_m`` inside its stroke (the runtime refuses a leg closer to an end).
A box the legs do not reach is clipped (:func:`_clip`: each failing side steps in, then each
goes back out as far as the grid holds); per side, the legs' reach is how far that side goes with
the rest of the box kept (scanned outward from home to the first box that fails, at most
:func:`~..plant.reach.reach_m`, the whole mechanism's span, and bisected to 0.01 mm); the shortfall is the envelope beyond the reach. The box is
written to 0.1 mm and 0.01 mrad, outward where it is the envelope, inward where it is the
reach.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

from ..core.errors import ParameterError
from .docking_scenarios import SCENARIOS, DockingScenario
from .scenario_workspace import AXES, default_margin_m, port_path

__all__ = ["MISSION", "MISSION_TOLERANCE", "AxisEnvelope", "MissionWorkspace", "derive_workspace",
           "mission_check", "rotation_margin_rad"]

MISSION = ("tracking", "inserting", "following")
"""The scenarios the rig is built for (``verify.docking_scenarios``); the fault scenarios run
inside them and are judged on where the platform went."""

ROTATIONS = ("roll", "pitch", "yaw")
_TRANSLATION_STEP_M = 1e-4       # the section's resolution: 0.1 mm
_ROTATION_STEP_RAD = 1e-5        # 0.01 mrad
_BISECT_TOL_M = 1e-5
_SHRINK_STEP_M = 1e-3           # the clip's step inward
_SCAN_STEP_M = 5e-3            # the scan outward; a leg's stroke end is never narrower than this
MISSION_TOLERANCE = (0.5 * _TRANSLATION_STEP_M, 0.5 * _ROTATION_STEP_RAD)
"""How far a file's box may lie from the derivation [m], [rad]: half the resolution it is written to."""


@dataclass(frozen=True)
class AxisEnvelope:
    """One axis: the scenarios' path, the envelope with its margins, what the legs reach and
    the box kept ([m] on x, y, z; [rad] on roll, pitch, yaw)."""

    axis: str
    path_low: float
    path_high: float
    low: float
    high: float
    reach_low: float
    reach_high: float
    box_low: float
    box_high: float

    @property
    def rotation(self) -> bool:
        return self.axis in ROTATIONS

    @property
    def shortfall(self) -> float:
        """How much of the envelope the legs do not reach, the worse side ([m] or [rad], >= 0)."""
        return max(0.0, self.reach_low - self.low, self.high - self.reach_high)

    def text(self) -> str:
        """'z  path -193 ... +230 mm, envelope -203 ... +240 mm, legs reach -260 ... +232 mm: 8 mm short'."""
        k, u = (1e3, "mrad") if self.rotation else (1e3, "mm")
        f = (lambda v: f"{v * k:+.1f}") if self.rotation else (lambda v: f"{v * k:+.0f}")
        path = "" if self.rotation else f"path {f(self.path_low)} ... {f(self.path_high)} {u}, "
        reach = ("reach not clipped" if self.rotation else
                 f"legs reach {f(self.reach_low)} ... {f(self.reach_high)} {u}")
        verdict = (f": {self.shortfall * k:.1f} {u} SHORT, box {f(self.box_low)} ... {f(self.box_high)} {u}"
                   if self.shortfall > 0 else "")
        return f"{self.axis:<5} {path}envelope {f(self.low)} ... {f(self.high)} {u}, {reach}{verdict}"

    def to_json(self) -> dict:
        return {"axis": self.axis, "path": [self.path_low, self.path_high], "envelope": [self.low, self.high],
                "reach": [self.reach_low, self.reach_high], "box": [self.box_low, self.box_high],
                "shortfall": self.shortfall}


@dataclass(frozen=True)
class MissionWorkspace:
    """The derived box (:func:`derive_workspace`): per axis, and as the ``[workspace]`` section."""

    scenarios: tuple[str, ...]
    translation_margin_m: float
    docked_margin_m: float
    stroke_margin_m: float
    axes: tuple[AxisEnvelope, ...]            # x, y, z, roll, pitch, yaw
    workspace: object                         # the plant's Workspace with the derived box, from_mission = true

    @property
    def reaches(self) -> bool:
        """The legs reach the whole envelope."""
        return all(a.shortfall <= 0.0 for a in self.axes)

    def text(self) -> str:
        head = (f"mission envelope of {', '.join(self.scenarios)}: the platform's paths +{self.translation_margin_m * 1e3:g} mm "
                f"a side ([limits] tracking_error_far_m), +{self.docked_margin_m * 1e3:g} mm more past the docked x "
                f"([runtime] contact_depth_m); rotations +- the pins' misalignment room; every grid pose's legs "
                f"{self.stroke_margin_m * 1e3:g} mm inside the stroke ([limits] stroke_margin_m)")
        verdict = ("the legs reach the whole envelope" if self.reaches else
                   "the legs do NOT reach the envelope: the box is clipped to their reach (simulate-docking "
                   "--fit-workspace moves a scenario into it)")
        return "\n".join([head, *("  " + a.text() for a in self.axes), verdict])

    def section_toml(self) -> str:
        """The ``[workspace]`` section this box is (SI, the file's resolution)."""
        w = self.workspace
        vec = (lambda v, n: "[" + ", ".join(f"{x:.{n}f}" for x in v) + "]")
        return "\n".join([
            "[workspace]", "from_mission = true",
            f"translation_min_m = {vec(w.translation_min_m, 4)}", f"translation_max_m = {vec(w.translation_max_m, 4)}",
            f"rotation_min_rad = {vec(w.rotation_min_rad, 5)}", f"rotation_max_rad = {vec(w.rotation_max_rad, 5)}",
            f"translation_points = {w.translation_points}", f"rotation_points = {w.rotation_points}",
            f"min_coupled_damping = {w.min_coupled_damping:g}", ""])

    def to_json(self) -> dict:
        w = self.workspace
        return {"scenarios": list(self.scenarios), "translation_margin_m": self.translation_margin_m,
                "docked_margin_m": self.docked_margin_m, "stroke_margin_m": self.stroke_margin_m,
                "reaches": self.reaches, "axes": [a.to_json() for a in self.axes],
                "workspace": {"translation_min_m": list(w.translation_min_m),
                              "translation_max_m": list(w.translation_max_m),
                              "rotation_min_rad": list(w.rotation_min_rad), "rotation_max_rad": list(w.rotation_max_rad)}}


def rotation_margin_rad(plant) -> tuple[float, float, float]:
    """The misalignment a docking survives about x, y, z [rad] (module notes): the room
    ``chamfer_width_m - tracking_error_near_m`` [m] over the farthest pin tip's lever across
    the pin's axis (x): hypot(y, z) for roll, |x| for pitch and yaw; 0 when there is no room."""
    d, lim = plant.docking, plant.limits
    room = max(0.0, d.chamfer_width_m - lim.tracking_error_near_m)
    face = d.connector_face_m
    tips = [(face[0] + d.pin_length_m, face[1] + d.pin_positions_m[i], face[2] + d.pin_positions_m[i + 1])
            for i in range(0, len(d.pin_positions_m), 2)]
    levers = (max(math.hypot(t[1], t[2]) for t in tips), max(abs(t[0]) for t in tips),
              max(abs(t[0]) for t in tips))
    return tuple(room / lv if lv > 0 else 0.0 for lv in levers)


def _grid_margin(stewart, home, lo, hi, rot, tp: int, rp: int) -> float:
    """The least distance of any leg from a stroke end [m] over a grid of ``[workspace]``'s
    kind: ``tp`` points per translation range ``lo`` ... ``hi`` [m], ``rp`` per rotation range
    +-``rot`` [rad] (1: zero); a range of one value is that value."""
    import itertools

    import numpy as np

    axes = [np.unique(np.linspace(a, b, tp)) for a, b in zip(lo, hi)]
    axes += [np.unique(np.linspace(-r, r, rp)) if rp > 1 else np.zeros(1) for r in rot]
    worst = math.inf
    for o in itertools.product(*axes):
        lengths = stewart.inverse(home + np.asarray(o))
        worst = min(worst, float(np.min(lengths - stewart.length_min_m)), float(np.min(stewart.length_max_m - lengths)))
    return worst


def _reach_side(stroke_left, need: float, i: int, side: int, lo, hi, limit: float) -> float:
    """The farthest offset [m, signed as the side: 0 low, 1 high] that side of translation axis
    ``i`` may take with the rest of the box ``lo``, ``hi`` kept, the grid keeping ``need`` of
    stroke (``stroke_left(lo, hi)``:
    the grid's least stroke margin), scanned outward from home and bisected, up to ``limit`` (beyond
    the first face that fails the legs may hold a mirrored pose: not a reach); 0 when even home's
    face does not."""
    sign = -1.0 if side == 0 else 1.0

    def ok(t):
        flo, fhi = list(lo), list(hi)
        (flo if side == 0 else fhi)[i] = sign * t
        return stroke_left(flo, fhi) >= need

    if not ok(0.0):
        return 0.0
    a = 0.0                         # outward from home to the first face that fails: the legs' continuous reach
    while a < limit:
        b = min(limit, a + _SCAN_STEP_M)
        if not ok(b):
            break
        a = b
    else:
        return sign * limit
    while b - a > _BISECT_TOL_M:
        m = 0.5 * (a + b)
        a, b = (m, b) if ok(m) else (a, m)
    return sign * a


def _clip(stroke_left, need: float, lo, hi) -> tuple[list, list]:
    """The box ``lo`` ... ``hi`` [m] shrunk until its grid keeps ``need`` of stroke
    (``stroke_left(lo, hi)``): every side whose face fails steps in by :data:`_SHRINK_STEP_M`
    (every side, when only inner poses fail), then each side that moved, in turn, goes back out
    as far as the whole grid holds with the others as they are (on the file's 0.1 mm lattice,
    by 1 mm steps, the last bisected): no side can then go 0.1 mm further alone.

    Raises
    ------
    ParameterError
        A side reaches home (no box with home inside is left)."""
    blo, bhi = list(lo), list(hi)

    def face_ok(i, value):
        flo, fhi = list(blo), list(bhi)
        flo[i] = fhi[i] = value
        return stroke_left(flo, fhi) >= need

    while stroke_left(blo, bhi) < need:
        failing = [(b, i) for i in range(3) for b in (blo, bhi) if not face_ok(i, b[i])]
        for b, i in failing or [(b, i) for i in range(3) for b in (blo, bhi)]:
            b[i] = math.copysign(max(0.0, abs(b[i]) - _SHRINK_STEP_M), b[i])
            if b[i] == 0.0:
                raise ParameterError("workspace.from_mission", True,
                                     f"a rig whose legs hold a box about home {need * 1e3:g} mm inside their stroke "
                                     f"with the mission's rotations; here the {AXES[i]} range shrinks to home "
                                     "(set the box by hand)")
    q = _TRANSLATION_STEP_M           # each moved side back out on the file's 0.1 mm lattice
    for i in range(3):
        for b, env, low in ((blo, lo, True), (bhi, hi, False)):
            if b[i] == env[i]:
                continue
            sign, top = math.copysign(1.0, b[i]), round(abs(_inward(env[i], q, low)) / q)
            a = round(abs(_inward(b[i], q, low)) / q)          # holds (inside what held)
            c = a
            while c < top:                    # out by 1 mm steps while the grid holds, the last step bisected
                c = min(top, a + round(_SHRINK_STEP_M / q))
                b[i] = round(sign * c * q, 9)
                if stroke_left(blo, bhi) < need:
                    break
                a = c
            while c - a > 1:
                m = (a + c) // 2
                b[i] = round(sign * m * q, 9)
                a, c = (m, c) if stroke_left(blo, bhi) >= need else (a, m)
            b[i] = round(sign * a * q, 9)
    return blo, bhi


def _outward(v: float, step: float, low: bool) -> float:
    return round((math.floor if low else math.ceil)(round(v / step, 6)) * step, 9)


def _inward(v: float, step: float, low: bool) -> float:
    return round((math.ceil if low else math.floor)(round(v / step, 6)) * step, 9)


def derive_workspace(plant, scenarios: tuple[DockingScenario, ...] | None = None) -> MissionWorkspace:
    """The proven workspace derived from ``scenarios`` (default the :data:`MISSION`'s) on
    ``plant``, clipped to the legs' reach (module notes); ``plant.workspace``'s grid points and
    damping requirement are kept.

    Raises
    ------
    ParameterError
        The legs cannot hold even home's translation with the derived rotations (no box is left).
    """
    import numpy as np

    from ..laws.platform.stewart import Stewart
    from ..plant.reach import reach_m

    scs = tuple(SCENARIOS[n] for n in MISSION) if scenarios is None else tuple(scenarios)
    margin = default_margin_m(plant)
    docked = plant.runtime.contact_depth_m
    lo, hi, plo, phi = [0.0] * 3, [0.0] * 3, [0.0] * 3, [0.0] * 3
    for sc in scs:
        for i, a in enumerate(port_path(plant, sc).axes):
            plo[i], phi[i] = min(plo[i], a.low_m), max(phi[i], a.high_m)
    for i in range(3):
        lo[i] = _outward(plo[i] - margin, _TRANSLATION_STEP_M, True)
        hi[i] = _outward(phi[i] + margin + (docked if i == 0 and any(s.mode == "dock" for s in scs) else 0.0),
                         _TRANSLATION_STEP_M, False)
    rot = tuple(_outward(r, _ROTATION_STEP_RAD, False) for r in rotation_margin_rad(plant))
    w0 = plant.workspace
    rp = w0.rotation_points if any(r > 0 for r in rot) else 1
    stewart = Stewart.from_plant(plant)
    home = np.asarray(stewart.home, dtype=float)
    need = plant.limits.stroke_margin_m
    limit = reach_m(plant)

    def stroke_left(a, b):
        return _grid_margin(stewart, home, a, b, rot, w0.translation_points, rp)

    blo, bhi = _clip(stroke_left, need, lo, hi)
    # what the legs reach on each side, the rest of the box kept
    reach_lo = [_reach_side(stroke_left, need, i, 0, blo, bhi, limit) for i in range(3)]
    reach_hi = [_reach_side(stroke_left, need, i, 1, blo, bhi, limit) for i in range(3)]
    ws = replace(w0, translation_min_m=tuple(blo), translation_max_m=tuple(bhi),
                 rotation_min_rad=tuple(-r for r in rot), rotation_max_rad=rot, rotation_points=rp,
                 from_mission=True)
    axes = [AxisEnvelope(AXES[i], plo[i], phi[i], lo[i], hi[i], reach_lo[i], reach_hi[i], blo[i], bhi[i])
            for i in range(3)]
    axes += [AxisEnvelope(ROTATIONS[i], 0.0, 0.0, -rot[i], rot[i], -rot[i], rot[i], -rot[i], rot[i])
             for i in range(3)]
    return MissionWorkspace(tuple(s.name for s in scs), margin, docked, need, tuple(axes), ws)


@functools.lru_cache(maxsize=8)
def mission_check(plant) -> tuple[bool, float, float, str]:
    """``workspace.mission`` of check-gains for a plant whose ``[workspace] from_mission`` is set:
    (ok, the largest difference of its box from :func:`derive_workspace`'s in units of
    :data:`MISSION_TOLERANCE`, 1, the message). A box that is not the mission's (edited by
    hand, or a plant changed since it was derived) fails with the numbers."""
    try:
        d = derive_workspace(plant)
    except ParameterError as exc:
        return False, math.inf, 1.0, f"the mission's box cannot be derived: {exc}"
    w, ref = plant.workspace, d.workspace
    worst = (0.0, "", 0.0, 0.0, "mm")
    for name, tol, unit in (("translation_min_m", MISSION_TOLERANCE[0], "mm"),
                            ("translation_max_m", MISSION_TOLERANCE[0], "mm"),
                            ("rotation_min_rad", MISSION_TOLERANCE[1], "mrad"),
                            ("rotation_max_rad", MISSION_TOLERANCE[1], "mrad")):
        for a, b in zip(getattr(w, name), getattr(ref, name)):
            worst = max(worst, (abs(a - b) / tol, name, a, b, unit))
    ratio, name, a, b, unit = worst
    if ratio > 1.0 + 1e-6:
        return False, ratio, 1.0, (f"[workspace] says from_mission but its {name} has {a * 1e3:.2f} {unit} where the "
                                   f"mission's envelope gives {b * 1e3:.2f} {unit} (`umbilical-design workspace "
                                   "--from-mission` prints the section)")
    if w.rotation_points != ref.rotation_points:
        return False, ratio, 1.0, (f"[workspace] rotation_points = {w.rotation_points}, the mission's box needs "
                                   f"{ref.rotation_points}")
    short = "; ".join(f"{x.axis} {x.shortfall * 1e3:.1f} {'mrad' if x.rotation else 'mm'} short"
                      for x in d.axes if x.shortfall > 0)
    return True, ratio, 1.0, (f"the box is the mission's envelope ({', '.join(d.scenarios)})"
                              + (f", clipped to the legs' reach: {short}" if short else ", within the legs' reach"))
