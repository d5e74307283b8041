"""The generated C core's step (``export --format c``) against the Python runtime, side by side.

The same stream goes through both: the shipped gains' six leg servos started at home, the leg
references swinging by up to 20 mm (saturated and unsaturated ticks), load pressures on every
leg. Rows: ``ud_step`` (C, compiled here with ``cc -std=c99 -O2``; time per call over many calls),
the Python runtime's ``LegServos.predict`` + ``command`` (the same work on floats), the
estimator's step in C and in Python, the refresh of D(q) (poses about home) and the docking
force sample of the Cartesian impedance (in contact, the pins in their bores) in C and in
Python, and the whole ``Controller.tick`` (mean over a docking run's ticks), each with its ratio
to the C servo step.
The goal for the C step: <= 2 us on this machine.

    python benchmarks/c_core.py [--quick] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_C_US = 2.0

_DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "ud_core.h"

static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }

int main(void)
{
    static ud_state st;
    static ud_input in[%(m)d];
    ud_output out;
    const double l0[6] = {%(l0)s}, home[6] = {%(home)s};
    double best = 1e30, sum = 0.0, times[%(rounds)d];
    int r, k, i;
    ud_init(&ud_gains, &st, l0);
    for (k = 0; k < %(m)d; ++k)
        for (i = 0; i < 6; ++i) {
            in[k].legs_m[i] = l0[i];
            in[k].leg_reference_m[i] = l0[i] + 0.02 * (((k * 7 + i * 3) %% 41) - 20) / 20.0;
            in[k].load_pressure_pa[i] = 1e6 * (((k + i) %% 11) - 5);
        }
    for (r = 0; r < %(rounds)d; ++r) {
        double t0 = now(), dt;
        for (k = 0; k < %(n)d; ++k) {
            const ud_input *p = &in[k %% %(m)d];
            ud_step(&ud_gains, &st, p, &out);
            st.length_m[0] = p->legs_m[0];      /* (keeps the stream bounded) */
            sum += out.valve_v[k %% 6];
        }
        dt = (now() - t0) / %(n)d;
        times[r] = dt;
        if (dt < best) best = dt;
    }
    for (r = 0; r < %(rounds)d; ++r) printf("%%.6g ", times[r] * 1e6);
    printf("\n%%.6g %%.6g\n", best * 1e6, sum);
    for (r = 0; r < %(rounds)d; ++r) {           /* the estimator: in contact, x and f varying */
        double t0 = now(), x_d = 0.0;
        ud_estimator_reset(&ud_gains, &st);
        for (k = 0; k < %(n)d; ++k) {
            ud_estimator_step(&ud_gains, &st, 0.05 + 1e-4 * (k %% 17), 50.0 + (k %% 13), &x_d);
            sum += x_d;
        }
        times[r] = (now() - t0) / %(n)d;
    }
    for (r = 0; r < %(rounds)d; ++r) printf("%%.6g ", times[r] * 1e6);
    printf("\n%%.6g\n", sum);
    for (r = 0; r < %(rounds)d; ++r) {           /* the refresh of D(q): poses about home */
        double t0 = now(), q[6];
        for (k = 0; k < %(n_slow)d; ++k) {
            for (i = 0; i < 6; ++i) q[i] = home[i] + 1e-3 * (((k * 5 + i * 7) %% 23) - 11);
            ud_refresh(&ud_gains, &st, q);
            sum += st.d[k %% 36];
        }
        times[r] = (now() - t0) / %(n_slow)d;
    }
    for (r = 0; r < %(rounds)d; ++r) printf("%%.6g ", times[r] * 1e6);
    printf("\n%%.6g\n", sum);
    for (r = 0; r < %(rounds)d; ++r) {           /* the docking force sample: in contact, the pins in the bores */
        double t0 = now(), zero[6] = {0, 0, 0, 0, 0, 0};
        ud_force_input fi = {{0}};
        ud_impedance_engage(&ud_gains, &st, home[0], home, zero);
        for (k = 0; k < %(n)d; ++k) {
            fi.force[0] = 20.0 + (k %% 13); fi.force[1] = 1.0 * ((k %% 7) - 3);
            fi.pose_x_m = home[0] + 1e-4 * (k %% 17);
            fi.port_m[0] = fi.pose_x_m + 0.01;
            ud_impedance_step(&ud_gains, &st, &fi);
            if (k %% 64 == 63) ud_impedance_engage(&ud_gains, &st, home[0], home, zero);   /* (bounded) */
            sum += st.imp.xc[0];
        }
        times[r] = (now() - t0) / %(n)d;
    }
    for (r = 0; r < %(rounds)d; ++r) printf("%%.6g ", times[r] * 1e6);
    printf("\n%%.6g\n", sum);
    return 0;
}
"""


def _python_rows(quick: bool) -> tuple[float, float, list]:
    """(LegServos predict + command [us], median of rounds; best [us]; home lengths)."""
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.runtime import Controller

    c = Controller(load_gainfile(ROOT / "examples" / "gains.toml"), unverified_for_tests=True)
    legs = c.legs
    l0 = list(c.state.leg_reference_m)
    legs.start(l0)
    m = 64
    refs = [[l0[i] + 0.02 * (((k * 7 + i * 3) % 41) - 20) / 20.0 for i in range(6)] for k in range(m)]
    prs = [[1e6 * (((k + i) % 11) - 5) for i in range(6)] for k in range(m)]
    n, rounds = (5_000, 5) if quick else (20_000, 9)
    times = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for k in range(n):
            readings = list(l0)
            legs.predict(readings)
            legs.command(refs[k % m], readings, prs[k % m])
            legs.state.x.length_m[0] = l0[0]
        times.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(times), min(times), l0


def _python_estimator_us(cfg, n: int, rounds: int) -> list[float]:
    """AdaptiveEstimator.update per call [us], the C driver's stream."""
    from umbilical_design.laws.impedance.adaptive import AdaptiveEstimator, AdaptiveParams

    est = AdaptiveEstimator(AdaptiveParams(
        gamma1=cfg.adaptive_gamma1, gamma2=cfg.adaptive_gamma2, stiffness_min=cfg.adaptive_stiffness_min_n_per_m,
        stiffness_max=cfg.adaptive_stiffness_max_n_per_m, contact_gate_n=cfg.adaptive_contact_gate_n,
        freeze_out_of_contact=cfg.adaptive_freeze_out_of_contact), k_e_initial=cfg.k_e_initial_n_per_m,
        x_e_initial=cfg.x_e_initial_m, f_r=cfg.desired_force_n)
    dt, out = cfg.force_period_s, []
    for _ in range(rounds):
        est.reset(cfg.k_e_initial_n_per_m, cfg.x_e_initial_m)
        t0 = time.perf_counter()
        for k in range(n):
            est.update(0.05 + 1e-4 * (k % 17), 50.0 + (k % 13), dt)
        out.append((time.perf_counter() - t0) / n * 1e6)
    return out


def _python_refresh_us(rounds: int, n: int) -> list[float]:
    """ConfiguredDecoupling.refresh per call [us], the C driver's poses."""
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.runtime.activation import decoupling_from
    from umbilical_design.runtime.config import RuntimeConfig

    dec = decoupling_from(RuntimeConfig.from_gain_file(load_gainfile(ROOT / "examples" / "gains.toml")))
    home = list(dec.stewart.home)
    qs = [[home[i] + 1e-3 * (((k * 5 + i * 7) % 23) - 11) for i in range(6)] for k in range(n)]
    out = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for q in qs:
            dec.refresh(q)
        out.append((time.perf_counter() - t0) / n * 1e6)
    return out


def _python_impedance_us(cfg, home, rounds: int, n: int) -> list[float]:
    """CartesianImpedance.step while docking per call [us], the C driver's stream."""
    from umbilical_design.runtime.activation import impedance_from

    _, imp = impedance_from(cfg)
    zero, orient, out = [0.0] * 6, (home[3], home[4], home[5]), []
    for _ in range(rounds):
        imp.engage(home[0], list(home), zero)
        t0 = time.perf_counter()
        for k in range(n):
            px = home[0] + 1e-4 * (k % 17)
            imp.step([20.0 + (k % 13), 1.0 * ((k % 7) - 3), 0.0, 0.0, 0.0, 0.0], px, 0.0, 0.0, orient, True,
                     px + 0.01, (0.0, 0.0, 0.0))
            if k % 64 == 63:
                imp.engage(home[0], list(home), zero)
        out.append((time.perf_counter() - t0) / n * 1e6)
    return out


def _tick_mean_us() -> float:
    """Controller.tick's mean over the first 8 s of the shipped gains' inserting run [us]."""
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.runtime import Controller
    from umbilical_design.sim.docking_job import run_docking
    from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides

    gf = load_gainfile(ROOT / "examples" / "gains.toml")
    run = run_docking(gf, with_overrides(SCENARIOS["inserting"], duration_s=8.0),
                      controller=Controller(gf, unverified_for_tests=True))
    return run.tick_s / len(run.data) * 1e6


def c_core_benchmarks(quick: bool = False) -> list[dict]:
    from umbilical_design.app.export.c_core import config_values, generate
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.runtime.activation import decoupling_from
    from umbilical_design.runtime.config import RuntimeConfig

    cc = shutil.which("cc")
    if cc is None:
        return [{"name": "ud_step (C)", "skipped": "no C compiler 'cc' on PATH"}]
    cfg = RuntimeConfig.from_gain_file(load_gainfile(ROOT / "examples" / "gains.toml"))
    dec = decoupling_from(cfg)
    home = ((tuple(v for r in dec.rows for v in r), tuple(v for r in dec.inv_rows for v in r)) if dec else
            (tuple(float(i == j) for i in range(6) for j in range(6)),) * 2)
    files, _ = generate(config_values(cfg), home, provenance="examples/gains.toml")
    py_med, py_best, l0 = _python_rows(quick)
    n, rounds = (200_000, 5) if quick else (1_000_000, 9)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for name, text in files.items():
            (folder / name).write_text(text)
        home_pose = list(dec.stewart.home) if dec else [0.0] * 6
        (folder / "bench.c").write_text(_DRIVER % {"m": 64, "n": n, "n_slow": n // 20, "rounds": rounds,
                                                    "l0": ", ".join(repr(v) for v in l0),
                                                    "home": ", ".join(repr(float(v)) for v in home_pose)})
        subprocess.run([cc, "-std=c99", "-Wall", "-Werror", "-O2", "-o", "bench", "bench.c", "ud_core.c",
                        "ud_core_gen.c", "ud_config.c", "-lm"], cwd=folder, check=True)
        lines = subprocess.run([str(folder / "bench")], capture_output=True, text=True, check=True).stdout.split("\n")
    c_times = [float(v) for v in lines[0].split()]
    c_med, c_best = statistics.median(c_times), float(lines[1].split()[0])
    e_times = [float(v) for v in lines[2].split()]
    e_py = _python_estimator_us(cfg, n // 10, rounds)
    r_c, i_c = [float(v) for v in lines[4].split()], [float(v) for v in lines[6].split()]
    r_py = _python_refresh_us(rounds, n // 200)
    i_py = _python_impedance_us(cfg, home_pose, rounds, n // 20)
    tick = _tick_mean_us()
    return [
        {"name": "ud_step (generated C, -O2)", "median_us": c_med, "best_us": c_best, "calls": n * rounds,
         "ratio_to_c": 1.0, "target_us": TARGET_C_US},
        {"name": "LegServos.predict + command (Python)", "median_us": py_med, "best_us": py_best,
         "ratio_to_c": py_med / c_med, "target_us": None},
        {"name": "ud_estimator_step (generated C, -O2)", "median_us": statistics.median(e_times),
         "best_us": min(e_times), "calls": n * rounds, "ratio_to_c": statistics.median(e_times) / c_med,
         "target_us": None},
        {"name": "AdaptiveEstimator.update (Python)", "median_us": statistics.median(e_py), "best_us": min(e_py),
         "ratio_to_c": statistics.median(e_py) / c_med, "target_us": None},
        _row("ud_refresh: D(q), D^-1 (generated C, -O2)", r_c, c_med, n_calls=(n // 20) * rounds),
        _row("ConfiguredDecoupling.refresh (Python)", r_py, c_med),
        _row("ud_impedance_step, docking (generated C, -O2)", i_c, c_med, n_calls=n * rounds),
        _row("CartesianImpedance.step, docking (Python)", i_py, c_med),
        {"name": "Controller.tick, mean over 8 s docking (Python)", "median_us": tick, "best_us": math.nan,
         "ratio_to_c": tick / c_med, "target_us": None},
    ]


def _row(name: str, times: list[float], c_step_us: float, n_calls: int | None = None) -> dict:
    row = {"name": name, "median_us": statistics.median(times), "best_us": min(times),
           "ratio_to_c": statistics.median(times) / c_step_us, "target_us": None}
    if n_calls is not None:
        row["calls"] = n_calls
    return row


def print_rows(rows: list[dict]) -> None:
    print("the generated C core (export --format c) against the Python runtime, the same work side by side")
    print(f"{'':50}{'median [us]':>12}{'best [us]':>11}{'x ud_step':>10}{'target [us]':>13}")
    for r in rows:
        if "skipped" in r:
            print(f"{r['name']:50}skipped: {r['skipped']}")
            continue
        tgt = f"{r['target_us']:.0f}" if r["target_us"] else "-"
        over = "  OVER" if r["target_us"] and r["median_us"] > r["target_us"] else ""
        best = "-" if math.isnan(r["best_us"]) else f"{r['best_us']:.3f}"
        print(f"{r['name']:50}{r['median_us']:12.3f}{best:>11}{r['ratio_to_c']:10.1f}{tgt:>13}{over}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer calls")
    ap.add_argument("--json", action="store_true", help="print JSON")
    args = ap.parse_args()
    rows = c_core_benchmarks(args.quick)
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        print_rows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
