"""The design set: the scenarios a robust design is chosen against, drawn from the dispersions.

Two parts, both from the dispersion file alone:

- ``DESIGN_SET_SIZE`` random samples, drawn as ``robustness`` draws its samples
  (``robustness.sampling``) but with :data:`DESIGN_SEED`, a seed no validation run uses
  (``robustness`` defaults to 0, the validation sample is drawn with its own seed): a design
  judged on its own design set proves nothing about an independent sample;
- the vertices: each dispersed parameter at each end of its support, the others at their median, for
  the criteria that are monotone in one parameter (a random sample reaches a support's end
  only by chance).

Why 60 random samples: the sample worst case of N independent draws lies above the 95 %
quantile of a criterion's margin distribution with probability 1 - 0.95^N; N = 60 makes that
95.4 %, and keeps the cheap criteria within about a second of the design's time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...robustness.dispersions import Dispersions
from ...robustness.parameters import BY_NAME
from ...robustness.sampling import sample_values

DESIGN_SEED = 0x5EED_DE51
"""Seed of the design set's random part (distinct from robustness' default seed 0)."""

DESIGN_SET_SIZE = 60
"""Random samples in the design set (module docstring: why 60)."""


@dataclass(frozen=True)
class DesignSet:
    """The scenarios: one row of parameter values per scenario, columns ``names``."""

    names: tuple[str, ...]
    values: np.ndarray          # scenarios x names
    labels: tuple[str, ...]     # 'random 12' or 'bulk_modulus_factor = 0.6'
    seed: int
    random_size: int

    def scenario(self, i: int) -> dict[str, float]:
        return dict(zip(self.names, (float(v) for v in self.values[i])))

    def to_json(self) -> dict:
        return {"seed": self.seed, "random_samples": self.random_size,
                "vertices": len(self.labels) - self.random_size, "scenarios": len(self.labels)}


def draw_design_set(dispersions: Dispersions, *, seed: int = DESIGN_SEED,
                    size: int = DESIGN_SET_SIZE) -> DesignSet:
    """The design set of ``dispersions`` (module docstring)."""
    names = dispersions.names
    rand = sample_values(dispersions, seed, range(size))
    # the others at their distribution's median: a scenario of the dispersions (an absolute
    # parameter's nominal, e.g. 0 s of vision latency, can lie outside its declared support)
    nominal = np.array([float(dispersions.distributions[n].ppf(np.array([0.5]))[0]) for n in names])
    rows, labels = [*rand], [f"random {i}" for i in range(size)]
    for k, name in enumerate(names):
        for end in dispersions.distributions[name].support:
            row = nominal.copy()
            row[k] = end
            rows.append(row)
            labels.append(f"{name} = {end:g}")
    return DesignSet(names=names, values=np.array(rows), labels=tuple(labels), seed=seed, random_size=size)


def worst_case(dispersions: Dispersions, name: str, *, high: bool = True) -> float:
    """The end of ``name``'s support (its nominal if the file does not disperse it)."""
    d = dispersions.distributions.get(name)
    if d is None:
        return float(BY_NAME[name].nominal)
    return float(d.support[1] if high else d.support[0])
