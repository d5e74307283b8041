"""The sealed gain-file section [docking] of a passing docking run: its figures bound to the
digests of every input it used (``gainfile.docking.DockingSection``)."""

from __future__ import annotations

from ..core.errors import GainFileError
from ..gainfile.docking import DockingSection
from ..gainfile.file import GainFile, input_digests
from .docking_result import DockingRun

__all__ = ["docking_section_from_run", "phases_text"]


def phases_text(run: DockingRun) -> str:
    """``'phase@t_s; ...'`` of the runtime's transitions (t to the microsecond)."""
    return "; ".join(f"{tr.target.name.lower()}@{tr.t_s:.6f}" for tr in run.transitions)


def docking_section_from_run(run: DockingRun, gf: GainFile, *, scenario_sha256: str, sensors_sha256: str,
                             world_substeps: int, force_sensor: str = "plate") -> DockingSection:
    """The sealed [docking] section of a passing ``run`` of ``gf`` (the file without [docking] or
    with an old one: its other sections are what the run used).

    Raises
    ------
    GainFileError
        The run fails a criterion (a failing run is never written), or has no figure to bind
        (it never converged).
    """
    crit = run.criteria()
    failed = [c.name for c in crit if not c.ok]
    if failed:
        raise GainFileError("docking", ", ".join(failed), "the docking run fails these criteria: a failing "
                            "run is never written to a gain file")
    doc = run.to_json(timing=False)
    rms, mx = doc["tracking_error_rms_m"], doc["tracking_error_max_m"]
    if doc["converged_t_s"] is None or rms["y"] is None:
        raise GainFileError("docking", "never converged", "a run with tracking errors after convergence")
    cap, ttd = doc["capture"], doc["time_to_dock_s"]
    docks = run.scenario.mode == "dock"
    if cap["capture_width_m"] is None or docks and (cap["lateral_m"] is None or ttd is None):
        raise GainFileError("docking", "no chamfer entry or no latch", "a docking run whose pins entered the "
                            "chamfers and latched")
    fields_ = dict(
        scenario=run.scenario.name, scenario_sha256=scenario_sha256, mode=run.scenario.mode, duration_s=float(run.scenario.duration_s),
        seed=int(run.seed), world=run.world, world_substeps=int(world_substeps), force_sensor=force_sensor,
        sensors_sha256=sensors_sha256, **input_digests(gf),
        simulated_s=len(run.data) / run.servo_hz, phases=phases_text(run), final_phase=doc["final_phase"],
        converged_t_s=float(doc["converged_t_s"]), latched=bool(doc["latched"]), inserted=bool(doc["inserted"]),
        returned_home=bool(doc["returned_home"]), peak_contact_force_n=float(doc["peak_contact_force_n"]),
        peak_contact_wrench=tuple(float(v) for v in doc["peak_contact_wrench"]),
        force_criterion_n=float(run.scenario.force_criterion_n),
        tracking_error_rms_m=(float(rms["y"]), float(rms["z"])), tracking_error_max_m=(float(mx["y"]), float(mx["z"])),
        gate_hold_s=float(doc["gate_hold_s"]), capture_error_m=float(cap["lateral_m"]) if docks else 0.0,
        capture_width_m=float(cap["capture_width_m"]), time_to_dock_s=float(ttd) if docks else 0.0,
        criteria=", ".join(c.name for c in crit))
    unsealed = DockingSection(**fields_, result_sha256="0" * 64)
    return DockingSection(**fields_, result_sha256=unsealed.seal())
