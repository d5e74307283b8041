"""The hand-written side of the C core: ``ud_core.h`` (the config, state, input and output
structs and the API), ``ud_core.c`` (``ud_init``, ``ud_set_decoupling``, ``ud_step``,
``ud_estimator_reset``, ``ud_estimator_step``, ``ud_refresh``, ``ud_impedance_engage``,
``ud_impedance_step`` over the CasADi-generated functions: packing, the finiteness gate and
copies only) and ``ud_config.c`` (the gain file's numbers, :mod:`.c_config`).

``ud_step`` allocates nothing: CasADi's work arrays are members of ``ud_state``, its argument
and result pointer arrays live on the stack. A non-finite result leaves the state as it was
and commands the valves closed (0 V, the runtime's safe command), returning 1.
"""

from __future__ import annotations

from .c_config import (CONFIG_FIELDS, ESTIMATOR, FIELD_DOCS, FUNCTION, IMPEDANCE, REFRESH, USES, config_source,
                       config_vector)

__all__ = ["CONFIG_FIELDS", "ESTIMATOR", "FUNCTION", "IMPEDANCE", "REFRESH", "USES", "c_files", "config_vector"]

def _header(sz_w: int, sz_iw: int) -> str:
    cfg = "\n".join(f"    double {n}{'' if k == 1 else f'[{k}]'};    /* {FIELD_DOCS[n]} */" for n, k in CONFIG_FIELDS)
    return f"""/* The real-time numeric core of the umbilical-design runtime (generated; C99).
 * Per servo tick: observer predict + correct, three-state command, leg-space decoupling,
 * flow compensation; at the host's schedule: the refresh of D(q); per force sample while docking:
 * the Cartesian impedance with the adaptive estimator. SI units. Nothing allocates, nothing fails
 * on data: a non-finite result keeps the state (return 1), ud_step's commands 0 V. */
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
    double xc[6], vc[6];           /* the six filters (x y z roll pitch yaw) [m | rad] and rates */
    double x_d[6], v_d[6];         /* the set points of the last force sample and their rates */
    double origin;                 /* the estimator's origin along x [m] (moved at the port's speed) */
    double f_used[6];              /* the last force sample within the limit (the drive) [N | N m] */
    double u[3], u_r[3];           /* the engaged admittance's washout u and low pass u_r [m/s] */
}} ud_impedance_state;

typedef struct {{
    double length_m[UD_LEGS], velocity_m_s[UD_LEGS], accel_m_s2[UD_LEGS];  /* observer x^ */
    double command_v[UD_LEGS];     /* the observer's input v of the last tick [V] */
    double d[36], d_inv[36];       /* D(q) and its inverse in use, row by row [1] */
    double decoupling_pose[6];     /* the pose D was computed at by ud_refresh [m, rad] */
    double k_est, kx_est;          /* the adaptive estimator: k_e~ [N/m], k_e~ x_e~ [N] */
    ud_impedance_state imp;        /* the Cartesian impedance (force rate) */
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

typedef struct {{
    double force[6];               /* the contact wrench sample [N, N m] (the plate's inertia taken out) */
    double pose_x_m;               /* the connector's x, the pose estimate [m] */
    double port_m[3];              /* the tracked port's x, y, z [m] (x NaN: unknown) */
    double orientation_rad[3];     /* the rotations' set points (home's) [rad] */
    double port_speed_m_s[3];      /* the port's tracked speed [m/s] (0: no feed-forward) */
}} ud_force_input;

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
/* D(q) and D^-1 at the pose q (x y z [m], roll pitch yaw [rad]), into st with the pose.
 * 0; 1: not finite there (D kept); -1: a NULL pointer. The host schedules it. */
int ud_refresh(const ud_config *cfg, ud_state *st, const double pose[6]);
/* The docking force loop engages: the estimator's origin at origin_x_m [m] and its initial
 * estimates, the filters at the reference (6) and its rate (6), x's set point where the
 * connector rests on eq. 80's. 0; -1: a NULL pointer. */
int ud_impedance_engage(const ud_config *cfg, ud_state *st, double origin_x_m, const double reference[6],
                        const double velocity[6]);
/* One docking force sample: the force limit, the search, the estimator, the set points, the six
 * filters (st->imp.xc, .vc: the reference the host follows). 0; 1: non-finite (state kept);
 * -1: a NULL pointer. */
int ud_impedance_step(const ud_config *cfg, ud_state *st, const ud_force_input *in);

#endif
"""


def _pack(function: str, tag: str) -> str:
    """``pack_TAG``: ``function``'s config vector from the config struct."""
    lines, k = [], 0
    for name, n in config_vector(function):
        lines.append(f"    p[{k}] = cfg->{name};" if n == 1 else
                     f"    memcpy(p + {k}, cfg->{name}, sizeof cfg->{name});")
        k += n
    body = "\n".join(lines)
    return f"""static void pack_{tag}(const ud_config *cfg, double *p)
{{
{body}
}}
"""


def _wrapper(sz_arg: int, sz_res: int) -> str:
    n_cfg = {tag: sum(n for _, n in config_vector(f)) for tag, f in
             (("core", FUNCTION), ("est", ESTIMATOR), ("ref", REFRESH), ("imp", IMPEDANCE))}
    pack = "\n".join(_pack(f, tag) for tag, f in
                     (("core", FUNCTION), ("est", ESTIMATOR), ("ref", REFRESH), ("imp", IMPEDANCE)))
    return f"""/* The thin wrapper of the generated core (see ud_core.h). */
#include <math.h>
#include <string.h>
#include "ud_core.h"

int {FUNCTION}(const double **arg, double **res, int *iw, double *w, int mem);
int {ESTIMATOR}(const double **arg, double **res, int *iw, double *w, int mem);
int {REFRESH}(const double **arg, double **res, int *iw, double *w, int mem);
int {IMPEDANCE}(const double **arg, double **res, int *iw, double *w, int mem);

{pack}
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
    double p[{n_cfg['core']}], x[18], drive[UD_LEGS], valve[UD_LEGS], pred[18];
    const double *arg[{max(sz_arg, 8)}];
    double *res[{max(sz_res, 5)}];
    int i, finite = 1;
    if (!cfg || !st || !in || !out) return -1;
    pack_core(cfg, p);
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
    double p[{n_cfg['est']}], est[2], next[2], x_d;
    const double *arg[{max(sz_arg, 8)}];
    double *res[{max(sz_res, 5)}];
    if (!cfg || !st || !x_d_m) return -1;
    pack_est(cfg, p);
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

int ud_refresh(const ud_config *cfg, ud_state *st, const double pose[6])
{{
    double p[{n_cfg['ref']}], d[36], d_inv[36];
    const double *arg[{max(sz_arg, 8)}];
    double *res[{max(sz_res, 5)}];
    int i, finite = 1;
    if (!cfg || !st || !pose) return -1;
    pack_ref(cfg, p);
    arg[0] = p; arg[1] = pose;
    res[0] = d; res[1] = d_inv;
    {REFRESH}(arg, res, st->iw_, st->w_, 0);
    for (i = 0; i < 36; ++i) finite = finite && isfinite(d[i]) && isfinite(d_inv[i]);
    if (!finite) return 1;
    memcpy(st->d, d, sizeof st->d);
    memcpy(st->d_inv, d_inv, sizeof st->d_inv);
    memcpy(st->decoupling_pose, pose, sizeof st->decoupling_pose);
    return 0;
}}

int ud_impedance_engage(const ud_config *cfg, ud_state *st, double origin_x_m, const double reference[6],
                        const double velocity[6])
{{
    int i;
    if (!cfg || !st || !reference || !velocity) return -1;
    st->imp.origin = origin_x_m;
    ud_estimator_reset(cfg, st);
    for (i = 0; i < 6; ++i) {{
        st->imp.f_used[i] = 0.0;
        st->imp.xc[i] = reference[i];
        st->imp.vc[i] = velocity[i];
    }}
    for (i = 0; i < 3; ++i) st->imp.u[i] = st->imp.u_r[i] = velocity[i];
    st->imp.x_d[0] = reference[0] - cfg->impedance_f_r[0] / cfg->impedance_k_d[0];
    return 0;
}}

/* the impedance's state as the generated function's vector, and back */
static void imp_pack(const ud_impedance_state *s, double *v)
{{
    memcpy(v, s->xc, 6 * sizeof *v); memcpy(v + 6, s->vc, 6 * sizeof *v);
    memcpy(v + 12, s->x_d, 6 * sizeof *v); memcpy(v + 18, s->v_d, 6 * sizeof *v);
    v[24] = s->origin;
    memcpy(v + 25, s->f_used, 6 * sizeof *v);
    memcpy(v + 31, s->u, 3 * sizeof *v); memcpy(v + 34, s->u_r, 3 * sizeof *v);
}}

static void imp_unpack(const double *v, ud_impedance_state *s)
{{
    memcpy(s->xc, v, 6 * sizeof *v); memcpy(s->vc, v + 6, 6 * sizeof *v);
    memcpy(s->x_d, v + 12, 6 * sizeof *v); memcpy(s->v_d, v + 18, 6 * sizeof *v);
    s->origin = v[24];
    memcpy(s->f_used, v + 25, 6 * sizeof *v);
    memcpy(s->u, v + 31, 3 * sizeof *v); memcpy(s->u_r, v + 34, 3 * sizeof *v);
}}

int ud_impedance_step(const ud_config *cfg, ud_state *st, const ud_force_input *in)
{{
    double p[{n_cfg['imp']}], now[37], next[37], est[2], est_next[2], positions[4];
    const double *arg[{max(sz_arg, 8)}];
    double *res[{max(sz_res, 5)}];
    int i, finite = 1;
    if (!cfg || !st || !in) return -1;
    pack_imp(cfg, p);
    imp_pack(&st->imp, now);
    est[0] = st->k_est;
    est[1] = st->kx_est;
    positions[0] = in->pose_x_m;
    for (i = 0; i < 3; ++i) positions[1 + i] = in->port_m[i];
    arg[0] = p; arg[1] = now; arg[2] = est; arg[3] = in->force; arg[4] = positions; arg[5] = in->orientation_rad;
    arg[6] = in->port_speed_m_s;
    res[0] = next; res[1] = est_next;
    {IMPEDANCE}(arg, res, st->iw_, st->w_, 0);
    for (i = 0; i < 37; ++i) finite = finite && isfinite(next[i]);
    if (!(finite && isfinite(est_next[0]) && isfinite(est_next[1]))) return 1;
    imp_unpack(next, &st->imp);
    st->k_est = est_next[0];
    st->kx_est = est_next[1];
    return 0;
}}
"""


def c_files(generated: str, values: dict, d_home: tuple, *, sz_w: int, sz_iw: int, sz_arg: int, sz_res: int,
            provenance: str) -> dict[str, str]:
    """The four files by name: the generated core, the header, the wrapper, the config."""
    return {"ud_core_gen.c": generated, "ud_core.h": _header(sz_w, sz_iw), "ud_core.c": _wrapper(sz_arg, sz_res),
            "ud_config.c": config_source(values, d_home, provenance)}
