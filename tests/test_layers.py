"""Every top folder of the package is one layer, and imports point down only.

The import graph is read from the source with ``ast``: ``import`` and ``from ... import`` at the
top of a module or inside a function (also under ``if TYPE_CHECKING``), and every string that
names a module of the package (``importlib.import_module``, ``__import__``, ``"module:attr"``
tables). A module's layer is the top folder it lives in under ``umbilical_design/``; there is
no hand-kept list of modules. The test fails on any file-level import cycle and on any import
from a layer to a higher one.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "umbilical_design"

LAYERS = ("core", "numerics", "plant", "laws", "gainfile", "design", "verify", "runtime", "sim", "robustness",
          "app")
"""The layers, lowest first. gainfile sits below design: each design result builds its own
gain-file section, and the schema imports no job."""

ALLOWED_CYCLES = {
    # the Monte-Carlo criteria registry: the built-in evaluations register themselves when the
    # registry is first read (criteria.registry imports evaluations and hooks, which import criteria)
    frozenset({"umbilical_design.robustness.criteria", "umbilical_design.robustness.evaluations",
               "umbilical_design.robustness.hooks"}),
}
"""File-level cycles accepted by name, each with its reason."""

_MODULE_STRING = re.compile(r"^[A-Za-z_][\w.]*(:[\w.]+)?$")


@dataclass(frozen=True)
class Edge:
    source: str
    target: str
    kind: str          # "top", "function" or "string"
    line: int


def modules_of(package: Path) -> dict[str, Path]:
    """Module name -> file of every ``.py`` under ``package`` (a package by its ``__init__``)."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _resolve(name: str, modules: dict[str, Path]) -> str | None:
    parts = name.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in modules:
            return ".".join(parts[:n])
    return None


def _in_function(tree: ast.AST) -> set[int]:
    inside: set[int] = set()

    def walk(node: ast.AST, in_func: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if in_func and isinstance(child, (ast.Import, ast.ImportFrom)):
                inside.add(id(child))
            walk(child, in_func or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

    walk(tree, False)
    return inside


def edges_of(module: str, path: Path, modules: dict[str, Path]) -> list[Edge]:
    """Every import of a package module by ``module`` (relative imports resolved)."""
    root = module.split(".")[0]
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    func = _in_function(tree)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out: list[Edge] = []

    def add(name: str, kind: str, line: int) -> None:
        target = _resolve(name, modules)
        if target is not None and target != module:
            out.append(Edge(module, target, kind, line))

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == root:
                    add(alias.name, "function" if id(node) in func else "top", node.lineno)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = ".".join(base[: len(base) - (node.level - 1)])
                name = f"{base}.{node.module}" if node.module else base
            else:
                name = node.module or ""
            if name.split(".")[0] != root:
                continue
            kind = "function" if id(node) in func else "top"
            for alias in node.names:
                full = f"{name}.{alias.name}"
                add(full if full in modules else name, kind, node.lineno)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            if _MODULE_STRING.match(node.value) and node.value.startswith(root + "."):
                add(node.value.split(":")[0], "string", node.lineno)
    return out


def import_graph(package: Path) -> tuple[dict[str, Path], list[Edge]]:
    modules = modules_of(package)
    return modules, [e for m, p in modules.items() for e in edges_of(m, p, modules)]


def cycles(modules, edges: list[Edge]) -> list[frozenset[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    adj: dict[str, list[str]] = {m: [] for m in modules}
    for e in edges:
        adj[e.source].append(e.target)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    for start in adj:
        if start in index:
            continue
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        work = [(start, iter(adj[start]))]
        while work:
            v, successors = work[-1]
            for w in successors:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(adj[w])))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = set()
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.add(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        found.append(frozenset(comp))
    return found


def layer_of(module: str, layers=LAYERS) -> int:
    """The rank of ``module``'s top folder; the package's own ``__init__`` (the public API, over
    every layer) ranks above them all."""
    parts = module.split(".")
    if len(parts) == 1:
        return len(layers)
    if parts[1] not in layers:
        raise KeyError(f"{module}: its top folder {parts[1]!r} is not a layer (add it to LAYERS)")
    return layers.index(parts[1])


def upward(edges: list[Edge], layers=LAYERS) -> list[Edge]:
    return [e for e in edges if layer_of(e.target, layers) > layer_of(e.source, layers)]


def violations(package: Path, layers=LAYERS, allowed_cycles=frozenset()) -> list[str]:
    """Every upward import and every file-level cycle not allowed, one line each."""
    modules, edges = import_graph(package)
    out = [f"{e.source} (line {e.line}, {e.kind}) imports {e.target} from a higher layer" for e in upward(edges, layers)]
    out += [f"import cycle: {sorted(c)}" for c in cycles(modules, edges) if c not in allowed_cycles]
    return out


def test_every_module_lives_in_a_layer():
    modules = modules_of(PACKAGE)
    loose = [m for m, p in modules.items() if m.count(".") == 1 and p.name != "__init__.py"]
    assert not loose, f"modules beside the layers' folders: {loose}"
    for m in modules:
        layer_of(m)


def test_imports_point_down_and_close_no_cycle():
    assert violations(PACKAGE, allowed_cycles=ALLOWED_CYCLES) == []


def test_the_allowed_cycles_still_exist():
    modules, edges = import_graph(PACKAGE)
    found = set(cycles(modules, edges))
    assert ALLOWED_CYCLES <= found, f"no longer a cycle, remove it from ALLOWED_CYCLES: {ALLOWED_CYCLES - found}"


def test_nothing_imports_the_package_root():
    """The root is the public API over every layer: no module imports it (the version is in
    ``core.version``), and the root imports only that at import time (the rest lazily)."""
    _, edges = import_graph(PACKAGE)
    assert [e for e in edges if e.target == "umbilical_design"] == []
    assert [e.target for e in edges if e.source == "umbilical_design" and e.kind == "top"] == ["umbilical_design.core.version"]


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    pkg = tmp_path / "umbilical_design"
    for rel, text in files.items():
        path = pkg / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        for parent in path.relative_to(pkg).parents:
            init = pkg / parent / "__init__.py"
            if not init.exists():
                init.write_text("", encoding="utf-8")
    return pkg


CLEAN = {"core/errors.py": "X = 1\n",
         "laws/servo.py": "from ..core.errors import X\n",
         "design/place.py": "from ..laws import servo\n"}


def test_the_checker_passes_a_clean_tree(tmp_path):
    assert violations(_tree(tmp_path, CLEAN)) == []


@pytest.mark.parametrize("added, kind", [
    ("from ...design.place import thing\n", "top"),                                  # relative, at the top
    ("def f():\n    from umbilical_design.design import place\n", "function"),      # absolute, in a function
    ("import importlib\nM = importlib.import_module('umbilical_design.design.place')\n", "string"),
])
def test_the_checker_fails_an_upward_import(tmp_path, added, kind):
    pkg = _tree(tmp_path, {**CLEAN, "laws/hydraulic/valve.py": added})
    found = violations(pkg)
    assert found == [f"umbilical_design.laws.hydraulic.valve (line {found[0].split('line ')[1].split(',')[0]}, {kind}) "
                     "imports umbilical_design.design.place from a higher layer"]


def test_the_checker_fails_a_cycle_within_a_layer(tmp_path):
    pkg = _tree(tmp_path, {**CLEAN, "laws/a.py": "from . import b\n", "laws/b.py": "def f():\n    from . import a\n"})
    assert violations(pkg) == ["import cycle: ['umbilical_design.laws.a', 'umbilical_design.laws.b']"]
