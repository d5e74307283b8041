"""Per-sample randomness derived from the sample's index alone.

Sample ``i`` of a sweep with seed ``s`` draws its uniform variates from
``SeedSequence(s, spawn_key=(i, 0))`` -- one per parameter of
:data:`~.parameters.PARAMETERS`, in that order -- and its sensor noise from
``SeedSequence(s, spawn_key=(i, 1))``. Nothing depends on which worker, batch or order a
sample is evaluated in, so a sweep gives identical samples for any number of workers, and a
resumed sweep continues with exactly the samples the interrupted one would have drawn.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ..core.errors import ParameterError
from .dispersions import Dispersions
from .parameters import PARAMETERS

SEED_MAX = 2**63 - 1


def check_seed(seed: int) -> int:
    """A sweep seed: an integer in [0, 2^63 - 1]."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) <= SEED_MAX:
        raise ParameterError("--seed", seed, f"must be an integer in [0, {SEED_MAX}]")
    return int(seed)


def uniform_variates(seed: int, index: int) -> npt.NDArray[np.float64]:
    """The uniform variates of sample ``index`` (one per parameter of :data:`PARAMETERS`)."""
    ss = np.random.SeedSequence(check_seed(seed), spawn_key=(int(index), 0))
    return np.random.default_rng(ss).random(len(PARAMETERS))


def noise_seed(seed: int, index: int) -> int:
    """The seed of sample ``index``'s sensor noise (a 32-bit integer)."""
    ss = np.random.SeedSequence(check_seed(seed), spawn_key=(int(index), 1))
    return int(ss.generate_state(1, dtype=np.uint32)[0])


def sample_values(dispersions: Dispersions, seed: int, indices) -> npt.NDArray[np.float64]:
    """The dispersed parameters' values of the given samples (len(indices) x len(names)),
    columns in ``dispersions.names`` order."""
    idx = [int(i) for i in indices]
    if not idx:
        return np.zeros((0, len(dispersions.names)))
    u = np.array([uniform_variates(seed, i) for i in idx])
    cols = {p.name: k for k, p in enumerate(PARAMETERS)}
    return np.column_stack([dist.ppf(u[:, cols[name]]) for name, dist in dispersions.distributions.items()])


__all__ = ["SEED_MAX", "check_seed", "noise_seed", "sample_values", "uniform_variates"]
