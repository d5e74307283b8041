"""The gate's cost: ``check-gains --plant examples/plant.toml examples/gains.toml`` (every
default criterion, the coupled proof among them) as a fresh process, against the yardstick
``python -c 'import numpy, tomllib'`` run alternately with it (paired ratios: a drifting
machine moves both); 100 copies with ``--jobs``; and in process, each coupled check's share.

    python benchmarks/gate.py                      # the rows
    python benchmarks/gate.py --rounds 9 --jobs 2
    python benchmarks/gate.py --against DIR        # this tree / the tree in DIR, paired
    python benchmarks/gate.py --one-cpu            # also: all CPUs / pinned to one (the stacks' split)

The requirement it measures: one file <= 4 x the yardstick (<= 0.45 s wall on an idle 2-core
machine), 100 files <= 5 s with --jobs. CPU time (user + system of the child) is printed beside
wall time: on a shared machine it is the steadier of the two; on a busy one the wall ratio to
the yardstick says little (both wait for a core), the CPU ratio still holds. The package's
bytecode is cached in a temporary folder first (an installed package has it). ``--one-cpu``
pairs the gate on all the process's CPUs with the gate pinned to one (``sched_setaffinity``):
the coupled proof's stacks are split over the CPUs (``numerics.stacks``), which only an idle
second core shows.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
_LAUNCH = "import os, sys, umbilical_design\nlayered = os.path.isdir(os.path.join(os.path.dirname(umbilical_design.__file__), 'app'))\nif layered:\n    from umbilical_design.app.cli import main\nelse:  # a baseline from before the layer folders\n    from umbilical_design.cli import main\nmain(sys.argv[1:], prog_name='umbilical-design')"
YARDSTICK = [sys.executable, "-c", "import numpy, tomllib"]


def _run(argv: list[str], env: dict, cwd: Path, cpus: set[int] | None = None) -> tuple[float, float, int]:
    pin = None if cpus is None else (lambda: os.sched_setaffinity(0, cpus))
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    rc = subprocess.run(argv, env=env, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                        preexec_fn=pin).returncode
    wall = time.perf_counter() - t0
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime, rc


def _env(root: Path, cache: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return dict(env, PYTHONPATH=str(root), PYTHONPYCACHEPREFIX=str(cache))


def _gate_argv(root: Path) -> list[str]:
    ex = root / "examples"
    return [sys.executable, "-c", _LAUNCH, "check-gains", "--plant", str(ex / "plant.toml"), str(ex / "gains.toml")]


def paired(a: list[str], b: list[str], env_a: dict, env_b: dict, cwd_a: Path, cwd_b: Path, rounds: int,
           cpus_b: set[int] | None = None) -> dict:
    """A and B alternately, ``rounds`` pairs after one warm-up each: medians and paired ratios
    (``cpus_b``: B pinned to those CPUs)."""
    _run(a, env_a, cwd_a), _run(b, env_b, cwd_b, cpus_b)
    rows = []
    for _ in range(rounds):
        wa, ca, ra = _run(a, env_a, cwd_a)
        wb, cb, rb = _run(b, env_b, cwd_b, cpus_b)
        if ra not in (0, 1) or rb not in (0, 1):
            raise SystemExit(f"gate benchmark: exit codes {ra}, {rb}")
        rows.append((wa, ca, wb, cb))
    med = statistics.median
    return {"a_wall_s": med(r[0] for r in rows), "a_cpu_s": med(r[1] for r in rows),
            "b_wall_s": med(r[2] for r in rows), "b_cpu_s": med(r[3] for r in rows),
            "wall_ratio": med(r[0] / r[2] for r in rows), "cpu_ratio": med(r[1] / r[3] for r in rows),
            "rounds": rounds}


def many_files(root: Path, env: dict, jobs: int, tmp: Path, n: int = 100) -> dict:
    """check-gains on ``n`` copies of the shipped gain file with ``--jobs``."""
    src = (root / "examples" / "gains.toml").read_bytes()
    files = []
    for i in range(n):
        p = tmp / f"gains_{i:03d}.toml"
        p.write_bytes(src)
        files.append(str(p))
    argv = [sys.executable, "-c", _LAUNCH, "check-gains", "--jobs", str(jobs), *files]
    wall, cpu, rc = _run(argv, env, root)
    return {"files": n, "jobs": jobs, "wall_s": wall, "cpu_s": cpu, "exit": rc}


def shares() -> list[tuple[str, float]]:
    """Each coupled check of the shipped file once, cold, in this process [s]."""
    sys.path.insert(0, str(HERE.parent))
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.verify.compensation_deadband import deadband_checks
    from umbilical_design.verify.coupled import coupled_checks
    from umbilical_design.verify.flow_gain import flow_gain_check
    from umbilical_design.verify.noise import noise_checks
    from umbilical_design.verify.plate_loop import plate_loop_checks

    gf = load_gainfile(HERE.parent / "examples" / "gains.toml")
    out = []
    for name, fn in (("coupled proof", coupled_checks), ("flow gain (3 cases)", flow_gain_check),
                     ("noise path", noise_checks), ("deadband", deadband_checks), ("plate loop", plate_loop_checks)):
        t0 = time.perf_counter()
        fn(gf)
        out.append((name, time.perf_counter() - t0))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--against", type=Path, default=None, help="another tree (e.g. git archive of main)")
    ap.add_argument("--one-cpu", action="store_true", help="also pair the gate with itself pinned to one CPU")
    args = ap.parse_args()
    root = HERE.parent
    with tempfile.TemporaryDirectory() as tmp:
        env = _env(root, Path(tmp) / "this")
        r = paired(_gate_argv(root), YARDSTICK, env, env, root, root, args.rounds)
        print(f"check-gains --plant examples/plant.toml examples/gains.toml vs python -c 'import numpy, tomllib' "
              f"({r['rounds']} pairs, medians)")
        print(f"  wall {r['a_wall_s']:.3f} s vs {r['b_wall_s']:.3f} s: ratio {r['wall_ratio']:.2f} (requirement <= 4)")
        print(f"  cpu  {r['a_cpu_s']:.3f} s vs {r['b_cpu_s']:.3f} s: ratio {r['cpu_ratio']:.2f}")
        if args.against is not None:
            other = args.against.resolve()
            o = paired(_gate_argv(root), _gate_argv(other), env, _env(other, Path(tmp) / "other"), root, other,
                       args.rounds)
            print(f"  this tree / {other}: wall {o['a_wall_s']:.3f} / {o['b_wall_s']:.3f} s (paired ratio "
                  f"{o['wall_ratio']:.2f}), cpu {o['a_cpu_s']:.3f} / {o['b_cpu_s']:.3f} s (paired ratio "
                  f"{o['cpu_ratio']:.2f})")
        if args.one_cpu:
            one = {min(os.sched_getaffinity(0))}
            o = paired(_gate_argv(root), _gate_argv(root), env, env, root, root, args.rounds, cpus_b=one)
            print(f"  all {len(os.sched_getaffinity(0))} CPUs / pinned to one: wall {o['a_wall_s']:.3f} / "
                  f"{o['b_wall_s']:.3f} s (paired ratio {o['wall_ratio']:.2f}), cpu {o['a_cpu_s']:.3f} / "
                  f"{o['b_cpu_s']:.3f} s")
        m = many_files(root, env, args.jobs, Path(tmp))
        print(f"check-gains --jobs {m['jobs']} on {m['files']} copies: wall {m['wall_s']:.2f} s, cpu {m['cpu_s']:.2f} s "
              f"(exit {m['exit']}; requirement <= 5 s wall)")
    print("in process, cold, each coupled check of examples/gains.toml:")
    for name, t in shares():
        print(f"  {name:22} {t * 1e3:8.1f} ms")


if __name__ == "__main__":
    main()
