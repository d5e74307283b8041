"""The docking proof of a gain file: ``simulate-docking``'s ``inserting`` (paper §5.3) run with the
runtime on the file, bound into its [docking] section (``gainfile_docking``), and checked again.

- :func:`prove_docking`: run the proof of a gain file; the sealed section when every criterion
  holds (``design``'s last proving step, ``simulate-docking --gains FILE --write``).
- :func:`docking_checks`: what ``check-gains --full`` adds above ``verify.docking``'s binding
  (which the gate and the runtime's activation both check, the stored scenario and sensors
  included): the run again from the file, compared field by field (:data:`RERUN_REL`,
  :data:`RERUN_ABS`).

The proof always runs what the file and the tool define: the scenario by name
(``verify.docking_scenarios.SCENARIOS``) fitted to the file's plant (:func:`proof_scenario`: the
port moved into the plant's proven workspace, ``verify.scenario_workspace.fit_scenario`` at its
default margin; the [docking] section's scenario digest is the fitted scenario's), the sensors
of the file's [plant] copy
(``SensorSettings.for_plant``, the force plate), the seed (:data:`PROOF_SEED`), the chambered
world at its default integration (``sim.world.WorldSettings``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields, replace

from ..core.errors import GainFileError
from ..gainfile.file import GainFile
from ..gainfile.docking import DockingSection
from .docking_section import docking_section_from_run
from ..verify.checks import Check
from ..verify.docking import PROOF_SCENARIO, proof_scenario, scenario_sha256, sensors_sha256, stored_scenario
from .docking_result import Criterion, DockingRun
from ..verify.docking_scenarios import DockingScenario
from .sensors import SensorSettings
from .docking_job import run_docking, runtime_for_run
from .world import WorldSettings

__all__ = ["DockingProof", "PROOF_SCENARIO", "PROOF_SEED", "RERUN_ABS", "RERUN_REL", "docking_checks",
           "proof_scenario", "prove_docking", "rerun_check", "scenario_sha256", "sensors_sha256",
           "with_docking_rerun"]

PROOF_SEED = 0
"""The sensors' seed of the proof (any seed gives one run; this one is the file's)."""

RERUN_REL = 1e-6
RERUN_ABS = 1e-9
"""``check-gains --full``: each stored number must agree with the re-run's within RERUN_REL
relative or RERUN_ABS absolute (SI: 1 nm, 1 nN, 1 ns); strings (the phases to the microsecond,
the criteria) and flags exactly. On the machine that wrote the file the run is deterministic
and agrees exactly (the report says which); the tolerance absorbs only a different floating-point
library's last bits, never a different run (a phase one tick later differs in ``phases``)."""


@dataclass(frozen=True)
class DockingProof:
    """A proof run: the run, and its sealed section (None when a criterion failed)."""

    run: DockingRun
    section: DockingSection | None

    @property
    def ok(self) -> bool:
        return self.section is not None

    @property
    def failed(self) -> list[Criterion]:
        return [c for c in self.run.criteria() if not c.ok]

    def failure_text(self) -> str:
        """The failed criteria, named with their values and limits."""
        return "; ".join(self.run.failure_text(c) for c in self.failed)


def prove_docking(gf: GainFile, *, scenario: DockingScenario | None = None, seed: int = PROOF_SEED,
                  progress: Callable[[int], None] | None = None, controller=None, plant=None) -> DockingProof:
    """Run the docking proof of ``gf`` (its [docking] section, if any, is not used).

    ``scenario``: default :func:`proof_scenario` of the file's plant (``SCENARIOS[PROOF_SCENARIO]``,
    looked up at the call, fitted to the plant's proven workspace). ``controller``:
    one already built from ``gf`` (default: ``sim.docking_job.runtime_for_run``, the runtime on
    the file without its proof, activated against ``plant``, which refuses a file that fails any
    other check-gains criterion: :class:`GainFileError`). ``plant``: the plant the runtime is
    activated against (a plant file's path, a ``LoadedPlant`` or a ``Plant``: ``runtime.trust``);
    default: the file's own ``[plant]``, the plant the proof simulates.
    """
    fit = proof_scenario(gf.plant) if scenario is None else None
    sc = fit.fitted if fit is not None else scenario
    sensors = SensorSettings.for_plant(gf.plant)
    ctl = (runtime_for_run(gf, plant=plant, force_sensor=sensors.force_reads)
           if controller is None else controller)
    run = run_docking(gf, sc, plant=gf.plant, sensors=sensors, seed=seed, world="world", progress=progress,
                      controller=ctl)
    if fit is not None:
        run = replace(run, scenario_fit=fit)
    if not run.ok:
        return DockingProof(run=run, section=None)
    try:
        section = docking_section_from_run(run, gf, scenario_sha256=scenario_sha256(sc),
                                           sensors_sha256=sensors_sha256(sensors),
                                           world_substeps=WorldSettings().substeps, force_sensor=sensors.force_reads)
    except GainFileError:        # a passing run with no figure to bind (never converged: not a pass)
        return DockingProof(run=run, section=None)
    return DockingProof(run=run, section=section)


def docking_checks(gf: GainFile, *, full: bool) -> tuple[list[Check], dict]:
    """``check-gains --full``'s re-run of ``gf``'s docking proof (``full`` False: none) and the
    status the report prints: ``{"present", "re_run", "status"}``. The binding, the scenario and
    the sensors are ``verify.docking``'s (every check-gains run and the runtime's activation)."""
    d = gf.docking
    if d is None:
        from ..verify.docking import NOT_PROVEN

        return [], {"present": False, "re_run": False, "status": NOT_PROVEN}
    if not full:
        return [], {"present": True, "re_run": False, "status": "bound, not re-run (use --full)"}
    sc, _ = stored_scenario(gf)
    check = _rerun_check(gf, d, sc)
    return [check], {"present": True, "re_run": True, "status": "bound and re-run (--full): " + check.message}


def with_docking_rerun(report):
    """``report`` (a ``verify.CheckReport``) with ``check-gains --full``'s re-run of each readable
    file's docking proof (:func:`docking_checks`); a file without one already fails
    ``docking.proven``."""
    from ..gainfile.file import load_gainfile

    files = []
    for f in report.files:
        if f.error is not None:
            files.append(f)
            continue
        try:
            gf = load_gainfile(f.path)
        except GainFileError:           # (changed since it was checked: the report already holds it)
            files.append(f)
            continue
        if gf.docking is None:
            files.append(f)
            continue
        extra, status = docking_checks(gf, full=True)
        files.append(replace(f, checks=f.checks + tuple(extra), docking=status))
    return replace(report, files=tuple(files))


def _rerun_check(gf: GainFile, d: DockingSection, sc: DockingScenario | None) -> Check:
    if sc is None:
        return Check("docking.rerun", False, d.scenario, "a scenario of this tool", "cannot re-run: no such scenario")
    try:
        proof = prove_docking(gf, scenario=sc, seed=d.seed)     # (sc: fitted to the file's plant, as design ran it)
    except GainFileError as exc:
        return Check("docking.rerun", False, "refused", "the runtime runs the file",
                     f"cannot re-run: the runtime refuses the file ({exc})")
    return rerun_check(d, proof)


def rerun_check(d: DockingSection, proof: DockingProof) -> Check:
    """``docking.rerun`` of a finished re-run ``proof`` (of the stored scenario and seed) against
    the stored section ``d``: every field within :data:`RERUN_REL` / :data:`RERUN_ABS`."""
    if proof.section is None:
        return Check("docking.rerun", False, proof.failure_text(), "every criterion holds",
                     f"the re-run FAILS: {proof.failure_text()}")
    diffs, exact = _compare(d, proof.section)
    if diffs:
        return Check("docking.rerun", False, diffs[0][1], diffs[0][2],
                     f"the re-run DIFFERS from the stored result: {diffs[0][0]} stored {diffs[0][1]!r}, re-run "
                     f"{diffs[0][2]!r} ({len(diffs)} field(s) differ)")
    how = "exactly" if exact else f"within {RERUN_REL:g} relative / {RERUN_ABS:g} absolute"
    return Check("docking.rerun", True, len(fields(d)), len(fields(d)),
                 f"the re-run reproduces the stored result {how} ({proof.run.data.shape[0] / proof.run.servo_hz:g} s "
                 f"simulated in {proof.run.wall_s:.2f} s)")


def _compare(stored: DockingSection, again: DockingSection) -> tuple[list[tuple[str, object, object]], bool]:
    """Fields that differ beyond the tolerance (name, stored, re-run), and whether all are identical.
    The digests of the inputs and the seal are not compared: the binding checks them."""
    skip = {"result_sha256"}
    diffs, exact = [], True
    for f in fields(stored):
        if f.name in skip:
            continue
        a, b = getattr(stored, f.name), getattr(again, f.name)
        if a == b:
            continue
        exact = False
        if isinstance(a, (bool, str, int)) and not isinstance(a, float):
            diffs.append((f.name, a, b))
        elif isinstance(a, tuple):
            if any(not _close(x, y) for x, y in zip(a, b)):
                diffs.append((f.name, a, b))
        elif not _close(a, b):
            diffs.append((f.name, a, b))
    return diffs, exact


def _close(a: float, b: float) -> bool:
    return math.isfinite(a) and math.isfinite(b) and abs(a - b) <= max(RERUN_REL * max(abs(a), abs(b)), RERUN_ABS)
