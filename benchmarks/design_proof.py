"""`design` with its last proving step (simulate-docking's inserting; the default) against
`design --no-prove-docking` of this tree and `design` of the previous tree (``--ref``, default the
commit before the proof: 96aeb10), all on the shipped rig, interleaved in the same run so that each
sees the same machine load: wall time and CPU time (the process and its figure workers).

    python benchmarks/design_proof.py [--runs N] [--ref COMMIT] [--robust] [--json]

``--robust``: every row's design is ``design --robust`` (the robust synthesis, then the nominal
docking proof: the case the 10 s requirement names).

The proof runs in the design process while the figure workers draw the earlier steps' figures, so
its cost shows in the wall time less than in the CPU time. Each row says whether the design passed
(a design whose docking fails stops early, with exit 1: the row says so).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess as sp
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
PREVIOUS = "96aeb10"


def _timed(argv: list[str], env: dict, cwd: Path) -> tuple[float, float, int]:
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    rc = sp.run(argv, env=env, cwd=cwd, stdout=sp.DEVNULL, stderr=sp.DEVNULL).returncode
    wall = time.perf_counter() - t0
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime, rc


def design_proof_benchmarks(runs: int = 3, ref: str = PREVIOUS, robust: bool = False) -> list[dict]:
    """Rows: this tree's design (the docking proof: the default), its design --no-prove-docking, the previous
    tree's design."""
    from run import _extract          # benchmarks/run.py: the previous tree by git archive

    launcher = [sys.executable, "-c", "import os, sys, umbilical_design\nlayered = os.path.isdir(os.path.join(os.path.dirname(umbilical_design.__file__), 'app'))\nif layered:\n    from umbilical_design.app.cli import main\nelse:  # a baseline from before the layer folders\n    from umbilical_design.cli import main\nmain(sys.argv[1:], prog_name='umbilical-design')"]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        old = _extract(ref, tmp / "previous")
        design = ["design", "--quiet"] + (["--robust"] if robust else [])
        cases = [("design (the default: the docking proof)", HERE.parent, design),
                 ("design --no-prove-docking", HERE.parent, design + ["--no-prove-docking"])]
        if old is not None:
            cases.append((f"design of {ref}", old, design))
        samples: dict[str, list[tuple[float, float, int]]] = {name: [] for name, _, _ in cases}
        for i in range(runs):
            for name, tree, args in cases:
                env = dict(os.environ, PYTHONPATH=str(tree))
                samples[name].append(_timed(launcher + args + ["--out", str(tmp / f"out_{i}_{len(samples[name])}")],
                                            env, tmp))
    base = statistics.median(w for w, _, _ in samples[cases[-1][0]])
    rows = []
    for name, _, _ in cases:
        s = samples[name]
        wall = statistics.median(w for w, _, _ in s)
        rows.append({"name": name, "wall_median_s": wall, "wall_best_s": min(w for w, _, _ in s),
                     "cpu_median_s": statistics.median(c for _, c, _ in s), "runs": runs,
                     "exit_codes": sorted({rc for _, _, rc in s}), "ratio_to_previous": wall / base})
    return rows


def print_rows(rows: list[dict]) -> None:
    print("design with its docking proof, against the previous tree in the same run (interleaved, median of "
          f"{rows[0]['runs']})")
    print(f"{'':44}{'wall [s]':>9}{'best':>7}{'cpu [s]':>9}{'x previous':>12}  exit")
    for r in rows:
        print(f"{r['name']:44}{r['wall_median_s']:9.2f}{r['wall_best_s']:7.2f}{r['cpu_median_s']:9.2f}"
              f"{r['ratio_to_previous']:12.2f}  {','.join(map(str, r['exit_codes']))}")
    print("(cpu: user + system of the design process and its figure workers; exit 1: a step failed -- the "
          "shipped design's docking, if it does not dock)")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--ref", default=PREVIOUS)
    ap.add_argument("--robust", action="store_true", help="design --robust in every row")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rows = design_proof_benchmarks(args.runs, args.ref, args.robust)
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        print_rows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
