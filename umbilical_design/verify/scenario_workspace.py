"""A docking scenario against the rig it runs on: where the target simulator's port path takes
the platform, compared with the plant's proven workspace (``[workspace]``: the box of offsets
from home over which ``check-gains`` proves the coupled loop stable), and the scenario moved into
that box when asked.

Geometry (SI, {B} axes, offsets from the runtime's home pose, where the scenarios' positions are
given): the port's face centre {O} follows ``port_start_m`` +- ``sway_amplitude_m`` per axis (a
triangle wave on an axis whose amplitude and speed are both non-zero; otherwise the start). The
runtime docks the connector's face centre, ``[docking] connector_face_m`` in {P}, onto {O}, at
the home orientation (the port does not rotate), so docked the platform's {P} origin stands at
``port - connector_face_m`` (``sim.docking_device``: latched, e = R_O^T (c + R face - o) = 0).

- 'dock' scenarios (the §5.3 sequence): y and z follow the port from the approach on, x advances
  from home to the docked x and returns; the platform's path per axis is therefore
  ``[min(0, lo), max(0, hi)]`` with lo, hi the docked reach (home, 0, is where it starts and ends).
- 'track' scenarios (§5.2): the runtime follows y and z only and x stays at home.

The rotations stay at home's (zero offset), inside every proven box.

A port that the connector could dock needs the pins' tips clear of it at the start: from home
the tips stand ``connector_face_m[0] + pin_length_m`` ahead of {P}, and the runtime arms its
contact gate ``[runtime] contact_window_m`` short of the face, so a 'dock' scenario's nearest
port x is at least ``face_x + pin_length_m + contact_window_m`` (:func:`docking_x_minimum`).
On a rig whose proven box ends short of that in x (both shipped rigs: +50 and +85 mm against
the 117 mm the 97 mm pins need) no docking lies inside it; :func:`fit_scenario` says so and
leaves x as it was.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..core.errors import ParameterError
from .docking_scenarios import DockingScenario

__all__ = ["AXES", "AxisReach", "PortPath", "ScenarioFit", "default_margin_m", "docking_x_minimum",
           "fit_scenario", "port_path", "travelled"]

AXES = ("x", "y", "z")


@dataclass(frozen=True)
class AxisReach:
    """One axis of the platform's path: its lowest and highest offset from home [m], the proven
    workspace's bounds there [m]."""

    axis: str
    low_m: float
    high_m: float
    bound_low_m: float
    bound_high_m: float

    @property
    def excess_m(self) -> float:
        """How far the path passes the nearer bound [m]; negative: the least clearance inside."""
        return max(self.bound_low_m - self.low_m, self.high_m - self.bound_high_m)

    @property
    def within(self) -> bool:
        return self.excess_m <= 0.0

    def text(self) -> str:
        """'z reaches -193 mm, the proven workspace ends at -100 mm' (mm, the side that fails)."""
        if self.bound_low_m - self.low_m >= self.high_m - self.bound_high_m:
            reach, bound = self.low_m, self.bound_low_m
        else:
            reach, bound = self.high_m, self.bound_high_m
        verb = "reaches" if not self.within else "reaches at most"
        return (f"{self.axis} {verb} {reach * 1e3:+.0f} mm, the proven workspace ends at {bound * 1e3:+.0f} mm"
                + (f" ({self.excess_m * 1e3:.0f} mm beyond)" if not self.within else ""))

    def to_json(self) -> dict:
        return {"axis": self.axis, "low_m": self.low_m, "high_m": self.high_m, "bound_low_m": self.bound_low_m,
                "bound_high_m": self.bound_high_m, "within": self.within}


@dataclass(frozen=True)
class PortPath:
    """Where a scenario takes the platform (per axis, offsets from home) against the proven box."""

    scenario: str
    mode: str
    axes: tuple[AxisReach, AxisReach, AxisReach]
    unfittable: tuple[str, ...] = ()      # what :func:`fit_scenario` at its default margin cannot bring inside
    hand_set: bool = False                # the box is set by hand ([workspace] from_mission false)

    @property
    def within(self) -> bool:
        return all(a.within for a in self.axes)

    @property
    def excess_m(self) -> float:
        """The largest :attr:`AxisReach.excess_m` [m] (negative: the least clearance inside)."""
        return max(a.excess_m for a in self.axes)

    @property
    def outside(self) -> tuple[AxisReach, ...]:
        return tuple(a for a in self.axes if not a.within)

    def text(self) -> str:
        """One line for the summary: the axes that leave the box, with reach and bound (mm)."""
        where = {"dock": "docked", "track": "tracking"}.get(self.mode, "as the platform went")
        what = f"the {'path' if self.mode == 'run' else 'port path'} ({where})"
        if self.within:
            return f"{what} lies in the proven workspace, {-self.excess_m * 1e3:.0f} mm inside at the closest"
        return f"{what} LEAVES the proven workspace: " + "; ".join(a.text() for a in self.outside)

    def hint(self) -> str:
        """What ``--fit-workspace`` can do about a path that leaves the box."""
        mission = ("; `workspace --from-mission` derives the box the mission's scenarios need, the legs' reach "
                   "permitting" if self.hand_set else "")
        if self.unfittable:
            return "--fit-workspace cannot fit it: " + "; ".join(self.unfittable) + mission
        return "--fit-workspace moves the port into it" + mission

    def to_json(self) -> dict:
        return {"within": self.within, "excess_m": self.excess_m, "mode": self.mode,
                "axes": [a.to_json() for a in self.axes]}


def _moves(sc: DockingScenario, i: int) -> bool:
    """The target simulator moves axis ``i`` (``target_simulator.triangle_wave``: amplitude and speed > 0)."""
    return sc.sway_amplitude_m[i] > 0.0 and sc.sway_speed_m_s[i] > 0.0


def port_path(plant, scenario: DockingScenario) -> PortPath:
    """The platform's path for ``scenario`` on ``plant`` against ``plant.workspace`` (module notes).

    Examples
    --------
    >>> from umbilical_design.plant.file import load_plant
    >>> from umbilical_design.verify.docking_scenarios import SCENARIOS
    >>> path = port_path(load_plant(None).plant, SCENARIOS["inserting"])
    >>> [a.axis for a in path.outside]
    ['x', 'y', 'z']
    """
    w, face = plant.workspace, plant.docking.connector_face_m
    out = []
    for i, axis in enumerate(AXES):
        amp = scenario.sway_amplitude_m[i] if _moves(scenario, i) else 0.0
        lo = scenario.port_start_m[i] - amp - face[i]
        hi = scenario.port_start_m[i] + amp - face[i]
        if i == 0:
            lo, hi = (min(0.0, lo), max(0.0, hi)) if scenario.mode == "dock" else (0.0, 0.0)
        out.append(AxisReach(axis, lo, hi, w.translation_min_m[i], w.translation_max_m[i]))
    try:
        unfittable = fit_scenario(plant, scenario).unfittable
    except ParameterError as exc:            # a box narrower than twice the default margin
        unfittable = (f"no fit at the default margin: {exc}",)
    return PortPath(scenario.name, scenario.mode, tuple(out), unfittable, hand_set=not w.from_mission)


def travelled(path: PortPath, offsets) -> PortPath:
    """Where a run's platform actually went: ``offsets`` (n x 3, x, y, z [m] from home, rows
    with NaN ignored) per axis against ``path``'s bounds (a fault scenario, which ends at its
    safe stop, is judged on this, not on the path it never finished)."""
    import numpy as np

    off = np.asarray(offsets, dtype=float).reshape(-1, 3)
    off = off[np.all(np.isfinite(off), axis=1)]
    axes = tuple(AxisReach(a.axis, float(off[:, i].min(initial=0.0)), float(off[:, i].max(initial=0.0)),
                           a.bound_low_m, a.bound_high_m) for i, a in enumerate(path.axes))
    return PortPath(path.scenario, "run", axes)


def docking_x_minimum(plant) -> float:
    """The nearest a docking's port may come along x at the start [m from home]: the pins' tips
    (``connector_face_m[0] + pin_length_m`` ahead of {P} at home) and the runtime's
    ``contact_window_m`` before them."""
    return plant.docking.connector_face_m[0] + plant.docking.pin_length_m + plant.runtime.contact_window_m


def default_margin_m(plant) -> float:
    """The fit's margin inside the proven box [m]: ``[limits] tracking_error_far_m`` (10 mm), the
    error the platform may lag or overshoot the port by while it follows it, so that a port path
    that far inside keeps the platform inside."""
    return plant.limits.tracking_error_far_m


@dataclass(frozen=True)
class ScenarioFit:
    """A scenario moved into a plant's proven workspace (:func:`fit_scenario`)."""

    original: DockingScenario
    fitted: DockingScenario
    margin_m: float
    changes: tuple[str, ...]
    shrunk: tuple[str, ...]
    unfittable: tuple[str, ...]

    @property
    def changed(self) -> bool:
        return self.fitted != self.original

    @property
    def fits(self) -> bool:
        """Every axis could be brought inside the box with the margin."""
        return not self.unfittable

    def text(self) -> str:
        """The summary's lines: what was changed, what could not be fitted."""
        if not self.changed and self.fits:
            return (f"--fit-workspace: the port path already lies {self.margin_m * 1e3:g} mm inside the proven "
                    "workspace; unchanged")
        lines = [f"fitted to the proven workspace ({self.margin_m * 1e3:g} mm inside it, speeds unchanged): " +
                 ("; ".join(self.changes) if self.changes else "nothing could be moved")]
        lines += [f"NOT fitted: {u}; left as it was" for u in self.unfittable]
        return "\n".join(lines)

    def to_json(self) -> dict:
        """``simulate-docking --json``'s ``scenario_fitted`` (SI)."""
        def pick(sc):
            return {"port_start_m": list(sc.port_start_m), "sway_amplitude_m": list(sc.sway_amplitude_m),
                    "sway_speed_m_s": list(sc.sway_speed_m_s)}
        return {"margin_m": self.margin_m, "original": pick(self.original), "fitted": pick(self.fitted),
                "changed": self.changed, "amplitude_shrunk": list(self.shrunk), "fits": self.fits,
                "changes": list(self.changes), "unfittable": list(self.unfittable)}


def fit_scenario(plant, scenario: DockingScenario, *, margin_m: float | None = None,
                 keep_amplitude: bool = False) -> ScenarioFit:
    """``scenario`` with its port moved so that the platform's whole path lies in ``plant``'s
    proven workspace, ``margin_m`` inside it; speeds, timing and everything else unchanged.

    Per axis (in port coordinates, the box shifted by ``connector_face_m``): a path already inside
    [bound_low + margin, bound_high - margin] is left as it is; else the start moves the least
    that brings start +- amplitude inside; only when the amplitude is larger than half the box's
    width is it shrunk to that half (the start then at the box's middle), and the fit says so. A
    'dock' scenario's x is bounded below by :func:`docking_x_minimum` too (the pins must start clear
    of the port); a 'track' scenario's x is not followed and is never moved. An axis whose
    interval is empty is left unchanged and listed in ``unfittable``, with the numbers.

    Parameters
    ----------
    plant
        The rig (``[workspace]``, ``[docking]``, ``[runtime]``, ``[limits]``).
    scenario
        The scenario to fit.
    margin_m
        Distance kept inside the box [m], >= 0; default :func:`default_margin_m`.
    keep_amplitude
        Refuse (:class:`ParameterError`) an amplitude that would have to shrink (the user gave it).

    Raises
    ------
    ParameterError
        A non-finite or negative margin, one that leaves no room on an axis, or an amplitude that
        must shrink with ``keep_amplitude``.
    """
    margin = default_margin_m(plant) if margin_m is None else float(margin_m)
    w, face = plant.workspace, plant.docking.connector_face_m
    width = min(hi - lo for lo, hi in zip(w.translation_min_m, w.translation_max_m))
    if not (math.isfinite(margin) and 0.0 <= margin < 0.5 * width):
        raise ParameterError("margin_m", margin, f"a distance in [0, {0.5 * width:g}) m (half the proven "
                             "workspace's narrowest translation range)")
    start, amp = list(scenario.port_start_m), list(scenario.sway_amplitude_m)
    changes, shrunk, unfittable = [], [], []
    for i, axis in enumerate(AXES):
        if i == 0 and scenario.mode != "dock":
            continue                              # x stays at home while tracking
        lo = w.translation_min_m[i] + margin + face[i]
        hi = w.translation_max_m[i] - margin + face[i]
        why = ""
        if i == 0 and docking_x_minimum(plant) > lo:
            lo = docking_x_minimum(plant)
            why = (f" ({plant.docking.pin_length_m * 1e3:g} mm pins + {plant.runtime.contact_window_m * 1e3:g} mm "
                   "contact window from home)")
        a = amp[i] if _moves(scenario, i) else 0.0
        if hi < lo:
            unfittable.append(f"{axis}: a docking needs the port at {lo * 1e3:+.0f} mm or more{why}, the proven "
                              f"workspace ends at {w.translation_max_m[i] * 1e3:+.0f} mm "
                              f"({hi * 1e3:+.0f} with the margin)")
            continue
        if a > 0.5 * (hi - lo):
            if keep_amplitude:
                raise ParameterError("sway_amplitude_m", round(amp[i], 9),
                                     f"{axis}: at most {0.5 * (hi - lo):g} m to fit the proven workspace "
                                     f"[{lo:g}, {hi:g}] m of the port{why}; leave the amplitude to the fit")
            new_a, new_s = 0.5 * (hi - lo), 0.5 * (hi + lo)
            changes.append(f"{axis} amplitude {a * 1e3:g} -> {new_a * 1e3:g} mm (larger than half the box), "
                           f"start {start[i] * 1e3:+g} -> {new_s * 1e3:+g} mm")
            shrunk.append(axis)
            amp[i], start[i] = new_a, new_s
            continue
        new_s = min(max(start[i], lo + a), hi - a)
        if new_s != start[i]:
            changes.append(f"{axis} start {start[i] * 1e3:+g} -> {new_s * 1e3:+g} mm")
            start[i] = new_s
    nm = (lambda v: tuple(round(x, 9) for x in v))            # to the nanometre: no float dust in the JSON and digest
    fitted = replace(scenario, port_start_m=nm(start), sway_amplitude_m=nm(amp)) if changes else scenario
    return ScenarioFit(original=scenario, fitted=fitted, margin_m=margin, changes=tuple(changes),
                       shrunk=tuple(shrunk), unfittable=tuple(unfittable))
