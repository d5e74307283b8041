"""Golden vectors of the numeric core, recorded from the Python runtime's own tick over a docking
run, and a small C driver that replays them through ``ud_step``, ``ud_estimator_step``,
``ud_refresh`` and ``ud_impedance_step``.

A record is one servo tick: the state the core starts from (the observer's x^ and its last input
v, D and D^-1 in use), this tick's inputs (the gated LVDT lengths, NaN without a reading; the
leg references; the load pressures, NaN where none or on a faulted tick) and what the runtime
produced (the valve commands, the linearised commands, x^, v). At each force sample the
docking's adaptive estimator step is recorded too (its estimates before, x, f; after, x_d); each
refresh of D(q) (the pose; D and D^-1 after); each force sample of the Cartesian impedance (its
state and the estimates before, the sample, its mode and the phase; the state after).
"""

from __future__ import annotations

import math
import subprocess
from dataclasses import dataclass

import numpy as np

IN_WIDTH = 18 + 6 + 36 + 36 + 6 + 6 + 6      # x, v, D, D^-1, legs, references, pressures
OUT_WIDTH = 6 + 6 + 18 + 6                   # valve, drive, x^, v
IMP_STATE = 37                               # xc, vc, x_d, v_d, origin, f_used, u, u_r
IMP_IN_WIDTH = IMP_STATE + 2 + 6 + 4 + 3 + 3  # state, estimates, force, (pose x, port xyz), orientation, speed
IMP_OUT_WIDTH = IMP_STATE + 2

DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "ud_core.h"

/* Replays records from stdin: "reset" starts each from the recorded state, "chain" only the
   first (later ones take D, D^-1 and the inputs; the state is the C core's own). */
int main(int argc, char **argv)
{
    static ud_state st;
    ud_input in;
    ud_output out;
    double r[%(in_width)d];
    int chain = argc > 1 && strcmp(argv[1], "chain") == 0, first = 1, i, rc;
    if (argc > 1 && strcmp(argv[1], "refresh") == 0) {        /* records: the pose */
        for (;;) {
            for (i = 0; i < 6; ++i)
                if (scanf("%%lf", &r[i]) != 1) return 0;
            for (i = 0; i < 36; ++i) st.d[i] = st.d_inv[i] = -1.0;
            rc = ud_refresh(&ud_gains, &st, r);
            printf("%%d", rc);
            for (i = 0; i < 36; ++i) printf(" %%.17g", st.d[i]);
            for (i = 0; i < 36; ++i) printf(" %%.17g", st.d_inv[i]);
            printf("\n");
        }
    }
    if (argc > 1 && strcmp(argv[1], "impedance") == 0) {      /* records: state, estimates, inputs */
        ud_force_input fi;
        double *v;
        for (;;) {
            for (i = 0; i < %(imp_width)d; ++i)
                if (scanf("%%lf", &r[i]) != 1) return 0;
            v = r;
            memcpy(st.imp.xc, v, sizeof st.imp.xc); memcpy(st.imp.vc, v + 6, sizeof st.imp.vc);
            memcpy(st.imp.x_d, v + 12, sizeof st.imp.x_d); memcpy(st.imp.v_d, v + 18, sizeof st.imp.v_d);
            st.imp.origin = v[24];
            memcpy(st.imp.f_used, v + 25, sizeof st.imp.f_used); memcpy(st.imp.u, v + 31, sizeof st.imp.u);
            memcpy(st.imp.u_r, v + 34, sizeof st.imp.u_r);
            st.k_est = v[37]; st.kx_est = v[38];
            memcpy(fi.force, v + 39, sizeof fi.force);
            fi.pose_x_m = v[45];
            memcpy(fi.port_m, v + 46, sizeof fi.port_m);
            memcpy(fi.orientation_rad, v + 49, sizeof fi.orientation_rad);
            memcpy(fi.port_speed_m_s, v + 52, sizeof fi.port_speed_m_s);
            rc = ud_impedance_step(&ud_gains, &st, &fi);
            printf("%%d", rc);
            for (i = 0; i < 6; ++i) printf(" %%.17g", st.imp.xc[i]);
            for (i = 0; i < 6; ++i) printf(" %%.17g", st.imp.vc[i]);
            for (i = 0; i < 6; ++i) printf(" %%.17g", st.imp.x_d[i]);
            for (i = 0; i < 6; ++i) printf(" %%.17g", st.imp.v_d[i]);
            printf(" %%.17g", st.imp.origin);
            for (i = 0; i < 6; ++i) printf(" %%.17g", st.imp.f_used[i]);
            for (i = 0; i < 3; ++i) printf(" %%.17g", st.imp.u[i]);
            for (i = 0; i < 3; ++i) printf(" %%.17g", st.imp.u_r[i]);
            printf(" %%.17g %%.17g\n", st.k_est, st.kx_est);
        }
    }
    if (argc > 1 && strcmp(argv[1], "estimator") == 0) {      /* records: k_e~, k_e~ x_e~, x, f */
        double x_d = 0.0;
        for (;;) {
            if (scanf("%%lf %%lf %%lf %%lf", &r[0], &r[1], &r[2], &r[3]) != 4) return 0;
            st.k_est = r[0]; st.kx_est = r[1];
            rc = ud_estimator_step(&ud_gains, &st, r[2], r[3], &x_d);
            printf("%%d %%.17g %%.17g %%.17g\n", rc, st.k_est, st.kx_est, x_d);
        }
    }
    for (;;) {
        for (i = 0; i < %(in_width)d; ++i)
            if (scanf("%%lf", &r[i]) != 1) return 0;
        if (!chain || first) {
            for (i = 0; i < 6; ++i) {
                st.length_m[i] = r[i]; st.velocity_m_s[i] = r[6 + i]; st.accel_m_s2[i] = r[12 + i];
                st.command_v[i] = r[18 + i];
            }
            first = 0;
        }
        ud_set_decoupling(&st, r + 24, r + 60);
        for (i = 0; i < 6; ++i) {
            in.legs_m[i] = r[96 + i]; in.leg_reference_m[i] = r[102 + i]; in.load_pressure_pa[i] = r[108 + i];
        }
        rc = ud_step(&ud_gains, &st, &in, &out);
        printf("%%d", rc);
        for (i = 0; i < 6; ++i) printf(" %%.17g", out.valve_v[i]);
        for (i = 0; i < 6; ++i) printf(" %%.17g", out.drive_v[i]);
        for (i = 0; i < 6; ++i) printf(" %%.17g", st.length_m[i]);
        for (i = 0; i < 6; ++i) printf(" %%.17g", st.velocity_m_s[i]);
        for (i = 0; i < 6; ++i) printf(" %%.17g", st.accel_m_s2[i]);
        for (i = 0; i < 6; ++i) printf(" %%.17g", st.command_v[i]);
        printf("\n");
    }
}
""" % {"in_width": IN_WIDTH, "imp_width": IMP_IN_WIDTH}


@dataclass
class Golden:
    inputs: np.ndarray      # (n, IN_WIDTH)
    outputs: np.ndarray     # (n, OUT_WIDTH)
    phases: np.ndarray      # the runtime's phase at each record (int)
    estimator_inputs: np.ndarray | None = None    # (m, 4): k_e~, k_e~ x_e~, x, f at each force sample
    estimator_outputs: np.ndarray | None = None   # (m, 3): the next k_e~, k_e~ x_e~ and x_d
    refresh_poses: np.ndarray | None = None       # (r, 6): each refresh's pose
    refresh_outputs: np.ndarray | None = None     # (r, 72): D and D^-1 after it (row by row)
    refresh_ok: np.ndarray | None = None          # (r,): the refresh took (D finite, invertible)
    impedance_inputs: np.ndarray | None = None    # (k, IMP_IN_WIDTH): state, estimates, the sample
    impedance_outputs: np.ndarray | None = None   # (k, IMP_OUT_WIDTH): the next state and estimates
    impedance_modes: np.ndarray | None = None     # (k,): the step's mode (cartesian.DOCK, ...)
    impedance_phases: np.ndarray | None = None    # (k,): the runtime's phase


class _EstimatorRecorder:
    """Stands in for the impedance's estimator: records each update's inputs and outputs."""

    def __init__(self, est, dt, into_in, into_out):
        self._est, self._dt, self._in, self._out = est, dt, into_in, into_out

    def __getattr__(self, name):
        return getattr(self._est, name)

    def update(self, x, f, dt):
        assert dt == self._dt, (dt, self._dt)
        s = self._est.state
        self._in.append([s.k_est, s.kx_est, x, f])
        x_d = self._est.update(x, f, dt)
        self._out.append([s.k_est, s.kx_est, x_d])
        return x_d


def record(gf, scenario, every: int = 1) -> Golden:
    """Run ``scenario`` with the runtime on ``gf`` and keep every ``every``-th servo tick's core."""
    from umbilical_design.runtime import Controller
    from umbilical_design.sim.docking_job import run_docking
    from umbilical_design.sim.sensors import SensorSettings

    reads = "contact" if SensorSettings.for_plant(gf.plant).force_reads == "contact" else "plate"
    ctl = Controller(gf, unverified_for_tests=True, force_sensor=reads)
    legs = ctl.legs
    ws = legs.state
    predict, command = ctl._predict, ctl._command
    pre: list = []
    rows_in, rows_out, phases = [], [], []
    count = [0]

    def rec_predict(readings):
        pre[:] = [list(ws.x.length_m) + list(ws.x.velocity_m_s) + list(ws.x.accel_m_s2) + list(ws.u)]
        return predict(readings)

    def rec_command(l_ref, readings, pressures):
        if not pre:
            return command(l_ref, readings, pressures)
        d = ws.decoupling
        rows = [v for r in d.rows for v in r] if d is not None else [float(i == j) for i in range(6) for j in range(6)]
        inv = [v for r in d.inv_rows for v in r] if d is not None else rows
        row = (pre[0] + rows + inv + (list(readings) if readings is not None else [math.nan] * 6) + list(l_ref)
               + (list(pressures) if pressures is not None else [math.nan] * 6))
        pre.clear()
        fault = command(l_ref, readings, pressures)
        count[0] += 1
        if count[0] % every == 0:
            rows_in.append(row)
            rows_out.append(list(ws.valve) + list(ws.drive) + list(ws.x.length_m) + list(ws.x.velocity_m_s)
                            + list(ws.x.accel_m_s2) + list(ws.u))
            phases.append(int(ctl.machine.phase))
        return fault

    est_in, est_out = [], []
    ctl._predict, ctl._command = rec_predict, rec_command
    ctl.impedance.estimator = _EstimatorRecorder(ctl.impedance.estimator, ctl.config.force_period_s, est_in, est_out)
    ref = _RefreshRecorder(ctl.legs.decoupling)
    if ctl.legs.decoupling is not None:
        ctl.legs.decoupling = ref
    imp = ctl.impedance = _ImpedanceRecorder(ctl.impedance, ctl.estimator, ctl.machine)
    run_docking(gf, scenario, controller=ctl)
    return Golden(np.array(rows_in, dtype=float), np.array(rows_out, dtype=float), np.array(phases),
                  np.array(est_in, dtype=float), np.array(est_out, dtype=float),
                  np.array(ref.poses, dtype=float).reshape(-1, 6), np.array(ref.outputs, dtype=float).reshape(-1, 72),
                  np.array(ref.ok, dtype=bool), np.array(imp.inputs, dtype=float).reshape(-1, IMP_IN_WIDTH),
                  np.array(imp.outputs, dtype=float).reshape(-1, IMP_OUT_WIDTH), np.array(imp.modes, dtype=int),
                  np.array(imp.phases, dtype=int))


class _RefreshRecorder:
    """Stands in for the leg servos' decoupling: records each refresh's pose and D, D^-1 after."""

    def __init__(self, dec):
        self._dec, self.poses, self.outputs, self.ok = dec, [], [], []

    def __getattr__(self, name):
        return getattr(self._dec, name)

    def refresh(self, pose):
        ok = self._dec.refresh(pose)
        self.poses.append([float(v) for v in pose])
        self.outputs.append([v for r in self._dec.rows for v in r] + [v for r in self._dec.inv_rows for v in r])
        self.ok.append(ok)
        return ok


def impedance_state(ws) -> list:
    """The impedance's working state as the C core's vector (``c_impedance.IMPEDANCE_STATE``)."""
    return [*ws.xc, *ws.vc, *ws.x_d, *ws.v_d, ws.origin, *ws.f_used, *ws.u, *ws.u_r]


def set_impedance_state(ws, v) -> None:
    v = [float(x) for x in v]
    ws.xc[:], ws.vc[:], ws.x_d[:], ws.v_d[:] = v[0:6], v[6:12], v[12:18], v[18:24]
    ws.origin = v[24]
    ws.f_used[:], ws.u[:], ws.u_r[:] = v[25:31], v[31:34], v[34:37]


class _ImpedanceRecorder:
    """Stands in for the Cartesian impedance: records each force sample's state, inputs, mode,
    phase and the state after."""

    def __init__(self, imp, est, machine):
        self._imp, self._est, self._machine = imp, est, machine
        self.inputs, self.outputs, self.modes, self.phases = [], [], [], []

    def __getattr__(self, name):
        return getattr(self._imp, name)

    def step(self, force, pose_x_m, port_y_m, port_z_m, orientation, docking, port_x_m=math.nan,
             port_speed=(0.0, 0.0, 0.0)):
        from umbilical_design.runtime.cartesian import DOCK, FOLLOW

        ws, es = self._imp.state, self._est.state
        row = (impedance_state(ws) + [es.k_est, es.kx_est] + [float(v) for v in force]
               + [pose_x_m, port_x_m, port_y_m, port_z_m] + list(orientation) + list(port_speed))
        self._imp.step(force, pose_x_m, port_y_m, port_z_m, orientation, docking, port_x_m, port_speed)
        self.inputs.append(row)
        self.outputs.append(impedance_state(ws) + [es.k_est, es.kx_est])
        self.modes.append(DOCK if docking is True else (FOLLOW if docking is False else int(docking)))
        self.phases.append(int(self._machine.phase))


def matrix_disagreement(got, want, rel_tol, floor_of_scale):
    """The records and entries of D, D^-1 (36 + 36 per record) outside rel_tol, the absolute
    floor floor_of_scale times that matrix's largest entry: an inverse's rounding is bounded by
    the matrix's norm (its condition number times eps), not by each entry's size."""
    scale = np.concatenate([np.repeat(np.max(np.abs(want[:, k:k + 36]), axis=1, keepdims=True), 36, axis=1)
                            for k in (0, 36)], axis=1)
    return np.argwhere(~(np.abs(got - want) <= rel_tol * np.abs(want) + floor_of_scale * scale))


def replay_refresh(exe, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(return codes, D and D^-1 per pose) of the driver's refresh mode."""
    return _run(exe, "refresh", poses)


def replay_impedance(exe, inputs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(return codes, the next state and estimates per record) of the driver's impedance mode."""
    return _run(exe, "impedance", inputs)


def _run(exe, mode, rows):
    text = "\n".join(" ".join(repr(float(v)) for v in row) for row in rows) + "\n"
    done = subprocess.run([str(exe), mode], input=text, capture_output=True, text=True, check=True, timeout=120)
    data = np.array([[float(v) for v in line.split()] for line in done.stdout.splitlines()])
    return data[:, 0].astype(int), data[:, 1:]


def replay_estimator(exe, inputs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(return codes, (k_e~, k_e~ x_e~, x_d) per record) of the driver's estimator mode."""
    text = "\n".join(" ".join(repr(float(v)) for v in row) for row in inputs) + "\n"
    done = subprocess.run([str(exe), "estimator"], input=text, capture_output=True, text=True, check=True,
                          timeout=120)
    data = np.array([[float(v) for v in line.split()] for line in done.stdout.splitlines()])
    return data[:, 0].astype(int), data[:, 1:]


def replay(exe, golden: Golden, mode: str = "reset") -> tuple[np.ndarray, np.ndarray]:
    """(return codes, outputs) of the compiled driver on the golden inputs."""
    text = "\n".join(" ".join(repr(float(v)) for v in row) for row in golden.inputs) + "\n"
    done = subprocess.run([str(exe), mode], input=text, capture_output=True, text=True, check=True, timeout=120)
    data = np.array([[float(v) for v in line.split()] for line in done.stdout.splitlines()])
    return data[:, 0].astype(int), data[:, 1:]
