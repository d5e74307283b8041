"""The dispersion file (``umbilical-dispersions/1``, strict TOML): per uncertain parameter a
distribution and its range, and the limits the sweep's criteria hold each sample to.

Distributions (each parameter's table in ``[parameters]``):

- ``uniform``: ``low``, ``high``;
- ``log-uniform``: ``low``, ``high`` (0 < low < high), uniform in log;
- ``normal``: ``mean``, ``std``; mean +- 9 std must lie in the parameter's accepted range (every
  variate the sampler can draw then does: it clips the uniform variate to [2^-53, 1 - 2^-53],
  where the normal quantile is +-8.2 std); else use ``truncated-normal``;
- ``truncated-normal``: ``mean``, ``std``, ``low``, ``high``: the normal restricted to [low, high].

Every value is checked on load: an unknown or missing key, a wrong type, a non-finite value, a
range outside the parameter's accepted one (:mod:`.parameters`) stops with one line naming the
field, the value and what is accepted (:class:`~umbilical_design.core.errors.ParameterError`).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ..core.schema import load_section, param
from ..core.errors import ParameterError
from ..core.safe_input import known_keys, load_toml_input, parse_toml_input, shipped_bytes, top_table
from .parameters import BY_NAME, PARAMETERS, UncertainParameter

DISPERSION_SCHEMA = "umbilical-dispersions/1"
DISTRIBUTIONS = ("uniform", "log-uniform", "normal", "truncated-normal")
NORMAL_SPAN_STD = 9.0
SHIPPED_DISPERSIONS = "data/dispersions.toml"   # relative to the package (== examples/dispersions.toml)
KIND = "a dispersion file"                      # for the loader's messages
"""A ``normal`` distribution's mean +- this many std must lie in the accepted range."""
_U_MIN = 2.0**-53

_KEYS = {"uniform": ("low", "high"), "log-uniform": ("low", "high"), "normal": ("mean", "std"),
         "truncated-normal": ("mean", "std", "low", "high")}


@dataclass(frozen=True)
class Distribution:
    """One parameter's distribution (values in the parameter's unit)."""

    kind: str
    low: float = math.nan
    high: float = math.nan
    mean: float = math.nan
    std: float = math.nan

    def ppf(self, u: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The quantile function at uniform variates ``u`` in [0, 1) (vectorised)."""
        u = np.clip(np.asarray(u, dtype=float), _U_MIN, 1.0 - _U_MIN)
        if self.kind == "uniform":
            return self.low + u * (self.high - self.low)
        if self.kind == "log-uniform":
            return np.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        from scipy import stats

        if self.kind == "normal":
            return stats.norm.ppf(u, loc=self.mean, scale=self.std)
        a, b = (self.low - self.mean) / self.std, (self.high - self.mean) / self.std
        return np.clip(stats.truncnorm.ppf(u, a, b, loc=self.mean, scale=self.std), self.low, self.high)

    @property
    def support(self) -> tuple[float, float]:
        """The interval every sampled value lies in."""
        if self.kind == "normal":
            return self.mean - NORMAL_SPAN_STD * self.std, self.mean + NORMAL_SPAN_STD * self.std
        return self.low, self.high

    def to_json(self) -> dict[str, Any]:
        return {"distribution": self.kind, **{k: getattr(self, k) for k in _KEYS[self.kind]}}


@dataclass(frozen=True, kw_only=True)
class SweepCriteria:
    """What the sweep holds each sample to, beyond the gain file's own criteria."""

    force_error_max_fraction: float = param(
        unit="1", doc="the adaptive run's final |f - f_r| may be at most this fraction of f_r", gt=0, le=1)
    settling_time_max_s: float = param(
        unit="s", doc="the adaptive run must enter, and stay in, that band within this time", gt=0, le=1e4)

    def to_json(self) -> dict[str, Any]:
        return {"force_error_max_fraction": self.force_error_max_fraction,
                "settling_time_max_s": self.settling_time_max_s}


@dataclass(frozen=True)
class Dispersions:
    """A parsed dispersion file."""

    description: str
    distributions: dict[str, Distribution]       # parameter name -> distribution, in PARAMETERS order
    criteria: SweepCriteria
    source: str
    sha256: str

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.distributions)

    def to_json(self) -> dict[str, Any]:
        return {"source": self.source, "sha256": self.sha256, "description": self.description,
                "parameters": {n: d.to_json() for n, d in self.distributions.items()},
                "criteria": self.criteria.to_json()}


def _number(field: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(field, value, "must be a finite number")
    return float(value)


def parse_distribution(p: UncertainParameter, table: Any) -> Distribution:
    """One ``[parameters.NAME]`` table, checked against the parameter's accepted range."""
    where = f"parameters.{p.name}"
    if not isinstance(table, dict):
        raise ParameterError(where, table, "must be a table with 'distribution' and its range")
    kind = table.get("distribution")
    if kind not in DISTRIBUTIONS:
        raise ParameterError(f"{where}.distribution", kind, "must be one of " + ", ".join(map(repr, DISTRIBUTIONS)))
    keys = _KEYS[kind]
    for key in table:
        if key != "distribution" and key not in keys:
            raise ParameterError(f"{where}.{key}", table[key],
                                 f"unknown key for a {kind} distribution; accepted keys: distribution, " + ", ".join(keys))
    vals = {}
    for key in keys:
        if key not in table:
            raise ParameterError(f"{where}.{key}", None, f"missing; a {kind} distribution needs " + ", ".join(keys))
        vals[key] = _number(f"{where}.{key}", table[key])
    rng = p.range_text()
    if "low" in vals:
        for key in ("low", "high"):
            if not p.contains(vals[key]):
                raise ParameterError(f"{where}.{key}", vals[key], f"must lie in the accepted range {rng}")
        if not vals["low"] < vals["high"]:
            raise ParameterError(f"{where}.high", vals["high"], f"must exceed {where}.low = {vals['low']:g}")
    if kind == "log-uniform" and not vals["low"] > 0:
        raise ParameterError(f"{where}.low", vals["low"], "must be > 0 for a log-uniform distribution")
    if "std" in vals and not vals["std"] > 0:
        raise ParameterError(f"{where}.std", vals["std"], "must be > 0")
    if kind == "truncated-normal" and not vals["low"] <= vals["mean"] + 8 * vals["std"]:
        raise ParameterError(f"{where}.mean", vals["mean"], f"must be within 8 std of [low, high] = "
                             f"[{vals['low']:g}, {vals['high']:g}] (else almost no mass is left)")
    if kind == "truncated-normal" and not vals["high"] >= vals["mean"] - 8 * vals["std"]:
        raise ParameterError(f"{where}.mean", vals["mean"], f"must be within 8 std of [low, high] = "
                             f"[{vals['low']:g}, {vals['high']:g}] (else almost no mass is left)")
    d = Distribution(kind=kind, **vals)
    if kind == "normal":
        lo, hi = d.support
        if not (p.contains(lo) and p.contains(hi)):
            raise ParameterError(f"{where}.std", vals["std"],
                                 f"mean +- {NORMAL_SPAN_STD:g} std = [{lo:.6g}, {hi:.6g}] must lie in the accepted "
                                 f"range {rng}: use a smaller std or a truncated-normal distribution")
    return d


def dispersions_from_dict(doc: Any, *, source: str = "dispersions", sha256: str = "") -> Dispersions:
    """Build :class:`Dispersions` strictly from a parsed TOML document.

    Raises
    ------
    ParameterError
        Naming the first offending key, its value and the accepted range.
    """
    known_keys(top_table(doc, source=source), ("schema", "description", "parameters", "criteria"))
    if doc.get("schema") != DISPERSION_SCHEMA:
        raise ParameterError("schema", doc.get("schema"), f"must be {DISPERSION_SCHEMA!r}")
    if not isinstance(doc.get("description"), str):
        raise ParameterError("description", doc.get("description"), "must be a string")
    params = doc.get("parameters")
    if not isinstance(params, dict) or not params:
        raise ParameterError("parameters", params, "must be a table of at least one parameter: "
                             + ", ".join(BY_NAME))
    for name in params:
        if name not in BY_NAME:
            raise ParameterError(f"parameters.{name}", params[name], "unknown parameter; accepted: " + ", ".join(BY_NAME))
    dists = {p.name: parse_distribution(p, params[p.name]) for p in PARAMETERS if p.name in params}
    if "criteria" not in doc:
        raise ParameterError("criteria", None, "missing section (force_error_max_fraction, settling_time_max_s)")
    crit = load_section(SweepCriteria, doc["criteria"], "criteria.")
    return Dispersions(description=doc["description"], distributions=dists, criteria=crit, source=source,
                       sha256=sha256)


def parse_dispersion_bytes(data: bytes, *, source: str = "dispersions") -> Dispersions:
    """Parse dispersion-file bytes (UTF-8 TOML) strictly (``safe_input.parse_toml_input``)."""
    doc = parse_toml_input(data, source=source, kind=KIND)
    return dispersions_from_dict(doc, source=source, sha256=hashlib.sha256(data).hexdigest())


def shipped_dispersion_bytes() -> bytes:
    """Bytes of the dispersion file shipped with the package (for the shipped rig)."""
    return shipped_bytes(SHIPPED_DISPERSIONS)


def load_dispersions(path: str | Path | None = None) -> Dispersions:
    """The dispersion file at ``path`` (``--dispersions``), or the one shipped for the shipped rig.

    The bytes are read and parsed by the package's one strict TOML loader (``safe_input.load_toml_input``);
    :func:`dispersions_from_dict` checks each distribution against ``robustness.parameters``.

    Raises
    ------
    ParameterError
        ``--dispersions = path`` when it is no regular file of at most 1 MB; the path when it is
        not UTF-8 TOML; an unknown parameter, a distribution's key or bound out of range.
    """
    src = load_toml_input(path, option="--dispersions", shipped=SHIPPED_DISPERSIONS,
                          shipped_source="<shipped dispersions>", kind=KIND)
    return dispersions_from_dict(src.doc, source=src.source, sha256=src.sha256)


__all__ = ["DISPERSION_SCHEMA", "DISTRIBUTIONS", "Dispersions", "Distribution", "SweepCriteria",
           "dispersions_from_dict", "load_dispersions", "parse_dispersion_bytes", "parse_distribution",
           "shipped_dispersion_bytes"]
