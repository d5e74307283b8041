"""umbilical-design benchmarks: one command, figures and ratios against a baseline measured in
the same run.

    python benchmarks/run.py            # all benchmarks
    python benchmarks/run.py --quick    # fewer repetitions
    python benchmarks/run.py --json     # machine-readable
    python benchmarks/run.py --runtime-only --against ../main-checkout   # tick vs another checkout
    python benchmarks/run.py --c-core-only   # the generated C step vs the Python tick (benchmarks/c_core.py)

``--against DIR`` measures the runtime tick of this checkout and of the checkout in DIR (e.g. a
``git worktree`` of the previous commit) alternately, in fresh processes of the same run, and
prints the ratios of the medians and p99s (each the median over the rounds).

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
        return [sys.executable, "-m", "umbilical_design.app.cli"]
    return [exe]


def time_command(argv: list[str], repeats: int, codes: tuple[int, ...] = (0,)) -> dict[str, float]:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        rc = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
        times.append(time.perf_counter() - t0)
        if rc not in codes:
            raise subprocess.CalledProcessError(rc, argv)
    return {"median_s": statistics.median(times), "best_s": min(times), "runs": repeats}


def command_benchmarks(repeats: int, tmp: Path) -> list[dict]:
    cli = _cli()
    cases = [
        ("python -c pass (baseline)", [sys.executable, "-c", "pass"], None),
        ("umbilical-design --help", cli + ["--help"], 0.080),
        ("umbilical-design place-poles --json", cli + ["place-poles", "--json"], 0.500),
        # check-gains' rows (per leg, with the coupled proof, 100 files): benchmarks/check_gains.py
        ("workspace --resolution 5 --json (217 + 75 poses)", cli + ["workspace", "--resolution", "5", "--json",
                                                                 "--quiet"], 3.0),
    ]
    rows = []
    base = None
    for name, argv, target in cases:
        r = time_command(argv, repeats, codes=(0, 1) if "workspace" in argv else (0,))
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

    from umbilical_design.design.impedance import stability as st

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


def adaptive_benchmarks(repeats: int) -> list[dict]:
    """Real-time factor of the paper scenario, 5 s at 1 kHz, ideal and hydraulic servo: the
    CasADi-compiled tick (cold: build + run; warm: stepper reused), the plain-Python tick, and
    python-control's ``input_output_response`` on the same discrete-time model (the baseline)."""
    import numpy as np

    import control

    from umbilical_design.design.impedance.check import hydraulic_servo
    from umbilical_design.plant.file import default_plant
    from umbilical_design.design.single_axis import single_axis as sa
    from umbilical_design.design.single_axis.adaptive_job import SCENARIOS

    plant = default_plant()
    sc = SCENARIOS["paper"]
    x = plant.impedance
    rows = []
    for servo in (None, hydraulic_servo(plant, None)[0]):
        model = sa.SingleAxisModel(m_d=x.mass[0], b_d=x.damping[0], k_d=x.stiffness[0], f_r=sc.f_r_n,
                                   servo=servo, dt_s=1e-3, adaptive=plant.adaptive, adaptive_on=True,
                                   k_e_initial=sc.k_e_initial, x_e_initial=sc.x_e_initial,
                                   x_start_m=sc.x_start_m)
        env = sc.environment(1e-3, seed=0, force_noise_n=0.05, position_noise_m=1e-5)
        disc = sa.discretise(model)
        tick = sa.make_tick(sa.tick_numbers(model, disc), len(disc.servo_gamma))

        def upd(t, s, u, params):
            return np.array(tick(list(s), list(u))[0])

        def out(t, s, u, params):
            return np.array(tick(list(s), list(u))[1])

        sys_ = control.nlsys(upd, out, dt=model.dt_s, states=len(disc.state0), inputs=4,
                             outputs=len(sa.OUTPUTS))
        t_grid = np.arange(env.ticks) * model.dt_s

        def pc():
            return control.input_output_response(sys_, t_grid, env.matrix(), disc.state0)

        def best(fn, n):
            b = float("inf")
            for _ in range(n):
                t0 = time.perf_counter()
                fn()
                b = min(b, time.perf_counter() - t0)
            return b

        stepper = sa.CasadiStepper(model)
        stepper.run(model, env)
        t_pc = best(pc, max(1, repeats // 3))
        t_cold = best(lambda: sa.CasadiStepper(model).run(model, env), repeats)
        t_warm = best(lambda: stepper.run(model, env), repeats)
        t_py = best(lambda: sa.run_python(model, env), repeats)
        ref = pc().outputs[1]
        same = float(np.max(np.abs(stepper.run(model, env)["force_n"] - ref)))
        sim_s = env.ticks * model.dt_s
        name = model.servo_name
        for label, t in (("python-control input_output_response (baseline)", t_pc),
                         ("casadi tick, cold (build + run)", t_cold),
                         ("casadi tick, warm (stepper reused)", t_warm),
                         ("plain-python tick", t_py)):
            rows.append({"name": f"{name:9} {label}", "wall_s": t, "realtime_factor": sim_s / t,
                         "speedup_vs_python_control": t_pc / t, "max_force_difference_n": same})
    return rows


def runtime_benchmarks(ticks: int) -> list[dict]:
    """Controller.tick cost over a realistic stream (the closed-loop docking of the shipped
    gain file: approach with quintic re-plans, contact, adaptive force control), with and
    without the forward kinematics, and with chamber-pressure sensors (the flow compensation
    active), as a fraction of the 2 ms servo period; then over a
    stream of random garbage (the fault path: the safe stop). Baseline, in the same run: one
    numpy add of two 6-vectors (what a tick costs in numpy calls)."""
    import numpy as np

    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.runtime import Controller, Measurement
    from umbilical_design.sim.reference_plant import ReferencePlant   # eq. 14's platform: the
    # shipped gains decouple the legs through M_l(q), so independent legs would not be the plant the
    # stream is for (their LVDTs leave the observer's prediction); the plant's step is not timed

    a, b, out = np.ones(6), np.ones(6), np.empty(6)
    base = np.empty(ticks // 10)
    for k in range(len(base)):
        t0 = time.perf_counter()
        np.add(a, b, out=out)
        base[k] = time.perf_counter() - t0
    base_us = float(np.median(base) * 1e6)

    def row(name, cost, target_median, target_p99):
        return {"name": name, "median_us": float(np.median(cost) * 1e6), "p99_us": float(np.percentile(cost, 99) * 1e6),
                "max_us": float(np.max(cost) * 1e6), "fraction_of_2ms": float(np.median(cost) / 2e-3),
                "ratio_to_baseline": float(np.median(cost) * 1e6 / base_us), "baseline_us": base_us,
                "ticks": len(cost), "target_median_us": target_median, "target_p99_us": target_p99}

    gains = load_gainfile(HERE.parent / "examples" / "gains.toml")
    rows = []
    from umbilical_design.laws.vision.synthetic import frame_for_port

    raw = [0.0] * 6
    for fk, pressures, camera in ((False, False, False), (True, False, False), (False, True, False),
                                  (True, False, True)):
        c = Controller(gains, plant=gains.plant, use_forward_kinematics=fk, force_sensor="contact")
        plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.03, 0.008, -0.004]),
                             force_noise_n=0.05, pressure_sensors=pressures)
        m = Measurement()
        cost = np.empty(ticks)
        for k in range(ticks):
            plant.measure(m)
            if camera:              # the raw camera and lasers (the synthetic frame: not timed)
                if plant.k % plant.vision_period == 0:
                    raw[:] = frame_for_port(gains.plant.vision, plant.pose, plant.port_m, gamma_rad=0.2)
                m.camera_target[:] = raw[:3]
                m.laser_ranges_m[:] = raw[3:]
            m.request = "dock" if k == 10 else ""
            t0 = time.perf_counter()
            c.tick(m)
            cost[k] = time.perf_counter() - t0
            plant.step(c.cmd.valve_v)
        if c.machine.phase.name != "DOCKING":      # the stream must measure the docking, not a stop
            raise SystemExit(f"runtime benchmark: the docking stream ended in {c.machine.phase.name} "
                             f"({c.machine.fault})")
        if camera:
            rows.append(row("Controller.tick, with FK, raw camera and lasers", cost, None, None))
        elif pressures:
            rows.append(row("Controller.tick, no FK, chamber pressures (h(p_L))", cost, None, None))
        else:
            rows.append(row(f"Controller.tick, {'with' if fk else 'without'} forward kinematics", cost,
                            60.0 if fk else 20.0, None if fk else 100.0))
    # the leg law decoupled through M_l(q) (the shipped examples/gains.toml): the D products every
    # tick, and D(q) recomputed every REFRESH_TICKS ticks when the pose has moved (the worst tick)
    dgains = load_gainfile(HERE.parent / "examples" / "gains.toml")
    c = Controller(dgains, plant=dgains.plant, use_forward_kinematics=False, force_sensor="contact")
    plant = ReferencePlant(gains=dgains, port_m=c.stewart.home[:3] + np.array([0.03, 0.008, -0.004]), force_noise_n=0.05)
    m = Measurement()
    cost = np.empty(ticks)
    dec = c.legs.decoupling
    refreshed = []
    for k in range(ticks):
        plant.measure(m)
        m.request = "dock" if k == 10 else ""
        before = dec.pose_at
        t0 = time.perf_counter()
        c.tick(m)
        cost[k] = time.perf_counter() - t0
        if dec.pose_at is not before:
            refreshed.append(cost[k])
        plant.step(c.cmd.valve_v)
    rows.append(row("Controller.tick, no FK, decoupled through M_l(q)", cost, None, None))
    if refreshed:
        rows.append(row("Controller.tick, no FK, decoupled: the ticks that refresh D(q)", np.array(refreshed), None, None))
    c = Controller(gains, plant=gains.plant, force_sensor="contact")
    m = Measurement()
    rng = np.random.default_rng(0)
    pool = np.array([np.nan, np.inf, 0.0, 1e308, 1.4085, 1.40851, -1.0])
    picks = rng.integers(0, len(pool), size=(ticks, 3))
    cost = np.empty(ticks)
    for k in range(ticks):
        i, j, q = picks[k]
        m.t_s = k * 0.002
        m.leg_lengths_m[:] = pool[i]
        m.force_n[0] = pool[j]
        m.port_offset_m[:] = pool[q]
        m.request = "reset" if k % 500 == 0 else ""
        t0 = time.perf_counter()
        c.tick(m)
        cost[k] = time.perf_counter() - t0
    rows.append(row("Controller.tick, random garbage (fault path)", cost, None, None))
    return rows


_PROBE = ("import json, sys; sys.path[:0] = [sys.argv[1], sys.argv[1] + '/benchmarks']; import run; "
          "print(json.dumps(run.runtime_benchmarks(int(sys.argv[2]))))")


def runtime_against(other: Path, ticks: int, rounds: int) -> list[dict]:
    """The tick benchmark of this checkout and of ``other``, alternately in fresh processes:
    per row, the median over the rounds of each side's median and p99, and their ratios."""
    sides: dict[str, list[list[dict]]] = {"this": [], "other": []}
    for _ in range(rounds):
        for side, root in (("this", HERE.parent), ("other", other)):
            out = subprocess.run([sys.executable, "-c", _PROBE, str(root), str(ticks)], capture_output=True,
                                 text=True, check=True, cwd=str(root)).stdout
            sides[side].append(json.loads(out.strip().splitlines()[-1]))
    rows = []
    other_names = [r["name"] for r in sides["other"][0]]
    for i, r in enumerate(sides["this"][0]):
        if r["name"] not in other_names:          # a row the other checkout does not measure
            rows.append({"name": r["name"], "rounds": rounds, "ticks": ticks,
                         "median_us": statistics.median(run[i]["median_us"] for run in sides["this"]),
                         "p99_us": statistics.median(run[i]["p99_us"] for run in sides["this"])})
            continue
        j = other_names.index(r["name"])

        def med(side: str, key: str) -> float:
            return statistics.median(run[i if side == "this" else j][key] for run in sides[side])
        row = {"name": r["name"], "rounds": rounds, "ticks": ticks}
        for key in ("median_us", "p99_us"):
            row[key] = med("this", key)
            row["other_" + key] = med("other", key)
            row["ratio_" + key] = row[key] / row["other_" + key]
        rows.append(row)
    return rows


BASELINE_REF = "b8d9bd9"
"""The commit before the speed work: ``design`` and ``impedance-check --out`` are timed
against it in the same run (``--baseline-ref`` to change)."""


def _numbers(doc, prefix=""):
    """Every number in a JSON document, keyed by its path."""
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _numbers(v, f"{prefix}.{k}")
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from _numbers(v, f"{prefix}[{i}]")
    elif isinstance(doc, (int, float)) and not isinstance(doc, bool):
        yield prefix, float(doc)


def _largest_difference(a: dict, b: dict) -> tuple[float, str]:
    """Largest |a - b| over the numbers both documents hold (relative above 1), and where."""
    nb = dict(_numbers(b))
    worst, where = 0.0, ""
    for key, va in _numbers(a):
        vb = nb.get(key)
        if vb is None or va == vb:
            continue
        d = abs(va - vb) / max(1.0, abs(va))
        if d > worst:
            worst, where = d, key
    return worst, where


def _extract(ref: str, into: Path) -> Path | None:
    import subprocess as sp

    into.mkdir()
    try:
        archive = sp.run(["git", "-C", str(HERE.parent), "archive", ref], check=True, capture_output=True).stdout
        sp.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    except (OSError, sp.CalledProcessError) as exc:
        print(f"main-job benchmark: cannot extract {ref}: {exc}", file=sys.stderr)
        return None
    return into


def main_job_benchmarks(repeats: int, tmp: Path, ref: str) -> list[dict]:
    """``design`` and ``impedance-check --out`` on each tree's shipped rig: this tree against
    ``ref``, extracted with ``git archive`` and run from the same interpreter via PYTHONPATH,
    runs interleaved so both see the same machine load; and the verdicts of the two compared
    (they differ where the shipped rig itself changed since ``ref``: the largest difference and
    where it is are reported, not judged)."""
    import resource
    import subprocess as sp

    cases = [("design", ["design", "--quiet"], "design.json", "impedance_check", ref),
             ("impedance-check --out", ["impedance-check"], "impedance_check.json", None, ref)]
    trees: dict[str, Path | None] = {}
    launcher = [sys.executable, "-c", "import os, sys, umbilical_design\nlayered = os.path.isdir(os.path.join(os.path.dirname(umbilical_design.__file__), 'app'))\nif layered:\n    from umbilical_design.app.cli import main\nelse:  # a baseline from before the layer folders\n    from umbilical_design.cli import main\nmain(sys.argv[1:], prog_name='umbilical-design')"]
    env_new = dict(os.environ, PYTHONPATH=str(HERE.parent))
    rows = []
    for name, args, doc_name, key, base_ref in cases:
        if base_ref not in trees:
            trees[base_ref] = _extract(base_ref, tmp / f"baseline_{len(trees)}")
        base = trees[base_ref]
        if base is None:
            continue
        env_old = dict(os.environ, PYTHONPATH=str(base))
        times: dict[str, list[float]] = {"new": [], "old": []}
        cpu: dict[str, list[float]] = {"new": [], "old": []}
        docs = {}
        for i in range(repeats):
            for which, env in (("old", env_old), ("new", env_new)):
                out = tmp / f"{which}_{len(rows)}_{i}"
                c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                t0 = time.perf_counter()
                sp.run(launcher + args + ["--out", str(out)], env=env, cwd=tmp, stdout=sp.DEVNULL,
                       stderr=sp.DEVNULL, check=True)
                times[which].append(time.perf_counter() - t0)
                c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu[which].append(c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime)
                doc = json.loads((out / doc_name).read_text())
                docs[which] = doc[key] if key else doc
        diff, where = _largest_difference(docs["old"], docs["new"])
        old, new = statistics.median(times["old"]), statistics.median(times["new"])
        rows.append({"name": name, "new_median_s": new, "new_best_s": min(times["new"]),
                     "baseline_median_s": old, "baseline_best_s": min(times["old"]), "baseline": base_ref,
                     "speedup": old / new, "target_s": 3.0, "runs": repeats,
                     "new_cpu_s": statistics.median(cpu["new"]), "baseline_cpu_s": statistics.median(cpu["old"]),
                     "largest_verdict_difference": diff, "where": where})
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    ap.add_argument("--json", action="store_true", help="print JSON")
    ap.add_argument("--runtime-only", action="store_true", help="only the runtime tick benchmark")
    ap.add_argument("--against", type=Path, default=None, metavar="DIR",
                    help="with --runtime-only: also measure the checkout in DIR and print the ratios")
    ap.add_argument("--rounds", type=int, default=3, help="with --against: alternating rounds per side")
    ap.add_argument("--baseline-ref", default=BASELINE_REF,
                    help=f"git commit the main-job timings are compared with (default {BASELINE_REF})")
    ap.add_argument("--only-main-job", action="store_true", help="run only the design / impedance-check comparison")
    ap.add_argument("--docking-only", action="store_true",
                    help="only the docking plant's cost per tick and simulate-docking's speed (docking*.py)")
    ap.add_argument("--c-core-only", action="store_true",
                    help="only the generated C core's step against the Python tick (c_core.py)")
    args = ap.parse_args()
    from c_core import c_core_benchmarks, print_rows as print_c_core   # benchmarks/c_core.py
    if args.c_core_only:
        rows = c_core_benchmarks(args.quick)
        if args.json:
            print(json.dumps(rows, indent=2))
        else:
            print_c_core(rows)
        return 0
    from docking import docking_benchmarks, print_docking
    from docking_plant import docking_plant_benchmarks, print_rows as print_docking_plant
    if args.docking_only:
        print_docking_plant(docking_plant_benchmarks(2000 if args.quick else 10000))
        print_docking(docking_benchmarks(args.quick))
        return 0
    if args.runtime_only:
        ticks = 20_000 if args.quick else 100_000
        if args.against is None:
            print(json.dumps(runtime_benchmarks(ticks), indent=2))
            return 0
        rows = runtime_against(args.against.resolve(), ticks, args.rounds)
        if args.json:
            print(json.dumps(rows, indent=2))
            return 0
        print(f"runtime tick, this checkout vs {args.against} ({ticks} ticks, median of {args.rounds} rounds each)")
        print(f"{'':48}{'median [us]':>12}{'other':>8}{'ratio':>7}{'p99 [us]':>10}{'other':>8}{'ratio':>7}")
        for r in rows:
            if "other_median_us" not in r:        # new in this checkout
                print(f"{r['name']:48}{r['median_us']:12.1f}{'-':>8}{'-':>7}{r['p99_us']:10.1f}{'-':>8}{'-':>7}")
                continue
            print(f"{r['name']:48}{r['median_us']:12.1f}{r['other_median_us']:8.1f}{r['ratio_median_us']:7.2f}"
                  f"{r['p99_us']:10.1f}{r['other_p99_us']:8.1f}{r['ratio_p99_us']:7.2f}")
        return 0
    repeats = 5 if args.quick else 15
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        main_job = main_job_benchmarks(1 if args.quick else 3, Path(tmp), args.baseline_ref)
    _print_main_job(main_job, as_json=args.json)
    if args.only_main_job:
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        rows = command_benchmarks(repeats, Path(tmp))
    imp = impedance_benchmarks(3 if args.quick else 7)
    ada = adaptive_benchmarks(3 if args.quick else 9)
    run = runtime_benchmarks(20_000 if args.quick else 100_000)
    from check_gains import check_gains_benchmarks, print_rows as print_check_gains   # benchmarks/check_gains.py
    with tempfile.TemporaryDirectory() as tmp:
        cpl = check_gains_benchmarks(_cli(), repeats, Path(tmp), time_command)
    from robustness import print_rows as print_robustness, robustness_benchmarks
    rob = robustness_benchmarks(args.quick)
    dock_plant = docking_plant_benchmarks(2000 if args.quick else 10000)
    dock = docking_benchmarks(args.quick)
    from design_proof import design_proof_benchmarks, print_rows as print_design_proof   # benchmarks/design_proof.py
    proof = design_proof_benchmarks(1 if args.quick else 3)
    c_core = c_core_benchmarks(args.quick)
    if args.json:
        print(json.dumps({"commands": rows, "impedance": imp, "adaptive": ada, "runtime": run,
                          "main_job": main_job, "check_gains": cpl, "robustness": rob,
                          "docking_plant": dock_plant, "docking": dock, "design_proof": proof,
                          "c_core": c_core}, indent=2))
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
    print()
    print("simulate-adaptive 'paper', 5 s at 1 kHz (targets: >= 500x real time, >= 10x python-control)")
    print(f"{'':60}{'wall [ms]':>10}{'x real time':>13}{'x python-control':>18}")
    for r in ada:
        print(f"{r['name']:60}{r['wall_s'] * 1e3:10.2f}{r['realtime_factor']:13.0f}{r['speedup_vs_python_control']:18.1f}")
    print(f"(largest force difference between python-control and the casadi tick: "
          f"{max(r['max_force_difference_n'] for r in ada):.2g} N)")
    print()
    print(f"runtime tick over {run[0]['ticks']} ticks (baseline: one numpy add of two 6-vectors, "
          f"{run[0]['baseline_us']:.2f} us)")
    print(f"{'':48}{'median [us]':>12}{'p99 [us]':>10}{'max [us]':>10}{'of 2 ms':>9}{'x baseline':>11}"
          f"{'target median/p99':>19}")
    for r in run:
        tgt = (f"{r['target_median_us']:.0f}/" if r["target_median_us"] else "-/") + (
            f"{r['target_p99_us']:.0f}" if r["target_p99_us"] else "-")
        over = (r["target_median_us"] and r["median_us"] > r["target_median_us"]) or (
            r["target_p99_us"] and r["p99_us"] > r["target_p99_us"])
        print(f"{r['name']:48}{r['median_us']:12.1f}{r['p99_us']:10.1f}{r['max_us']:10.0f}"
              f"{r['fraction_of_2ms'] * 100:8.2f}%{r['ratio_to_baseline']:11.1f}{tgt:>19}{'  OVER' if over else ''}")
    print()
    print_check_gains(cpl)
    print()
    print_robustness(rob)
    print()
    print_docking_plant(dock_plant)
    print()
    print_docking(dock)
    print()
    print_design_proof(proof)
    print()
    print_c_core(c_core)
    return 0


def _print_main_job(rows: list[dict], *, as_json: bool) -> None:
    if as_json or not rows:
        return
    print(f"main job, each against its baseline commit in the same run "
          f"(median of {rows[0]['runs']}, interleaved; target <= 3 s)")
    print(f"{'':26}{'now [s]':>9}{'best':>7}{'cpu':>6}{'baseline [s]':>14}{'best':>7}{'cpu':>6}{'speed-up':>10}"
          f"{'against':>9}  verdicts")
    for r in rows:
        same = ("identical" if r["largest_verdict_difference"] == 0.0 else
                f"differ by {r['largest_verdict_difference']:.2g} at {r['where']}")
        over = "  OVER" if r["new_median_s"] > r["target_s"] else ""
        print(f"{r['name']:26}{r['new_median_s']:9.2f}{r['new_best_s']:7.2f}{r['new_cpu_s']:6.2f}"
              f"{r['baseline_median_s']:14.2f}{r['baseline_best_s']:7.2f}{r['baseline_cpu_s']:6.2f}"
              f"{r['speedup']:9.2f}x{r['baseline']:>9}  {same}{over}")
    print("(wall-clock medians and bests; cpu: median user + system time of the process and its workers)")
    print()


if __name__ == "__main__":
    sys.exit(main())
