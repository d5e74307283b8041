"""check-gains' ``coupled.plate_loop``: the force loop closed around the force plate's residual
(``dynamics.plate_loop``), per Cartesian axis and per impedance the runtime runs on it, at home
and at the coupled proof's least-damped workspace poses (where the coupled platform departs most
from the designed per-leg loop the compensation's model assumes; the proof's grid is shared,
``dynamics.workspace.prove_workspace``).

Each loop must be stable (the lifted closed loop's eigenvalues inside the unit circle) with a
modulus margin min |1 + L| of at least PLATE_LOOP_MARGIN. The impedances: ``[impedance]``'s
m_d, b_d, k_d per axis (docking; the rotations always), and with ``[compliance]`` enabled the
engaged admittance the runtime runs on y, z while docking (on the chamfers with k_d, in the
bores free) and on x, y, z latched (free). Imports numpy only.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from ..design.coupled.workspace import describe_offset
from .coupled import CoupledCheck, _model

__all__ = ["PLATE_LOOP_MARGIN", "PLATE_LOOP_POSES", "plate_loop_checks", "plate_loop_impedances"]

PLATE_LOOP_MARGIN = 0.5
"""The least modulus margin min |1 + L| [1]: the Nyquist curve stays 0.5 from -1, which bounds
the sensitivity to 2 and guarantees a gain margin of 2 (6 dB) and a phase margin of 29 deg
(the usual robustness floor, e.g. Astrom & Murray, Feedback Systems, sec. 9.3): the residual's
model (the linearised coupled platform, single-axis loops) is no better than that."""

PLATE_LOOP_POSES = 3
"""Home and the coupled proof's least-damped poses, this many in all."""

PLATE_LOOP_FREQUENCIES = 48
"""Frequencies over the force rate's band (0, 50 Hz]: 1.04 Hz apart, a tenth of the width of the
loop's resonance (its least damping 0.23 at ~17 Hz)."""


def plate_loop_impedances(gf: Any, dt_force_s: float) -> list[list]:
    """Per axis the :class:`~umbilical_design.design.coupled.plate_loop.Impedance` s the runtime runs
    (``runtime.cartesian``, module docstring)."""
    from ..design.coupled.plate_loop import Impedance

    imp, c = gf.impedance, gf.plant.compliance
    out = [[Impedance("docking", imp.mass[i], imp.damping[i], imp.stiffness[i])] for i in range(6)]
    if c.enabled:
        g = 1.0 - math.exp(-c.latched_washout_rad_s * dt_force_s)
        for i in range(3):
            m, b, bh = c.latched_mass[i], c.latched_damping[i], c.latched_damping_hf[i]
            free = Impedance("latched" if i == 0 else "engaged/latched", m, b, 0.0, bh, g)
            out[i] = [out[i][0], free] if i == 0 else [Impedance("chamfer", m, b, imp.stiffness[i], bh, g), free]
    return out


def plate_loop_checks(gf: Any) -> list[CoupledCheck]:
    """``coupled.plate_loop`` of a gain file with [hydraulic] and [impedance] (empty without)."""
    if gf.hydraulic is None or gf.impedance is None:
        return []
    r = _verdict(gf)
    if r is None:
        return []           # an unstable coupled loop: coupled.damping fails it
    return [r]


def _verdict(gf: Any) -> CoupledCheck | None:
    plant, h = gf.plant, gf.hydraulic
    dt_force = 1.0 / plant.rates.force_hz
    imps = plate_loop_impedances(gf, dt_force)
    key = tuple(tuple(i) for i in imps)
    return _cached(plant, h, key)


@functools.lru_cache(maxsize=8)
def _cached(plant: Any, h: Any, imps: tuple) -> CoupledCheck | None:
    from ..design.coupled.plate_loop import AXES, plate_loop_at
    from ..design.coupled.sampled import runtime_sampling
    from ..design.coupled.workspace import prove_workspace
    from ..laws.impedance.plate_inertia import ModelRates, anti_alias_poles

    res = prove_workspace(plant, (h.k_df, h.k_vf, h.k_af), compensated=h.compensated, decoupling=h.decoupling,
                          omega_h_rad_s=h.omega_h_rad_s, zeta_h=h.zeta_h, k_sh=h.k_sh,
                          observer_pole=h.observer_pole)
    if res.min_least_damping < 0.0:
        return None
    observer, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, plant, h.observer_pole)
    s = plant.sensors
    period = max(1, int(round(plant.rates.servo_hz / plant.rates.force_hz)))
    aa_re, aa_im = anti_alias_poles(s.force_filter_hz)
    aa = ModelRates(aa_re, aa_im, dt).sections
    model = ModelRates((*h.poles_re, *aa_re), (*h.poles_im, *aa_im), dt).sections
    home = res.records[0].pose
    order = np.argsort([r.damping for r in res.records[1:]]) + 1
    poses = [home] + [res.records[k].pose for k in order[:PLATE_LOOP_POSES - 1]]
    loops = []
    for q in poses:
        r = plate_loop_at(_model(plant, h), q, observer, dt, imps, measured_force=bool(s.front_accelerometer),
                          aa_sections=aa, model_sections=model, latency_ticks=int(round(s.force_latency_s / dt)),
                          force_period=period, scale_error=s.accel_scale_error, n_freq=PLATE_LOOP_FREQUENCIES)
        loops += [(q, lp) for lp in r.loops]
    need = PLATE_LOOP_MARGIN
    bad = [(q, lp) for q, lp in loops if not lp.stable]
    q, w = min(loops, key=lambda t: (t[1].stable, t[1].margin))
    where = describe_offset(q - home)
    measured = ("the front accelerometer measures the translations' inertia (their loops keep its "
                f"+-{abs(s.accel_scale_error):.3g} scale error's share), the rotations keep the modelled I_f alpha"
                if s.front_accelerometer else
                "no front accelerometer: every axis keeps the model's error times the front part's inertia")
    per_axis = ", ".join(f"{AXES[i]} {min(lp.margin for _, lp in loops if lp.axis == i):.2f}" for i in range(6))
    at = "" if not math.isfinite(w.margin_hz) else f" at {w.margin_hz:.3g} Hz"
    if bad:
        q, w = max(bad, key=lambda t: t[1].radius)
        names = sorted({(lp.axis, lp.impedance) for _, lp in bad})
        verdict = (f"UNSTABLE: {AXES[w.axis]} with the {w.impedance} impedance at {describe_offset(q - home)}, "
                   f"closed-loop spectral radius {w.radius:.4g} per force period, growing at {w.mode_hz:.3g} Hz "
                   f"(|L| peaks at {w.peak_gain:.3g}"
                   f"{'' if not math.isfinite(w.peak_hz) else f' at {w.peak_hz:.3g} Hz'}, margin min |1 + L| "
                   f"{w.margin:.3g}); {len(bad)} of {len(loops)} loops unstable: "
                   + ", ".join(f"{AXES[i]} ({n})" for i, n in names))
        ok = False
    else:
        ok = w.margin >= need
        verdict = (f"least margin {w.margin:.3g} on {AXES[w.axis]} ({w.impedance}){at} at {where}, |L| up to "
                   f"{w.peak_gain:.3g}; required >= {need:g}" + ("" if ok else ": FAILS (stable, but too close to -1)"))
    msg = (f"the force loop closed around the plate's residual (1 + L = 0, L = W (G_true - G_model) A per axis, "
           f"lifted to the force rate) at home and the {len(poses) - 1} least-damped workspace poses: {measured}; "
           f"modulus margin min |1 + L| per axis {per_axis}; {verdict}")
    return CoupledCheck("coupled.plate_loop", ok, w.margin if not bad else w.radius, need if not bad else 1.0, msg)
