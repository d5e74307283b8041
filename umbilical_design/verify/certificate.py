"""The [certificate] section's binding (``gainfile_certificate``), recomputed from the file and
the dispersion file's digest alone; no sample is re-run here (``check-gains --full`` re-runs
them: ``robustness.certificate_check``).

- ``certificate.inputs``: its digests of the [plant] copy and of the design sections are the
  file's (else it certified other gains: stale, or copied from another file);
- ``certificate.dispersions``: it sampled the dispersion file checked against (the one given,
  else the shipped one);
- ``certificate.seal``: its seal is that of its fields (else a figure was edited by hand);
- ``certificate.bounds``: each stored bound is the one its counts give at its confidence
  (within :data:`BOUND_REL`), and the verdict is what bounds and targets say;
- ``certificate.verdict``: the certificate passed (a failed one fails the file: the design's
  failure probability is not shown to be within its targets).
"""

from __future__ import annotations

from ..gainfile.file import GainFile
from ..gainfile.certificate import names_of
from ..gainfile.file import binding_digests, certified_sections
from .checks import Checks

BOUND_REL = 1e-9
"""Stored bound vs the recomputation (the same closed form or beta quantile): relative tolerance."""

CERTIFY_STEP = "umbilical-design certify FILE"


def _digest_pair(stored: str, found: str) -> str:
    return f"stored {stored[:12]}..., the file gives {found[:12]}..."


def verify_certificate(gf: GainFile, c: Checks, *, dispersions_sha256: str, dispersions_source: str) -> None:
    """Add the binding checks of ``gf``'s [certificate] section (which it must have) to ``c``."""
    from ..numerics.failure_bound import failure_bound

    cert = gf.certificate
    digests = binding_digests(gf)
    stale = [k for k in ("plant_sha256", "sections_sha256") if getattr(cert, k) != digests[k]]
    sections = ", ".join(certified_sections(gf))
    if cert.sections != sections and "sections_sha256" not in stale:
        stale.append("sections_sha256")
    what = {"plant_sha256": "the [plant] copy", "sections_sha256": "the design sections"}
    c.add("certificate.inputs", not stale, [getattr(cert, k)[:12] for k in stale], [digests[k][:12] for k in stale],
          "the certificate is bound to this file's plant and sections" if not stale else
          "stale certificate: " + "; ".join(f"{what[k]} ({_digest_pair(getattr(cert, k), digests[k])})" for k in stale)
          + f" changed since it was made (or it was copied from another file); rerun `{CERTIFY_STEP}`")
    same = cert.dispersions_sha256 == dispersions_sha256
    c.add("certificate.dispersions", same, cert.dispersions_sha256[:12], dispersions_sha256[:12],
          f"the certificate sampled {dispersions_source} (sha256 {dispersions_sha256[:12]}...)" if same else
          f"the certificate sampled another dispersion file ({cert.dispersions_source}, sha256 "
          f"{cert.dispersions_sha256[:12]}...) than {dispersions_source} (sha256 {dispersions_sha256[:12]}...); give "
          f"that file with --dispersions, or rerun `{CERTIFY_STEP} --dispersions FILE`")
    seal = cert.seal()
    c.add("certificate.seal", seal == cert.result_sha256, cert.result_sha256[:12], seal[:12],
          "the certificate's figures are those certify wrote" if seal == cert.result_sha256 else
          f"the [certificate] figures do not match their seal: edited by hand; rerun `{CERTIFY_STEP}`")
    problems = []
    passed = True
    for part in ("cheap", "docking"):
        n, k = getattr(cert, f"{part}_samples"), getattr(cert, f"{part}_failures")
        stored, target = getattr(cert, f"{part}_bound"), getattr(cert, f"{part}_target")
        again = failure_bound(k, n, cert.confidence)
        if abs(stored - again) > BOUND_REL * max(abs(again), 1e-300):
            problems.append(f"{part} bound {stored:.10g} but {k} failures of {n} give {again:.10g}")
        if k < max((int(v) for v in getattr(cert, f"{part}_criterion_failures")), default=0):
            problems.append(f"{part}: {k} failing samples but a criterion failed more often")
        passed = passed and again <= target
    if cert.passed != passed:
        problems.append(f"verdict {cert.verdict!r} but the bounds against the targets say "
                        f"{'pass' if passed else 'fail'}")
    c.add("certificate.bounds", not problems, problems[0] if problems else cert.verdict, "the counts' bounds",
          "the stored bounds and the verdict are those the counts give" if not problems else "; ".join(problems))
    c.add("certificate.verdict", cert.passed, _part_text(cert), "every bound within its target",
          f"certified: {_part_text(cert)}" if cert.passed else f"the certificate FAILED: {_part_text(cert)}"
          + _failing_criteria(cert))


def _part_text(cert) -> str:
    return "; ".join(f"{part} {getattr(cert, f'{part}_failures')} of {getattr(cert, f'{part}_samples')} fail, bound "
                     f"{100 * getattr(cert, f'{part}_bound'):.3g} % vs {100 * getattr(cert, f'{part}_target'):g} %"
                     for part in ("cheap", "docking")) + f" at {100 * cert.confidence:g} %"


def _failing_criteria(cert) -> str:
    out = []
    for part in ("cheap", "docking"):
        for name, k in zip(names_of(getattr(cert, f"{part}_criteria")), getattr(cert, f"{part}_criterion_failures")):
            if k:
                out.append(f"{name} {int(k)}")
    return f" (failures per criterion: {', '.join(out)})" if out else ""


__all__ = ["BOUND_REL", "CERTIFY_STEP", "verify_certificate"]
