"""The public surface: what a user calls is exported from its package and documented in
numpydoc (Parameters with units where it takes any, Returns for a function that returns, an
Example)."""

from __future__ import annotations

import importlib
import inspect

import pytest

PACKAGES = ["umbilical_design.runtime", "umbilical_design.laws.hydraulic", "umbilical_design.laws.impedance",
            "umbilical_design.laws.platform", "umbilical_design.laws.vision"]

# exported, not yet in numpydoc: this list may only shrink (the test fails when one is fixed
# and still listed, and for any new export without the sections)
KNOWN_GAPS: set[str] = set()


def exported():
    for name in PACKAGES:
        pkg = importlib.import_module(name)
        for attr in pkg.__all__:
            obj = getattr(pkg, attr)
            if callable(obj):
                yield f"{name}.{attr}", obj


def missing_sections(obj) -> list[str]:
    doc = inspect.getdoc(obj) or ""
    need = ["Examples"]
    target = obj.__init__ if inspect.isclass(obj) else obj
    try:
        params = [p for p in inspect.signature(target).parameters if p not in ("self", "cls")]
    except (TypeError, ValueError):
        params = []
    if params and not (inspect.isclass(obj) and "Attributes" in doc):
        need.append("Parameters")
    if inspect.isfunction(obj) and inspect.signature(obj).return_annotation not in (None, "None"):
        need.append("Returns")                   # (a function that fills its argument returns nothing)
    return [s for s in need if f"{s}\n" + "-" * len(s) not in doc]


@pytest.mark.parametrize("name,obj", list(exported()), ids=lambda v: v if isinstance(v, str) else "")
def test_exported_callables_carry_numpydoc(name, obj):
    missing = missing_sections(obj)
    if name in KNOWN_GAPS:
        assert missing, f"{name} is documented now: remove it from KNOWN_GAPS"
    else:
        assert not missing, f"{name} lacks the numpydoc section(s) {missing}"


def test_every_package_exports_what_its_all_names():
    for name in PACKAGES:
        pkg = importlib.import_module(name)
        assert pkg.__all__ and all(hasattr(pkg, a) for a in pkg.__all__)
    assert KNOWN_GAPS <= {n for n, _ in exported()}
