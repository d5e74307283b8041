"""check-gains' cost with the coupled proof on by default: the command on one file
(per-leg criteria only, the default with the coupled proof, a file that fails it), on 100 copies,
and in process the coupled proof cold, per pose as it was computed before the batching (the
reference, measured in the same run), and kept by value (a second check of an equal design).

    python benchmarks/run.py             # these rows among the others
    python benchmarks/check_gains.py     # only these
    python benchmarks/check_gains.py --against DIR [--rounds N]   # start-up vs another tree

``--against DIR`` times ``check-gains --no-coupled examples/gains.toml`` (the CI's per-change
check, nearly all of it import) for this tree and the tree in DIR (e.g. ``git archive`` of the
previous commit), alternately, the same interpreter with PYTHONPATH set, each tree's own gain
file; and each tree's import time by top-level package (``python -X importtime``, the median
over the rounds).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
EXAMPLES = HERE.parent / "examples"


def command_rows(cli: list[str], repeats: int, tmp: Path, timer) -> list[dict]:
    """Wall clock of fresh processes (``timer``: run.time_command), as ratios to ``python -c
    pass`` in the same run."""
    shipped, counter = EXAMPLES / "gains.toml", EXAMPLES / "undecoupled" / "per_leg_only.toml"
    many = []
    for i in range(100):
        p = tmp / f"gains_{i:03d}.toml"
        p.write_bytes(shipped.read_bytes())
        many.append(str(p))
    cases = [
        ("python -c pass (baseline)", [sys.executable, "-c", "pass"], (0,), None),
        ("check-gains --no-coupled examples/gains.toml", cli + ["check-gains", "--no-coupled", str(shipped)], (0,), 0.250),
        ("check-gains examples/gains.toml (coupled, 217 poses)", cli + ["check-gains", str(shipped)], (0,), 1.0),
        ("check-gains undecoupled/per_leg_only.toml (fails)", cli + ["check-gains", str(counter)], (1,), 1.0),
        ("check-gains on 100 copies (one proof a worker)", cli + ["check-gains", *many], (0,), 4.0),
    ]
    rows, base = [], None
    for name, argv, codes, target in cases:
        r = timer(argv, repeats, codes)
        base = base or r["median_s"]
        r.update(name=name, ratio_to_baseline=r["median_s"] / base, target_s=target)
        rows.append(r)
    return rows


def _best(fn, repeats: int) -> float:
    """Best wall time of fn() over ``repeats`` [s] (run.py's measure)."""
    from run import _best_rate

    return 1.0 / _best_rate(fn, 1, repeats)


def _per_pose_reference(gf) -> float:
    """The coupled proof as computed before the batching: per pose, the continuous loop and the
    sampled loop each built from their own open loop, one eigenproblem at a time, D(q) again for
    the command budget. Returns the least damping (checked equal to the batched proof's)."""
    import numpy as np

    from umbilical_design.design.coupled.coupled import least_damping
    from umbilical_design.laws.platform.decoupling import peak_entry
    from umbilical_design.design.coupled.sampled import runtime_sampling, sampled_loop_at
    from umbilical_design.verify.coupled import coupled_model

    h, plant = gf.hydraulic, gf.plant
    cm = coupled_model(gf)
    obs, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, plant, h.observer_pole)
    worst = np.inf
    poses = [cm.stewart.home + off for off in plant.workspace.offsets()]
    for pose in poses:
        cont = least_damping(np.linalg.eigvals(cm.state_matrix(pose)[0]))
        worst = min(worst, cont, sampled_loop_at(cm, pose, obs, dt).least_damping)
    if cm.decoupling is not None:
        peak_entry(cm.decoupling, poses)
    return float(worst)


def inprocess_rows(repeats: int) -> list[dict]:
    """The coupled proof in process, against the per-leg checks of the same file (the baseline)."""
    from umbilical_design.design.coupled import workspace
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.verify import coupled, verify_gainfile

    def cold(gf):
        coupled._coupled_checks.cache_clear()
        workspace._prove_workspace.cache_clear()
        return coupled.coupled_checks(gf)

    shipped = load_gainfile(EXAMPLES / "gains.toml")
    counter = load_gainfile(EXAMPLES / "undecoupled" / "per_leg_only.toml")
    n = len(shipped.plant.workspace.offsets())
    cold(shipped)                                           # imports, first call
    damping = {c.name: c.value for c in cold(shipped)}["coupled.damping"]
    if abs(_per_pose_reference(shipped) - damping) > 1e-9:
        raise SystemExit("check-gains benchmark: the per-pose reference and the batched proof disagree")
    t_base = _best(lambda: verify_gainfile(shipped, coupled=False), repeats)
    rows = [("per-leg checks of examples/gains.toml (baseline)", t_base, None)]
    rows.append(("coupled proof, shipped gains, cold (batched)", _best(lambda: cold(shipped), repeats), n))
    rows.append(("coupled proof, per pose (the former path)", _best(lambda: _per_pose_reference(shipped), repeats), n))
    rows.append(("coupled proof, counter-example (fails), cold", _best(lambda: cold(counter), repeats), n))
    cold(shipped)
    rows.append(("coupled proof, an equal design again (kept)", _best(lambda: coupled.coupled_checks(shipped), repeats), n))
    return [{"name": name, "wall_s": t, "per_pose_ms": (t / k * 1e3) if k else None, "grid_size": k,
             "ratio_to_baseline": t / t_base} for name, t, k in rows]


_LAUNCH = "import os, sys, umbilical_design\nlayered = os.path.isdir(os.path.join(os.path.dirname(umbilical_design.__file__), 'app'))\nif layered:\n    from umbilical_design.app.cli import main\nelse:  # a baseline from before the layer folders\n    from umbilical_design.cli import main\nmain(sys.argv[1:], prog_name='umbilical-design')"


def _importtime(env: dict, argv: list[str], cwd: Path) -> dict[str, float]:
    """Cumulative import time [s] of each top-level import of one run (``-X importtime``)."""
    import subprocess

    err = subprocess.run([sys.executable, "-X", "importtime", "-c", _LAUNCH, *argv], env=env, cwd=cwd,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True).stderr
    out: dict[str, float] = {}
    for line in err.splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        _, cum, name = line[len("import time:"):].split("|")
        if not name.startswith("  "):                    # top level: not indented below another import
            key = name.strip().split(".")[0] if not name.strip().startswith("umbilical_design") else \
                ".".join(name.strip().split(".")[:2])
            out[key] = out.get(key, 0.0) + int(cum) * 1e-6
    return out


def startup_against(other: Path, rounds: int) -> dict:
    """``check-gains --no-coupled examples/gains.toml`` of this tree and of ``other``, alternately:
    wall clock and CPU time (user + system: steadier than wall on a shared machine) of fresh
    processes, with the package's bytecode cached (``PYTHONPYCACHEPREFIX``, warmed once: an
    installed package) and without (``PYTHONDONTWRITEBYTECODE``: every module compiled, as in
    an editable checkout that may not write ``__pycache__``); and each tree's import time by
    top-level package (cached bytecode)."""
    import os
    import resource
    import statistics
    import subprocess
    import tempfile

    trees = {"this": HERE.parent, "other": other}
    modes = ("cached", "no bytecode")
    wall = {(k, m): [] for k in trees for m in modes}
    cpu = {(k, m): [] for k in trees for m in modes}
    imports: dict[str, list[dict]] = {k: [] for k in trees}
    with tempfile.TemporaryDirectory() as tmp:
        envs = {}
        for side, root in trees.items():
            base = {k: v for k, v in os.environ.items() if k not in ("PYTHONDONTWRITEBYTECODE", "PYTHONPYCACHEPREFIX")}
            base["PYTHONPATH"] = str(root)
            envs[side, "cached"] = dict(base, PYTHONPYCACHEPREFIX=str(Path(tmp) / side))
            envs[side, "no bytecode"] = dict(base, PYTHONDONTWRITEBYTECODE="1",
                                             PYTHONPYCACHEPREFIX=str(Path(tmp) / f"{side}_none"))
        argv = {side: ["check-gains", "--no-coupled", str(root / "examples" / "gains.toml")]
                for side, root in trees.items()}
        for side, root in trees.items():              # warm the bytecode cache
            subprocess.run([sys.executable, "-c", _LAUNCH, *argv[side]], env=envs[side, "cached"], cwd=root,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        for _ in range(rounds):
            for mode in modes:
                for side, root in trees.items():
                    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                    t0 = time.perf_counter()
                    rc = subprocess.run([sys.executable, "-c", _LAUNCH, *argv[side]], env=envs[side, mode], cwd=root,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
                    wall[side, mode].append(time.perf_counter() - t0)
                    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                    cpu[side, mode].append(c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime)
                    if rc != 0:
                        raise SystemExit(f"check-gains exited {rc} in {root}")
            for side, root in trees.items():
                imports[side].append(_importtime(envs[side, "cached"], argv[side], root))
    rows = []
    for mode in modes:
        for what, data in (("wall", wall), ("cpu", cpu)):
            t, o = statistics.median(data["this", mode]), statistics.median(data["other", mode])
            rows.append({"name": f"{what}, {mode}", "this_median_s": t, "other_median_s": o, "ratio": t / o,
                         "this_best_s": min(data["this", mode]), "other_best_s": min(data["other", mode])})
    names = sorted({n for side in imports.values() for run in side for n in run})
    by_module = {n: {k: statistics.median(run.get(n, 0.0) for run in imports[k]) for k in trees} for n in names}
    return {"rounds": rounds, "rows": rows, "imports_s": by_module, "other": str(other)}


def print_startup(doc: dict) -> None:
    print(f"check-gains --no-coupled examples/gains.toml, this tree vs {doc['other']} ({doc['rounds']} rounds, "
          "medians; best in brackets)")
    print(f"{'':34}{'this [ms]':>18}{'other [ms]':>18}{'ratio':>8}")
    for r in doc["rows"]:
        this = f"{r['this_median_s'] * 1e3:.1f} ({r['this_best_s'] * 1e3:.0f})"
        other = f"{r['other_median_s'] * 1e3:.1f} ({r['other_best_s'] * 1e3:.0f})"
        print(f"{r['name']:34}{this:>18}{other:>18}{r['ratio']:8.2f}")
    rows = sorted(doc["imports_s"].items(), key=lambda kv: -max(kv[1].values()))
    for name, t in rows:
        if max(t.values()) >= 2e-3:
            print(f"{'  import ' + name:34}{t['this'] * 1e3:18.1f}{t['other'] * 1e3:18.1f}")


def check_gains_benchmarks(cli: list[str], repeats: int, tmp: Path, timer) -> dict[str, list[dict]]:
    """The rows of both tables (``timer``: how run.py times a command)."""
    return {"commands": command_rows(cli, repeats, tmp, timer), "in_process": inprocess_rows(max(3, repeats // 2))}


def print_rows(doc: dict[str, list[dict]]) -> None:
    print(f"{'check-gains (fresh processes)':52}{'median [ms]':>12}{'best [ms]':>11}{'x baseline':>12}{'target [ms]':>13}")
    for r in doc["commands"]:
        target = f"{r['target_s'] * 1e3:.0f}" if r["target_s"] else "-"
        flag = "" if not r["target_s"] or r["median_s"] <= r["target_s"] else "  OVER"
        print(f"{r['name']:52}{r['median_s'] * 1e3:12.1f}{r['best_s'] * 1e3:11.1f}{r['ratio_to_baseline']:12.2f}"
              f"{target:>13}{flag}")
    print(f"{'check-gains on the coupled platform (in process)':52}{'wall [ms]':>12}{'per pose [ms]':>15}{'x baseline':>12}")
    for r in doc["in_process"]:
        per = f"{r['per_pose_ms']:.3f}" if r["per_pose_ms"] else "-"
        print(f"{r['name']:52}{r['wall_s'] * 1e3:12.1f}{per:>15}{r['ratio_to_baseline']:12.2f}")


if __name__ == "__main__":
    import json
    import tempfile

    sys.path.insert(0, str(HERE))
    from run import _cli, time_command

    if "--against" in sys.argv:
        other = Path(sys.argv[sys.argv.index("--against") + 1]).resolve()
        n = int(sys.argv[sys.argv.index("--rounds") + 1]) if "--rounds" in sys.argv else 7
        doc = startup_against(other, n)
        print(json.dumps(doc, indent=2) if "--json" in sys.argv else "", end="")
        if "--json" not in sys.argv:
            print_startup(doc)
        raise SystemExit(0)
    with tempfile.TemporaryDirectory() as d:
        out = check_gains_benchmarks(_cli(), 3 if "--quick" in sys.argv else 7, Path(d), time_command)
    if "--json" in sys.argv:
        print(json.dumps(out, indent=2))
    else:
        print_rows(out)
