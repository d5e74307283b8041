"""The impedance check's figures: stability maps over kappa = k_e/k_d and the eq. 63
force-error map."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ._figure import new_figure, quiet


@quiet
def stability_map_figure(smap: Any, *, same_as: tuple[str, ...] = ()) -> Figure:
    """zeta_d against kappa = k_e/k_d: the eq. 54 curve, the frequency-domain boundary, the
    contact boundaries (ideal and hydraulic servo, both sampled at every map point), the
    design over its k_e range and its margins at kappa_max. ``same_as`` names other axes with
    the identical impedance and environment, which this map therefore also shows."""
    s = smap.spec
    fig = new_figure(8.5, 6.0, left=0.1, right=0.97, top=0.9, bottom=0.1)
    ax = fig.subplots()
    ax.loglog(smap.kappa, smap.eq54, "k-", label="eq. 54 bound: (sqrt(1+kappa) - 1)/2")
    ax.loglog(smap.kappa, smap.frequency, "C0--", label="eq. 53 frequency-domain boundary (exact)")
    ax.loglog(smap.kappa, smap.contact_ideal, "C2-.", label="contact kept, ideal servo (eq. 52)")
    if np.any(np.isfinite(smap.contact_hydraulic)):
        ax.loglog(smap.kappa_servo, smap.contact_hydraulic, "C3-", lw=1.8,
                  label=f"contact kept, hydraulic three-state servo ({len(smap.kappa_servo)} points)")
    z = smap.zeta_d
    k_lo, k_hi = s.k_e_min / s.k_d, s.k_e_max / s.k_d
    ax.plot([k_lo, k_hi], [z, z], color="C1", lw=4, solid_capstyle="butt",
            label=f"design: zeta_d = {z:.3g} over k_e = {s.k_e_min:.3g} to {s.k_e_max:.3g}")
    if math.isfinite(smap.kappa_max):
        names = ("eq. 54", "eq. 53", "ideal contact", "hydraulic contact")
        need = [(n, v) for n, v in zip(names, smap.at_kappa_max) if math.isfinite(v)]
        ax.axvline(smap.kappa_max, color="C1", lw=0.8, ls=":")
        worst_name, worst = max(need, key=lambda p: p[1])
        ax.plot([smap.kappa_max], [worst], "C1v", ms=8)
        text = (f"at kappa_max = {smap.kappa_max:.3g}: zeta_d = {z:.3g}\n"
                + "\n".join(f"  {n} needs {v:.3g} ({(z / v - 1) * 100:+.0f} %)" if v > 0 else f"  {n} needs 0"
                            for n, v in need)
                + f"\nmargin: {(z / worst - 1) * 100:+.0f} % over the strictest ({worst_name})")
        ax.text(0.02, 0.74, text, transform=ax.transAxes, fontsize=8, va="top", family="monospace",
                bbox={"boxstyle": "round", "fc": "white", "ec": "0.7", "alpha": 0.9})
    ax.set_xlabel("kappa = k_e / k_d [1]")
    ax.set_ylabel("zeta_d = b_d / (2 sqrt(m_d k_d)) [1]")
    axes = ", ".join((s.axis,) + tuple(same_as))
    ax.set_title(f"Contact stability, axis {axes}: m_d = {s.m_d:g}, k_d = {s.k_d:g}, b_e = {s.b_e:g}, "
                 f"m_e = {s.m_e:g} (SI); a verdict passes above its curve"
                 + (f"\n(axes {', '.join(same_as)} have the same impedance and environment as {s.axis}: "
                    "this map is theirs too)" if same_as else ""), fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return fig


@quiet
def force_error_map_figure(fmap: Any, *, stated: tuple[float, float] | None = None) -> Figure:
    """Steady-state force error (eq. 63) over the estimate errors dx_e and dk_e."""
    fig = new_figure(7.5, 5.2, left=0.11, right=0.98, top=0.92, bottom=0.11)
    ax = fig.subplots()
    x_mm = fmap.dx_e_m * 1e3
    y_pct = fmap.dk_e_n_per_m / fmap.k_e_n_per_m * 100.0
    vmax = float(np.max(np.abs(fmap.e_ss_n)))
    cs = ax.contourf(x_mm, y_pct, fmap.e_ss_n, levels=21, cmap="RdBu_r", vmin=-vmax, vmax=vmax)
    ax.contour(x_mm, y_pct, fmap.e_ss_n, levels=[0.0], colors="k", linewidths=1.0)
    fig.colorbar(cs, ax=ax, label="steady-state force error e_ss [N]")
    if stated is not None:
        ax.plot(stated[0] * 1e3, stated[1] / fmap.k_e_n_per_m * 100.0, "k*", ms=12, label="stated estimates")
        ax.legend(fontsize=8, loc="upper right")
    ax.set_xlabel("position estimate error dx_e = x_e - x_e~ [mm]")
    ax.set_ylabel("stiffness estimate error dk_e / k_e [%]")
    ax.set_title(f"Eq. 63: k_e = {fmap.k_e_n_per_m:g} N/m, k_d = {fmap.k_d_n_per_m:g} N/m, "
                 f"f_r = {fmap.f_r_n:g} N", fontsize=10)
    return fig
