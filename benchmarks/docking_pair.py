"""The docking proof's run (simulate-docking's inserting on examples/gains.toml, as design runs
it) in this tree and in another, alternately in fresh processes: the loop's CPU and wall time,
the real-time factors, the paired CPU ratio, and whether the two runs' time series are the same
to the bit (a speed change must not move a number).

    python benchmarks/docking_pair.py --against DIR [--rounds N]

DIR: another checkout (e.g. ``git worktree add --detach DIR main``), run from this interpreter
through PYTHONPATH. x real: simulated seconds over CPU (or wall) seconds; "over 70 s": the
scenario's duration over the CPU time (the run ends at home after the undock, before the 70 s).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
_ONE = """
import json, sys
import numpy as np
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.sim.docking_job import runtime_for_run
from umbilical_design.sim.docking_proof import prove_docking
from umbilical_design.sim.sensors import SensorSettings
from umbilical_design.verify.docking_scenarios import SCENARIOS
gf = load_gainfile(sys.argv[1])
ctl = runtime_for_run(gf, force_sensor=SensorSettings.for_plant(gf.plant).force_reads)
run = prove_docking(gf, controller=ctl).run
np.save(sys.argv[2], run.data)
print(json.dumps({"cpu_s": run.cpu_s, "wall_s": run.wall_s, "simulated_s": len(run.data) / run.servo_hz,
                  "duration_s": SCENARIOS["inserting"].duration_s}))
"""


def _once(root: Path, gains: Path, out: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(root))
    text = subprocess.run([sys.executable, "-c", _ONE, str(gains), str(out)], env=env, cwd=root, check=True,
                          capture_output=True, text=True).stdout
    return json.loads(text.strip().splitlines()[-1])


def docking_pair(other: Path, rounds: int) -> dict:
    """``rounds`` pairs (this tree, then ``other``) on this tree's examples/gains.toml."""
    import numpy as np

    gains = HERE.parent / "examples" / "gains.toml"
    rows: dict[str, list[dict]] = {"this": [], "other": []}
    with tempfile.TemporaryDirectory() as tmp:
        data = {k: Path(tmp) / f"{k}.npy" for k in rows}
        for _ in range(rounds):
            rows["this"].append(_once(HERE.parent, gains, data["this"]))
            rows["other"].append(_once(other, gains, data["other"]))
        a, b = np.load(data["this"]), np.load(data["other"])
        same = a.shape == b.shape and bool(np.array_equal(a, b, equal_nan=True))
    med = statistics.median
    out = {"rounds": rounds, "same_to_the_bit": same,
           "cpu_ratio": med(x["cpu_s"] / y["cpu_s"] for x, y in zip(rows["this"], rows["other"]))}
    for k, r in rows.items():
        sim, dur = r[0]["simulated_s"], r[0]["duration_s"]
        cpu, wall = med(x["cpu_s"] for x in r), med(x["wall_s"] for x in r)
        out[k] = {"simulated_s": sim, "cpu_s": cpu, "wall_s": wall, "cpu_realtime": sim / cpu,
                  "wall_realtime": sim / wall, "cpu_realtime_over_duration": dur / cpu}
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", type=Path, required=True, help="the baseline checkout")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    r = docking_pair(args.against.resolve(), args.rounds)
    if args.json:
        print(json.dumps(r, indent=2))
        return 0
    print(f"docking proof (inserting, examples/gains.toml), {r['rounds']} pairs, medians")
    for k, name in (("this", "this tree"), ("other", str(args.against))):
        x = r[k]
        print(f"  {name:32} {x['simulated_s']:.2f} s simulated: cpu {x['cpu_s']:.3f} s (x real {x['cpu_realtime']:.2f}; "
              f"over 70 s {x['cpu_realtime_over_duration']:.1f}), wall {x['wall_s']:.3f} s (x real "
              f"{x['wall_realtime']:.2f})")
    print(f"  paired cpu ratio {r['cpu_ratio']:.3f}; time series the same to the bit: {r['same_to_the_bit']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
