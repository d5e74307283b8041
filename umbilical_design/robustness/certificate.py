"""The validation certificate of a gain file: its stored gains on an independent sample of the
rig's dispersions, the failure-probability bound the counts give
(:mod:`umbilical_design.numerics.failure_bound`), the verdict against the requested targets, and the
[certificate] section that stores it (:mod:`umbilical_design.gainfile.certificate`). What is
sampled and how to read it: ``docs/certificate.md``.

Two parts, each one sweep of the robustness machinery (:func:`.job.run_sweep`: the same
index-keyed sampling, evaluations and serial or Dask runner):

- ``cheap``: every default evaluation of the sweep (the coupled platform over the workspace
  grid, the contact verdicts, the adaptive force loop, the following verdicts) on samples
  0 .. N_c - 1;
- ``docking``: the closed-loop docking simulation (:mod:`.closed_loop`) on samples
  0 .. N_d - 1 -- the same dispersed rigs as the first N_d cheap samples, each run with its own
  sensor-noise seed.

A sample fails a part when it fails any criterion of it; the bound is that of the part's
failure count. The validation seed :data:`VALIDATION_SEED` differs from every seed the design
uses (:data:`DESIGN_SEEDS`); a certificate run on a design seed is refused.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core.errors import ParameterError
from ..numerics.failure_bound import check_confidence, failure_bound
from .result import ANY, RobustnessResult

VALIDATION_SEED = 24_051_999
"""The validation sample's seed (``certify --seed`` changes it)."""

DESIGN_SEEDS = (0,)
"""Seeds the design and its proofs draw from (``design``'s adaptive proof, the docking proof,
``robustness``'s default sweep): a validation sample drawn from one of them would not be
independent of what the design was checked on."""

DEFAULT_CHEAP_SAMPLES = 299
DEFAULT_DOCKING_SAMPLES = 59
"""The sizes that prove 1 % and 5 % at 95 % with no failure (:func:`umbilical_design.numerics.failure_bound.samples_needed`)."""

DEFAULT_EPSILON_CHEAP = 0.01
DEFAULT_EPSILON_DOCKING = 0.05
DEFAULT_CONFIDENCE = 0.95

DOCKING_BATCH = 1
"""Docking samples per Dask task (a sample is two closed-loop runs of tens of seconds each:
the runner's pilot, which sizes batches from samples run on the driver, would only idle the
workers)."""

WORST_SHOWN = 3
"""Worst samples a failed part names."""
EXTREME_SHOWN = 4
"""Dispersed values the text names for each of them (those furthest into a tail)."""


@dataclass(frozen=True)
class CertifyRequest:
    """What to certify and how to run it (sizes, targets, seed, workers)."""

    cheap_samples: int = DEFAULT_CHEAP_SAMPLES
    docking_samples: int = DEFAULT_DOCKING_SAMPLES
    epsilon_cheap: float = DEFAULT_EPSILON_CHEAP
    epsilon_docking: float = DEFAULT_EPSILON_DOCKING
    confidence: float = DEFAULT_CONFIDENCE
    seed: int = VALIDATION_SEED
    jobs: int = 1
    scheduler: str | None = None
    batch_size: int | None = None

    def __post_init__(self) -> None:
        for name in ("cheap_samples", "docking_samples"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ParameterError("--" + name.replace("_", "-"), v, "must be an integer >= 1")
        for name in ("epsilon_cheap", "epsilon_docking"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0.0 < v < 1.0):
                raise ParameterError("--" + name.replace("_", "-"), v, "must be a probability in (0, 1)")
        check_confidence(self.confidence)
        if self.seed in DESIGN_SEEDS:
            raise ParameterError("--seed", self.seed, "is a seed the design draws from "
                                 f"({', '.join(map(str, DESIGN_SEEDS))}); a validation sample needs another one "
                                 f"(default {VALIDATION_SEED})")


@dataclass(frozen=True)
class CriterionTally:
    """One criterion over a part: failures, the least finite margin and the worst sample."""

    name: str
    failures: int
    worst_margin: float
    worst_sample: int
    nonfinite: int

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "failures": self.failures, "worst_margin": self.worst_margin,
                "worst_sample": self.worst_sample, "nonfinite_margins": self.nonfinite}


@dataclass(frozen=True)
class WorstSample:
    """A failing sample: its index, the criteria it failed, its dispersed values and each one's
    quantile in its distribution (the uniform variate it was drawn from)."""

    index: int
    failed: tuple[str, ...]
    values: dict[str, float]
    quantiles: dict[str, float] = field(default_factory=dict)

    def extreme(self, count: int = EXTREME_SHOWN) -> list[str]:
        """The ``count`` values drawn furthest into a tail of their distribution."""
        names = sorted(self.quantiles, key=lambda n: (-abs(self.quantiles[n] - 0.5), n))[:count]
        return [f"{n} {self.values[n]:.4g} (quantile {self.quantiles[n]:.2f})" for n in names]

    def to_json(self) -> dict[str, Any]:
        return {"index": self.index, "failed": list(self.failed), "values": self.values, "quantiles": self.quantiles}


@dataclass(frozen=True)
class PartResult:
    """One part of the certificate (``cheap`` or ``docking``)."""

    name: str
    samples: int
    failures: int
    bound: float
    target: float
    confidence: float
    criteria: tuple[CriterionTally, ...]
    worst: tuple[WorstSample, ...]
    duration_s: float
    sweep: RobustnessResult = field(repr=False, compare=False)
    run_failures: tuple[tuple[str, int], ...] = ()
    real_time_factor: float = math.nan
    cpu_real_time_factor: float = math.nan

    def run_failures_text(self) -> str:
        """``'inserting: no_safe_stop 3, latched 2; following: ...'`` (the docking runs' criteria)."""
        groups: dict[str, list[str]] = {}
        for name, k in self.run_failures:
            scenario, criterion = name.split(".", 1)
            groups.setdefault(scenario, []).append(f"{criterion} {k}")
        return "; ".join(f"{s}: {', '.join(v)}" for s, v in groups.items())

    @property
    def passed(self) -> bool:
        return self.bound <= self.target

    def to_json(self) -> dict[str, Any]:
        return {"part": self.name, "samples": self.samples, "failures": self.failures, "bound": self.bound,
                "target": self.target, "confidence": self.confidence, "passed": self.passed,
                "criteria": [c.to_json() for c in self.criteria], "worst_samples": [w.to_json() for w in self.worst],
                "duration_s": self.duration_s,
                "run_criteria_failures": {n: k for n, k in self.run_failures},
                "real_time_factor": self.real_time_factor if math.isfinite(self.real_time_factor) else None,
                "cpu_real_time_factor": (self.cpu_real_time_factor if math.isfinite(self.cpu_real_time_factor)
                                         else None),
                "run": {"engine": self.sweep.run.engine, "workers": self.sweep.run.workers,
                        "batch_size": self.sweep.run.batch_size, "wall_s": self.sweep.run.wall_s,
                        "startup_s": self.sweep.run.startup_s}}

    def lines(self) -> list[str]:
        """What the summary prints for this part (margins in engineering units)."""
        from ..core.quantities import format_quantity
        from .criteria import margin_unit

        verdict = "PASS" if self.passed else "FAIL"
        pct = 100 * (1 - self.confidence)
        out = [f"{verdict}  {self.name}: {self.failures} of {self.samples} samples fail; failure probability "
               f"<= {100 * self.bound:.3g} % at {100 * self.confidence:g} % confidence (target "
               f"{100 * self.target:g} %; beta = {pct:g} %)"]
        for c in self.criteria:
            if c.failures:
                extra = f", {c.nonfinite} not finite" if c.nonfinite else ""
                out.append(f"      {c.name}: {c.failures} failure(s), least margin "
                           f"{format_quantity(c.worst_margin, margin_unit(c.name))} (sample {c.worst_sample}{extra})")
        if self.run_failures:
            out.append(f"      the runs' failed criteria (runs): {self.run_failures_text()}")
        if math.isfinite(self.real_time_factor):
            out.append(f"      docking simulation: {self.real_time_factor:.3g} x real time (simulated / wall time), "
                       f"{self.cpu_real_time_factor:.3g} x per CPU second")
        for w in self.worst:
            out.append(f"      worst sample {w.index}: fails {', '.join(w.failed)}; drawn furthest out: "
                       + ", ".join(w.extreme()))
        return out


@dataclass(frozen=True)
class CertificateResult:
    """A finished certificate: both parts, the seed, the dispersion file and the binding."""

    cheap: PartResult
    docking: PartResult
    seed: int
    confidence: float
    dispersions_source: str
    dispersions_sha256: str
    binding: dict[str, str]
    sections: tuple[str, ...]
    tool_version: str

    @property
    def passed(self) -> bool:
        return self.cheap.passed and self.docking.passed

    @property
    def failed_parts(self) -> list[PartResult]:
        return [p for p in (self.cheap, self.docking) if not p.passed]

    def summary(self) -> str:
        head = (f"validation sample: seed {self.seed}, dispersions {self.dispersions_source} "
                f"(sha256 {self.dispersions_sha256[:12]}...), gains bound by sections "
                f"{self.binding['sections_sha256'][:12]}...")
        return "\n".join([head, *self.cheap.lines(), *self.docking.lines(),
                          "certificate: " + ("PASS" if self.passed else "FAIL")])

    def to_json(self) -> dict[str, Any]:
        return {"verdict": "pass" if self.passed else "fail", "seed": self.seed, "confidence": self.confidence,
                "dispersions": {"source": self.dispersions_source, "sha256": self.dispersions_sha256},
                "binding": dict(self.binding), "sections": list(self.sections), "tool_version": self.tool_version,
                "cheap": self.cheap.to_json(), "docking": self.docking.to_json()}

    def section(self):
        """The sealed [certificate] section of this result."""
        from ..gainfile.certificate import CertificateSection

        def part(p: PartResult) -> dict[str, Any]:
            return {f"{p.name}_samples": p.samples, f"{p.name}_failures": p.failures, f"{p.name}_bound": p.bound,
                    f"{p.name}_target": p.target, f"{p.name}_criteria": ", ".join(c.name for c in p.criteria),
                    f"{p.name}_criterion_failures": tuple(float(c.failures) for c in p.criteria),
                    f"{p.name}_worst_margins": tuple(float(c.worst_margin) for c in p.criteria),
                    f"{p.name}_worst_samples": tuple(float(c.worst_sample) for c in p.criteria),
                    f"{p.name}_duration_s": p.duration_s}

        from .closed_loop import SCENARIOS

        sec = CertificateSection(
            verdict="pass" if self.passed else "fail", confidence=self.confidence, seed=self.seed,
            dispersions_source=self.dispersions_source, dispersions_sha256=self.dispersions_sha256,
            plant_sha256=self.binding["plant_sha256"], sections_sha256=self.binding["sections_sha256"],
            sections=", ".join(self.sections), tool_version=self.tool_version,
            docking_scenarios=", ".join(n for n, _ in SCENARIOS), **part(self.cheap), **part(self.docking),
            docking_run_failures=self.docking.run_failures_text(),
            result_sha256="0" * 64)
        return sec.sealed()


def tally(result: RobustnessResult) -> tuple[CriterionTally, ...]:
    """Per criterion of a sweep: failures, least finite margin, worst sample, non-finite margins."""
    out = []
    for name in result.criteria:
        failed, margin = result.failed(name), result.margin(name)
        finite = np.isfinite(margin)
        key = np.where(finite, margin, -np.inf)
        worst = int(result.records[int(np.argmin(key))].index) if len(key) else 0
        least = float(np.min(margin[finite])) if finite.any() else 0.0
        out.append(CriterionTally(name=name, failures=int(np.count_nonzero(failed)), worst_margin=least,
                                  worst_sample=worst, nonfinite=int(np.count_nonzero(~finite))))
    return tuple(out)


def worst_samples(result: RobustnessResult, count: int = WORST_SHOWN) -> tuple[WorstSample, ...]:
    """The failing samples that fail the most criteria (ties: the lower index), at most ``count``."""
    any_failed = result.failed(ANY)
    if not any_failed.any():
        return ()
    fails = np.array([result.failed(c) for c in result.criteria])      # criteria x samples
    n_failed = fails.sum(axis=0)
    order = sorted(np.nonzero(any_failed)[0], key=lambda j: (-int(n_failed[j]), int(result.records[j].index)))
    out = []
    from .parameters import PARAMETERS
    from .sampling import uniform_variates

    column = {p.name: k for k, p in enumerate(PARAMETERS)}
    seed = int(result.identity["seed"])
    for j in order[:count]:
        rec = result.records[j]
        u = uniform_variates(seed, rec.index)
        out.append(WorstSample(index=int(rec.index),
                               failed=tuple(c for k, c in enumerate(result.criteria) if fails[k, j]),
                               values={n: float(v) for n, v in zip(result.names, rec.values)},
                               quantiles={n: float(u[column[n]]) for n in result.names}))
    return tuple(out)


def part_result(name: str, sweep: RobustnessResult, *, target: float, confidence: float,
                duration_s: float) -> PartResult:
    """A :class:`PartResult` of a finished sweep."""
    n = len(sweep.records)
    k = int(np.count_nonzero(sweep.failed(ANY)))
    return PartResult(name=name, samples=n, failures=k, bound=failure_bound(k, n, confidence), target=target,
                      confidence=confidence, criteria=tally(sweep), worst=worst_samples(sweep),
                      duration_s=duration_s, sweep=sweep, run_failures=run_failures(sweep),
                      real_time_factor=real_time_factor(sweep), cpu_real_time_factor=real_time_factor(sweep, "cpu_s"))


def run_failures(sweep: RobustnessResult) -> tuple[tuple[str, int], ...]:
    """``(SCENARIO.CRITERION, runs failing it)`` of the closed-loop columns ``closed_loop.SCENARIO.fail.CRITERION``
    (criteria no run failed left out)."""
    out = []
    for col in sweep.columns:
        head, sep, criterion = col.partition(".fail.")
        if sep and head.startswith("closed_loop."):
            k = int(np.count_nonzero(sweep.column(col) > 0.5))
            if k:
                out.append((f"{head.removeprefix('closed_loop.')}.{criterion}", k))
    return tuple(out)


def real_time_factor(sweep: RobustnessResult, clock: str = "wall_s") -> float:
    """Simulated over wall (or ``clock="cpu_s"``: CPU) time, summed over the closed-loop runs
    (NaN without any)."""
    sim = [c for c in sweep.columns if c.startswith("closed_loop.") and c.endswith(".simulated_s")]
    if not sim or not sweep.records:
        return math.nan
    simulated = sum(float(np.nansum(sweep.column(c))) for c in sim)
    wall = sum(float(np.nansum(sweep.column(c.removesuffix("simulated_s") + clock))) for c in sim)
    return simulated / wall if wall > 0 else math.nan


def run_certificate(gains: Any, plant: Any, dispersions: Any, request: CertifyRequest, *, gains_sha256: str,
                    plant_sha256: str, progress: Callable[[int], None] | None = None) -> CertificateResult:
    """Certify ``gains`` (a ``GainFile``) on ``plant`` (the nominal truth) over ``dispersions``.

    ``progress(n)`` is called as samples complete (cheap and docking together: the total is
    ``request.cheap_samples + request.docking_samples``).

    Raises
    ------
    ParameterError
        A gain file lacking a section the evaluations need, an unreachable scheduler.
    """
    from ..core.version import __version__
    from ..gainfile.file import binding_digests, certified_sections
    from .closed_loop import CLOSED_LOOP
    from .context import make_context, select_evaluations
    from .job import SweepRequest, run_sweep, sweep_identity

    why = CLOSED_LOOP.available()
    if why is not None:
        raise ParameterError("certify", "docking", f"the docking simulation is not available: {why}")
    parts = []
    for name, evaluations, samples, target in (
            ("cheap", select_evaluations(None), request.cheap_samples, request.epsilon_cheap),
            ("docking", (CLOSED_LOOP,), request.docking_samples, request.epsilon_docking)):
        ctx = make_context(gains, plant, dispersions, seed=request.seed, evaluations=evaluations)
        # a docking sample runs for tens of seconds: one a task, and no pilot run on the driver
        batch = request.batch_size or (DOCKING_BATCH if name == "docking" else None)
        sweep_request = SweepRequest(samples=samples, jobs=request.jobs, scheduler=request.scheduler,
                                     batch_size=batch, interval_method="clopper-pearson")
        identity = sweep_identity(ctx, gains_sha256=gains_sha256, plant_sha256=plant_sha256)
        t0 = time.perf_counter()
        sweep = run_sweep(ctx, sweep_request, identity=identity, progress=progress)
        parts.append(part_result(name, sweep, target=target, confidence=request.confidence,
                                 duration_s=time.perf_counter() - t0))
    return CertificateResult(cheap=parts[0], docking=parts[1], seed=request.seed, confidence=request.confidence,
                             dispersions_source=dispersions.source, dispersions_sha256=dispersions.sha256,
                             binding=binding_digests(gains), sections=tuple(certified_sections(gains)),
                             tool_version=__version__)


__all__ = ["CertificateResult", "CertifyRequest", "CriterionTally", "DEFAULT_CHEAP_SAMPLES", "DEFAULT_CONFIDENCE",
           "DEFAULT_DOCKING_SAMPLES", "DEFAULT_EPSILON_CHEAP", "DEFAULT_EPSILON_DOCKING", "DESIGN_SEEDS",
           "PartResult", "VALIDATION_SEED", "WorstSample", "part_result", "run_certificate", "tally",
           "worst_samples"]
