"""``check-gains``'s certificate checks above the binding (``verify.certificate``): with
``full``, the certificate re-run at its stored sample sizes, seed, confidence and targets, and
compared with the stored one.

Tolerances of the comparison: the sample sizes, the failure counts (per part and per
criterion), the worst samples' indices and the verdict exactly; each least margin within
:data:`RERUN_REL` relative or :data:`RERUN_ABS` absolute (the samples are drawn from the seed
and index alone and every evaluation is deterministic, so on the machine that certified the
re-run agrees exactly; the tolerance absorbs only another floating-point library's last bits);
the durations, the tool version and the dispersion file's path (its digest is compared) are not.
"""

from __future__ import annotations

from typing import Any

from ..gainfile.file import GainFile
from ..gainfile.certificate import names_of
from ..verify.checks import Check, close

RERUN_REL = 1e-6
RERUN_ABS = 1e-9


def rerun_certificate(gf: GainFile, dispersions: Any, *, jobs: int, scheduler: str | None, gains_sha256: str,
                      progress=None):
    """The certificate of ``gf`` re-run at its stored sizes, seed, confidence and targets."""
    from .certificate import CertifyRequest, run_certificate

    cert = gf.certificate
    request = CertifyRequest(cheap_samples=cert.cheap_samples, docking_samples=cert.docking_samples,
                             epsilon_cheap=cert.cheap_target, epsilon_docking=cert.docking_target,
                             confidence=cert.confidence, seed=cert.seed, jobs=jobs, scheduler=scheduler)
    return run_certificate(gf, gf.plant, dispersions, request, gains_sha256=gains_sha256,
                           plant_sha256=gf.plant_sha256, progress=progress)


def compare_certificates(stored, again) -> list[tuple[str, object, object]]:
    """Fields of two [certificate] sections that differ beyond the tolerances (module notes):
    (name, stored, re-run)."""
    skip = {"cheap_duration_s", "docking_duration_s", "result_sha256", "tool_version", "dispersions_source"}
    diffs = []
    for name, a in stored.unsealed().items():
        if name in skip:
            continue
        b = getattr(again, name)
        b = list(b) if isinstance(b, tuple) else b
        if name.endswith("_worst_margins"):
            if len(a) != len(b) or any(not _close(x, y) for x, y in zip(a, b)):
                diffs.append((name, a, b))
        elif name.endswith("_bound"):
            if not _close(a, b):
                diffs.append((name, a, b))
        elif a != b:
            diffs.append((name, a, b))
    return diffs


def _close(a: float, b: float) -> bool:
    return a == b or close(a, b, RERUN_REL, RERUN_ABS)


def rerun_check(gf: GainFile, dispersions: Any, *, jobs: int, scheduler: str | None, gains_sha256: str) -> Check:
    """``certificate.rerun``: the re-run reproduces the stored certificate (module notes)."""
    from ..core.errors import GainFileError, ParameterError

    cert = gf.certificate
    try:
        again = rerun_certificate(gf, dispersions, jobs=jobs, scheduler=scheduler, gains_sha256=gains_sha256)
    except (ParameterError, GainFileError) as exc:
        return Check("certificate.rerun", False, "refused", "a re-run", f"cannot re-run the certificate: {exc}")
    diffs = compare_certificates(cert, again.section())
    n = cert.cheap_samples + cert.docking_samples
    wall = again.cheap.duration_s + again.docking.duration_s
    if diffs:
        name, a, b = diffs[0]
        return Check("certificate.rerun", False, a, b, f"the re-run DIFFERS from the stored certificate: {name} "
                     f"stored {a!r}, re-run {b!r} ({len(diffs)} field(s) differ)")
    crit = names_of(cert.cheap_criteria) + names_of(cert.docking_criteria)
    return Check("certificate.rerun", True, n, n,
                 f"the re-run reproduces the stored certificate ({cert.cheap_samples} + {cert.docking_samples} "
                 f"samples, {len(crit)} criteria; counts exactly, margins within {RERUN_REL:g} relative / "
                 f"{RERUN_ABS:g} absolute) in {wall:.3g} s")


__all__ = ["RERUN_ABS", "RERUN_REL", "compare_certificates", "rerun_certificate", "rerun_check"]
