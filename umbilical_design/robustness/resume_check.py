"""What a resumed sweep checks of the rows it keeps: a results file is input, not truth.

Each row must be a sample this sweep would have produced:

- its index is an integer in ``[0, samples)`` and appears once;
- its parameter values lie in their distribution's support (the same tolerance: a quantile
  may round to a bound) and equal the values recomputed
  from (seed, index) (:func:`.sampling.sample_values`) within :data:`VALUE_RTOL` of the value
  plus :data:`VALUE_ATOL_SPAN` of the support's span;
- every ``NAME.ok`` is exactly 0 or 1, and a pass is one its figures allow: ``ok = 1`` needs a
  margin >= 0 and no NaN among the criterion's columns (a non-finite result is a failure);
  where the margin alone decides the verdict (:attr:`.criteria.Criterion.margin_decides`),
  ``ok`` must equal ``margin >= 0``.

Any mismatch refuses the resume with one line naming the file's line, the sample and the
column. The check costs one quantile evaluation per row (no sample is re-evaluated).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from ..core.errors import ParameterError
from .context import SweepContext
from .evaluate import SampleRecord
from .sampling import sample_values

VALUE_RTOL = 1e-12
"""Relative tolerance of a stored parameter value against its recomputation. Values are
written exactly (``repr``) and the variates are bit-reproducible from (seed, index); what may
differ on another machine is the quantile function's last few bits (scipy's normal quantile
across versions), far below 1e-12 relative, while any edit a person makes is far above it."""
VALUE_ATOL_SPAN = 1e-12
"""Absolute tolerance, as a fraction of the distribution's support span (for values near 0)."""

Row = tuple[int, SampleRecord]
"""A row of the results file: its line number (1-based, the identity line is 1) and its record."""


def _refuse(path: str | Path, line: int, index: int | None, what: str) -> ParameterError:
    sample = "" if index is None else f" (sample {index})"
    return ParameterError("--resume", str(path), f"line {line}{sample}: {what}: not a row this sweep "
                          "produces (delete the line, or start over without --resume)")


def check_indices(rows: Sequence[Row], samples: int, path: str | Path) -> None:
    """Every index in ``[0, samples)`` and none twice."""
    seen: dict[int, int] = {}
    for line, r in rows:
        if not 0 <= r.index < samples:
            raise _refuse(path, line, None, f"column index is {r.index}, outside 0..{samples - 1} "
                          f"(--samples {samples})")
        if r.index in seen:
            raise _refuse(path, line, r.index, f"column index repeats line {seen[r.index]}")
        seen[r.index] = line


def check_values(ctx: SweepContext, rows: Sequence[Row], path: str | Path) -> None:
    """Each row's parameter values in their support and equal to their recomputation."""
    if not rows:
        return
    expected = sample_values(ctx.dispersions, ctx.seed, [r.index for _, r in rows])
    dists = list(ctx.dispersions.distributions.items())
    for (line, r), want_row in zip(rows, expected):
        for (name, dist), got, want in zip(dists, r.values, want_row):
            lo, hi = dist.support
            tol = VALUE_RTOL * max(abs(lo), abs(hi)) + VALUE_ATOL_SPAN * (hi - lo)
            if not (math.isfinite(got) and lo - tol <= got <= hi + tol):
                raise _refuse(path, line, r.index, f"column {name} is {got!r}, outside its dispersion "
                              f"[{lo:.6g}, {hi:.6g}]")
            if not abs(got - want) <= VALUE_RTOL * abs(want) + VALUE_ATOL_SPAN * (hi - lo):
                raise _refuse(path, line, r.index, f"column {name} is {got!r}, but sample {r.index} of seed "
                              f"{ctx.seed} draws {float(want)!r}")


def check_verdicts(ctx: SweepContext, rows: Sequence[Row], path: str | Path) -> None:
    """Every ``NAME.ok`` exactly 0 or 1 and consistent with its margin and figures."""
    cols = ctx.columns
    where = {c: j for j, c in enumerate(cols)}
    for line, r in rows:
        for ev in ctx.evaluations:
            for c in ev.criteria:
                j_ok, j_m = where[f"{c.name}.ok"], where[f"{c.name}.margin"]
                ok, margin = r.results[j_ok], r.results[j_m]
                if ok not in (0.0, 1.0):
                    raise _refuse(path, line, r.index, f"column {c.name}.ok is {ok!r}, must be 0 or 1")
                if ok == 1.0:
                    if not margin >= 0.0:
                        raise _refuse(path, line, r.index, f"column {c.name}.ok is 1 but {c.name}.margin is "
                                      f"{margin!r} (a pass needs a margin >= 0)")
                    for m in c.metrics:
                        v = r.results[where[f"{c.name}.{m}"]]
                        if math.isnan(v):
                            raise _refuse(path, line, r.index, f"column {c.name}.ok is 1 but {c.name}.{m} is nan "
                                          "(a non-finite result is a failure)")
                elif c.margin_decides and margin >= 0.0:
                    raise _refuse(path, line, r.index, f"column {c.name}.ok is 0 but {c.name}.margin is "
                                  f"{margin!r} (its verdict is margin >= 0)")


def verify_rows(ctx: SweepContext, rows: Sequence[Row], *, samples: int, path: str | Path) -> None:
    """Refuse a resume whose kept rows this sweep would not have produced (module docstring).

    Raises
    ------
    ParameterError
        ``--resume = path``: the first offending line, its sample and column.
    """
    check_indices(rows, samples, path)
    check_values(ctx, rows, path)
    check_verdicts(ctx, rows, path)


__all__ = ["Row", "VALUE_ATOL_SPAN", "VALUE_RTOL", "check_indices", "check_values", "check_verdicts",
           "verify_rows"]
