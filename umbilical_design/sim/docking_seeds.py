"""``simulate-docking --seeds``: one scenario run for each of a range of seeds (the sensors' noise
and dropouts, the world's), the runtime built from the gain file for each, and the pass rate
with its Wilson 95 % score interval.

A seed is a sample of the noise the rig's sensors declare, so the pass count over N seeds
estimates the probability that a docking passes; the Wilson interval (closed form,
:func:`wilson_interval`) bounds it. ``jobs`` > 1 runs the seeds in that many processes (each
run is independent: the result does not depend on ``jobs``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

from ..core.errors import ParameterError
from ..verify.docking_scenarios import DockingScenario

__all__ = ["SEEDS_MAX", "SeedOutcome", "SeedsResult", "Z_95", "parse_seeds", "run_seeds", "wilson_interval"]

Z_95 = 1.959963984540054
"""The two-sided 95 % normal quantile."""

SEEDS_MAX = 100_000
"""The most seeds one sweep runs."""

_RANGE = re.compile(r"^\s*(\d+)\s*-\s*(\d+)\s*$")


def parse_seeds(text: str) -> tuple[int, ...]:
    """``'A-B'``: the seeds A to B inclusive (A <= B); ``'N'``: 0 to N - 1 (N >= 1).

    Raises
    ------
    ParameterError
        Anything else (named ``--seeds``, with the accepted forms).

    Examples
    --------
    >>> parse_seeds("3"), parse_seeds("5-7")
    ((0, 1, 2), (5, 6, 7))
    """
    s = str(text).strip()
    m = _RANGE.match(s)
    if m:
        lo, hi = int(m.group(1)), int(m.group(2))
        if lo > hi:
            raise ParameterError("--seeds", s, f"A-B with A <= B (got {lo} > {hi})")
    elif s.isdigit() and int(s) >= 1:
        lo, hi = 0, int(s) - 1
    else:
        raise ParameterError("--seeds", s, "'N' (the seeds 0 to N - 1, N >= 1) or 'A-B' (A to B inclusive, A <= B)")
    if hi - lo + 1 > SEEDS_MAX:
        raise ParameterError("--seeds", s, f"at most {SEEDS_MAX} seeds")
    return tuple(range(lo, hi + 1))


def wilson_interval(passed: int, n: int, z: float = Z_95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion ``passed / n`` at the normal quantile
    ``z`` ((0, 1) without samples):

        (p + z^2 / 2n -+ z sqrt(p (1 - p) / n + z^2 / 4n^2)) / (1 + z^2 / n)

    Examples
    --------
    >>> [round(v, 4) for v in wilson_interval(88, 100)]
    [0.8019, 0.93]
    """
    if n <= 0:
        return 0.0, 1.0
    p = passed / n
    z2 = z * z
    centre = p + z2 / (2.0 * n)
    half = z * math.sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n))
    d = 1.0 + z2 / n
    return max(0.0, (centre - half) / d), min(1.0, (centre + half) / d)


@dataclass(frozen=True)
class SeedOutcome:
    """One seed's run: its verdict, the failed criteria in words (value, limit, margin), the
    peak contact force [N] and the safe stop's reason (None: none)."""

    seed: int
    ok: bool
    failed: tuple[str, ...]
    failed_names: tuple[str, ...]
    peak_contact_force_n: float
    safe_stop: str | None

    def to_json(self) -> dict:
        return {"seed": self.seed, "ok": self.ok, "failed": list(self.failed_names),
                "failed_text": list(self.failed), "peak_contact_force_n": self.peak_contact_force_n,
                "safe_stop": self.safe_stop}


@dataclass(frozen=True)
class SeedsResult:
    """The sweep: each seed's outcome, the pass count and its Wilson 95 % interval."""

    scenario: str
    outcomes: tuple[SeedOutcome, ...]

    @property
    def n(self) -> int:
        return len(self.outcomes)

    @property
    def passed(self) -> int:
        return sum(o.ok for o in self.outcomes)

    @property
    def ok(self) -> bool:
        return self.passed == self.n

    @property
    def interval(self) -> tuple[float, float]:
        return wilson_interval(self.passed, self.n)

    @property
    def failing(self) -> tuple[SeedOutcome, ...]:
        return tuple(o for o in self.outcomes if not o.ok)

    def summary(self) -> str:
        """Per failing seed its failed criteria with numbers, then the pass count (percent)."""
        lines = [f"seed {o.seed}: " + "; ".join(o.failed) for o in self.failing]
        lo, hi = self.interval
        lines.append(f"{self.scenario}: {self.passed} / {self.n} seeds pass "
                     f"({100.0 * self.passed / self.n:.1f} %; Wilson 95 % interval {100.0 * lo:.1f}-{100.0 * hi:.1f} %)")
        return "\n".join(lines)

    def to_json(self) -> dict:
        lo, hi = self.interval
        return {"scenario": self.scenario, "seeds": [o.seed for o in self.outcomes], "passed": self.passed,
                "n": self.n, "pass_rate": self.passed / self.n if self.n else None,
                "interval": [lo, hi], "interval_method": "wilson", "confidence": 0.95,
                "outcomes": [o.to_json() for o in self.outcomes]}


def _one(args) -> SeedOutcome:
    """One seed's run (a module-level function: the worker processes call it)."""
    from .docking_job import run_docking, runtime_for_run

    gains, scenario, seed, plant, sensors, world, force_sensor = args
    ctl = runtime_for_run(gains, plant=plant, force_sensor=force_sensor)
    run = run_docking(gains, scenario, plant=getattr(plant, "plant", plant), sensors=sensors, seed=seed,
                      world=world, controller=ctl)
    crit = run.criteria()
    failed = [c for c in crit if not c.ok]
    stop = run.safe_stop
    return SeedOutcome(seed=seed, ok=not failed, failed=tuple(run.failure_text(c) for c in failed),
                       failed_names=tuple(c.name for c in failed),
                       peak_contact_force_n=float(run.contact["peak_n"]),
                       safe_stop=None if stop is None else stop.reason)


def run_seeds(gains, scenario: DockingScenario, seeds, *, plant=None, sensors=None, world: str = "world",
              force_sensor: str = "plate", jobs: int = 1,
              progress: Callable[[int], None] | None = None) -> SeedsResult:
    """Run ``scenario`` once per seed with the runtime on ``gains`` (``sim.docking_job``).

    Parameters
    ----------
    gains
        The gain file.
    scenario
        The scenario (fitted or not: as given).
    seeds
        The seeds (``parse_seeds``).
    plant
        The rig the runtime is activated against and the world simulates (a ``LoadedPlant``
        or a ``Plant``; default: the file's own).
    sensors
        :class:`~umbilical_design.sim.sensors.SensorSettings` (default: the plant's).
    world, force_sensor
        As ``run_docking`` and ``runtime_for_run`` take them.
    jobs
        Processes (1: in this one).
    progress
        Called with 1 as each seed is done.

    Returns
    -------
    SeedsResult
        The outcomes in the seeds' order.
    """
    seeds = tuple(int(s) for s in seeds)
    if not seeds:
        raise ParameterError("seeds", [], "at least one seed")
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ParameterError("jobs", jobs, "an integer >= 1")
    plant = gains.plant if plant is None else plant
    work = [(gains, scenario, s, plant, sensors, world, force_sensor) for s in seeds]
    out: list[SeedOutcome] = []
    if jobs == 1 or len(seeds) == 1:
        for w in work:
            out.append(_one(w))
            if progress is not None:
                progress(1)
    else:
        with ProcessPoolExecutor(max_workers=min(jobs, len(seeds))) as pool:
            for o in pool.map(_one, work):
                out.append(o)
                if progress is not None:
                    progress(1)
    return SeedsResult(scenario=scenario.name, outcomes=tuple(out))
