"""The main job: from a plant to one complete, proven gain file.

Steps (each a library call the single-purpose commands also make):
1. place-poles: three-state gains at the plant's omega_nc, backed off to the widest the rig
   delivers when the request breaks one of place-poles' limits or the coupled proof
   (``design_robust.rig``: else the refusal names the binding criterion and its relief);
2. impedance-check --suggest: per axis the smallest b_d passing the three verdicts over the
   environment range, with the hydraulic servo of step 1 inside the loop, that also follows the
   plant's [following] port motion (a stiffer k_d where needed); and the engaged (latched)
   admittance's verdicts on the declared range and the rig's own mount (``design_robust.latched``);
3. simulate-adaptive: the paper scenario on the insertion axis at the rig's force-loop rate;
4. assemble the gain file in memory and verify it with check-gains, once;
5. simulate-docking --scenario inserting (paper §5.3, the runtime on the file just verified, in
   the docking world): the last proving step, on by default (``prove_docking``); its result is
   bound into the file's [docking] section (``sim.docking_proof``, ``gainfile_docking``), and a
   failed criterion fails the design (the command then writes the file atomically, with the
   plots and data: step 6). Without it (``prove_docking=False``, ``design --no-prove-docking``)
   the file has no [docking] section, says so in its header, and check-gains fails it until
   ``simulate-docking --gains FILE --write``.

A failing step raises :class:`DesignError` naming the step, and nothing is written.

A step is a function of the :class:`DesignResult` so far returning it with its own fields
filled (:data:`PIPELINE`); a new step is one more function and one more entry there (and its
name in :data:`STEPS`, before the command's writing step).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Callable

from ..core.errors import DesignError
from ..plant.file import LoadedPlant


@dataclass(frozen=True)
class DesignResult:
    """Everything the design produced: the results of each step and the gain file. While the
    steps run (``run_design``'s ``on_result``), the fields of the steps not yet run are None."""

    loaded: Any = None
    place: Any = None
    omega: Any = None          # design_robust.omega.OmegaChoice of step 1: omega_nc and the criterion bounding it
    servo: Any = None          # impedance.stability.ServoTF of step 1's design: the servo of steps 2 and 3
    impedance: Any = None
    following: Any = None      # impedance.following_check's result of step 2 (contact and following)
    adaptive: Any = None
    adaptive_choice: Any = None  # design_robust.adaptive.AdaptiveChoice of step 3 (robust design only)
    gainfile: Any = None
    checks: list | None = None
    docking: Any = None        # sim.docking_proof.DockingProof of step 5 (None: not run, --no-prove-docking)


def _place_poles(r: DesignResult, ctx: dict[str, Any]) -> DesignResult:
    from ..design.impedance.stability import ServoTF

    choices = ctx.get("choices")
    if choices is not None:
        omega = choices.omega
    else:
        from .design_robust.rig import rig_omega

        omega = rig_omega(r.loaded)     # the request, or backed off to what the rig delivers; or the refusal
    place = omega.place
    if not place.feasible:
        raise DesignError(f"step 1 ({STEPS[0]}) failed: " + "; ".join(place.design.violations))
    d = place.design
    s = d.servo
    return replace(r, place=place, omega=omega,
                   servo=ServoTF.three_state(s.omega_h_rad_s, s.zeta_h, s.k_sh, d.k_df, d.k_vf, d.k_af))



def _impedance_check(r: DesignResult, ctx: dict[str, Any]) -> DesignResult:
    from ..design.impedance.check import axes_from_plant
    from ..design.impedance.following import FollowingCase
    from ..design.impedance.following_check import run_following_check

    plant = r.loaded.plant
    choices = ctx.get("choices")
    case = FollowingCase.from_plant(plant)
    axes = axes_from_plant(plant)
    design_axes, design_case = (axes, case) if choices is None else (choices.axes(axes), choices.case(case))
    full = run_following_check(design_axes, servo=r.servo, servo_mode="both",
                               servo_omega_nc_rad_s=r.place.design.omega_nc_rad_s, suggest=True,
                               margin=plant.impedance.suggest_margin, case=design_case)
    if full.ok and choices is not None:
        # designed for the worst case; the stored following proof is the plant's own case
        # (check-gains holds its inputs to the plant file), which the design meets a fortiori
        full = run_following_check(tuple(s.spec for s in full.suggestions), servo=r.servo, servo_mode="both",
                                   servo_omega_nc_rad_s=r.place.design.omega_nc_rad_s, suggest=False,
                                   margin=plant.impedance.suggest_margin, case=case)
        full = replace(full, contact=replace(full.contact, suggested=True))
    if not full.ok:
        raise DesignError(f"step 2 ({STEPS[1]}) failed: " + "; ".join(full.failures))
    if plant.compliance.enabled:
        # the engaged admittance through step 1's servo, on the declared range and the rig's own
        # mount (the docking proof's world): a cheap verdict the proof would otherwise find as a
        # runaway contact force
        from .design_robust.latched import latched_failure

        why = latched_failure(r.loaded, r.servo)
        if why is not None:
            raise DesignError(f"step 2 ({STEPS[1]}) failed: {why}")
    return replace(r, impedance=full.contact, following=full)


def _simulate_adaptive(r: DesignResult, ctx: dict[str, Any]) -> DesignResult:
    from ..design.single_axis.adaptive_job import SCENARIOS, run_adaptive

    plant = r.loaded.plant
    x = r.impedance.axes[0].spec

    def run_with(params):
        return run_adaptive(SCENARIOS["paper"], m_d=x.m_d, b_d=x.b_d, k_d=x.k_d, servo=r.servo,
                            adaptive=params, dt_s=1.0 / plant.rates.force_hz, seed=0,
                            force_noise_n=plant.sensors.force_noise_n,
                            position_noise_m=plant.sensors.lvdt_noise_m)

    run = run_with(plant.adaptive)
    choices = ctx.get("choices")
    if choices is not None and run.metrics.settling_time_s is not None:
        # robust: gamma1, gamma2 chosen for the design set, the paper scenario still proving them
        from ..design.servo.section import hydraulic_section_from_design
        from .design_robust.adaptive import choose_adaptive

        pick = choose_adaptive(r.loaded, choices.dispersions, choices.design_set, run,
                               hydraulic_section_from_design(r.place.design, plant,
                                                             observer_pole=choices.observer_pole))
        if not pick.kept_plant:
            run = run_with(pick.params)
        r = replace(r, adaptive_choice=pick)
    if run.metrics.settling_time_s is None:
        raise DesignError(f"step 3 ({STEPS[2]}) failed: the force does not settle within 1 % of f_r = "
                          f"{run.scenario.f_r_n:g} N (final {run.metrics.final_force_n:.4g} N)")
    return replace(r, adaptive=run)



def _check_gains(r: DesignResult, ctx: dict[str, Any]) -> DesignResult:
    from ..design.impedance.section import following_section_from_check, impedance_section_from_check
    from ..design.servo.section import hydraulic_section_from_design
    from ..design.single_axis.section import adaptive_section_from_run
    from ..gainfile.file import build_gainfile
    from ..verify import verify_gainfile

    plant = r.loaded.plant
    choices = ctx.get("choices")
    pole = None if choices is None else choices.observer_pole       # None: the plant's [runtime] starting value
    gf = build_gainfile(r.loaded, {"hydraulic": hydraulic_section_from_design(r.place.design, plant,
                                                                             observer_pole=pole),
                                   "impedance": impedance_section_from_check(r.impedance),
                                   "adaptive": adaptive_section_from_run(r.adaptive),
                                   "limits": plant.limits, "rates": plant.rates,
                                   "runtime": plant.runtime, "following": following_section_from_check(r.following)},
                        command=ctx["command"], tool_version=ctx["tool_version"], created_utc=ctx["created_utc"])
    checks = verify_gainfile(gf, require_docking=False)      # (the docking proof is the next step)
    failed = [c for c in checks if not c.ok]
    if failed:
        more = f"; {len(failed) - 1} more failed: " + ", ".join(c.name for c in failed[1:]) if len(failed) > 1 else ""
        raise DesignError(f"step 4 ({STEPS[3]}) failed: {failed[0].name}: {failed[0].message}{more}")
    return replace(r, gainfile=gf, checks=checks)


def _simulate_docking(r: DesignResult, ctx: dict[str, Any]) -> DesignResult:
    from ..gainfile.file import build_gainfile
    from ..sim.docking_proof import PROOF_SCENARIO, prove_docking
    from ..verify.checks import Checks
    from ..verify.docking import verify_docking

    if not ctx["prove_docking"]:
        return r
    rep = ctx.get("progress")
    servo_hz = r.gainfile.rates.servo_hz
    proof = prove_docking(r.gainfile, plant=r.loaded,      # (the runtime activated against the plant designed for)
                          progress=None if rep is None else (lambda n: rep.update(n / servo_hz)))
    if not proof.ok:
        raise DesignError(f"step 5 ({STEPS[4]}) failed: {proof.failure_text()}; no relief computed (a "
                          f"sensitivity re-runs the whole design and the proof per parameter); no gain file written (to see the "
                          f"run: design --no-prove-docking --gains FILE, then simulate-docking --gains FILE "
                          f"--scenario {PROOF_SCENARIO} --fit-workspace --out DIR)")
    gf = build_gainfile(r.loaded, {**r.gainfile.sections, "docking": proof.section}, command=ctx["command"],
                        tool_version=ctx["tool_version"], created_utc=ctx["created_utc"])
    c = Checks()
    verify_docking(gf, c, require=True)          # the binding, as check-gains and the runtime will check it
    checks = [*r.checks, *c.items]
    failed = [x for x in checks if not x.ok]
    if failed:              # (a binding that fails at once is a bug: said, never written)
        raise DesignError(f"step 5 ({STEPS[4]}) failed: " + "; ".join(f"{x.name}: {x.message}" for x in failed))
    return replace(r, gainfile=gf, checks=checks, docking=proof)


PIPELINE: tuple[tuple[str, Callable[[DesignResult, dict[str, Any]], DesignResult]], ...] = (
    ("place-poles", _place_poles),
    ("impedance-check --suggest", _impedance_check),
    ("simulate-adaptive", _simulate_adaptive),
    ("check-gains", _check_gains),
    ("simulate-docking --scenario inserting", _simulate_docking),
)
"""The steps :func:`run_design` runs, in order: (name, function of the result so far)."""

STEPS = tuple(name for name, _ in PIPELINE) + ("gain file, plots and data",)
"""The steps of `design`; the last (writing) is the command's, the others :func:`run_design`'s."""


def run_design(loaded: LoadedPlant, *, command: str, tool_version: str, created_utc: str | None = None,
               prove_docking: bool = True, choices: Any = None,
               on_step: Callable[[int, str], None] | None = None,
               on_done: Callable[[int, str], None] | None = None,
               on_result: Callable[[int, DesignResult], None] | None = None,
               progress: Any = None) -> DesignResult:
    """Run the whole chain for ``loaded``; returns the (unwritten) gain file and the evidence,
    including the checks of its one verification (``checks``). ``on_step(i, name)`` is called
    as step i starts, ``on_done(i, name)`` as it ends (for progress and timings), and
    ``on_result(i, result)`` with the result so far once step i has passed (for work that
    needs only that much: the command starts drawing its figures there). ``prove_docking``
    False: step 5 (the docking proof) is skipped: the file has no [docking] section.
    ``choices`` (``design_robust.choices.RobustChoices``): step 1 takes its place-poles result
    (omega_nc chosen for the rig and the design set) and step 2 designs each axis for its
    contact-stiffness range and following case, and step 3 chooses the adaptive gains for the
    design set (``design_robust.adaptive``); None: the plant file's request, as stated.
    ``progress`` (a ``core.progress.Progress``, started on each step by the caller's
    ``on_step``): step 5's docking simulation reports the seconds it has simulated to it."""
    from ..gainfile.file import utc_now

    ctx = {"command": command, "tool_version": tool_version, "created_utc": created_utc or utc_now(),
           "prove_docking": prove_docking, "choices": choices, "progress": progress}
    result = DesignResult(loaded=loaded)
    for i, (name, step) in enumerate(PIPELINE):
        if on_step is not None:
            on_step(i, name)
        result = step(result, ctx)
        if on_done is not None:
            on_done(i, name)
        if on_result is not None:
            on_result(i, result)
    return result
