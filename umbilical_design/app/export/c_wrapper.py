"""The hand-written side of the C core: ``ud_core.h`` (the config, state, input and output
structs and the API), ``ud_core.c`` (``ud_init``, ``ud_set_decoupling``, ``ud_step``,
``ud_estimator_reset``, ``ud_estimator_step`` over the CasADi-generated functions) and
``ud_config.c`` (the gain file's numbers).

``ud_step`` allocates nothing: CasADi's work arrays are members of ``ud_state``, its argument
and result pointer arrays live on the stack. A non-finite result leaves the state as it was
and commands the valves closed (0 V, the runtime's safe command), returning 1.
"""

from __future__ import annotations

__all__ = ["CONFIG_FIELDS", "FUNCTION", "c_files"]

FUNCTION = "ud_core"
ESTIMATOR = "ud_estimator_core"

CONFIG_FIELDS: tuple[tuple[str, int], ...] = (
    ("observer", 15), ("k_df", 1), ("k_vf", 1), ("k_af", 1), ("input_max_v", 1), ("lvdt_plausible_low_m", 1),
    ("lvdt_plausible_high_m", 1), ("inv_k_sh", 1), ("decoupled", 1), ("compensated", 1), ("supply_pressure_pa", 1),
    ("compensation_guard_fraction", 1), ("compensation_deadband_v", 1),
    ("adaptive_gamma1", 1), ("adaptive_gamma2", 1), ("adaptive_stiffness_min_n_per_m", 1),
    ("adaptive_stiffness_max_n_per_m", 1), ("adaptive_contact_gate_n", 1), ("adaptive_freeze", 1),
    ("desired_force_n", 1), ("force_period_s", 1), ("k_est_initial_n_per_m", 1), ("kx_est_initial_n", 1),
)
"""The config vector of the generated function, in order: name and length (doubles)."""

_DOCS = {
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
}


def _num(v: float) -> str:
    return format(float(v), ".17g") if v == v and abs(v) != float("inf") else "0.0"


def _header(sz_w: int, sz_iw: int) -> str:
    cfg = "\n".join(f"    double {n}{'' if k == 1 else f'[{k}]'};    /* {_DOCS[n]} */" for n, k in CONFIG_FIELDS)
    return f"""/* The real-time numeric core of the umbilical-design runtime (generated; C99).
 * Per servo tick: observer predict + correct, three-state command, leg-space decoupling,
 * flow compensation; per force sample: the adaptive estimator. SI units. ud_step allocates nothing and never fails on data: a
 * non-finite result commands 0 V and keeps the state (return 1). */
#ifndef UD_CORE_H
#define UD_CORE_H

#define UD_LEGS 6
#define UD_WORK_DOUBLES {max(sz_w, 1)}
#define UD_WORK_INTS {max(sz_iw, 1)}

typedef struct {{
{cfg}
    double d_home[36];       /* D(q) at home, row by row [1] */
    double d_inv_home[36];   /* D(q)^-1 at home [1] */
}} ud_config;

typedef struct {{
    double length_m[UD_LEGS], velocity_m_s[UD_LEGS], accel_m_s2[UD_LEGS];  /* observer x^ */
    double command_v[UD_LEGS];     /* the observer's input v of the last tick [V] */
    double d[36], d_inv[36];       /* D(q) and its inverse in use, row by row [1] */
    double k_est, kx_est;          /* the adaptive estimator: k_e~ [N/m], k_e~ x_e~ [N] */
    double next_[18 + UD_LEGS];    /* (the step's results before they are accepted) */
    double w_[UD_WORK_DOUBLES];    /* (the generated code's work arrays) */
    int iw_[UD_WORK_INTS];
}} ud_state;

typedef struct {{
    double legs_m[UD_LEGS];            /* gated LVDT lengths [m]; NaN: no reading (prediction only) */
    double leg_reference_m[UD_LEGS];   /* [m] */
    double load_pressure_pa[UD_LEGS];  /* p_L [Pa]; NaN: no sensor, no compensation on that leg */
}} ud_input;

typedef struct {{
    double valve_v[UD_LEGS];       /* the valve commands [V] */
    double drive_v[UD_LEGS];       /* the linearised valves' commands, before h(p_L) [V] */
    double predicted_length_m[UD_LEGS], predicted_velocity_m_s[UD_LEGS], predicted_accel_m_s2[UD_LEGS];
                                   /* the next tick's prediction x- (the host's LVDT gate) */
}} ud_output;

extern const ud_config ud_gains;   /* the exported gain file's numbers (ud_config.c) */

/* At rest at the measured lengths, commands zero, D at home. 0, or -1 on a NULL pointer. */
int ud_init(const ud_config *cfg, ud_state *st, const double lengths_m[UD_LEGS]);
/* D(q) and D^-1 computed by the host at a new pose (row by row). */
void ud_set_decoupling(ud_state *st, const double d[36], const double d_inv[36]);
/* One servo tick. 0; 1: a non-finite result (valves 0 V, state kept); -1: a NULL pointer. */
int ud_step(const ud_config *cfg, ud_state *st, const ud_input *in, ud_output *out);
/* The adaptive estimator (eqs. 75-80) at engagement: its initial estimates. */
void ud_estimator_reset(const ud_config *cfg, ud_state *st);
/* One force-loop step of the estimator: x [m] from its origin, f the contact force along x [N];
 * *x_d_m the set point x_e~ + f_r / k_e~ [m from the origin]. 0; 1: non-finite (state and
 * *x_d_m kept); -1: a NULL pointer. */
int ud_estimator_step(const ud_config *cfg, ud_state *st, double x_m, double f_n, double *x_d_m);

#endif
"""


def _wrapper(sz_arg: int, sz_res: int) -> str:
    n_cfg = sum(n for _, n in CONFIG_FIELDS)
    packs, k = [], 0
    for name, n in CONFIG_FIELDS:
        if n == 1:
            packs.append(f"    p[{k}] = cfg->{name};")
        else:
            packs.append(f"    for (i = 0; i < {n}; ++i) p[{k} + i] = cfg->{name}[i];")
        k += n
    pack = "\n".join(packs)
    return f"""/* The thin wrapper of the generated core (see ud_core.h). */
#include <math.h>
#include <string.h>
#include "ud_core.h"

int {FUNCTION}(const double **arg, double **res, int *iw, double *w, int mem);
int {ESTIMATOR}(const double **arg, double **res, int *iw, double *w, int mem);

static void pack(const ud_config *cfg, double *p)
{{
    int i;
{pack}
}}

int ud_init(const ud_config *cfg, ud_state *st, const double lengths_m[UD_LEGS])
{{
    int i;
    if (!cfg || !st || !lengths_m) return -1;
    for (i = 0; i < UD_LEGS; ++i) {{
        st->length_m[i] = lengths_m[i];
        st->velocity_m_s[i] = st->accel_m_s2[i] = st->command_v[i] = 0.0;
    }}
    memcpy(st->d, cfg->d_home, sizeof st->d);
    memcpy(st->d_inv, cfg->d_inv_home, sizeof st->d_inv);
    return 0;
}}

void ud_set_decoupling(ud_state *st, const double d[36], const double d_inv[36])
{{
    memcpy(st->d, d, sizeof st->d);
    memcpy(st->d_inv, d_inv, sizeof st->d_inv);
}}

int ud_step(const ud_config *cfg, ud_state *st, const ud_input *in, ud_output *out)
{{
    double p[{n_cfg}], x[18], drive[UD_LEGS], valve[UD_LEGS], pred[18];
    const double *arg[{max(sz_arg, 8)}];
    double *res[{max(sz_res, 5)}];
    int i, finite = 1;
    if (!cfg || !st || !in || !out) return -1;
    pack(cfg, p);
    for (i = 0; i < UD_LEGS; ++i) {{
        x[i] = st->length_m[i];
        x[UD_LEGS + i] = st->velocity_m_s[i];
        x[2 * UD_LEGS + i] = st->accel_m_s2[i];
    }}
    arg[0] = p; arg[1] = x; arg[2] = st->command_v; arg[3] = in->legs_m; arg[4] = in->leg_reference_m;
    arg[5] = in->load_pressure_pa; arg[6] = st->d; arg[7] = st->d_inv;
    res[0] = st->next_; res[1] = st->next_ + 18; res[2] = drive; res[3] = valve; res[4] = pred;
    {FUNCTION}(arg, res, st->iw_, st->w_, 0);
    for (i = 0; i < 18 + UD_LEGS; ++i) finite = finite && isfinite(st->next_[i]);
    for (i = 0; i < UD_LEGS; ++i) finite = finite && isfinite(valve[i]) && isfinite(drive[i]);
    if (!finite) {{
        for (i = 0; i < UD_LEGS; ++i) out->valve_v[i] = out->drive_v[i] = 0.0;
        return 1;
    }}
    for (i = 0; i < UD_LEGS; ++i) {{
        st->length_m[i] = st->next_[i];
        st->velocity_m_s[i] = st->next_[UD_LEGS + i];
        st->accel_m_s2[i] = st->next_[2 * UD_LEGS + i];
        st->command_v[i] = st->next_[18 + i];
        out->valve_v[i] = valve[i];
        out->drive_v[i] = drive[i];
        out->predicted_length_m[i] = pred[i];
        out->predicted_velocity_m_s[i] = pred[UD_LEGS + i];
        out->predicted_accel_m_s2[i] = pred[2 * UD_LEGS + i];
    }}
    return 0;
}}

void ud_estimator_reset(const ud_config *cfg, ud_state *st)
{{
    st->k_est = cfg->k_est_initial_n_per_m;
    st->kx_est = cfg->kx_est_initial_n;
}}

int ud_estimator_step(const ud_config *cfg, ud_state *st, double x_m, double f_n, double *x_d_m)
{{
    double p[{n_cfg}], est[2], next[2], x_d;
    const double *arg[{max(sz_arg, 8)}];
    double *res[{max(sz_res, 5)}];
    if (!cfg || !st || !x_d_m) return -1;
    pack(cfg, p);
    est[0] = st->k_est;
    est[1] = st->kx_est;
    arg[0] = p; arg[1] = est; arg[2] = &x_m; arg[3] = &f_n;
    res[0] = next; res[1] = &x_d;
    {ESTIMATOR}(arg, res, st->iw_, st->w_, 0);
    if (!(isfinite(next[0]) && isfinite(next[1]) && isfinite(x_d))) return 1;
    st->k_est = next[0];
    st->kx_est = next[1];
    *x_d_m = x_d;
    return 0;
}}
"""


def _config(values: dict, d_home: tuple, provenance: str) -> str:
    lines = []
    for name, n in CONFIG_FIELDS:
        vals = values[name]
        body = _num(vals[0]) if n == 1 else "{" + ", ".join(_num(v) for v in vals) + "}"
        lines.append(f"    .{name} = {body},")
    lines.append("    .d_home = {" + ", ".join(_num(v) for v in d_home[0]) + "},")
    lines.append("    .d_inv_home = {" + ", ".join(_num(v) for v in d_home[1]) + "},")
    body = "\n".join(lines)
    return f"""/* The numbers of {provenance.replace('*/', '* /')} (SI, exact doubles). */
#include "ud_core.h"

const ud_config ud_gains = {{
{body}
}};
"""


def c_files(generated: str, values: dict, d_home: tuple, *, sz_w: int, sz_iw: int, sz_arg: int, sz_res: int,
            provenance: str) -> dict[str, str]:
    """The four files by name: the generated core, the header, the wrapper, the config."""
    return {"ud_core_gen.c": generated, "ud_core.h": _header(sz_w, sz_iw), "ud_core.c": _wrapper(sz_arg, sz_res),
            "ud_config.c": _config(values, d_home, provenance)}
