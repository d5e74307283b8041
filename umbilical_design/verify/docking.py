"""The [docking] section's binding (``gainfile_docking``): recomputed from the file alone, on
every check-gains run and at the runtime's activation. No simulation is run here (it sits layers
above): ``check-gains --full`` re-runs it (``sim.docking_proof``).

- ``docking.proven``: the file has a [docking] section (required by check-gains, not by the
  runtime, whose docking run makes it);
- ``docking.inputs``: its digests of the [plant] copy and of the other sections are the file's
  (else the result is stale: something changed since, or it was copied from another file);
- ``docking.seal``: its seal is that of its fields (else a figure was edited by hand);
- ``docking.criteria``: its figures meet the file's [limits] and the scenario's criteria.
"""

from __future__ import annotations

from ..gainfile.file import GainFile
from ..gainfile.file import input_digests
from .checks import Checks

REQUIRED_CRITERIA = ("finite", "no_safe_stop", "returned_home")
"""Criteria every bound run must have met (a docking scenario adds :data:`DOCKING_CRITERIA`)."""

DOCKING_CRITERIA = ("pins_captured", "latched", "peak_contact_force")
"""What docking needs: the pins captured by the chamfers, latched, the contact force within the
scenario's limit. §5.3's tracking thresholds are the runtime's gate on the approach's advance,
not a criterion of the run (the stored tracking errors are figures)."""

PROOF_STEP = "umbilical-design simulate-docking --gains FILE --write"

PROOF_SCENARIO = "inserting"
"""The scenario a gain file is proven on (``sim.docking_proof.PROOF_SCENARIO``, the same name)."""


def verify_docking(gf: GainFile, c: Checks, *, require: bool) -> None:
    """Add the binding checks of ``gf``'s [docking] section to ``c``; ``require``: a file without
    the section fails ``docking.proven`` (check-gains' default), else it is left unjudged."""
    d = gf.docking
    if d is None:
        if require:
            c.add("docking.proven", False, None, "[docking]",
                  f"no [docking] section: the file was never docked in simulation; run `{PROOF_STEP}` "
                  "(design runs it by default)")
        return
    c.add("docking.proven", True, d.scenario, "[docking]",
          f"[docking]: {d.scenario}, seed {d.seed}, {d.world} world, {d.force_sensor} sensor")
    digests = input_digests(gf)
    stale = [k for k, v in digests.items() if getattr(d, k) != v]
    what = {"plant_sha256": "the [plant] copy", "sections_sha256": "the design sections"}
    c.add("docking.inputs", not stale, [getattr(d, k)[:12] for k in stale], [digests[k][:12] for k in stale],
          "the docking result is bound to this file's plant and sections" if not stale else
          "stale docking result: " + " and ".join(what[k] for k in stale) + " changed since the run (or the section "
          f"was copied from another file); rerun `{PROOF_STEP}`")
    seal = d.seal()
    c.add("docking.seal", seal == d.result_sha256, d.result_sha256[:12], seal[:12],
          "the docking figures are those the run wrote" if seal == d.result_sha256 else
          "the [docking] figures do not match their seal: edited by hand; rerun the docking "
          f"(`{PROOF_STEP}`)")
    problems = _criteria_problems(gf)
    c.add("docking.criteria", not problems, problems[0] if problems else d.criteria, "every criterion met",
          "the stored docking figures meet the file's limits" if not problems else "; ".join(problems))


def _criteria_problems(gf: GainFile) -> list[str]:
    d, lim = gf.docking, gf.limits
    names = [n.strip() for n in d.criteria.split(",") if n.strip()]
    out = [] if d.scenario == PROOF_SCENARIO else [f"scenario {d.scenario!r}: the proof is {PROOF_SCENARIO!r}"]
    out += [f"criterion {n} missing" for n in REQUIRED_CRITERIA if n not in names]
    if d.mode == "dock":
        out += [f"criterion {n} missing (a docking scenario)" for n in DOCKING_CRITERIA if n not in names]
    if not (d.returned_home and d.final_phase == "preparation"):
        out.append(f"not home at the end (final phase {d.final_phase})")
    if "latched" in names and not (d.latched and d.inserted):
        out.append(f"latched {d.latched}, inserted {d.inserted}")
    if "pins_captured" in names and not d.capture_error_m <= d.capture_width_m:
        out.append(f"the pins' lateral error at chamfer entry {d.capture_error_m * 1e3:.3g} mm over the capture "
                   f"width {d.capture_width_m * 1e3:.3g} mm")
    dk = getattr(gf.plant, "docking", None) if gf.plant is not None else None
    if dk is not None and abs(d.capture_width_m - (dk.hole_clearance_m + dk.chamfer_width_m)) > 1e-12:
        out.append(f"capture width {d.capture_width_m * 1e3:.4g} mm is not the [plant.docking] copy's "
                   f"clearance + chamfer width {(dk.hole_clearance_m + dk.chamfer_width_m) * 1e3:.4g} mm")
    if lim is not None:
        if d.force_criterion_n > lim.contact_force_limit_n:
            out.append(f"force criterion {d.force_criterion_n:g} N above the limit {lim.contact_force_limit_n:g} N")
    if "peak_contact_force" in names and d.peak_contact_force_n > d.force_criterion_n:
        out.append(f"peak contact force {d.peak_contact_force_n:.4g} N over {d.force_criterion_n:g} N")
    if not d.converged_t_s <= d.simulated_s <= d.duration_s + 1e-9:
        out.append(f"times out of order: converged {d.converged_t_s:g} s, simulated {d.simulated_s:g} s "
                   f"of {d.duration_s:g} s")
    if d.mode == "dock" and not d.time_to_dock_s > 0.0:
        out.append(f"time to dock {d.time_to_dock_s:g} s: a docking run latches after its dock request")
    if not (d.time_to_dock_s <= d.simulated_s and d.gate_hold_s <= d.simulated_s):
        out.append(f"times out of order: time to dock {d.time_to_dock_s:g} s, gate held {d.gate_hold_s:g} s, "
                   f"simulated {d.simulated_s:g} s")
    return out
