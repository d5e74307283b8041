"""One criterion (:class:`Check`) and the collector every verification module adds to."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..core.tolerance import REL_CLOSED_FORM as REL
from ..core.tolerance import REL_NUMERICAL as REL_EVIDENCE
from ..core.tolerance import close

__all__ = ["REL", "REL_EVIDENCE", "Check", "Checks", "close"]


@dataclass(frozen=True)
class Check:
    """One criterion: its name, verdict, the value found and the limit it is held to."""

    name: str
    ok: bool
    value: Any
    limit: Any
    message: str

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "ok": self.ok, "value": self.value, "limit": self.limit,
                "message": self.message}


class Checks:
    def __init__(self) -> None:
        self.items: list[Check] = []

    def add(self, name: str, ok: bool, value: Any, limit: Any, message: str) -> None:
        self.items.append(Check(name, bool(ok), value, limit, message))

    def evidence(self, name: str, pairs: list[tuple[str, float, float]], rel: float, abs_: float = 0.0) -> None:
        bad = [(k, s, r) for k, s, r in pairs if not close(s, r, rel, abs_)]
        if bad:
            k, s, r = bad[0]
            self.add(name, False, s, r, f"stored {k} = {s:.10g} but the recomputation gives {r:.10g}: "
                                        f"stale or edited by hand ({len(bad)} field(s) disagree); rerun the design")
        else:
            self.add(name, True, len(pairs), len(pairs), f"{len(pairs)} stored figure(s) agree with the recomputation")


