"""Small modules: no file of the package over 400 lines. A file
that grows past it is split by responsibility (as ``runtime/controller.py`` was into
``activation``, ``transitions``, ``standby``), not trimmed of its comments."""

from __future__ import annotations

from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "umbilical_design"
MAX_LINES = 400


def test_no_package_file_is_over_400_lines():
    sizes = {p.relative_to(PACKAGE.parent).as_posix(): len(p.read_text(encoding="utf-8").splitlines())
             for p in sorted(PACKAGE.rglob("*.py"))}
    assert len(sizes) > 100                        # the package was found (not an empty glob)
    over = {name: n for name, n in sizes.items() if n > MAX_LINES}
    assert not over, f"over {MAX_LINES} lines (split by responsibility): {over}"
