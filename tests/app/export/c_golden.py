"""Golden vectors of the leg servos' numeric core, recorded from the Python runtime's own tick over
a docking run, and a small C driver that replays them through ``ud_step``.

A record is one servo tick: the state the core starts from (the observer's x^ and its last input
v, D and D^-1 in use), this tick's inputs (the gated LVDT lengths, NaN without a reading; the
leg references; the load pressures, NaN where none or on a faulted tick) and what the runtime
produced (the valve commands, the linearised commands, x^, v). At each force sample the
docking's adaptive estimator step is recorded too (its estimates before, x, f; after, x_d).
"""

from __future__ import annotations

import math
import subprocess
from dataclasses import dataclass

import numpy as np

IN_WIDTH = 18 + 6 + 36 + 36 + 6 + 6 + 6      # x, v, D, D^-1, legs, references, pressures
OUT_WIDTH = 6 + 6 + 18 + 6                   # valve, drive, x^, v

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
""" % {"in_width": IN_WIDTH}


@dataclass
class Golden:
    inputs: np.ndarray      # (n, IN_WIDTH)
    outputs: np.ndarray     # (n, OUT_WIDTH)
    phases: np.ndarray      # the runtime's phase at each record (int)
    estimator_inputs: np.ndarray | None = None    # (m, 4): k_e~, k_e~ x_e~, x, f at each force sample
    estimator_outputs: np.ndarray | None = None   # (m, 3): the next k_e~, k_e~ x_e~ and x_d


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
    run_docking(gf, scenario, controller=ctl)
    return Golden(np.array(rows_in, dtype=float), np.array(rows_out, dtype=float), np.array(phases),
                  np.array(est_in, dtype=float), np.array(est_out, dtype=float))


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
