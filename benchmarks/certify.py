"""``certify``'s cost: wall time of each part, the cluster's start-up, samples per second, the
docking simulation's real-time factor, the CPU time spent (the driver and its workers) and the
machine's load while it ran -- a figure measured on a loaded machine says so.

    python benchmarks/certify.py                                   # 300 cheap, 60 docking, 2 workers
    python benchmarks/certify.py --cheap-samples 300 --docking-samples 8 --jobs 2
    python benchmarks/certify.py --scheduler tcp://127.0.0.1:8786  # an external cluster

It certifies a copy of the gain file (``--no-write``: nothing is stored) and exits 0 whatever
the verdict (the shipped design fails its certificate; the time is what is measured).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gains", default=str(REPO / "examples" / "gains.toml"))
    ap.add_argument("--cheap-samples", type=int, default=300)
    ap.add_argument("--docking-samples", type=int, default=60)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--scheduler", default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    exe = Path(sys.executable).parent / "umbilical-design"
    argv = [str(exe), "certify", args.gains, "--no-write", "--json", "--quiet",
            "--cheap-samples", str(args.cheap_samples), "--docking-samples", str(args.docking_samples),
            "--jobs", str(args.jobs)] + (["--scheduler", args.scheduler] if args.scheduler else [])
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    proc = subprocess.run(argv, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode not in (0, 1):
        print(proc.stderr, file=sys.stderr)
        return proc.returncode
    doc = json.loads(proc.stdout)
    out = {"command": " ".join(argv[1:]), "wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime,
           "load_average_before": load0, "load_average_after": os.getloadavg(), "verdict": doc["verdict"]}
    for part in ("cheap", "docking"):
        p = doc[part]
        busy = p["run"]["wall_s"] - p["run"]["startup_s"]
        out[part] = {"samples": p["samples"], "failures": p["failures"], "bound": p["bound"],
                     "wall_s": p["duration_s"], "startup_s": p["run"]["startup_s"], "workers": p["run"]["workers"],
                     "samples_per_s": p["samples"] / busy if busy > 0 else None,
                     "real_time_factor": p.get("real_time_factor"),
                     "cpu_real_time_factor": p.get("cpu_real_time_factor")}
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"certify {args.cheap_samples} cheap + {args.docking_samples} docking samples on {out['cheap']['workers']} "
          f"worker(s): {wall:.1f} s wall, {out['cpu_s']:.1f} s CPU; load average {load0[0]:.1f} -> "
          f"{out['load_average_after'][0]:.1f} on {os.cpu_count()} CPUs; verdict {doc['verdict']}")
    for part in ("cheap", "docking"):
        p = out[part]
        rtf = (f", docking simulation {p['real_time_factor']:.3g} x real time ({p['cpu_real_time_factor']:.3g} x per "
               "CPU second)" if p["real_time_factor"] else "")
        print(f"  {part:8s} {p['samples']} samples in {p['wall_s']:.1f} s (start-up {p['startup_s']:.1f} s, "
              f"{p['samples_per_s']:.3g} samples/s){rtf}; {p['failures']} fail, bound {100 * p['bound']:.3g} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
