"""The certificate's closed-loop evaluation: on each sample, the docking simulation of
``inserting`` (fitted to the design's proven workspace, as the docking proof runs it) and of
``following`` (latched following at section 5.2's speeds), each with the runtime on the stored
gains, the sample's truth, its sensors' noise and vision latency and its own noise seed
(:func:`.hooks.dispersed_docking_run`, the robustness sweep's ``--docking`` adapter).

Criterion ``closed_loop.SCENARIO`` passes when every criterion of the run holds; its margin is
minus the number that failed. Its figures say which ones failed (``fail.NAME``: 1 failed, 0
held, NaN not judged in that run), the peak contact force, and the simulated, wall and CPU
time (the simulation's real-time factor; the CPU time is the process's, which on a loaded
machine the wall time is not).

This evaluation is not in the sweep's registry (``robustness`` keeps its own ``--docking``);
``certify`` passes it to :func:`.context.make_context` itself.
"""

from __future__ import annotations

import math
import time

from .criteria import Criterion, Evaluation, Outcome

SCENARIOS: tuple[tuple[str, bool], ...] = (("inserting", True), ("following", False))
"""The scenarios run on every sample, and whether each is fitted to the proven workspace
(``following`` starts on the axis, 125 mm ahead, inside it)."""

RUN_CRITERIA = ("finite", "port_path_within_workspace", "no_safe_stop", "converged", "tracking_error_y_far",
                "tracking_error_y_near", "tracking_error_z_far", "tracking_error_z_near", "pins_captured", "latched",
                "peak_contact_force", "returned_home")
"""The criteria a docking run can judge (``sim.docking_result.DockingRun.criteria``); one
with another name still counts in ``criteria_failed``."""

FIGURES = ("criteria_failed", "peak_contact_force_n", "simulated_s", "wall_s", "cpu_s",
           *(f"fail.{n}" for n in RUN_CRITERIA))


def _hooks():
    """The sweep's docking adapter module, loaded through the registry (which registers the
    built-in evaluations before the hooks: the registry's order does not depend on who came first)."""
    from .criteria import registry

    registry()
    from . import hooks

    return hooks


def _closed_loop(ctx, truth) -> dict[str, Outcome]:
    dispersed_docking_run = _hooks().dispersed_docking_run
    out = {}
    for name, fit in SCENARIOS:
        t0, c0 = time.perf_counter(), time.process_time()
        run = dispersed_docking_run(ctx, truth, name, fit=fit)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        crit = run.criteria()
        failed = sum(1 for c in crit if not c.ok)
        figures = {f"fail.{n}": math.nan for n in RUN_CRITERIA}
        figures.update({f"fail.{c.name}": 0.0 if c.ok else 1.0 for c in crit if c.name in RUN_CRITERIA})
        peak = float(run.contact["peak_n"])
        figures.update(criteria_failed=float(failed), peak_contact_force_n=peak if math.isfinite(peak) else math.nan,
                       simulated_s=len(run.data) / run.servo_hz, wall_s=wall, cpu_s=cpu)
        out[f"closed_loop.{name}"] = Outcome(ok=failed == 0, margin=-float(failed), metrics=figures)
    return out


def _available() -> str | None:
    return _hooks()._docking_available()


CLOSED_LOOP = Evaluation(
    "closed-loop", tuple(Criterion(f"closed_loop.{n}", "1", f"minus the {n} run's failed criteria", FIGURES)
                         for n, _ in SCENARIOS),
    _closed_loop, cheap=False, default=False, available=_available,
    doc="the docking simulation of inserting (fitted) and following on the sample")
"""The closed-loop evaluation (not registered: see the module notes)."""

__all__ = ["CLOSED_LOOP", "FIGURES", "RUN_CRITERIA", "SCENARIOS"]
