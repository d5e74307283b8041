"""Throughput of ``umbilical-design robustness``: samples per second in-process (``--jobs 1``,
the baseline) and on a local Dask cluster of two single-threaded workers, for the cheap
criteria (contact verdicts and the adaptive run) and with the coupled loop over the workspace
grid; the scaling efficiency is rate(2 workers) / (2 x rate(serial)), measured in the same run.
The cluster's start-up is left out of its rate (reported beside it)."""

from __future__ import annotations

from pathlib import Path

HERE = Path(__file__).resolve().parent


def robustness_benchmarks(quick: bool = False) -> list[dict]:
    """Rows of samples per second, serial and on two workers, with their ratio."""
    from umbilical_design.gainfile import load_gainfile
    from umbilical_design.plant import load_plant
    from umbilical_design.robustness.context import make_context, select_evaluations
    from umbilical_design.robustness.dispersions import load_dispersions
    from umbilical_design.robustness.job import SweepRequest, run_sweep

    gf = load_gainfile(HERE.parent / "examples" / "decoupled" / "proven.toml")
    plant = load_plant(HERE.parent / "examples" / "decoupled" / "plant.toml").plant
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
    return rows


def print_rows(rows: list[dict]) -> None:
    """The table ``benchmarks/run.py`` prints."""
    print(f"{'robustness sweep':44}{'samples':>8}{'samples/s':>11}{'batch':>7}{'start-up [s]':>14}"
          f"{'x serial':>10}{'efficiency':>12}")
    for r in rows:
        print(f"{r['name']:44}{r['samples']:8d}{r['samples_per_s']:11.3g}{r['batch_size']:7d}{r['startup_s']:14.2f}"
              f"{r['ratio_to_baseline']:10.2f}{r['scaling_efficiency']:12.2f}")
