"""The ``workspace`` study: the coupled loop over the declared grid (the proof), plus dense
slices for the maps -- x-y, x-z and roll-pitch over the declared ranges, each through the grid's
worst pose (the other coordinates at its values, the pose itself on the slice's axes), with the
least damping of the continuous loop and, given the runtime's sampling, of the sampled loop the
proof judges."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ...plant.file import Plant
from .coupled import CoupledModel
from .workspace import WorkspaceResult, analyse_workspace
from .workspace import describe_offset

Array = npt.NDArray[np.float64]
SLICES = {"xy": (0, 1), "xz": (0, 2), "roll_pitch": (3, 4)}
"""Slice name -> the two pose components it spans (the others at the worst pose's values)."""
QUANTITIES = ("least_damping", "sampled_least_damping", "omega_h_min_rad_s", "omega_h_max_rad_s", "lowest_platform_frequency_rad_s",
              "stroke_margin_m", "load_pressure_ratio_max")


@dataclass(frozen=True)
class WorkspaceSlice:
    """One map: axis values and a grid of each quantity (shape len(u) x len(v)); ``through``:
    the offset from home (6,) of the pose the slice passes through (the other four coordinates
    are its values; its own two are on ``u`` and ``v``). ``sampled_least_damping`` is NaN where
    the sampled loop was not computed."""

    name: str
    axes: tuple[int, int]
    u: Array
    v: Array
    maps: dict[str, Array]
    through: Array


@dataclass(frozen=True)
class WorkspaceStudy:
    """What ``umbilical-design workspace`` computes."""

    grid: WorkspaceResult
    slices: tuple[WorkspaceSlice, ...]
    gains_source: str

    @property
    def ok(self) -> bool:
        return self.grid.ok

    def to_json(self) -> dict[str, Any]:
        doc = self.grid.to_json()
        doc["gains_source"] = self.gains_source
        doc["slices"] = [{"name": s.name, "axes": list(s.axes), "u": s.u.tolist(), "v": s.v.tolist(),
                          "through": s.through.tolist(),
                          **{k: [[None if v != v else v for v in row] for row in m.tolist()] for k, m in s.maps.items()}}
                         for s in self.slices]
        return doc

    def summary(self) -> str:
        g = self.grid
        w = g.worst
        home = g.records[0].pose

        lo, hi = g.modal_mass_range_kg()
        wh = np.array([r.omega_h_rad_s for r in g.records])
        pl = max(float(np.max(np.abs(r.load_pressure_ratio))) for r in g.records)
        lines = [
            f"gains        {self.gains_source}",
            f"loop         {g.cylinder_model} legs, compensation {'on' if g.compensated else 'off'}, "
            f"valve dynamics {'in' if g.valve_dynamics else 'out'}, leg law '{g.decoupling}'; {len(g.records)} workspace poses",
            f"modal mass   {lo:.1f} .. {hi:.1f} kg (home: "
            + ", ".join(f"{v:.0f}" for v in g.records[0].modal_masses_kg) + " kg)",
            f"omega_h      {wh.min():.1f} .. {wh.max():.1f} rad/s per leg (design mass {g.plant.cylinder.load_mass_kg:g} kg)",
            f"platform     lowest natural frequency {min(r.lowest_platform_frequency_rad_s for r in g.records):.1f} rad/s",
            f"gravity      |p_L|/p_s up to {pl:.3f}",
            f"reach        least stroke margin {min(r.stroke_margin_m for r in g.records) * 1e3:.1f} mm",
            f"damping      least {g.min_least_damping:.4f} at {describe_offset(w.pose - home)}, pole "
            f"{w.damping_pole.real:.2f}{w.damping_pole.imag:+.2f}j rad/s (required >= {g.required_min_damping:g}; "
            f"continuous {min(r.least_damping for r in g.records):.4f}"
            + (f", sampled with the observer {min(r.sampled_least_damping for r in g.records):.4f})" if g.sampled else ")")
            + ": "
            + ("ok" if g.min_least_damping >= g.required_min_damping else "FAILS"),
            f"decay        slowest pole's -Re(s) {g.min_decay_rate_rad_s:.3g} rad/s at "
            f"{describe_offset(g.records[g.slowest_index].pose - home)} (required >= "
            f"{g.required_min_decay_rate_rad_s:.3g} rad/s): " + ("ok" if g.decays else "FAILS"),
        ]
        return "\n".join(lines)


def _slice(cm: CoupledModel, plant: Plant, name: str, axes: tuple[int, int], n: int, through: Array,
           sampled=None) -> WorkspaceSlice:
    w = plant.workspace
    lo = list(w.translation_min_m) + list(w.rotation_min_rad)
    hi = list(w.translation_max_m) + list(w.rotation_max_rad)
    u = np.union1d(np.linspace(lo[axes[0]], hi[axes[0]], n), [through[axes[0]]])
    v = np.union1d(np.linspace(lo[axes[1]], hi[axes[1]], n), [through[axes[1]]])
    offs = np.tile(np.asarray(through, dtype=float), (len(u) * len(v), 1))
    offs[:, axes[0]] = np.repeat(u, len(v))
    offs[:, axes[1]] = np.tile(v, len(u))
    res = analyse_workspace(plant, None, offsets=offs, model=cm, sampled=sampled)
    recs = res.records
    maps = {
        "least_damping": [r.least_damping for r in recs],
        "sampled_least_damping": [np.nan if r.sampled_least_damping is None else r.sampled_least_damping
                                  for r in recs],
        "omega_h_min_rad_s": [float(np.min(r.omega_h_rad_s)) for r in recs],
        "omega_h_max_rad_s": [float(np.max(r.omega_h_rad_s)) for r in recs],
        "lowest_platform_frequency_rad_s": [r.lowest_platform_frequency_rad_s for r in recs],
        "stroke_margin_m": [r.stroke_margin_m for r in recs],
        "load_pressure_ratio_max": [float(np.max(np.abs(r.load_pressure_ratio))) for r in recs],
    }
    return WorkspaceSlice(name=name, axes=axes, u=u, v=v, through=np.asarray(through, dtype=float).copy(),
                          maps={k: np.asarray(m, dtype=float).reshape(len(u), len(v)) for k, m in maps.items()})


def run_workspace(plant: Plant, gains, *, gains_source: str, cylinder_model: str = "asymmetric",
                  compensated: bool | None = None, valve_dynamics: bool = True, resolution: int = 15,
                  progress=None, sampled=None, decoupling=None) -> WorkspaceStudy:
    """The proof over the grid (with the runtime's sampled loop when ``sampled`` = (observer,
    period) is given) and the three slices through its worst pose at ``resolution`` x
    ``resolution`` (plus the worst pose's own coordinates), sampled too when ``sampled`` is given;
    ``decoupling``: the runtime's leg law (a ``decoupling.LegSpaceDecoupling``, or None)."""
    cm = CoupledModel(plant, gains, cylinder_model=cylinder_model, compensated=compensated,
                      valve_dynamics=valve_dynamics, decoupling=decoupling)
    grid = analyse_workspace(plant, gains, model=cm, sampled=sampled)
    if progress is not None:
        progress(1)
    slices = []
    for name, axes in SLICES.items():
        slices.append(_slice(cm, plant, name, axes, resolution, grid.offsets[grid.worst_index], sampled))
        if progress is not None:
            progress(1)
    return WorkspaceStudy(grid=grid, slices=tuple(slices), gains_source=gains_source)
