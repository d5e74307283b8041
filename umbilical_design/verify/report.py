"""The report of a check-gains run: per file, per check; text and JSON."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..core.errors import one_line
from .checks import Check
from .criteria import CRITERIA, check_line, check_text


@dataclass(frozen=True)
class FileReport:
    path: str
    checks: tuple[Check, ...] = ()
    error: str | None = None
    docking: dict | None = None     # check-gains' docking status: {"present", "re_run", "status"}
    certificate: dict | None = None  # check-gains' certificate status: {"present", "re_run", "status"}

    @property
    def ok(self) -> bool:
        return self.error is None and all(c.ok for c in self.checks)

    def to_json(self) -> dict[str, Any]:
        return {"path": self.path, "ok": self.ok, "error": self.error, "docking": self.docking,
                "certificate": self.certificate, "checks": [_with_display(c) for c in self.checks]}


@dataclass(frozen=True)
class CheckReport:
    """The files' reports and the plant file they were checked against (None: none given)."""

    files: tuple[FileReport, ...] = field(default=())
    plant: str | None = None

    @property
    def plant_note(self) -> str:
        if self.plant is not None:
            return f"plant: checked against {self.plant} (SHA-256 and contents)"
        from .unchecked import unchecked_summary, unchecked_without_plant

        return ("plant: NOT checked against a source (no --plant): each file was verified against its "
                "own [plant] copy, so a consistent edit of [plant] and the sections would pass; "
                f"not checked at all, the {len(unchecked_without_plant())} numbers the runtime takes from the copy "
                f"that no check re-derives: {unchecked_summary()}; the runtime activates such a file only against "
                "the rig's plant file (plant=) or with a signed attestation (check-gains --plant PLANT --sign KEY); "
                "a CI gate passes --plant with the rig's plant file")

    @property
    def exit_code(self) -> int:
        if any(f.error is not None for f in self.files):
            return 2
        return 0 if all(f.ok for f in self.files) else 1

    def to_json(self) -> dict[str, Any]:
        return {"ok": self.exit_code == 0, "exit_code": self.exit_code,
                "plant_checked": self.plant is not None, "plant": self.plant, "plant_note": self.plant_note,
                "unchecked": [] if self.plant is not None else [{"field": n, "why": w} for n, w in _unchecked()],
                "files": [f.to_json() for f in self.files]}

    def summary(self, *, every: bool = False) -> str:
        """The lines a person reads: each failed criterion (``every``: each criterion) in
        engineering units with its margin (``verify.criteria``), the docking and certificate
        status, and per file the count, saying what it counts (:func:`count_note`)."""
        lines = []
        for f in self.files:
            if f.error is not None:
                lines.append(f"{f.path}: UNREADABLE: {f.error}")
                continue
            failed = [c for c in f.checks if not c.ok]
            for c in (f.checks if every else failed):
                lines.append(f"{f.path}: {check_line(c)}")
            if f.docking is not None:
                lines.append(f"{f.path}: docking: {f.docking['status']}")
            if f.certificate is not None:
                lines.append(f"{f.path}: certificate: {f.certificate['status']}")
            note = count_note(f.checks, plant_checked=self.plant is not None, docking=f.docking)
            lines.append(f"{f.path}: {'ok' if not failed else 'FAILED'}: {len(f.checks) - len(failed)} of "
                         f"{len(f.checks)} checks pass" + (f" ({note})" if note else ""))
        lines.append(self.plant_note)
        # each line escaped (a file's strings may hold control characters) and bounded
        return "\n".join(one_line(ln, 2000) for ln in lines)


def _unchecked() -> tuple[tuple[str, str], ...]:
    from .unchecked import unchecked_without_plant

    return unchecked_without_plant()


def _with_display(c: Check) -> dict[str, Any]:
    """A check's JSON (SI) and, under "display", the strings the console prints for it."""
    t = check_text(c)
    return {**c.to_json(), "display": {"label": t.label, "value": t.value, "limit": t.limit, "margin": t.margin}}


def count_note(checks: tuple[Check, ...] | list[Check], *, plant_checked: bool = True,
               docking: dict | None = None) -> str:
    """What a count of ``checks`` holds beyond the file's own criteria, read from their names
    (the same file counts differently by command: docs/commands.md's table): the plant file's
    provenance checks (``--plant``), the coupled platform (``--no-coupled`` leaves it out),
    the docking proof bound and whether it was re-run (``--full``; ``docking``: check-gains'
    docking status, None where the proof was just run), the certificate's."""
    names = {c.name for c in checks}
    parts = []
    if not plant_checked and "provenance.plant_sha256" not in names:
        n_plant = sum(1 for name in CRITERIA if name.startswith("provenance.plant_"))
        parts.append(f"no --plant: the {n_plant} plant-file checks not run")
    if not any(n.startswith("coupled.") for n in names):
        parts.append("--no-coupled: the coupled platform's checks not run")
    if "docking.rerun" in names:
        parts.append("the docking proof bound and re-run")
    elif "docking.inputs" in names and docking is not None:
        parts.append("the docking proof bound, not re-run: --full re-runs it")
    elif "docking.inputs" in names:           # (design: the proof it has just run)
        parts.append("the docking proof bound")
    elif "docking.proven" in names:           # (required and missing: it fails)
        parts.append("not proven: no [docking] section")
    elif not any(n.startswith("docking.") for n in names):
        parts.append("no docking proof to bind: no [docking] section")
    cert = [n for n in names if n.startswith("certificate.")]
    if cert:
        parts.append(f"with the certificate's {len(cert)}" + (", re-run" if "certificate.rerun" in names else ""))
    return "; ".join(parts)


