"""Imports point down only (DESIGN.md, "Layers"): every ``umbilical_design`` import in every
module -- at the top or inside a function -- goes to the same layer or a lower one. The graph is
read from the source (``ast``), so a lazy upward import fails too."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "umbilical_design"

# the lowest layer first; a module's layer is that of the longest prefix listed here
LAYERS = [
    ("base", ["umbilical_design", "umbilical_design.errors", "umbilical_design._schema", "umbilical_design._ops",
              "umbilical_design.atomic"]),
    ("parameters", ["umbilical_design.parameters", "umbilical_design.plant", "umbilical_design.params",
                    "umbilical_design.dynamics.params", "umbilical_design.vision.params",
                    "umbilical_design.impedance.params", "umbilical_design.plant_sections",
                    "umbilical_design.impedance.following_params", "umbilical_design.dynamics.docking_params",
                    "umbilical_design.impedance.compliance_params", "umbilical_design.sensor_params"]),
    ("laws", ["umbilical_design.lti", "umbilical_design.hydraulic.servo", "umbilical_design.hydraulic.valve",
              "umbilical_design.hydraulic.command", "umbilical_design.hydraulic.observer",
              "umbilical_design.impedance.adaptive", "umbilical_design.impedance.target",
              "umbilical_design.impedance.contact", "umbilical_design.impedance.force_error",
              "umbilical_design.impedance.stability", "umbilical_design.kinematics", "umbilical_design.trajectory",
              "umbilical_design.vision", "umbilical_design.dynamics", "umbilical_design.laws",
              "umbilical_design.hydraulic", "umbilical_design.impedance", "umbilical_design.sim.casadi_ops"]),
    ("design", ["umbilical_design.hydraulic.three_state", "umbilical_design.hydraulic.pid",
                "umbilical_design.hydraulic.place", "umbilical_design.hydraulic.flow_study",
                "umbilical_design.hydraulic.symbolic", "umbilical_design.impedance.check",
                "umbilical_design.impedance.following_check",
                "umbilical_design.dynamics.design_search", "umbilical_design.dynamics.study",
                "umbilical_design.sim", "umbilical_design.sim.single_axis", "umbilical_design.sim.adaptive_job",
                "umbilical_design.workspace", "umbilical_design.dynamics.design_search",
                "umbilical_design.dynamics.study"]),
    ("gain file, verification", ["umbilical_design.gainfile", "umbilical_design.gainfile_sections",
                                 "umbilical_design.gainfile_docking",
                                 "umbilical_design.verify", "umbilical_design.gainfile_following"]),
    ("runtime", ["umbilical_design.runtime"]),
    ("simulation of the rig, robustness", ["umbilical_design.sim.docking", "umbilical_design.robustness",
                                           "umbilical_design.sim.following_runs",
                                           "umbilical_design.sim.world", "umbilical_design.sim.docking_device",
                                           "umbilical_design.sim.port", "umbilical_design.sim.world_sx",
                                           "umbilical_design.sim.docking_job", "umbilical_design.sim.docking_result",
                                           "umbilical_design.sim.docking_scenarios", "umbilical_design.sim.sensors",
                                           "umbilical_design.sim.port_motion", "umbilical_design.sim.legacy_world",
                                           "umbilical_design.sim.docking_proof", "umbilical_design.sim.scenario_workspace"]),
    ("reports, design pipeline, cli", ["umbilical_design.reports", "umbilical_design.design", "umbilical_design.cli",
                                       "umbilical_design._cli_support"]),
]
# issue 10's modules (the axis-impedance type, the plant file's and the gain file's sections),
# added here rather than in the lists above so that those merge with the other additions
_LAYER = dict(LAYERS)
_LAYER["parameters"] += ["umbilical_design.impedance.params", "umbilical_design.plant_sections"]
_LAYER["gain file, verification"] += ["umbilical_design.gainfile_sections"]
_LAYER["gain file, verification"] += ["umbilical_design.export"]   # gain file -> another controller's format
# the validation certificate's section (its bound, umbilical_design.failure_bound, is in the base layer)
_LAYER["gain file, verification"] += ["umbilical_design.gainfile_certificate"]
_LAYER["reports, design pipeline, cli"] += ["umbilical_design.design_robust"]     # design --robust's choices
RANK = {prefix: i for i, (_, prefixes) in enumerate(LAYERS) for prefix in prefixes}


def layer_of(module: str) -> int:
    parts = module.split(".")
    for n in range(len(parts), 0, -1):
        prefix = ".".join(parts[:n])
        if prefix in RANK:
            return RANK[prefix]
    raise KeyError(f"{module}: in no layer; place it in tests/test_layers.py LAYERS")


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports_of(path: Path) -> set[str]:
    """Every umbilical_design module ``path`` imports (names imported from a package count as
    modules when they are one)."""
    module = module_name(path)
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("umbilical_design"):
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                is_module = (PACKAGE.parent / Path(*sub.split("."))).with_suffix(".py").exists() or \
                    (PACKAGE.parent / Path(*sub.split("."))).is_dir()
                out.add(sub if is_module else target)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("umbilical_design"))
    return out


MODULES = sorted(PACKAGE.rglob("*.py"))


def upward_imports() -> list[str]:
    bad = []
    for path in MODULES:
        mod = module_name(path)
        for target in sorted(imports_of(path)):
            if layer_of(target) > layer_of(mod):
                bad.append(f"{mod} ({LAYERS[layer_of(mod)][0]}) imports {target} ({LAYERS[layer_of(target)][0]})")
    return bad


def test_every_module_has_a_layer():
    for path in MODULES:
        layer_of(module_name(path))


def test_imports_point_down_only():
    bad = upward_imports()
    assert not bad, "upward imports:\n" + "\n".join(bad)


def test_the_runtime_imports_laws_and_the_gain_file_only():
    """DESIGN.md: "runtime: the controller on the machine: laws + gain file only" (verification
    is loaded at activation, by the lazy import in ``runtime.activation.refuse_unverified``)."""
    allowed = {RANK["umbilical_design.lti"], RANK["umbilical_design.gainfile"], RANK["umbilical_design.runtime"],
               RANK["umbilical_design.errors"], RANK["umbilical_design.plant"]}
    for path in (PACKAGE / "runtime").glob("*.py"):
        for target in imports_of(path):
            assert layer_of(target) in allowed, f"{module_name(path)} imports {target}"


@pytest.mark.parametrize("source,expect", [
    ("from .impedance.adaptive import AdaptiveParams\n", True),  # the import plant.py had
    ("def f():\n    from .runtime import Controller\n", True),  # lazy ones count
    ("from .parameters import AdaptiveParams\n", False),
])
def test_the_checker_sees_an_upward_import(tmp_path, monkeypatch, source, expect):
    fake = PACKAGE / "plant.py"
    monkeypatch.setattr(Path, "read_text", lambda self, *a, **k: source if self == fake else _read(self))
    found = [b for b in upward_imports() if b.startswith("umbilical_design.plant ")]
    assert bool(found) == expect, found


def _read(path: Path) -> str:
    with open(path, encoding="utf-8") as fh:
        return fh.read()
