"""One sample, and a batch of them: the truth drawn from the index, every evaluation run on
it, one small record back (never a trace)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .context import SweepContext
from .sampling import sample_values


@dataclass(frozen=True)
class SampleRecord:
    """What one sample returns: its index, its parameter values (``dispersions.names`` order)
    and one value per result column (:attr:`SweepContext.columns`; ``NAME.ok`` is 1.0 or 0.0)."""

    index: int
    values: tuple[float, ...]
    results: tuple[float, ...]

    def row(self) -> list[float]:
        return [float(self.index), *self.values, *self.results]


def evaluate_sample(ctx: SweepContext, index: int, values=None) -> SampleRecord:
    """Evaluate sample ``index`` (``values``: its parameter values if already drawn)."""
    truth = ctx.truth(index, values)
    out: list[float] = []
    for ev in ctx.evaluations:
        outcomes = ev.run(ctx, truth)
        for c in ev.criteria:
            o = outcomes[c.name]
            out += [1.0 if o.ok else 0.0, float(o.margin)]
            out += [float(o.metrics.get(m, math.nan)) for m in c.metrics]
    return SampleRecord(index=int(index), values=tuple(float(truth.values[n]) for n in ctx.dispersions.names),
                        results=tuple(out))


def evaluate_batch(ctx: SweepContext, indices) -> list[SampleRecord]:
    """Evaluate the samples ``indices`` in order (what one Dask task runs)."""
    idx = [int(i) for i in indices]
    values = sample_values(ctx.dispersions, ctx.seed, idx)
    return [evaluate_sample(ctx, i, v) for i, v in zip(idx, values)]


__all__ = ["SampleRecord", "evaluate_batch", "evaluate_sample"]
