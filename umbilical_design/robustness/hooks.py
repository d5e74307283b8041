"""Evaluations that call modules other issues build: the following verdicts (issue 14,
``impedance.following``) and the ``inserting`` docking scenario (issue 13, ``simulate-docking``).

Each is registered like the built-in ones (:func:`.criteria.register`); ``available()`` says
why it cannot run when its module is absent, so the sweep reports "not available" instead of a
pass. The adapters below are the one place that knows those modules' entry points.
"""

from __future__ import annotations

import importlib

from .criteria import Criterion, Evaluation, Outcome, register

FOLLOWING_MODULE = "umbilical_design.impedance.following"
FOLLOWING_ENTRY = "robustness_outcomes"
DOCKING_MODULE = "umbilical_design.sim.docking_scenarios"
DOCKING_ENTRY = "robustness_outcomes"


def _entry(module: str, entry: str):
    try:
        mod = importlib.import_module(module)
    except ImportError:
        return None
    return getattr(mod, entry, None)


def _why(module: str, entry: str, issue: str) -> str | None:
    if _entry(module, entry) is not None:
        return None
    return f"{module}.{entry} ({issue}) is not in this installation"


def _call(module: str, entry: str, names: tuple[str, ...]):
    def run(ctx, truth) -> dict[str, Outcome]:
        # the entry point returns {criterion name: (ok, margin)} for the stored gains on the truth
        got = _entry(module, entry)(ctx.gains, truth.plant, truth.values, seed=truth.noise_seed)
        return {n: Outcome(ok=bool(got[n][0]), margin=float(got[n][1])) for n in names}
    return run


_FOLLOWING = ("following.ok",)
_DOCKING = ("docking.inserting",)

register(Evaluation(
    "following", (Criterion("following.ok", "1", "the following verdicts of impedance-check (issue 14)"),),
    _call(FOLLOWING_MODULE, FOLLOWING_ENTRY, _FOLLOWING), cheap=True,
    available=lambda: _why(FOLLOWING_MODULE, FOLLOWING_ENTRY, "issue 14's following verdicts"),
    doc="the following verdicts on the swaying port"))
register(Evaluation(
    "docking", (Criterion("docking.inserting", "1", "simulate-docking's 'inserting' scenario passes"),),
    _call(DOCKING_MODULE, DOCKING_ENTRY, _DOCKING), cheap=False, default=False,
    available=lambda: _why(DOCKING_MODULE, DOCKING_ENTRY, "issue 13's simulate-docking"),
    doc="the inserting scenario of simulate-docking (--docking)"))
