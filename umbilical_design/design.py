"""The main job: from a plant to one complete, proven gain file.

Steps (each a library call the single-purpose commands also make):
1. place-poles: three-state gains at the plant's default omega_nc;
2. impedance-check --suggest: per axis the smallest b_d passing the three verdicts over the
   environment range, with the hydraulic servo of step 1 inside the loop, that also follows the
   plant's [following] port motion (issue 14; a stiffer k_d where needed);
3. simulate-adaptive: the paper scenario on the insertion axis at the rig's force-loop rate;
4. assemble the gain file in memory and verify it with check-gains, once (the command then
   writes it atomically, with the plots and data: step 5).

A failing step raises :class:`DesignError` naming the step, and nothing is written.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from .errors import DesignError
from .plant import LoadedPlant

STEPS = ("place-poles", "impedance-check --suggest", "simulate-adaptive", "check-gains",
         "gain file, plots and data")
"""The steps of `design`; the last (writing) is the command's, the others :func:`run_design`'s."""


@dataclass(frozen=True)
class DesignResult:
    """Everything the design produced: the results of each step and the gain file."""

    place: Any
    impedance: Any
    adaptive: Any
    gainfile: Any
    checks: list


def run_design(loaded: LoadedPlant, *, command: str, tool_version: str, created_utc: str | None = None,
               on_step: Callable[[int, str], None] | None = None,
               on_done: Callable[[int, str], None] | None = None) -> DesignResult:
    """Run the whole chain for ``loaded``; returns the (unwritten) gain file and the evidence,
    including the checks of its one verification (``checks``). ``on_step(i, name)`` is called
    as step i starts, ``on_done(i, name)`` as it ends (for progress and timings)."""
    from .gainfile import (adaptive_section_from_run, build_gainfile, hydraulic_section_from_design,
                           impedance_section_from_check)
    from .hydraulic.place import OmegaRequest, run_place_poles
    from .gainfile import following_section_from_check
    from .impedance.check import axes_from_plant
    from .impedance.following import FollowingCase
    from .impedance.following_check import run_following_check
    from .impedance.stability import ServoTF
    from .sim.adaptive_job import SCENARIOS, run_adaptive
    from .verify import verify_gainfile

    plant = loaded.plant

    def step(i: int) -> None:
        if i > 0 and on_done is not None:
            on_done(i - 1, STEPS[i - 1])
        if on_step is not None:
            on_step(i, STEPS[i])

    step(0)
    place = run_place_poles(loaded, OmegaRequest())
    if not place.feasible:
        raise DesignError(f"step 1 ({STEPS[0]}) failed: " + "; ".join(place.design.violations))
    d = place.design
    s = d.servo
    servo = ServoTF.three_state(s.omega_h_rad_s, s.zeta_h, s.k_sh, d.k_df, d.k_vf, d.k_af)

    step(1)
    full = run_following_check(axes_from_plant(plant), servo=servo, servo_mode="both",
                               servo_omega_nc_rad_s=d.omega_nc_rad_s, suggest=True,
                               margin=plant.impedance.suggest_margin, case=FollowingCase.from_plant(plant))
    if not full.ok:
        raise DesignError(f"step 2 ({STEPS[1]}) failed: " + "; ".join(full.failures))
    imp = full.contact

    step(2)
    x = imp.axes[0].spec
    run = run_adaptive(SCENARIOS["paper"], m_d=x.m_d, b_d=x.b_d, k_d=x.k_d, servo=servo,
                       adaptive=plant.adaptive, dt_s=1.0 / plant.rates.force_hz, seed=0,
                       force_noise_n=plant.simulation.force_noise_n,
                       position_noise_m=plant.simulation.position_noise_m)
    if run.metrics.settling_time_s is None:
        raise DesignError(f"step 3 ({STEPS[2]}) failed: the force does not settle within 1 % of f_r = "
                          f"{run.scenario.f_r_n:g} N (final {run.metrics.final_force_n:.4g} N)")

    step(3)
    gf = build_gainfile(loaded, {"hydraulic": hydraulic_section_from_design(d, plant),
                                 "impedance": impedance_section_from_check(imp),
                                 "adaptive": adaptive_section_from_run(run),
                                 "limits": plant.limits, "rates": plant.rates,
                                 "runtime": plant.runtime, "following": following_section_from_check(full)},
                        command=command, tool_version=tool_version, created_utc=created_utc)
    checks = verify_gainfile(gf)
    failed = [c for c in checks if not c.ok]
    if failed:
        raise DesignError(f"step 4 ({STEPS[3]}) failed: " + "; ".join(f"{c.name}: {c.message}" for c in failed))
    if on_done is not None:
        on_done(3, STEPS[3])
    return DesignResult(place=place, impedance=imp, adaptive=run, gainfile=gf, checks=checks)
