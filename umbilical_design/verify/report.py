"""The report of a check-gains run: per file, per check; text and JSON."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..core.errors import one_line
from .checks import Check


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
                "certificate": self.certificate, "checks": [c.to_json() for c in self.checks]}


@dataclass(frozen=True)
class CheckReport:
    """The files' reports and the plant file they were checked against (None: none given)."""

    files: tuple[FileReport, ...] = field(default=())
    plant: str | None = None

    @property
    def plant_note(self) -> str:
        if self.plant is not None:
            return f"plant: checked against {self.plant} (SHA-256 and contents)"
        return ("plant: NOT checked against a source (no --plant): each file was verified against its "
                "own [plant] copy, so a consistent edit of [plant] and the sections would pass; "
                "a CI gate passes --plant with the rig's plant file")

    @property
    def exit_code(self) -> int:
        if any(f.error is not None for f in self.files):
            return 2
        return 0 if all(f.ok for f in self.files) else 1

    def to_json(self) -> dict[str, Any]:
        return {"ok": self.exit_code == 0, "exit_code": self.exit_code,
                "plant_checked": self.plant is not None, "plant": self.plant, "plant_note": self.plant_note,
                "files": [f.to_json() for f in self.files]}

    def summary(self) -> str:
        lines = []
        for f in self.files:
            if f.error is not None:
                lines.append(f"{f.path}: UNREADABLE: {f.error}")
                continue
            failed = [c for c in f.checks if not c.ok]
            for c in failed:
                lines.append(f"{f.path}: FAIL {c.name}: {c.message} (value {_short(c.value)}, limit {_short(c.limit)})")
            if f.docking is not None:
                lines.append(f"{f.path}: docking: {f.docking['status']}")
            if f.certificate is not None:
                lines.append(f"{f.path}: certificate: {f.certificate['status']}")
            lines.append(f"{f.path}: {'ok' if not failed else 'FAILED'}: {len(f.checks) - len(failed)} of "
                         f"{len(f.checks)} checks pass")
        lines.append(self.plant_note)
        # each line escaped (a file's strings may hold control characters) and bounded
        return "\n".join(one_line(ln, 2000) for ln in lines)


def _short(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return "[" + ", ".join(_short(x) for x in v) + "]"
    return str(v)


