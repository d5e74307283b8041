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


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    ap.add_argument("--json", action="store_true", help="print JSON")
    args = ap.parse_args()
    repeats = 5 if args.quick else 15
    rows = command_benchmarks(repeats)
    if args.json:
        print(json.dumps({"commands": rows}, indent=2))
        return 0
    print(f"{'benchmark':42}{'median [ms]':>12}{'best [ms]':>11}{'x baseline':>12}{'target [ms]':>13}")
    for r in rows:
        target = f"{r['target_s'] * 1e3:.0f}" if r["target_s"] else "-"
        flag = "" if not r["target_s"] or r["median_s"] <= r["target_s"] else "  OVER"
        print(f"{r['name']:42}{r['median_s'] * 1e3:12.1f}{r['best_s'] * 1e3:11.1f}"
              f"{r['ratio_to_baseline']:12.2f}{target:>13}{flag}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
