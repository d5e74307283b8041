"""The chosen design on its design set: the robustness sweep's cheap evaluations (contact,
adaptive, following: the functions ``robustness --criteria cheap`` runs) on every scenario of
the design set, with the candidate gain file's stored gains; per criterion the worst margin
and the scenario that gives it."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .design_set import DesignSet


@dataclass(frozen=True)
class WorstCase:
    criterion: str
    margin: float
    scenario: str
    failures: int
    scenarios: int

    @property
    def ok(self) -> bool:
        return self.failures == 0

    def text(self) -> str:
        verdict = "holds" if self.ok else f"NOT MET on {self.failures} of {self.scenarios}"
        return f"{self.criterion}: worst margin {self.margin:.4g} ({self.scenario}): {verdict}"

    def to_json(self) -> dict[str, Any]:
        return {"criterion": self.criterion, "worst_margin": self.margin, "worst_scenario": self.scenario,
                "failures": self.failures, "scenarios": self.scenarios, "ok": self.ok}


def design_set_check(gainfile: Any, plant: Any, dispersions: Any, design_set: DesignSet) -> tuple[WorstCase, ...]:
    """Every cheap criterion's worst case over ``design_set`` for ``gainfile``."""
    from ...robustness.context import make_context, select_evaluations
    from ...robustness.evaluate import evaluate_sample

    ctx = make_context(gainfile, plant, dispersions, seed=design_set.seed,
                       evaluations=select_evaluations(("cheap",)))
    names = ctx.criterion_names
    cols = ctx.columns
    worst = {n: (math.inf, "", 0) for n in names}
    for i in range(len(design_set.labels)):
        rec = evaluate_sample(ctx, i, design_set.values[i])
        res = dict(zip(cols, rec.results))
        for n in names:
            m, where, fails = worst[n]
            ok = res[f"{n}.ok"] == 1.0
            margin = res[f"{n}.margin"]
            if not margin >= m:
                m, where = margin, design_set.labels[i]
            worst[n] = (m, where, fails + (0 if ok else 1))
    return tuple(WorstCase(n, *worst[n][:2], worst[n][2], len(design_set.labels)) for n in names)
