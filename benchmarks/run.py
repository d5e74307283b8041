"""umbilical-design benchmarks: one command, figures and ratios against a baseline measured in
the same run.

    python benchmarks/run.py            # all benchmarks
    python benchmarks/run.py --quick    # fewer repetitions
    python benchmarks/run.py --json     # machine-readable

Each command benchmark reports the median and the best of N wall-clock runs of a fresh
process, and its ratio to ``python -c pass`` measured in the same run.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _cli() -> list[str]:
    exe = shutil.which("umbilical-design", path=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""))
    if exe is None:
        return [sys.executable, "-m", "umbilical_design.cli"]
    return [exe]


def time_command(argv: list[str], repeats: int) -> dict[str, float]:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        times.append(time.perf_counter() - t0)
    return {"median_s": statistics.median(times), "best_s": min(times), "runs": repeats}


def command_benchmarks(repeats: int) -> list[dict]:
    cli = _cli()
    cases = [
        ("python -c pass (baseline)", [sys.executable, "-c", "pass"], None),
        ("umbilical-design --help", cli + ["--help"], 0.080),
        ("umbilical-design place-poles --json", cli + ["place-poles", "--json"], 0.500),
    ]
    rows = []
    base = None
    for name, argv, target in cases:
        r = time_command(argv, repeats)
        if base is None:
            base = r["median_s"]
        r.update(name=name, ratio_to_baseline=r["median_s"] / base, target_s=target)
        rows.append(r)
    return rows


def _best_rate(fn, count: int, repeats: int) -> float:
    """Items per second of fn() (best of ``repeats``)."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return count / best


def impedance_benchmarks(repeats: int) -> list[dict]:
    """Environments checked per second: the closed-form verdicts (eq. 54 and the exact eq. 53
    quadratic), against a plain Python loop of the same formulas; and frequency points per
    second of the 200-point grid verdict."""
    import math

    import numpy as np

    from umbilical_design.impedance import stability as st

    m_d, b_d, k_d = 5.0, 2540.0, 2000.0
    n = 100_000
    k_e = np.geomspace(1e3, 1e5, n)

    def closed():
        st.eq54_ok(m_d, b_d, k_d, k_e)
        st.frequency_ok(m_d, b_d, k_d, k_e)

    k_list = k_e[:5000].tolist()

    def loop():
        z = b_d / (2 * math.sqrt(m_d * k_d))
        for ke in k_list:
            _ = z >= 0.5 * (math.sqrt(1 + ke / k_d) - 1)
            a, b, c = m_d * m_d, m_d * (k_d + ke) + k_d * m_d - b_d * b_d, k_d * (k_d + ke)
            _ = b <= 0 or b * b <= 4 * a * c

    n_grid = 20_000

    def grid():
        st.frequency_ok_grid(m_d, b_d, k_d, k_e[:n_grid])

    closed_rate = _best_rate(closed, n, repeats)
    loop_rate = _best_rate(loop, len(k_list), repeats)
    grid_rate = _best_rate(grid, n_grid * st.GRID_POINTS, repeats)
    return [
        {"name": "closed-form verdicts [environments/s]", "rate": closed_rate, "target": 1e6,
         "baseline": "python loop", "ratio_to_baseline": closed_rate / loop_rate},
        {"name": "python-loop closed form (baseline) [env/s]", "rate": loop_rate, "target": None,
         "baseline": None, "ratio_to_baseline": 1.0},
        {"name": "200-point grid verdict [frequency points/s]", "rate": grid_rate, "target": 1e6,
         "baseline": "closed form", "ratio_to_baseline": grid_rate / st.GRID_POINTS / closed_rate},
    ]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    ap.add_argument("--json", action="store_true", help="print JSON")
    args = ap.parse_args()
    repeats = 5 if args.quick else 15
    rows = command_benchmarks(repeats)
    imp = impedance_benchmarks(3 if args.quick else 7)
    if args.json:
        print(json.dumps({"commands": rows, "impedance": imp}, indent=2))
        return 0
    print(f"{'benchmark':42}{'median [ms]':>12}{'best [ms]':>11}{'x baseline':>12}{'target [ms]':>13}")
    for r in rows:
        target = f"{r['target_s'] * 1e3:.0f}" if r["target_s"] else "-"
        flag = "" if not r["target_s"] or r["median_s"] <= r["target_s"] else "  OVER"
        print(f"{r['name']:42}{r['median_s'] * 1e3:12.1f}{r['best_s'] * 1e3:11.1f}"
              f"{r['ratio_to_baseline']:12.2f}{target:>13}{flag}")
    print()
    print(f"{'impedance verdicts':48}{'rate':>12}  {'x baseline':<26}{'target':>8}")
    for r in imp:
        target = f"{r['target']:.0e}" if r["target"] else "-"
        flag = "" if not r["target"] or r["rate"] >= r["target"] else "  UNDER"
        base = f"{r['ratio_to_baseline']:.3g}" + (f" ({r['baseline']})" if r["baseline"] else "")
        print(f"{r['name']:48}{r['rate']:12.3g}  {base:<26}{target:>8}{flag}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
