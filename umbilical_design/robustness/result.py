"""The sweep's result: every sample's record (in index order) and what a reviewer reads from
them -- per criterion the failure probability with its 95 % interval, the drivers, the
throughput."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

from .evaluate import SampleRecord
from .runners import RunInfo
from .stats import CriterionStats, Driver, criterion_stats, drivers

ANY = "any"
"""The pseudo-criterion failed by a sample that fails any criterion."""
TOP_DRIVERS = 3


@dataclass(frozen=True)
class RobustnessResult:
    """A finished (or partly finished) sweep."""

    names: tuple[str, ...]              # dispersed parameters
    columns: tuple[str, ...]            # result columns (criteria.columns)
    criteria: tuple[str, ...]
    records: tuple[SampleRecord, ...]   # index order
    run: RunInfo
    interval_method: str
    identity: dict[str, Any]
    max_failure_probability: float | None = None
    not_available: tuple[str, ...] = ()

    @cached_property
    def values(self) -> npt.NDArray[np.float64]:
        """Parameter values, samples x parameters."""
        return np.array([r.values for r in self.records]).reshape(len(self.records), len(self.names))

    @cached_property
    def table(self) -> npt.NDArray[np.float64]:
        """Result columns, samples x columns."""
        return np.array([r.results for r in self.records]).reshape(len(self.records), len(self.columns))

    def column(self, name: str) -> npt.NDArray[np.float64]:
        return self.table[:, self.columns.index(name)]

    def failed(self, criterion: str) -> npt.NDArray[np.bool_]:
        if criterion == ANY:
            if not self.criteria:
                return np.zeros(len(self.records), dtype=bool)
            return np.any([self.failed(c) for c in self.criteria], axis=0)
        return ~(self.column(f"{criterion}.ok") == 1.0)      # anything but a clear pass (NaN too) fails

    def margin(self, criterion: str) -> npt.NDArray[np.float64]:
        return self.column(f"{criterion}.margin")

    @cached_property
    def stats(self) -> tuple[CriterionStats, ...]:
        return tuple(criterion_stats(c, self.failed(c), self.interval_method) for c in (*self.criteria, ANY))

    @cached_property
    def drivers(self) -> dict[str, list[Driver]]:
        """Per criterion with failures (and ``any``), every parameter ranked."""
        out = {}
        for s in self.stats:
            if s.failures and s.failures < s.samples:
                margin = None if s.name == ANY else self.margin(s.name)
                ranked = drivers(list(self.names), self.values, s.name, self.failed(s.name), margin)
                out[s.name] = [d for d in ranked if d.parameter not in self.unused]
        return out

    @cached_property
    def unused(self) -> tuple[str, ...]:
        """Dispersed parameters none of the sweep's evaluations reads (they drive nothing)."""
        from .parameters import BY_NAME

        evs = set(self.identity.get("evaluations", ()))
        return tuple(n for n in self.names if n in BY_NAME and not evs & set(BY_NAME[n].used_by))

    @property
    def exceeded(self) -> list[CriterionStats]:
        """Criteria (``any`` among them: the design's failure probability) whose failure
        probability exceeds ``max_failure_probability`` (the point estimate; the interval is
        reported beside it)."""
        if self.max_failure_probability is None:
            return []
        return [s for s in self.stats if s.samples and s.probability > self.max_failure_probability]

    def to_json(self) -> dict[str, Any]:
        return {
            "samples": len(self.records),
            "criteria": [s.to_json() for s in self.stats],
            "drivers": [d.to_json() for ds in self.drivers.values() for d in ds[:TOP_DRIVERS] if d.score > 0],
            "unused_parameters": list(self.unused),
            "throughput_samples_per_s": self.run.samples_per_s,
            "run": {"engine": self.run.engine, "workers": self.run.workers, "batch_size": self.run.batch_size,
                    "evaluated_this_run": self.run.evaluated, "wall_s": self.run.wall_s,
                    "startup_s": self.run.startup_s},
            "max_failure_probability": self.max_failure_probability,
            "exceeded": [s.name for s in self.exceeded],
            "not_available": list(self.not_available),
            "sweep": self.identity,
        }

    def _least_margin(self, name: str) -> str:
        """The least finite margin of criterion ``name`` over the samples, in engineering units
        ("-": none, or the "any" row)."""
        if name == ANY or not self.records:
            return "-"
        from ..core.quantities import format_quantity
        from .criteria import margin_unit

        m = self.margin(name)
        m = m[np.isfinite(m)]
        return format_quantity(float(m.min()), margin_unit(name)) if m.size else "-"

    def summary(self) -> str:
        from ..core.table import format_table

        lines = [f"samples      {len(self.records)} ({self.run.evaluated} evaluated this run on {self.run.engine}, "
                 f"{self.run.workers} worker(s), {self.run.samples_per_s:.3g} samples/s)"]
        rows = []
        for s in self.stats:
            lo, hi = s.interval
            rows.append([s.name, str(s.samples), str(s.failures), f"{s.probability:.4g}" if s.samples else "-",
                         f"[{lo:.3g}, {hi:.3g}]", self._least_margin(s.name)])
        lines += format_table(["criterion", "samples", "failures", "P(fail)", f"95 % ({self.interval_method})",
                               "least margin"], rows)
        for name, ds in self.drivers.items():
            top = [d for d in ds[:TOP_DRIVERS] if d.significant]
            if top:
                lines.append(f"drivers of {name}: " + "; ".join(
                    f"{d.parameter} (failure rate {min(k / n for *_, n, k in d.bins):.3g}-"
                    f"{max(k / n for *_, n, k in d.bins):.3g} across its bins)" for d in top))
        if self.unused:
            lines.append("dispersed but read by no evaluation run: " + ", ".join(self.unused))
        if self.not_available:
            lines.append("not available: " + "; ".join(self.not_available))
        for s in self.exceeded:
            lines.append(f"FAIL  {s.name}: failure probability {s.probability:.4g} (95 % interval "
                         f"[{s.interval[0]:.3g}, {s.interval[1]:.3g}]) exceeds --max-failure-probability "
                         f"{self.max_failure_probability:g}")
        return "\n".join(lines)



__all__ = ["ANY", "RobustnessResult"]
