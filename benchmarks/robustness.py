"""Throughput of ``umbilical-design robustness``: samples per second in-process (``--jobs 1``,
the baseline) and on a local Dask cluster of two single-threaded workers, for the cheap
criteria (contact verdicts and the adaptive run) and with the coupled loop over the workspace
grid; the scaling efficiency is rate(2 workers) / (2 x rate(serial)), measured in the same run.
The cluster's start-up is left out of its rate (reported beside it). On a machine shared with
other work the wall-clock rates measure the CPU share the processes get; the last rows give the
CPU time one sample takes in process and inside a Dask worker (thread CPU time of a batch),
which does not depend on that share."""

from __future__ import annotations

from pathlib import Path

HERE = Path(__file__).resolve().parent


def robustness_benchmarks(quick: bool = False) -> list[dict]:
    """Rows of samples per second, serial and on two workers, with their ratio."""
    from umbilical_design.gainfile.file import load_gainfile
    from umbilical_design.plant.file import load_plant
    from umbilical_design.robustness.context import make_context, select_evaluations
    from umbilical_design.robustness.dispersions import load_dispersions
    from umbilical_design.robustness.job import SweepRequest, run_sweep

    gf = load_gainfile(HERE.parent / "examples" / "gains.toml")
    plant = load_plant(HERE.parent / "examples" / "plant.toml").plant
    disp = load_dispersions()
    rows = []
    for label, names, serial_n, dask_n in (("contact + adaptive", ("contact", "adaptive"), 60 if quick else 200,
                                            120 if quick else 600),
                                           ("coupled + contact + adaptive", ("coupled", "contact", "adaptive"),
                                            4 if quick else 10, 8 if quick else 30)):
        ctx = make_context(gf, plant, disp, seed=0, evaluations=select_evaluations(names))
        ident = {"evaluations": list(names)}
        run_sweep(ctx, SweepRequest(samples=2), identity=ident)            # imports, first call
        serial = run_sweep(ctx, SweepRequest(samples=serial_n), identity=ident).run
        dask = run_sweep(ctx, SweepRequest(samples=dask_n, jobs=2), identity=ident).run
        rows.append({"name": f"{label}, serial (baseline)", "samples": serial.evaluated,
                     "samples_per_s": serial.samples_per_s, "workers": 1, "batch_size": serial.batch_size,
                     "startup_s": 0.0, "ratio_to_baseline": 1.0, "scaling_efficiency": 1.0})
        ratio = dask.samples_per_s / serial.samples_per_s
        rows.append({"name": f"{label}, LocalCluster of 2", "samples": dask.evaluated,
                     "samples_per_s": dask.samples_per_s, "workers": dask.workers, "batch_size": dask.batch_size,
                     "startup_s": dask.startup_s, "ratio_to_baseline": ratio, "scaling_efficiency": ratio / 2.0})
    rows += cpu_per_sample(make_context(gf, plant, disp, seed=0, evaluations=select_evaluations(("cheap",))),
                           50 if quick else 200)
    return rows


def _timed_batch(ctx, indices) -> tuple[float, float]:
    import time

    from umbilical_design.robustness.evaluate import evaluate_batch

    t, c = time.perf_counter(), time.thread_time()
    evaluate_batch(ctx, indices)
    return time.perf_counter() - t, time.thread_time() - c


def cpu_per_sample(ctx, n: int) -> list[dict]:
    """CPU time per sample of the cheap criteria in process and in a worker of a LocalCluster of
    two (both warmed up first)."""
    import logging
    import warnings

    from distributed import Client, LocalCluster

    from umbilical_design.robustness.runners import warm_up

    _timed_batch(ctx, range(5))
    wall, cpu = _timed_batch(ctx, range(5, 5 + n))
    rows = [{"name": "cheap criteria, CPU per sample in process (baseline)", "samples": n, "cpu_ms": cpu / n * 1e3,
             "wall_ms": wall / n * 1e3, "ratio_to_baseline": 1.0}]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)
    try:
        with Client(cluster) as client:
            client.run(warm_up)
            shared = client.scatter(ctx, broadcast=True, hash=False)
            client.gather([client.submit(_timed_batch, shared, list(range(5)), pure=False) for _ in range(2)])
            got = client.gather([client.submit(_timed_batch, shared, list(range(5 + k * n, 5 + (k + 1) * n)),
                                               pure=False) for k in (1, 2)])
    finally:
        cluster.close()
    w_cpu = sum(c for _, c in got) / (2 * n)
    rows.append({"name": "cheap criteria, CPU per sample in a worker (2 at once)", "samples": 2 * n,
                 "cpu_ms": w_cpu * 1e3, "wall_ms": max(w for w, _ in got) / (2 * n) * 1e3,
                 "ratio_to_baseline": w_cpu / (cpu / n)})
    return rows


def print_rows(rows: list[dict]) -> None:
    """The table ``benchmarks/run.py`` prints."""
    print(f"{'robustness sweep':44}{'samples':>8}{'samples/s':>11}{'batch':>7}{'start-up [s]':>14}"
          f"{'x serial':>10}{'efficiency':>12}")
    for r in rows:
        if "cpu_ms" in r:
            print(f"{r['name']:56} {r['cpu_ms']:.3g} ms CPU, {r['wall_ms']:.3g} ms wall a sample, "
                  f"CPU x baseline {r['ratio_to_baseline']:.2f}")
            continue
        print(f"{r['name']:44}{r['samples']:8d}{r['samples_per_s']:11.3g}{r['batch_size']:7d}{r['startup_s']:14.2f}"
              f"{r['ratio_to_baseline']:10.2f}{r['scaling_efficiency']:12.2f}")
