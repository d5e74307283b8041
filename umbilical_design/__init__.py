"""umbilical-design: control design toolbox for a hydraulic Stewart-platform rocket umbilical.

The handful of entry points a Python user needs (docs/api.md):

- :func:`load_plant` -- read a plant file (or the shipped rig);
- :func:`design` -- the whole design chain, returning the (unwritten) gain file and its evidence;
- :func:`load_gainfile`, :func:`write_gainfile` -- read and write a gain file;
- :func:`check_files` -- the CI gate (``check-gains``) as a library call;
- :class:`Controller` -- the runtime controller that runs a verified gain file;
- :func:`simulate_docking` -- a section 5 scenario in closed loop with the runtime.

Importing the package is cheap: it loads no numerical library. Each entry point is imported
from its layer when it is first used.
"""

from __future__ import annotations

from typing import Any

from .core.version import __version__

_API = {
    "load_plant": ("umbilical_design.plant.file", "load_plant"),
    "load_gainfile": ("umbilical_design.gainfile.file", "load_gainfile"),
    "write_gainfile": ("umbilical_design.gainfile.file", "write_gainfile"),
    "check_files": ("umbilical_design.verify.files", "check_files"),
    "Controller": ("umbilical_design.runtime.controller", "Controller"),
    "SCENARIOS": ("umbilical_design.verify.docking_scenarios", "SCENARIOS"),
}


def design(loaded: Any = None, *, prove_docking: bool = True) -> Any:
    """The design chain of ``umbilical-design design`` on ``loaded`` (a :func:`load_plant`
    result; None: the shipped rig): place-poles, impedance-check --suggest, simulate-adaptive,
    check-gains and the docking proof. Returns the pipeline's result: ``.gainfile`` (not written;
    :func:`write_gainfile` writes it) and ``.checks`` (every criterion of its verification)."""
    from .app.pipeline import run_design
    from .plant.file import load_plant

    return run_design(loaded if loaded is not None else load_plant(None), command="umbilical_design.design()",
                      tool_version=__version__, prove_docking=prove_docking)


def simulate_docking(gains: Any, scenario: str = "inserting", *, seed: int = 0, fit_workspace: bool = True) -> Any:
    """Run docking scenario ``scenario`` (a name of :data:`SCENARIOS`) with the runtime on
    ``gains`` (a loaded gain file) in closed loop; ``fit_workspace`` fits it to the rig's proven
    workspace first, as ``simulate-docking --fit-workspace``. Returns the run (its ``criteria()``)."""
    from .sim.docking_job import run_docking
    from .verify.docking_scenarios import SCENARIOS
    from .verify.scenario_workspace import fit_scenario

    sc = SCENARIOS[scenario]
    if fit_workspace:
        sc = fit_scenario(gains.plant, sc).fitted
    return run_docking(gains, sc, seed=seed)


def __getattr__(name: str) -> Any:
    """The lazily imported entry points of ``_API`` (keeps ``import umbilical_design`` light)."""
    if name in _API:
        import importlib

        module, attr = _API[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'umbilical_design' has no attribute {name!r}")


__all__ = ["Controller", "SCENARIOS", "__version__", "check_files", "design", "load_gainfile", "load_plant",
           "simulate_docking", "write_gainfile"]
