"""The engaged admittance on the rig's own mount: the latched verdicts (``design.impedance.
latched``) design step 2 holds, and when one fails, the plant parameters that would relieve it.

The verdict's margin (``latched_margin``), continuous across the edge of stability (where the
peak force grows without bound): stable, the force margin (limit - peak) / max(limit, peak), in
(-1, 1]; unstable, -1 plus the least pole margin (negative) over the latched resonance
sqrt(k / (m_f + m_p)) at the range's top. The relief (``relief.find_relief`` over :func:`parameters`) varies the
failing axes' latched mass and damping ([compliance], the runtime's admittance) and the port's
mount stiffness ([docking], the hardware), the servo of step 1 kept.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

from ...plant.file import LoadedPlant
from .relief import combined_relief, find_relief


def latched_margin(plant: Any, servo: Any, axes: tuple[int, ...] = (0, 1, 2)) -> float:
    """The least normalised margin (module docstring) of the latched verdicts on ``axes``."""
    from ...design.impedance.latched import latched_verdicts

    out = math.inf
    for i, v in enumerate(latched_verdicts(plant, servo)):
        if i not in axes:
            continue
        s = v.spec
        if not v.stable:
            out = min(out, -1.0 + v.least_margin_1_per_s / math.sqrt(s.k_max / (s.m_f + s.m_p)))
        else:
            out = min(out, (v.limit_n - v.peak_force_n) / max(v.limit_n, v.peak_force_n))
    return out


def _vector_param(section: str, key: str, unit: str, axes: tuple[int, ...]):
    """(name, unit, value, scaled plant) of ``[section] key`` on ``axes`` together (the failing
    axes share the change: the least margin over them moves only when every one does)."""
    def value(p):
        return float(getattr(getattr(p, section), key)[axes[0]])

    def scaled(p, f):
        sec = getattr(p, section)
        vec = list(getattr(sec, key))
        for i in axes:
            vec[i] = vec[i] * f
        return p.replace(**{section: replace(sec, **{key: tuple(vec)})})

    return (f"{section}.{key}[{', '.join('xyz'[i] for i in axes)}]", unit, value, scaled)


def parameters(axes: tuple[int, ...]) -> tuple:
    """The relief's parameters for the failing ``axes`` (indices of x, y, z)."""
    return (_vector_param("compliance", "latched_mass", "kg", axes),
            _vector_param("compliance", "latched_damping", "N s/m", axes),
            _vector_param("docking", "mount_stiffness", "N/m", axes))


def latched_failure(loaded: LoadedPlant, servo: Any) -> str | None:
    """None when every latched verdict holds; else the failed verdicts and the relief (re-run)."""
    from ...design.impedance.latched import felt_mount_stiffness, latched_verdicts

    plant = loaded.plant
    verdicts = latched_verdicts(plant, servo)
    bad = tuple(i for i, v in enumerate(verdicts) if not v.ok)
    if not bad:
        return None
    base = latched_margin(plant, servo, bad)
    params = parameters(bad)

    def margin_of(lp: LoadedPlant) -> float:
        return latched_margin(lp.plant, servo, bad)

    reliefs = find_relief(loaded, margin_of, base, params)
    shown = [r.text() for r in reliefs if r.proposed is not None][:2] or ["none of the parameters tried moves it"]
    if not any(r.relieves for r in reliefs):
        both = combined_relief(loaded, margin_of, base, reliefs, params)
        if both is not None:
            shown.append(both.text())
    felt = felt_mount_stiffness(plant)
    fails = "; ".join(f for i in bad for f in verdicts[i].failures)
    return (f"latched: {fails} (the mount as the latched connector feels it: "
            + ", ".join(f"{'xyz'[i]} {felt[i]:.4g} N/m" for i in bad)
            + f"; [compliance] declares {plant.compliance.latched_stiffness_min_n_per_m:g}.."
              f"{plant.compliance.latched_stiffness_max_n_per_m:g} N/m); relief (re-run): " + "; ".join(shown))
