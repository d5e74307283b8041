"""The public API: docs/api.md's example runs as written, and importing the package stays light."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from tests.conftest import REPO


def _example() -> str:
    text = (REPO / "docs" / "api.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 1, "docs/api.md must hold exactly one python example"
    return blocks[0]


@pytest.mark.slow
def test_the_documented_example_runs():
    out = subprocess.run([sys.executable, "-c", _example()], capture_output=True, text=True, cwd=REPO, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "V/m" in out.stdout


def test_every_documented_entry_point_resolves():
    import umbilical_design as ud

    for name in ud.__all__:
        assert getattr(ud, name) is not None, name
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        ud.nothing  # noqa: B018


def test_importing_the_package_loads_no_numerical_library():
    probe = "import sys, umbilical_design; print(sorted(m for m in ('numpy', 'scipy', 'sympy', 'matplotlib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=REPO, timeout=60)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr
