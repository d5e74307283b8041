"""The C core's configuration: the entries of ``ud_config`` (:data:`CONFIG_FIELDS`, each with its
unit), which of them each generated function reads (:data:`USES`), and ``ud_config.c``'s text."""

from __future__ import annotations

__all__ = ["CONFIG_FIELDS", "ESTIMATOR", "FIELD_DOCS", "FUNCTION", "IMPEDANCE", "REFRESH", "USES", "config_source",
           "config_vector"]

FUNCTION = "ud_core"
ESTIMATOR = "ud_estimator_core"
REFRESH = "ud_refresh_core"
IMPEDANCE = "ud_impedance_core"

CONFIG_FIELDS: tuple[tuple[str, int], ...] = (
    ("observer", 15), ("k_df", 1), ("k_vf", 1), ("k_af", 1), ("input_max_v", 1), ("lvdt_plausible_low_m", 1),
    ("lvdt_plausible_high_m", 1), ("inv_k_sh", 1), ("decoupled", 1), ("compensated", 1), ("supply_pressure_pa", 1),
    ("compensation_guard_fraction", 1), ("compensation_deadband_v", 1),
    ("adaptive_gamma1", 1), ("adaptive_gamma2", 1), ("adaptive_stiffness_min_n_per_m", 1),
    ("adaptive_stiffness_max_n_per_m", 1), ("adaptive_contact_gate_n", 1), ("adaptive_freeze", 1),
    ("desired_force_n", 1), ("force_period_s", 1), ("k_est_initial_n_per_m", 1), ("kx_est_initial_n", 1),
    ("stewart_joints_m", 36), ("leg_length_min_m", 1), ("body", 14), ("cylinder", 6), ("omega_nom_sq", 1),
    ("impedance_filters", 36), ("chamfer_filters", 18), ("latched_filters", 18), ("impedance_k_d", 6),
    ("impedance_b_d", 6), ("impedance_f_r", 6), ("latched_b_f", 3), ("latched_b_h", 3), ("u_gain", 1),
    ("u_r_gain", 1), ("latched", 1), ("force_limit_n", 1), ("search_speed_m_s", 1), ("search_gate_n", 1),
    ("insertion_force_n", 1), ("bore_gap_m", 1), ("set_point_speed_m_s", 1),
)
"""The configuration (``ud_config``), in order: name and length (doubles)."""

_NAMES = [name for name, _ in CONFIG_FIELDS]
_ADAPTIVE = tuple(_NAMES[_NAMES.index("adaptive_gamma1"):_NAMES.index("kx_est_initial_n") + 1])
USES: dict[str, tuple[str, ...]] = {
    FUNCTION: tuple(_NAMES[:_NAMES.index("compensation_deadband_v") + 1]),
    ESTIMATOR: _ADAPTIVE,
    REFRESH: tuple(_NAMES[_NAMES.index("stewart_joints_m"):_NAMES.index("omega_nom_sq") + 1]),
    IMPEDANCE: _ADAPTIVE + tuple(_NAMES[_NAMES.index("impedance_filters"):]),
}
"""The entries of the configuration each generated function reads: its config vector, in
:data:`CONFIG_FIELDS`' order (a step packs only its own)."""


def config_vector(function: str) -> tuple[tuple[str, int], ...]:
    """(name, length) of ``function``'s config vector, in order."""
    uses = set(USES[function])
    return tuple((name, n) for name, n in CONFIG_FIELDS if name in uses)

FIELD_DOCS = {
    "observer": "Phi (3 x 3 row-major), Gamma (3), L (3) of the leg-state observer [SI]",
    "k_df": "three-state position gain [V/m]", "k_vf": "velocity gain [V/(m/s)]",
    "k_af": "acceleration gain [V/(m/s^2)]", "input_max_v": "valve command range +- [V]",
    "lvdt_plausible_low_m": "an LVDT reading at or below is no length [m]",
    "lvdt_plausible_high_m": "an LVDT reading at or above is no length [m]",
    "inv_k_sh": "1 / k_sh [V/(m/s)]", "decoupled": "1: u = l'/k_sh + D (v - l'/k_sh); 0: u = v",
    "compensated": "1: the flow compensation h(p_L) on", "supply_pressure_pa": "p_s [Pa]",
    "compensation_guard_fraction": "h(p_L)'s guard epsilon [1]",
    "compensation_deadband_v": "|u| at or below which h = 1 [V]",
    "adaptive_gamma1": "eq. 78's gain [1/(m^2 s)]", "adaptive_gamma2": "eq. 79's gain [1/s]",
    "adaptive_stiffness_min_n_per_m": "k_e~'s lower bound [N/m]",
    "adaptive_stiffness_max_n_per_m": "k_e~'s upper bound [N/m]",
    "adaptive_contact_gate_n": "the force at or below which a freezing estimator holds [N]",
    "adaptive_freeze": "1: frozen at or below the gate", "desired_force_n": "the estimator's f_r [N]",
    "force_period_s": "the force loop's period, the estimator's step [s]",
    "k_est_initial_n_per_m": "k_e~ at engagement, within its bounds [N/m]",
    "kx_est_initial_n": "k_e~ x_e~ at engagement [N]",
    "stewart_joints_m": "per leg A_i (platform, in {P}) then B_i (base, in {B}) [m]",
    "leg_length_min_m": "the leg length at zero extension [m]",
    "body": "m [kg], m_leg [kg], r_c (3) [m], I (3 x 3 row-major) [kg m^2]",
    "cylinder": "beta_e [Pa], A1, A2 [m^2], V1, V2 dead [m^3], stroke [m]",
    "omega_nom_sq": "w_nom^2 of D = w_nom^2 K_h^-1 M_l [rad^2/s^2]",
    "impedance_filters": "per axis (x y z roll pitch yaw) Phi (a00 a01 a10 a11), Gamma (g0 g1) of eq. 45's ZOH",
    "chamfer_filters": "per translation axis the admittance with k_d's spring (as impedance_filters)",
    "latched_filters": "per translation axis the admittance alone (as impedance_filters)",
    "impedance_k_d": "k_d per axis [N/m | N m/rad]", "impedance_b_d": "b_d per axis [N s/m | N m s/rad]",
    "impedance_f_r": "f_r per axis while docking [N | N m]", "latched_b_f": "b_f per translation axis [N s/m]",
    "latched_b_h": "b_h per translation axis [N s/m]", "u_gain": "the washout u's step [1]",
    "u_r_gain": "the low pass u_r's step [1]", "latched": "1: y, z the engaged admittance; 0: eq. 45's",
    "force_limit_n": "a force sample beyond this (translation part) is no drive [N]",
    "search_speed_m_s": "the face search's speed [m/s] (0: off)",
    "search_gate_n": "at or below this force the face search runs [N]",
    "insertion_force_n": "at or below this, the face ahead, the search runs [N]",
    "bore_gap_m": "the port's x less the connector's below which the pins are in their bores [m]",
    "set_point_speed_m_s": "eq. 80's set point's rate limit beyond the port's speed [m/s]",
}


def _num(v: float) -> str:
    if v != v:
        return "0.0"
    return format(float(v), ".17g") if abs(v) != float("inf") else ("HUGE_VAL" if v > 0 else "-HUGE_VAL")


def config_source(values: dict, d_home: tuple, provenance: str) -> str:
    """``ud_config.c``: ``ud_gains``, every double with 17 significant digits (exact)."""
    lines = []
    for name, n in CONFIG_FIELDS:
        vals = values[name]
        body = _num(vals[0]) if n == 1 else "{" + ", ".join(_num(v) for v in vals) + "}"
        lines.append(f"    .{name} = {body},")
    lines.append("    .d_home = {" + ", ".join(_num(v) for v in d_home[0]) + "},")
    lines.append("    .d_inv_home = {" + ", ".join(_num(v) for v in d_home[1]) + "},")
    body = "\n".join(lines)
    return f"""/* The numbers of {provenance.replace('*/', '* /')} (SI, exact doubles). */
#include <math.h>
#include "ud_core.h"

const ud_config ud_gains = {{
{body}
}};
"""
