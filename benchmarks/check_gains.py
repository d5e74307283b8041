"""check-gains' cost with the coupled proof on by default (issue 12): the command on one file
(per-leg criteria only, the default with the coupled proof, a file that fails it), on 100 copies,
and in process the coupled proof cold, per pose as it was computed before the batching (the
reference, measured in the same run), and kept by value (a second check of an equal design).

    python benchmarks/run.py             # these rows among the others
    python benchmarks/check_gains.py     # only these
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

    from umbilical_design.dynamics.coupled import least_damping
    from umbilical_design.dynamics.decoupling import peak_entry
    from umbilical_design.dynamics.sampled import runtime_sampling, sampled_loop_at
    from umbilical_design.verify.coupled import coupled_model

    h, plant = gf.hydraulic, gf.plant
    cm = coupled_model(gf)
    obs, dt = runtime_sampling(h.omega_h_rad_s, h.zeta_h, h.k_sh, plant)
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
    from umbilical_design.dynamics import workspace
    from umbilical_design.gainfile import load_gainfile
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

    with tempfile.TemporaryDirectory() as d:
        out = check_gains_benchmarks(_cli(), 3 if "--quick" in sys.argv else 7, Path(d), time_command)
    if "--json" in sys.argv:
        print(json.dumps(out, indent=2))
    else:
        print_rows(out)
