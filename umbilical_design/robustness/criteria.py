"""What a sample is judged by: a registry of evaluations, each deciding a few named criteria.

An :class:`Evaluation` runs once per sample on its :class:`~.truth.Truth` and returns one
:class:`Outcome` per criterion it decides: pass/fail, a margin (>= 0 on the passing side, in the
criterion's unit; what the histograms show) and a few named figures. Adding a criterion is one
:func:`register` call (``following`` and ``docking`` in :mod:`.hooks` are registered that way,
and say "not available" when the module they call is absent).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Outcome:
    """One criterion's verdict on one sample."""

    ok: bool
    margin: float
    metrics: dict[str, float] = field(default_factory=dict)

    @classmethod
    def judge(cls, margin: float, metrics: dict[str, float] | None = None) -> "Outcome":
        """Pass when the margin is finite and >= 0 (a non-finite result is a failure)."""
        m = float(margin)
        return cls(ok=bool(math.isfinite(m) and m >= 0.0) or m == math.inf, margin=m, metrics=metrics or {})


@dataclass(frozen=True)
class Criterion:
    """A named criterion: its margin's unit and what passing means.

    ``margin_decides``: the verdict is exactly ``margin >= 0`` (as :meth:`Outcome.judge`
    decides it), so a resumed row whose ``ok`` disagrees with its margin either way is refused;
    otherwise only a pass with a negative or NaN margin is (the verdict may weigh more than the
    margin).
    """

    name: str
    margin_unit: str
    doc: str
    metrics: tuple[str, ...] = ()
    margin_decides: bool = False


@dataclass(frozen=True)
class Evaluation:
    """A per-sample evaluation deciding ``criteria``.

    ``run(context, truth) -> {criterion name: Outcome}``; ``available() -> None`` when it can
    run, else the reason it cannot (a missing module); ``cheap``: milliseconds per sample (the
    coupled loop over the workspace grid is the one that is not); ``default``: run without
    being asked for.
    """

    name: str
    criteria: tuple[Criterion, ...]
    run: Callable[[Any, Any], dict[str, Outcome]]
    cheap: bool
    default: bool = True
    available: Callable[[], str | None] = lambda: None
    doc: str = ""


REGISTRY: dict[str, Evaluation] = {}
"""Every registered evaluation by name, in registration order."""


def register(evaluation: Evaluation) -> Evaluation:
    """Add ``evaluation`` to :data:`REGISTRY` (a name registered twice is a programming error)."""
    if evaluation.name in REGISTRY:
        raise ValueError(f"evaluation {evaluation.name!r} registered twice")
    REGISTRY[evaluation.name] = evaluation
    return evaluation


def registry() -> dict[str, Evaluation]:
    """:data:`REGISTRY` with the built-in evaluations loaded."""
    from . import evaluations, hooks  # noqa: F401 - they register themselves

    return REGISTRY


def margin_unit(name: str) -> str:
    """The SI unit of criterion ``name``'s margin ("1" for a name no evaluation declares)."""
    for ev in registry().values():
        for c in ev.criteria:
            if c.name == name:
                return c.margin_unit
    return "1"


def columns(evaluations: tuple[Evaluation, ...]) -> list[str]:
    """The result columns of these evaluations: per criterion ``NAME.ok``, ``NAME.margin`` and
    its figures ``NAME.FIGURE``."""
    out = []
    for ev in evaluations:
        for c in ev.criteria:
            out += [f"{c.name}.ok", f"{c.name}.margin", *(f"{c.name}.{m}" for m in c.metrics)]
    return out


__all__ = ["Criterion", "Evaluation", "Outcome", "REGISTRY", "columns", "margin_unit", "register", "registry"]
