"""The docking plant's cost per 2 ms controller tick (``umbilical_design.sim.world.DockingWorld``):
the compiled step alone, ``step()`` with its checks and port motion, ``truth()``, and the two
together -- what ``simulate-docking`` pays for the plant -- as microseconds, as a real-time
factor of the plant alone, and against a baseline measured in the same run (one numpy solve of a
6 x 6 system, what a numpy right-hand side of eq. 14 costs at the least).

    python benchmarks/docking_plant.py [--ticks N] [--json]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def docking_plant_benchmarks(ticks: int) -> list[dict]:
    """Rows: name, median_us, p99_us, max_us, fraction_of_2ms, realtime_factor (2 ms / median),
    ratio_to_baseline (a numpy 6 x 6 solve), ticks; the plant per tick has a 200 us target (the
    70 s inserting run at >= 10x real time with the runtime's tick on top)."""
    import numpy as np

    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.plant.file import default_plant
    from umbilical_design.sim.port import SinusoidalPort
    from umbilical_design.sim.world import DockingWorld

    a, b = np.eye(6) * 3.0 + 0.1, np.ones(6)
    base = np.empty(2000)
    for k in range(len(base)):
        t0 = time.perf_counter()
        np.linalg.solve(a, b)
        base[k] = time.perf_counter() - t0
    base_us = float(np.median(base) * 1e6)
    plant = default_plant()
    gains = load_gainfile(HERE.parent / "examples" / "gains.toml")
    t0 = time.perf_counter()
    probe = DockingWorld(plant, gains, port=SinusoidalPort((5.0, 0, 0, 0, 0, 0), (0,) * 6, (0,) * 6))
    build_s = time.perf_counter() - t0
    home = probe.stewart.home
    port = SinusoidalPort(tuple(home + np.array([plant.docking.pin_length_m + 0.01, 0.004, 0.0, 0, 0, 0])),
                          (0.0, 0.1, 0.1, 0.0, 0.0, 0.0), (0.0, 0.125, 0.1, 0.0, 0.0, 0.0))
    world = DockingWorld(plant, gains, port=port)
    st, u0 = world.stewart, world.hold_command()
    cost = {"step": np.empty(ticks), "truth": np.empty(ticks), "call": np.empty(ticks)}
    for k in range(ticks):
        ref = home.copy()
        ref[0] += min(0.02 * world.t_s, 0.12)
        u = u0 + 100.0 * (st.inverse(ref) - world.truth().leg_lengths_m)
        world._truth = None                                      # measure truth() from scratch below
        t0 = time.perf_counter()
        world.step(u)
        t1 = time.perf_counter()
        world.truth()
        t2 = time.perf_counter()
        world._step()                                            # the compiled tick alone (state not kept)
        t3 = time.perf_counter()
        cost["step"][k], cost["truth"][k], cost["call"][k] = t1 - t0, t2 - t1, t3 - t2
    both = cost["step"] + cost["truth"]

    def row(name, c):
        med = float(np.median(c))
        return {"name": name, "median_us": med * 1e6, "p99_us": float(np.percentile(c, 99) * 1e6),
                "max_us": float(np.max(c) * 1e6), "fraction_of_2ms": med / world.dt_s,
                "realtime_factor": world.dt_s / med, "ratio_to_baseline": med * 1e6 / base_us,
                "baseline_us": base_us, "ticks": ticks, "compiled": world.functions.compiled,
                "build_s": build_s, "substeps": world.settings.substeps,
                "target_median_us": 200.0 if name.startswith("step() + truth()") else None, "target_p99_us": None}

    return [row("compiled tick alone (4 RK4 steps)", cost["call"]), row("DockingWorld.step()", cost["step"]),
            row("DockingWorld.truth()", cost["truth"]), row("step() + truth(): the plant per tick", both)]


def print_rows(rows: list[dict]) -> None:
    r0 = rows[0]
    print(f"docking plant per 2 ms tick ({r0['ticks']} ticks, {r0['substeps']} RK4 steps a tick, "
          f"{'compiled C' if r0['compiled'] else 'CasADi virtual machine'}; world built in {r0['build_s']:.2f} s; "
          f"baseline: one numpy 6 x 6 solve, {r0['baseline_us']:.2f} us)")
    print(f"{'':44}{'median [us]':>12}{'p99 [us]':>10}{'x real time':>13}{'x baseline':>12}")
    for r in rows:
        print(f"{r['name']:44}{r['median_us']:12.1f}{r['p99_us']:10.1f}{r['realtime_factor']:13.1f}"
              f"{r['ratio_to_baseline']:12.1f}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=5000)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rows = docking_plant_benchmarks(args.ticks)
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        print_rows(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
