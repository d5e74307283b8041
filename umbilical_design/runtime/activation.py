"""What the runtime does once, at activation, before it builds its parts: refuse a gain file
that check-gains would fail."""

from __future__ import annotations

from ..errors import GainFileError
from ..gainfile import GainFile

__all__ = ["refuse_unverified"]


def refuse_unverified(gains: GainFile) -> None:
    """Raise :class:`GainFileError` naming every failing check-gains criterion of ``gains``."""
    from ..verify import verify_gainfile          # sympy-, click-free; loaded only at activation

    failed = [c for c in verify_gainfile(gains) if not c.ok]
    if failed:
        names = ", ".join(c.name for c in failed)
        raise GainFileError("(file)", names, f"fails {len(failed)} check-gains criteria; the runtime runs only a "
                            "verified gain file (run `umbilical-design check-gains` for the details)", path=None)
