"""The [docking] section's binding (``gainfile_docking``): recomputed from the file alone, on
every check-gains run and at the runtime's activation (the same checks: ``verify_gainfile``).
No simulation is run here (it sits layers above): ``check-gains --full`` re-runs it
(``sim.docking_proof``).

- ``docking.proven``: the file has a [docking] section (required by default, by check-gains and
  by the runtime; ``--allow-unproven`` / ``allow_unproven=True`` accept a file without one, and
  the docking simulation runs the runtime on such a file to make the proof);
- ``docking.inputs``: its digests of the [plant] copy and of the other sections are the file's
  (else the result is stale: something changed since, or it was copied from another file);
- ``docking.seal``: its seal is that of its fields (else a figure was edited by hand);
- ``docking.scenario``: the scenario it names, fitted to the file's plant
  (:func:`proof_scenario`), has the digest it stores (else the scenario or the plant's docking
  geometry changed since the run);
- ``docking.sensors``: the sensors the file's plant declares (``SensorSettings.for_plant``)
  have the digest it stores;
- ``docking.criteria``: its figures meet the file's [limits] and the scenario's criteria, and
  agree with what can be recomputed without a run (:func:`figure_problems`).
"""

from __future__ import annotations

import math

from ..core.errors import ParameterError
from ..gainfile.docking import canonical_sha256
from ..gainfile.file import GainFile
from ..gainfile.file import input_digests
from .checks import Checks
from .docking_scenarios import SCENARIOS, DockingScenario
from .scenario_workspace import ScenarioFit, fit_scenario
from .sensor_settings import SensorSettings

REQUIRED_CRITERIA = ("finite", "no_safe_stop", "returned_home")
"""Criteria every bound run must have met (a docking scenario adds :data:`DOCKING_CRITERIA`)."""

DOCKING_CRITERIA = ("pins_captured", "latched", "peak_contact_force")
"""What docking needs: the pins captured by the chamfers, latched, the contact force within the
scenario's limit. §5.3's tracking thresholds are the runtime's gate on the approach's advance,
not a criterion of the run (the stored tracking errors are figures)."""

PROOF_STEP = "umbilical-design simulate-docking --gains FILE --write"

PROOF_SCENARIO = "inserting"
"""The scenario a gain file is proven on (``sim.docking_proof.PROOF_SCENARIO``, the same name)."""

NOT_PROVEN = (f"not proven: no [docking] section (the docking proof); `{PROOF_STEP}` makes it "
              "(`umbilical-design design` runs it by default)")
"""The message of a file without its docking proof, at the gate and at the runtime's activation."""

PEAK_FORCE_REL = 1e-9
"""The stored peak contact force is the magnitude of the stored peak wrench's force (both written
from one sample, each float to its last digit): they agree to this relative tolerance, a few
rounding errors of a three-term norm; an edit of one of them does not."""

TIME_ROUNDING_S = 0.5e-6 + 1e-12
"""A stored time (the phases', written to the microsecond; the convergence's and the simulated
time, written in full) is a whole number of servo ticks to within half a microsecond, the
rounding of the phases' text (plus a picosecond of the float's own rounding)."""


def proof_scenario(plant, name: str = PROOF_SCENARIO) -> ScenarioFit:
    """The proof's scenario on ``plant``: ``SCENARIOS[name]`` fitted to its proven workspace
    (:func:`~umbilical_design.verify.scenario_workspace.fit_scenario`, default margin). Where an axis
    cannot be fitted (``fit.fits`` False) the scenario is left there as it was, and the run's
    ``port_path_within_workspace`` criterion fails: the proof cannot pass on that rig."""
    return fit_scenario(plant, SCENARIOS[name])


def scenario_sha256(scenario: DockingScenario) -> str:
    """The digest of a scenario's whole definition (every field)."""
    return canonical_sha256(scenario)


def sensors_sha256(settings: SensorSettings) -> str:
    """The digest of the sensor settings simulated (every field)."""
    return canonical_sha256(settings)


def stored_scenario(gf: GainFile) -> tuple[DockingScenario | None, str]:
    """The scenario ``gf``'s [docking] names, fitted to the file's plant as the proof runs it, or
    None with the reason (no such scenario; the plant leaves it no fit)."""
    name = gf.docking.scenario
    if name not in SCENARIOS:
        return None, f"this tool has no scenario {name!r}"
    try:
        return proof_scenario(gf.plant, name).fitted, ""
    except ParameterError as exc:
        return None, f"the scenario {name!r} cannot be fitted to the file's plant ({exc})"


ALLOWED_UNPROVEN = ("NOT proven: no [docking] section; accepted with --allow-unproven (the runtime refuses it "
                    "unless allow_unproven=True); `" + PROOF_STEP + "` makes the proof")
NOT_REQUIRED = "not required (--no-coupled: the per-leg criteria only)"


def docking_status(gf: GainFile, checks, *, required: bool, coupled: bool = True) -> dict:
    """The docking line of a check-gains report (``{"present", "re_run", "status"}``): the proof
    bound (not re-run: ``--full``), or why a file without one passes or fails; ``checks``: the
    file's checks (a file that fails others cannot be docked: said)."""
    if gf.docking is not None:
        return {"present": True, "re_run": False, "status": "bound, not re-run (use --full)"}
    if not coupled:
        status = NOT_REQUIRED
    elif not required:
        status = ALLOWED_UNPROVEN
    else:
        others = [c.name for c in checks if not c.ok and not c.name.startswith("docking.")]
        status = (NOT_PROVEN if not others else f"{NOT_PROVEN}; the runtime refuses this file (it fails "
                  f"{', '.join(others)}), so it cannot be docked before those pass")
    return {"present": False, "re_run": False, "status": status}


def verify_docking(gf: GainFile, c: Checks, *, require: bool) -> None:
    """Add the binding checks of ``gf``'s [docking] section to ``c``; ``require``: a file without
    the section fails ``docking.proven`` (the default of the gate and of the runtime's
    activation), else it is left unjudged."""
    d = gf.docking
    if d is None:
        if require:
            c.add("docking.proven", False, None, "[docking]", NOT_PROVEN)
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
    sc, why = stored_scenario(gf)
    same = sc is not None and scenario_sha256(sc) == d.scenario_sha256
    c.add("docking.scenario", same, d.scenario_sha256[:12], scenario_sha256(sc)[:12] if sc else None,
          f"the scenario {d.scenario!r} (fitted to the plant's proven workspace) is this tool's" if same else
          "stale docking result: " + (why if sc is None else f"this tool's scenario {d.scenario!r} fitted to the "
                                       "file's plant is not the one run (the scenario or the plant's docking "
                                       "geometry changed since)") + f"; rerun `{PROOF_STEP}`")
    sensors = sensors_sha256(SensorSettings.for_plant(gf.plant))
    c.add("docking.sensors", sensors == d.sensors_sha256, d.sensors_sha256[:12], sensors[:12],
          "the sensors simulated are the plant's" if sensors == d.sensors_sha256 else
          "stale docking result: the sensors the plant file declares are not those simulated; rerun "
          f"`{PROOF_STEP}`")
    problems = _criteria_problems(gf) + figure_problems(gf, sc)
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


def figure_problems(gf: GainFile, scenario: DockingScenario | None) -> list[str]:
    """What the stored [docking] figures contradict among the numbers recomputed without a run:
    the scenario's duration, mode and force criterion (``scenario``: the stored one fitted to the
    plant, None when unknown), the servo tick every stored time falls on, the phases' order
    and their end, the peak force against the peak wrench, the RMS against the largest error."""
    d = gf.docking
    out: list[str] = []
    if scenario is not None:
        if d.duration_s != scenario.duration_s:
            out.append(f"duration {d.duration_s:g} s, the scenario's {scenario.duration_s:g} s")
        if d.mode != scenario.mode:
            out.append(f"mode {d.mode!r}, the scenario's {scenario.mode!r}")
        if d.force_criterion_n != scenario.force_criterion_n:
            out.append(f"force criterion {d.force_criterion_n:g} N, the scenario's {scenario.force_criterion_n:g} N")
    servo_hz = (gf.rates or gf.plant.rates).servo_hz

    def off(t: float) -> bool:
        return abs(t - round(t * servo_hz) / servo_hz) > TIME_ROUNDING_S

    off_tick = [(what, t) for what, t in (("simulated time", d.simulated_s), ("convergence", d.converged_t_s))
                if off(t)]
    phases, bad = _phases(d.phases)
    if bad:
        out.append(f"phases {bad!r}: not 'phase@time_s; ...'")
    times = [t for _, t in phases]
    off_tick += [(f"phase {name}", t) for name, t in phases if off(t)]
    for what, t in off_tick[:1]:
        out.append(f"{what} {t:g} s is not a whole number of servo ticks of {1e3 / servo_hz:g} ms")
    if any(b < a for a, b in zip(times, times[1:])) or any(not 0.0 <= t <= d.simulated_s for t in times):
        out.append(f"phase times out of order or outside [0, {d.simulated_s:g}] s")
    if phases and phases[-1][0] != d.final_phase:
        out.append(f"final phase {d.final_phase}, the last phase entered {phases[-1][0]}")
    if d.mode == "dock" and d.latched and "following" not in {n for n, _ in phases}:
        out.append("latched without entering following")
    force = math.sqrt(sum(v * v for v in d.peak_contact_wrench[:3]))
    if not abs(force - d.peak_contact_force_n) <= PEAK_FORCE_REL * max(force, d.peak_contact_force_n):
        out.append(f"peak contact force {d.peak_contact_force_n:.6g} N, its stored wrench's force "
                   f"{force:.6g} N")
    for axis, rms, mx in zip("yz", d.tracking_error_rms_m, d.tracking_error_max_m):
        if rms > mx * (1.0 + PEAK_FORCE_REL):
            out.append(f"{axis} error RMS {rms * 1e3:.4g} mm above its largest {mx * 1e3:.4g} mm")
    return out


def _phases(text: str) -> tuple[list[tuple[str, float]], str]:
    """``'phase@t_s; ...'`` as (name, t_s) pairs, and the first entry that does not parse ('')."""
    out = []
    for part in (p.strip() for p in text.split(";")):
        name, _, t = part.partition("@")
        try:
            value = float(t)
        except ValueError:
            return out, part
        if not name or not math.isfinite(value):
            return out, part
        out.append((name, value))
    return out, ""
