"""Evaluations that call the higher-level jobs: the following verdicts
(``impedance.following``) and the ``inserting`` docking scenario (``simulate-docking``).

Each is registered like the built-in ones (:func:`.criteria.register`); ``available()`` names
what is missing when its module is absent, so the sweep says "not available" instead of
passing. The adapters below are the one place that knows those modules' entry points:

- ``following``: ``FollowingCase.from_plant`` of the gain file's plant (the port's speeds and
  the tracker as the runtime has them) with the sample's sway speed on the insertion axis and
  its vision latency, ``follow_axis`` on each axis of the stored impedance over the truth's
  environment range. ``following.contact``: x's least contact force while the port recedes
  minus the estimator's gate [N]; ``following.lag``: the tracking threshold minus the lateral
  lag [m]; ``following.force``: the force budget minus the largest force to follow [N].
- ``docking`` (``--docking``): ``run_docking`` of the ``inserting`` scenario (fitted to the design's
  proven workspace, as the docking proof runs it) with the runtime on
  the stored gains, the truth as the docking world's plant (its legs' Coulomb friction from
  the sample), the sway added along x, the sensors' noise scaled and the vision latency set;
  ``docking.inserting``: every criterion of the run passes (margin: minus the failed count).
"""

from __future__ import annotations

import importlib
import math
from dataclasses import replace

from .criteria import Criterion, Evaluation, Outcome, register

FOLLOWING_MODULE = "umbilical_design.design.impedance.following"
DOCKING_MODULES = ("umbilical_design.sim.docking_job", "umbilical_design.verify.docking_scenarios",
                   "umbilical_design.sim.sensors")


def _module(name: str):
    try:
        return importlib.import_module(name)
    except ImportError:
        return None


def _missing(module: str, names: tuple[str, ...], issue: str) -> str | None:
    mod = _module(module)
    if mod is None:
        return f"{module} ({issue}) is not in this installation"
    lacking = [n for n in names if not hasattr(mod, n)]
    return f"{module} lacks {', '.join(lacking)} ({issue})" if lacking else None


def _following_available() -> str | None:
    return _missing(FOLLOWING_MODULE, ("FollowingCase", "follow_axis"), "following verdicts")


def _following(ctx, truth) -> dict[str, Outcome]:
    from .evaluations import truth_axes

    fol = importlib.import_module(FOLLOWING_MODULE)
    nominal = ctx.gains.plant
    case = fol.FollowingCase.from_plant(nominal)
    speed = list(case.speed)
    speed[0] = max(abs(speed[0]), truth["sway_speed_m_s"])
    case = replace(case, speed=tuple(speed), vision_latency_s=max(case.vision_latency_s, truth["vision_latency_s"]))
    contact, lag, force = math.inf, math.inf, math.inf
    ok = {"contact": True, "lag": True, "force": True}
    for n, spec in enumerate(truth_axes(ctx, truth)):
        a = fol.follow_axis(spec, n, case)
        if n == 0:
            contact = min(contact, a.contact_min_force_n - case.contact_gate_n)
            force = min(force, case.force_budget_n - a.contact_max_force_n)
        elif "following lag" in a.criteria:
            lag = min(lag, case.lag_limit_m - a.lag_m)
            force = min(force, case.force_budget_n - a.force_n)
        for f in a.failures:
            ok["contact" if "contact" in f else ("lag" if "lag" in f else "force")] = False
    return {"following.contact": Outcome(ok=ok["contact"] and contact >= 0, margin=contact),
            "following.lag": Outcome(ok=ok["lag"] and lag >= 0, margin=lag),
            "following.force": Outcome(ok=ok["force"] and force >= 0, margin=force)}


def _docking_available() -> str | None:
    for module, names in zip(DOCKING_MODULES, (("run_docking",), ("SCENARIOS",), ("SensorSettings",))):
        why = _missing(module, names, "simulate-docking")
        if why is not None:
            return why
    return None


def dispersed_docking_run(ctx, truth, scenario: str, *, fit: bool = True):
    """Run docking ``scenario`` (by name; ``fit``: fitted to the design's proven workspace, as the
    docking proof runs it) with the runtime on the stored gains, on the sample's truth (see the
    module notes); returns the ``DockingRun``."""
    job, scen, sens = (importlib.import_module(m) for m in DOCKING_MODULES)
    plant = truth.plant
    if hasattr(plant, "docking"):
        plant = plant.replace(docking=replace(plant.docking, coulomb_friction_n=truth["coulomb_friction_n"]))
    sc = scen.SCENARIOS[scenario]
    if fit:
        sc = importlib.import_module("umbilical_design.verify.scenario_workspace").fit_scenario(ctx.gains.plant, sc).fitted
    sc = replace(sc, sway_amplitude_m=(truth["sway_amplitude_m"], *sc.sway_amplitude_m[1:]),
                 sway_speed_m_s=(truth["sway_speed_m_s"], *sc.sway_speed_m_s[1:]))
    base = sens.SensorSettings.for_plant(plant)
    sensors = replace(base, vision_latency_s=truth["vision_latency_s"],
                      force_noise_n=base.force_noise_n * truth["force_noise_factor"],
                      lvdt_noise_m=base.lvdt_noise_m * truth["position_noise_factor"])
    return job.run_docking(ctx.gains, sc, plant=plant, sensors=sensors, seed=truth.noise_seed)


def _docking(ctx, truth) -> dict[str, Outcome]:
    run = dispersed_docking_run(ctx, truth, "inserting")
    crit = run.criteria()
    failed = sum(1 for c in crit if not c.ok)
    return {"docking.inserting": Outcome(ok=failed == 0, margin=-float(failed),
                                         metrics={"criteria_failed": float(failed)})}


register(Evaluation(
    "following", (Criterion("following.contact", "N", "x: least contact force while the port recedes - the gate"),
                  Criterion("following.lag", "m", "tracking threshold - the lateral following lag"),
                  Criterion("following.force", "N", "force budget - the largest force to follow")),
    _following, cheap=True, available=_following_available, doc="the following verdicts on the swaying port"))
register(Evaluation(
    "docking", (Criterion("docking.inserting", "1", "minus the inserting run's failed criteria",
                          ("criteria_failed",), margin_decides=True),),
    _docking, cheap=False, default=False, available=_docking_available,
    doc="simulate-docking's inserting scenario (--docking)"))
