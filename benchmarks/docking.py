"""simulate-docking's speed: the 70 s `inserting` run (the target: >= 10x real time on this
2-core machine), against the plant alone measured in the same run (the world stepped the same
number of ticks with its valves held), and the share of the runtime's tick in it.

Two rows per plant: the scenario as simulate-docking runs it (it ends once home after the undock,
or 2 s into a safe stop: ``x real`` is then the scenario's 70 s over the wall time, what the user
waits for), and the whole 70 s simulated tick by tick (how every run ended before: the baseline,
measured in the same run; its ``x real`` is per simulated second).

    python benchmarks/docking.py [--quick] [--json] [--world world|reference]

A plant whose 70 s run would take longer than ``BUDGET_S`` runs a shorter stretch of the same
scenario; the row says so (``simulated_s``) and its rates are per simulated second all the same.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BUDGET_S = 120.0      # longest wall time one docking row may take (--quick: QUICK_BUDGET_S)
QUICK_BUDGET_S = 20.0
TARGET_REALTIME = 10.0


def _gains():
    from umbilical_design.gainfile.file import load_gainfile

    for p in (ROOT / "examples" / "gains.toml", ROOT / "examples" / "decoupled" / "proven.toml"):
        if p.exists() and load_gainfile(p).hydraulic.decoupling == "leg-space-mass":
            return p, load_gainfile(p)
    raise FileNotFoundError("no example gain file decoupled through M_l(q)")


def _plant_alone(world_cls, gains, ticks: int) -> float:
    """CPU time [s] of ``ticks`` world steps with the valves at the hold command (no runtime,
    no sensors)."""
    import numpy as np

    from umbilical_design.sim.target_simulator import TargetSimulator

    home = np.zeros(3)
    from umbilical_design.laws.platform.stewart import Stewart

    home = Stewart.from_plant(gains.plant).home[:3]
    w = world_cls(gains.plant, gains, port=TargetSimulator(start_m=tuple(home + [0.133, -0.026, -0.093])))
    hold = np.asarray(getattr(w, "hold_command", lambda: np.zeros(6))(), dtype=float)
    t0 = time.process_time()
    for _ in range(ticks):
        w.step(hold)
        w.truth()
    return time.process_time() - t0


def docking_benchmarks(quick: bool = False, worlds: tuple[str, ...] = ("world", "reference")) -> list[dict]:
    """Two rows per plant (the `inserting` run as simulate-docking runs it, and the whole duration
    simulated): the real-time factor, the tick share, and the ratio to the plant alone."""
    from umbilical_design.runtime import Controller
    from umbilical_design.sim.docking_job import run_docking, world_class
    from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides

    path, gains = _gains()
    rows = []
    for name in worlds:
        cls = world_class(name)
        probe = 100
        per_tick = _plant_alone(cls, gains, probe) / probe
        full = SCENARIOS["inserting"].duration_s
        duration = full if not quick else 5.0
        budget = QUICK_BUDGET_S if quick else BUDGET_S
        if per_tick * duration * gains.rates.servo_hz * 1.5 > budget:
            duration = max(0.5, round(budget / (1.5 * per_tick * gains.rates.servo_hz), 1))
        ticks = int(round(duration * gains.rates.servo_hz))
        sensor = "contact" if name == "reference" else "plate"
        sc = with_overrides(SCENARIOS["inserting"], duration_s=duration)
        for label, ends in (("as run", True), ("whole", False)):
            run = run_docking(gains, sc, world=name, end_on_safe_stop=ends, end_at_home=ends,
                              controller=Controller(gains, unverified_for_tests=True, force_sensor=sensor))
            simulated = len(run.data) / gains.rates.servo_hz
            alone = _plant_alone(cls, gains, len(run.data))
            rows.append({"name": f"inserting on {name}, {label}", "gains": str(path.relative_to(ROOT)),
                         "simulated_s": simulated, "of_s": duration, "wall_s": run.wall_s,
                         # over the scenario's duration: what the user waits for (the whole: per simulated s)
                         "realtime_factor": duration / run.wall_s, "cpu_s": run.cpu_s,
                         "cpu_realtime_factor": duration / run.cpu_s,
                         "tick_share": run.tick_share, "tick_us": run.tick_s / len(run.data) * 1e6,
                         "plant_alone_s": alone, "plant_alone_realtime": simulated / alone,
                         "ratio_to_plant_alone": run.cpu_s / alone, "target_realtime": TARGET_REALTIME,
                         "final_phase": run.final_phase, "ended": "early" if len(run.data) < ticks else "at the end"})
    return rows


def print_docking(rows: list[dict]) -> None:
    print("simulate-docking 'inserting' (target >= 10x real time over the scenario's duration, wall; baselines in the "
          "same run: the whole duration simulated, the plant alone over the same ticks)")
    print(f"{'':32}{'simulated':>10}{'wall [s]':>10}{'x real':>8}{'cpu [s]':>9}{'x real':>8}{'tick share':>11}"
          f"{'tick [us]':>10}{'plant alone':>12}{'x plant':>9}")
    for r in rows:
        sim = f"{r['simulated_s']:g}/{r['of_s']:g} s"
        flag = "" if r["realtime_factor"] >= r["target_realtime"] else "  UNDER"
        print(f"{r['name']:32}{sim:>10}{r['wall_s']:10.2f}{r['realtime_factor']:8.2f}{r['cpu_s']:9.2f}"
              f"{r['cpu_realtime_factor']:8.2f}{r['tick_share'] * 100:10.1f}%{r['tick_us']:10.0f}"
              f"{r['plant_alone_realtime']:11.2f}x{r['ratio_to_plant_alone']:9.2f}{flag}")
    print("(x real: the scenario's duration over wall / CPU time; tick share: the runtime's Controller.tick in the "
          "run's wall time; final phases: " + ", ".join(f"{r['name']}: {r['final_phase']}" for r in rows) + ")")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="5 s of the run instead of 70 s")
    ap.add_argument("--json", action="store_true", help="print JSON")
    ap.add_argument("--world", choices=("world", "reference"), action="append", default=None,
                    help="plant(s) to run (default: both)")
    args = ap.parse_args()
    rows = docking_benchmarks(args.quick, tuple(args.world or ("world", "reference")))
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        print_docking(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
