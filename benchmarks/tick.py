"""The runtime tick, this checkout against a baseline, side by side in the same run.

    python benchmarks/tick.py                      # against `git archive main`
    python benchmarks/tick.py --against DIR        # against another checkout (e.g. a git worktree; its
                                                   # own .venv/bin/python runs it where it has one)
    python benchmarks/tick.py --ref main --against /work/bench-old --stat best   # two baselines at once
    python benchmarks/tick.py --ref COMMIT --rounds 5 --cycles 17 --json
    python benchmarks/tick.py --loop 60            # the 500 Hz loop's jitter (run it as the rig would:
                                                   # taskset -c 3 chrt -f 80 python benchmarks/tick.py --loop 60)

Both sides tick the same measurement stream: the closed-loop docking run of
``examples/runtime_docking.py`` (dock request, approach, contact, adaptive force control, latch,
following, undock, return home: 12 s, 6000 ticks at 500 Hz) recorded once from this checkout's
simulated rig (``sim.reference_plant``), then replayed open loop -- so each side's tick sees the
identical inputs and the plant's own cost is not in the loop. Each round runs each side in a fresh
process, alternately, so both see the same machine load; the figures are the medians over the
rounds (``--stat best``: the smallest, the round the machine disturbed least -- on a shared
machine the nearest to an idle one), and the ratios this / baseline.

Per side and round (``probe``):

- tick cost [us] over the stream, with and without forward kinematics: median, p99, max; and the
  ticks that refresh D(q) (the shipped gains decouple the legs through M_l(q));
- bytes allocated per tick (tracemalloc: each tick's peak above its start, and what it leaves
  allocated), over one pass of the stream;
- (the first round) heap growth over ``cycles`` passes of the stream (17: 1.02e5 ticks; time stamps shifted by
  12 s per pass, the rig back home at the end of each): tracemalloc's traced size and the number of
  objects the garbage collector tracks, after the first pass and at the end; the phase log's own
  objects (a bounded deque, filling) taken out, over all the passes and over their second half;
- garbage-collector pauses (``gc.callbacks``: start to stop of every collection) over the same
  passes, with a rig process that allocates between ticks (one telemetry record per tick, the
  buffer flushed every 1000: what triggers collections in a real loop), and the collections that
  start inside a tick; this checkout once without and once after ``Controller.prepare_realtime()``.

The targets of the tick (an idle 2-core machine): median <= 25 us with forward kinematics, p99 <=
60 us, refresh ticks <= 60 us. Under load, read the ratios: both sides run under the same load.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
PERIOD_S = 0.002
RUN_S = 12.0


def _controller(controller_class, gains, **kw):
    """A controller on the contact sensor, activated against the file's own plant copy where the
    tree's runtime asks for the plant (a baseline from before that rule has no such argument)."""
    import inspect

    if "plant" in inspect.signature(controller_class.__init__).parameters:
        kw["plant"] = gains.plant
    return controller_class(gains, force_sensor="contact", **kw)


def record_stream(path: Path) -> int:
    """The example's closed-loop docking run, every tick's Measurement as a dict, pickled."""
    import numpy as np

    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.runtime import Controller, Measurement
    from umbilical_design.sim.reference_plant import ReferencePlant

    gains = load_gainfile(HERE.parent / "examples" / "gains.toml")
    ctl = _controller(Controller, gains)
    plant = ReferencePlant(gains=gains, port_m=ctl.stewart.home[:3] + np.array([0.03, 0.008, -0.004]),
                           port_stiffness_n_per_m=1.5e4, force_noise_n=0.05)
    m = Measurement()
    stream = []
    for k in range(int(round(RUN_S / PERIOD_S))):
        plant.measure(m)
        t = plant.t_s
        m.request = "dock" if k == 10 else ("undock" if 8.0 <= t < 8.1 else "")
        m.latched = 5.0 <= t < 7.9
        stream.append({f: (v.copy() if isinstance(v, np.ndarray) else v)
                       for f in Measurement.__slots__ for v in (getattr(m, f),)})
        plant.step(ctl.tick(m).valve_v)
    if ctl.machine.phase.name != "PREPARATION":
        raise SystemExit(f"tick benchmark: the recorded run ended in {ctl.machine.phase.name}, not back home")
    path.write_bytes(pickle.dumps(stream))
    return len(stream)


def probe(stream_path: str, cycles: int) -> dict:
    """Every figure of one side (this interpreter's ``umbilical_design``), as a dict."""
    import gc
    import tracemalloc

    import numpy as np

    from umbilical_design.runtime import Controller, Measurement

    load_gainfile = _gainfile_loader()
    import umbilical_design
    root = Path(umbilical_design.__file__).resolve().parent.parent
    gains = load_gainfile(root / "examples" / "gains.toml")
    stream = pickle.loads(Path(stream_path).read_bytes())
    arrays = [k for k, v in stream[0].items() if isinstance(v, np.ndarray)]
    scalars = [k for k, v in stream[0].items() if not isinstance(v, np.ndarray)]
    shifted = ("t_s", "force_t_s", "vision_t_s")

    def feeder(m, cycle_count):
        """Fill ``m`` with each tick of ``cycle_count`` passes in turn (yield after each)."""
        for c in range(cycle_count):
            off = c * RUN_S
            for s in stream:
                for k in arrays:
                    getattr(m, k)[:] = s[k]
                for k in scalars:
                    setattr(m, k, s[k] + off if k in shifted else s[k])
                yield

    out: dict = {"root": str(root)}
    # tick cost, with and without forward kinematics; the refresh ticks
    for fk in (True, False):
        c = _controller(Controller, gains, use_forward_kinematics=fk)
        m = Measurement()
        dec = c.legs.decoupling
        cost, refresh = [], []
        pc = time.perf_counter
        for _ in feeder(m, 1):
            before = dec.pose_at
            t0 = pc()
            c.tick(m)
            dt = pc() - t0
            cost.append(dt)
            if dec.pose_at is not before:
                refresh.append(dt)
        key = "fk" if fk else "no_fk"
        out[key] = _stats(cost)
        out[key + "_refresh"] = _stats(refresh)
        out[key + "_phase"] = c.machine.phase.name
    # bytes per tick
    c = _controller(Controller, gains)
    m = Measurement()
    peak, left = [], []
    tracemalloc.start()
    for _ in feeder(m, 1):
        tracemalloc.reset_peak()
        a = tracemalloc.get_traced_memory()[0]
        c.tick(m)
        b, p = tracemalloc.get_traced_memory()
        peak.append(p - a)
        left.append(b - a)
    tracemalloc.stop()
    out["bytes_peak"] = {"median": statistics.median(peak), "max": max(peak)}
    out["bytes_left"] = {"median": statistics.median(left), "max": max(left), "sum": sum(left)}
    if cycles <= 0:
        return out
    # heap growth over the passes (tracemalloc on): after the first pass, at the end
    gc.collect()
    c = _controller(Controller, gains)
    m = Measurement()
    mem = []
    tracemalloc.start()
    n = 0
    for _ in feeder(m, cycles):
        c.tick(m)
        n += 1
        if n % len(stream) == 0:           # after each pass
            gc.collect()
            mem.append((tracemalloc.get_traced_memory()[0], len(gc.get_objects()), len(c.machine.log),
                        _log_bytes(c.machine.log)))
    tracemalloc.stop()
    half = len(mem) // 2                   # the second half of the passes: the working set's steady state
    out["heap"] = {"ticks": n - len(stream), "growth_bytes": mem[-1][0] - mem[0][0],
                   "tracked_objects_growth": mem[-1][1] - mem[0][1], "phase": c.machine.phase.name,
                   "log_growth": mem[-1][2] - mem[0][2], "log_bytes_growth": mem[-1][3] - mem[0][3],
                   "outside_log_growth_bytes": (mem[-1][0] - mem[0][0]) - (mem[-1][3] - mem[0][3]),
                   "late_ticks": (len(mem) - 1 - half) * len(stream),
                   "late_outside_log_growth_bytes": (mem[-1][0] - mem[half][0]) - (mem[-1][3] - mem[half][3]),
                   "per_pass_bytes": [v[0] - mem[0][0] for v in mem]}
    # GC pauses over the passes (tracemalloc off), the rig's process allocating between ticks:
    # without, then (where the checkout has it) after prepare_realtime
    for frozen in (False, True):
        if frozen and not hasattr(Controller, "prepare_realtime"):
            continue
        gc.unfreeze()
        gc.collect()
        c = _controller(Controller, gains)
        m = Measurement()
        if frozen:
            c.prepare_realtime()
        inside = [False]
        pauses: list[list] = []
        t_start = [0.0]

        def on_gc(phase, info, inside=inside, pauses=pauses, t_start=t_start):
            if phase == "start":
                pauses.append([info["generation"], 0.0, inside[0]])
                t_start[0] = time.perf_counter()
            else:
                pauses[-1][1] = time.perf_counter() - t_start[0]

        telemetry: list = []
        gc.callbacks.append(on_gc)
        try:
            for _ in feeder(m, cycles):
                inside[0] = True
                c.tick(m)
                inside[0] = False
                telemetry.append([m.t_s, c.cmd.phase])   # the rig's own record of each tick
                if len(telemetry) == 1000:              # flushed every 2 s
                    telemetry.clear()
        finally:
            gc.callbacks.remove(on_gc)
        out["gc_frozen" if frozen else "gc"] = {
            "ticks": cycles * len(stream), "collections": len(pauses),
            "inside_tick": sum(1 for p in pauses if p[2]),
            "pause_us": _pause_stats([p[1] for p in pauses]),
            "gen2_pause_us": _pause_stats([p[1] for p in pauses if p[0] == 2]),
            "phase": c.machine.phase.name, "frozen": gc.get_freeze_count()}
    gc.unfreeze()
    return out


def _log_bytes(log) -> int:
    """The phase log's own objects [bytes] (each entry, its attributes' dict, its reason and time):
    a bounded deque (the last 256 transitions), which grows until it is full."""
    total = 0
    for e in log:
        total += sys.getsizeof(e) + sys.getsizeof(getattr(e, "reason", "")) + sys.getsizeof(getattr(e, "t_s", 0.0))
        d = getattr(e, "__dict__", None)
        if d is not None:
            total += sys.getsizeof(d)
    return total


def _gainfile_loader():
    """The tree's ``load_gainfile`` (a baseline from before the layers has it at the package's top)."""
    try:
        from umbilical_design.gainfile.file import load_gainfile
    except ImportError:
        from umbilical_design.gainfile import load_gainfile
    return load_gainfile


def loop(seconds: float, stream_path: Path) -> dict:
    """The tick as a rig's real-time loop runs it: at 500 Hz against absolute deadlines (sleep to
    the next one, tick, repeat), the replayed stream, after ``prepare_realtime``. Per period: the
    wake-up lateness (start - deadline), the tick's cost, and the overruns (a tick that ends past
    the next deadline). Run it the way the rig's process runs, e.g.
    ``taskset -c 3 chrt -f 80 python benchmarks/tick.py --loop 60``."""
    import gc

    import numpy as np

    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.runtime import Controller, Measurement

    gains = load_gainfile(HERE.parent / "examples" / "gains.toml")
    stream = pickle.loads(stream_path.read_bytes())
    c = _controller(Controller, gains)
    m = Measurement()
    frozen = c.prepare_realtime()
    n = int(round(seconds / PERIOD_S))
    late, cost = np.empty(n), np.empty(n)
    overruns = 0
    collections = [0]
    gc.callbacks.append(lambda phase, info: collections.__setitem__(0, collections[0] + (phase == "start")))
    mono, sleep = time.perf_counter, time.sleep
    deadline = mono() + PERIOD_S
    for k in range(n):
        s = stream[k % len(stream)]
        off = (k // len(stream)) * RUN_S
        for key, v in s.items():
            if hasattr(v, "shape"):
                getattr(m, key)[:] = v
            else:
                setattr(m, key, v + off if key in ("t_s", "force_t_s", "vision_t_s") else v)
        now = mono()
        if deadline > now:
            sleep(deadline - now)
        t0 = mono()
        c.tick(m)
        t1 = mono()
        late[k], cost[k] = t0 - deadline, t1 - t0
        deadline += PERIOD_S
        if t1 > deadline:
            overruns += 1
    gc.callbacks.pop()
    try:
        policy = {os.SCHED_FIFO: "SCHED_FIFO", os.SCHED_RR: "SCHED_RR"}.get(os.sched_getscheduler(0), "SCHED_OTHER")
        cpus = sorted(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        policy, cpus = "unknown", []
    return {"seconds": seconds, "ticks": n, "policy": policy, "cpus": cpus, "niceness": os.nice(0),
            "frozen": frozen, "collections": collections[0], "overruns": overruns,
            "wake_late_us": _pause_stats(late.tolist()), "tick_us": _pause_stats(cost.tolist()),
            "phase": c.machine.phase.name, "load": _load()}


def _stats(seconds: list[float]) -> dict:
    import numpy as np

    if not seconds:
        return {"n": 0}
    a = np.array(seconds) * 1e6
    return {"n": len(a), "median_us": float(np.median(a)), "p99_us": float(np.percentile(a, 99)),
            "max_us": float(a.max())}


def _pause_stats(seconds: list[float]) -> dict:
    import numpy as np

    if not seconds:
        return {"n": 0}
    a = np.array(seconds) * 1e6
    return {"n": len(a), "median": float(np.median(a)), "p99": float(np.percentile(a, 99)), "max": float(a.max())}


# (this checkout's probe on both sides: the same measurement code, whatever the baseline's benchmarks hold)
_PROBE = ("import json, sys; sys.path[:0] = [sys.argv[1], sys.argv[4]]; import tick; "
          "print(json.dumps(tick.probe(sys.argv[2], int(sys.argv[3]))))")


def _load() -> str:
    la = os.getloadavg()
    return f"load average {la[0]:.2f} {la[1]:.2f} {la[2]:.2f} on {os.cpu_count()} cores"


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="tick.py", description=__doc__.splitlines()[0])
    ap.add_argument("--against", type=Path, action="append", help="a baseline checkout (repeatable; its "
                    ".venv/bin/python runs it where it has one)")
    ap.add_argument("--ref", action="append", help="a baseline commit, from git archive (repeatable; default main "
                    "when no --against is given)")
    ap.add_argument("--stat", choices=("median", "best"), default="median", help="each figure over the rounds: "
                    "the median (default) or the smallest (on a shared machine, the round nearest an idle one)")
    ap.add_argument("--rounds", type=int, default=3, help="fresh-process rounds per side (default 3)")
    ap.add_argument("--cycles", type=int, default=17, help="passes of the 6000-tick stream for the heap and GC "
                    "figures (default 17: 1.02e5 ticks)")
    ap.add_argument("--json", action="store_true", help="machine-readable output")
    ap.add_argument("--loop", type=float, metavar="SECONDS", help="instead: this checkout's tick in a 500 Hz "
                    "loop against absolute deadlines for SECONDS (the jitter a rig's process sees)")
    args = ap.parse_args(argv[1:])
    if args.loop:
        with tempfile.TemporaryDirectory() as tmp:
            stream = Path(tmp) / "stream.pkl"
            record_stream(stream)
            r = loop(args.loop, stream)
        if args.json:
            print(json.dumps(r))
            return 0
        w, t = r["wake_late_us"], r["tick_us"]
        print(f"500 Hz loop, {r['ticks']} ticks ({r['seconds']:g} s), {r['policy']} on CPUs {r['cpus']}, "
              f"nice {r['niceness']}, {r['load']}, {r['frozen']} objects frozen")
        print(f"wake-up lateness [us]: median {w['median']:.1f}, p99 {w['p99']:.1f}, max {w['max']:.0f}")
        print(f"tick [us]:             median {t['median']:.1f}, p99 {t['p99']:.1f}, max {t['max']:.0f}")
        print(f"overruns (a tick ending past the next deadline): {r['overruns']}; "
              f"garbage collections: {r['collections']}; final phase {r['phase']}")
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        tmp_p = Path(tmp)
        sides = [("this", HERE.parent)]
        for ref in args.ref or ([] if args.against else ["main"]):
            base = tmp_p / f"ref{len(sides)}"
            base.mkdir()
            archive = subprocess.run(["git", "-C", str(HERE.parent), "archive", ref], check=True,
                                     capture_output=True).stdout
            subprocess.run(["tar", "-x", "-C", str(base)], input=archive, check=True)
            sides.append((ref, base))
        sides += [(str(d), d) for d in args.against or []]
        stream = tmp_p / "stream.pkl"
        n = record_stream(stream)
        load_before = _load()
        runs: dict[str, list[dict]] = {name: [] for name, _ in sides}
        env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
        for i in range(args.rounds):
            for name, root in sides:
                cycles = args.cycles if i == 0 else 0        # the heap and GC passes: the first round
                res = subprocess.run([_python(root), "-c", _PROBE, str(root), str(stream), str(cycles),
                                      str(HERE)], capture_output=True, text=True, check=True, cwd=str(root), env=env)
                runs[name].append(json.loads(res.stdout.strip().splitlines()[-1]))
        load_after = _load()
    report = {"stream_ticks": n, "rounds": args.rounds, "cycles": args.cycles, "stat": args.stat,
              "conditions": {"before": load_before, "after": load_after, "python": sys.version.split()[0]},
              "this": runs["this"],
              "baselines": [{"name": name, "python": _python(root), "runs": runs[name]} for name, root in sides[1:]]}
    if args.json:
        print(json.dumps(report))
        return 0
    _print(report)
    return 0


def _python(root: Path) -> str:
    """The interpreter of the checkout at ``root``: its own venv's where it has one (a baseline
    installed with its own dependencies), else this one."""
    own = Path(root) / ".venv" / "bin" / "python"
    return str(own) if own.exists() and Path(root).resolve() != HERE.parent.resolve() else sys.executable


def _med(runs: list[dict], *keys: str, stat: str = "median") -> float:
    """The figure at ``keys`` over the rounds: their median, or (``stat`` 'best') the smallest."""
    vals = []
    for r in runs:
        v = r
        for k in keys:
            v = v.get(k, {}) if isinstance(v, dict) else {}
        if isinstance(v, (int, float)):
            vals.append(float(v))
    if not vals:
        return float("nan")
    return min(vals) if stat == "best" else statistics.median(vals)


def _print(rep: dict) -> None:
    this, bases, stat = rep["this"], rep["baselines"], rep.get("stat", "median")
    names = ", ".join(f"{b['name']} ({b['python']})" for b in bases)
    print(f"tick benchmark: {rep['stream_ticks']} ticks of the docking stream, {rep['rounds']} rounds per side, "
          f"the {'smallest' if stat == 'best' else 'median'} over the rounds; baselines {names}")
    print(f"conditions: {rep['conditions']['before']} (before), {rep['conditions']['after']} (after), "
          f"Python {rep['conditions']['python']}")
    head = "".join(f" {'base ' + str(i + 1):>10} {'ratio':>7}" for i in range(len(bases)))
    print(f"{'figure':58} {'this':>10}{head}  target")
    rows = [
        ("tick with FK, median [us]", ("fk", "median_us"), 25.0),
        ("tick with FK, p99 [us]", ("fk", "p99_us"), 60.0),
        ("tick with FK, max [us]", ("fk", "max_us"), None),
        ("tick with FK, D(q) refresh ticks, median [us]", ("fk_refresh", "median_us"), 60.0),
        ("tick with FK, D(q) refresh ticks, max [us]", ("fk_refresh", "max_us"), None),
        ("tick without FK, median [us]", ("no_fk", "median_us"), None),
        ("tick without FK, p99 [us]", ("no_fk", "p99_us"), None),
        ("tick without FK, D(q) refresh ticks, median [us]", ("no_fk_refresh", "median_us"), 60.0),
        ("bytes allocated per tick (peak above start), median", ("bytes_peak", "median"), None),
        ("bytes allocated per tick (peak above start), max", ("bytes_peak", "max"), None),
        ("bytes a tick leaves allocated, max", ("bytes_left", "max"), None),
        ("heap growth after the first pass [bytes] (tracemalloc)", ("heap", "growth_bytes"), 0),
        ("GC-tracked objects growth after the first pass", ("heap", "tracked_objects_growth"), 0),
        ("  phase transitions logged meanwhile (a deque, 256 kept)", ("heap", "log_growth"), None),
        ("  the growth outside the log's objects [bytes]", ("heap", "outside_log_growth_bytes"), None),
        ("  the same over the second half of the passes [bytes]", ("heap", "late_outside_log_growth_bytes"), 0),
        ("GC collections over the passes (telemetry between ticks)", ("gc", "collections"), None),
        ("GC collections started inside a tick", ("gc", "inside_tick"), 0),
        ("GC pause, median [us]", ("gc", "pause_us", "median"), None),
        ("GC pause, p99 [us]", ("gc", "pause_us", "p99"), None),
        ("GC pause, max [us]", ("gc", "pause_us", "max"), None),
        ("GC gen-2 pause, max [us]", ("gc", "gen2_pause_us", "max"), None),
    ]
    for name, keys, target in rows:
        a = _med(this, *keys, stat=stat)
        line = f"{name:58} {a:10.1f}"
        for base in bases:
            b = _med(base["runs"], *keys, stat=stat)
            ratio = a / b if b not in (0.0,) and b == b and a == a else float("nan")
            line += f" {b:10.1f} {ratio:7.3f}"
        print(f"{line}  {'' if target is None else target}")
    if any("gc_frozen" in r for r in this):
        print("after Controller.prepare_realtime() (this checkout):")
        for name, keys in (("  GC collections", ("gc_frozen", "collections")),
                           ("  GC collections started inside a tick", ("gc_frozen", "inside_tick")),
                           ("  GC pause, median [us]", ("gc_frozen", "pause_us", "median")),
                           ("  GC pause, p99 [us]", ("gc_frozen", "pause_us", "p99")),
                           ("  GC pause, max [us]", ("gc_frozen", "pause_us", "max")),
                           ("  GC gen-2 pause, max [us]", ("gc_frozen", "gen2_pause_us", "max")),
                           ("  objects frozen", ("gc_frozen", "frozen"))):
            print(f"{name:58} {_med(this, *keys, stat=stat):10.1f}")
    every = this + [r for b in bases for r in b["runs"]]
    phases = {r.get("fk_phase") for r in every} | {r.get(k, {}).get("phase") for r in every
                                                   for k in ("heap", "gc", "gc_frozen")}
    print(f"final phases: {sorted(p for p in phases if p)}")


if __name__ == "__main__":
    sys.exit(main(sys.argv))
