"""Gain-file section ``[certificate]``: the stored gains evaluated on an independent validation
sample of the rig's dispersions (``umbilical-design certify``, :mod:`.robustness.certificate`),
the failure-probability bound the counts give, and the verdict -- bound to what it certified.

Two parts, each with its sample size, failures, bound, target and per-criterion failure counts,
least margins and worst samples: ``cheap`` (every evaluation of the robustness sweep but the
docking simulation: the coupled platform over the workspace grid, the contact verdicts, the
adaptive force loop, the following verdicts) and ``docking`` (the closed-loop docking
simulation of ``inserting`` and ``following`` with the runtime on the file).

The binding: ``plant_sha256`` and ``sections_sha256`` are the digests of the [plant] copy and of
the design sections the runtime runs (``gainfile_docking.input_digests``: every section but the
proofs [docking] and [certificate]), ``dispersions_sha256`` the SHA-256 of the dispersion file's
bytes; ``result_sha256`` seals every other field. A failed certificate is stored with
``verdict = "fail"`` (check-gains fails a file whose certificate failed). Any change of a
section it certified removes it (``gainfile_update.DEPENDS_ON``).

Worst margins: per criterion the least *finite* margin over the sample (a sample whose margin
is not finite -- a diverged evaluation -- fails and is counted, its margin is not a number to
store; 0 is stored when no margin was finite); the worst sample is the one with the least
margin, a non-finite one first.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..core.schema import check_bounds, param, section_to_dict
from ..core.errors import GainFileError
from .docking import canonical_sha256

VERDICTS = ("pass", "fail")


def _error(field: str, value: object, accepted: str) -> GainFileError:
    return GainFileError(field, value, accepted)


def _sha(doc: str) -> Any:
    return param(unit="", doc=f"SHA-256 of {doc}", kind=str)


def _part(name: str, what: str) -> dict[str, Any]:
    """The fields of one part (``cheap`` or ``docking``)."""
    return {
        f"{name}_samples": param(unit="", doc=f"samples of {what}", kind=int, ge=1),
        f"{name}_failures": param(unit="", doc="samples failing at least one criterion", kind=int, ge=0),
        f"{name}_bound": param(unit="1", doc="failure-probability upper bound at the confidence", ge=0, le=1),
        f"{name}_target": param(unit="1", doc="the failure probability the certificate is held to", gt=0, lt=1),
        f"{name}_criteria": param(unit="", doc="the criteria judged (comma-separated)", kind=str),
        f"{name}_criterion_failures": param(unit="", doc="failures per criterion (criteria order)", kind=list, ge=0),
        f"{name}_worst_margins": param(unit="1", doc="least finite margin per criterion (each in its criterion's "
                                       "unit)", kind=list),
        f"{name}_worst_samples": param(unit="", doc="index of the sample with the least margin per criterion",
                                       kind=list, ge=0),
        f"{name}_duration_s": param(unit="s", doc="wall time of the part", ge=0),
    }


_CHEAP = _part("cheap", "the cheap criteria")
_DOCKING = _part("docking", "the closed-loop docking runs")


@dataclass(frozen=True, kw_only=True)
class CertificateSection:
    """The validation certificate of the file (see the module notes)."""

    verdict: str = param(unit="", doc="'pass': every bound within its target; else 'fail'", kind=str,
                         choices=VERDICTS)
    confidence: float = param(unit="1", doc="confidence of the bounds (1 - beta)", gt=0, lt=1)
    seed: int = param(unit="", doc="seed of the validation sample (distinct from the design's)", kind=int, ge=0)
    dispersions_source: str = param(unit="", doc="the dispersion file sampled", kind=str)
    dispersions_sha256: str = _sha("the dispersion file's bytes")
    plant_sha256: str = _sha("the [plant] copy (canonical)")
    sections_sha256: str = _sha("the design sections certified (canonical)")
    sections: str = param(unit="", doc="the design sections certified (comma-separated)", kind=str)
    tool_version: str = param(unit="", doc="umbilical-design version that certified", kind=str)
    docking_scenarios: str = param(unit="", doc="the docking scenarios run on every docking sample", kind=str)
    cheap_samples: int = _CHEAP["cheap_samples"]
    cheap_failures: int = _CHEAP["cheap_failures"]
    cheap_bound: float = _CHEAP["cheap_bound"]
    cheap_target: float = _CHEAP["cheap_target"]
    cheap_criteria: str = _CHEAP["cheap_criteria"]
    cheap_criterion_failures: tuple[float, ...] = _CHEAP["cheap_criterion_failures"]
    cheap_worst_margins: tuple[float, ...] = _CHEAP["cheap_worst_margins"]
    cheap_worst_samples: tuple[float, ...] = _CHEAP["cheap_worst_samples"]
    cheap_duration_s: float = _CHEAP["cheap_duration_s"]
    docking_samples: int = _DOCKING["docking_samples"]
    docking_failures: int = _DOCKING["docking_failures"]
    docking_bound: float = _DOCKING["docking_bound"]
    docking_target: float = _DOCKING["docking_target"]
    docking_criteria: str = _DOCKING["docking_criteria"]
    docking_criterion_failures: tuple[float, ...] = _DOCKING["docking_criterion_failures"]
    docking_worst_margins: tuple[float, ...] = _DOCKING["docking_worst_margins"]
    docking_worst_samples: tuple[float, ...] = _DOCKING["docking_worst_samples"]
    docking_duration_s: float = _DOCKING["docking_duration_s"]
    docking_run_failures: str = param(unit="", doc="the runs' failed criteria: 'scenario: criterion runs, ...; ...'",
                                      kind=str)
    result_sha256: str = _sha("every other field of this section (the seal)")

    def __post_init__(self) -> None:
        check_bounds(self, "certificate.", _error)
        for part in ("cheap", "docking"):
            n, k = getattr(self, f"{part}_samples"), getattr(self, f"{part}_failures")
            if k > n:
                raise _error(f"certificate.{part}_failures", k, f"must be <= {part}_samples = {n}")
            names = names_of(getattr(self, f"{part}_criteria"))
            for key in ("criterion_failures", "worst_margins", "worst_samples"):
                v = getattr(self, f"{part}_{key}")
                if len(v) != len(names):
                    raise _error(f"certificate.{part}_{key}", list(v), f"must have one entry per criterion of "
                                 f"{part}_criteria ({len(names)})")

    @property
    def passed(self) -> bool:
        return self.verdict == "pass"

    def unsealed(self) -> dict[str, Any]:
        """Every field but the seal, as the file holds it."""
        d = section_to_dict(self)
        d.pop("result_sha256")
        return d

    def seal(self) -> str:
        """The seal this section's other fields give."""
        return canonical_sha256(self.unsealed())

    def sealed(self) -> "CertificateSection":
        """This section with its seal recomputed."""
        from dataclasses import replace

        return replace(self, result_sha256=self.seal())


def names_of(text: str) -> list[str]:
    """The names of a comma-separated field."""
    return [n.strip() for n in text.split(",") if n.strip()]


__all__ = ["CertificateSection", "VERDICTS", "names_of"]
