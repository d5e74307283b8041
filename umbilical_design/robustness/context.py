"""What every sample of a sweep shares: the gain file, the nominal truth, the dispersions, the
seed and the evaluations. Built once on the driver; the Dask runner scatters it to every
worker once (it pickles: plain dataclasses and numpy arrays)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..core.errors import ParameterError
from .criteria import Evaluation, columns, registry
from .dispersions import Dispersions
from .sampling import check_seed, noise_seed, sample_values
from .truth import Truth, make_truth


@dataclass(frozen=True)
class SweepContext:
    """One sweep's shared inputs (see the module docstring).

    Attributes
    ----------
    gains
        The gain file (``GainFile``) whose stored gains every sample evaluates.
    plant
        The nominal truth: the rig's plant file, else the gain file's copy of it.
    dispersions, seed
        What is dispersed, and the sweep's seed (:mod:`.sampling`).
    evaluations
        The evaluations every sample runs, in registry order.
    """

    gains: Any
    plant: Any
    dispersions: Dispersions
    seed: int
    evaluations: tuple[Evaluation, ...]
    cache: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def columns(self) -> list[str]:
        return columns(self.evaluations)

    @property
    def criterion_names(self) -> list[str]:
        return [c.name for ev in self.evaluations for c in ev.criteria]

    def truth(self, index: int, values=None) -> Truth:
        """Sample ``index``'s truth (``values``: its parameter values if already drawn)."""
        if values is None:
            values = sample_values(self.dispersions, self.seed, [index])[0]
        return make_truth(self.plant, index, dict(zip(self.dispersions.names, (float(v) for v in values))),
                          noise_seed(self.seed, index))

    def cached(self, key: str, build) -> Any:
        """A per-process cache of things derived from the nominal inputs (the runtime's
        decoupling law, its observer): built on first use on each worker, never pickled."""
        if key not in self.cache:
            self.cache[key] = build()
        return self.cache[key]

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state["cache"] = {}
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)


def select_evaluations(names: tuple[str, ...] | None, *, docking: bool = False) -> tuple[Evaluation, ...]:
    """The evaluations to run: ``names`` (None: every default one available; ``("cheap",)``:
    those of them that take milliseconds a sample), plus ``docking`` when asked.

    Raises
    ------
    ParameterError
        An unknown name, or an evaluation that is not available in this installation.
    """
    reg = registry()
    if names is None or tuple(names) == ("cheap",):
        cheap = names is not None
        chosen = [n for n, ev in reg.items() if ev.default and ev.available() is None and (ev.cheap or not cheap)]
    else:
        chosen = list(dict.fromkeys(names))
        for n in chosen:
            if n not in reg:
                raise ParameterError("--criteria", n, "unknown evaluation; accepted: " + ", ".join(reg))
    if docking and "docking" not in chosen:
        chosen.append("docking")
    for n in chosen:
        why = reg[n].available()
        if why is not None:
            raise ParameterError("--docking" if n == "docking" else "--criteria", n, f"not available: {why}")
    if not chosen:
        raise ParameterError("--criteria", "", "no evaluation selected")
    return tuple(reg[n] for n in reg if n in chosen)


def make_context(gains: Any, plant: Any, dispersions: Dispersions, *, seed: int,
                 evaluations: tuple[Evaluation, ...]) -> SweepContext:
    """A :class:`SweepContext`, the gain file checked for the sections the evaluations need."""
    need = {"coupled": ("hydraulic",), "contact": ("hydraulic", "impedance"),
            "adaptive": ("hydraulic", "impedance", "adaptive"), "following": ("hydraulic", "impedance"),
            "docking": ("hydraulic", "impedance", "adaptive")}
    for ev in evaluations:
        for section in need.get(ev.name, ()):
            if gains.sections.get(section) is None:
                raise ParameterError("GAINS", gains.plant_source, f"has no [{section}] section, which the "
                                     f"'{ev.name}' evaluation needs (run `umbilical-design design` first)")
    return SweepContext(gains=gains, plant=plant, dispersions=dispersions, seed=check_seed(seed),
                        evaluations=evaluations)


__all__ = ["SweepContext", "make_context", "select_evaluations"]
