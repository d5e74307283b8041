"""plant.py and gainfile.py were split by responsibility (sections' dataclasses in
``plant_sections`` / ``gainfile_sections``; composition, parsing, loading, writing where they
were): every project name importable from ``umbilical_design.plant.file`` / ``umbilical_design.gainfile.file``
before the split still is, and is the same object as in its new home."""

from __future__ import annotations

import importlib

import pytest

PLANT_NAMES = ["AXES", "AdaptiveParams", "Body", "Compensation", "Cylinder", "DesignTargets", "Environment", "Fluid",
               "ImpedanceTargets", "Limits", "LoadedPlant", "PLANT_SCHEMA", "ParameterError", "Plant", "Rates",
               "RuntimeSettings", "SimulationDefaults", "StewartGeometry", "Supply", "Valve", "Vision", "WHOLE_FILE",
               "Workspace", "_SECTIONS", "default_plant", "load_plant", "parse_plant_bytes", "plant_from_dict",
               "shipped_plant_bytes"]
GAINFILE_NAMES = ["ADAPTIVE_EVIDENCE", "AdaptiveSection", "DESIGN_SECTIONS", "DesignSection", "GAIN_SCHEMA", "GainFile",
                  "GainFileError", "HydraulicSection", "ImpedanceSection", "Limits", "LoadedPlant", "MAX_FILE_BYTES",
                  "ParameterError", "Plant", "Rates", "RuntimeSettings", "SectionProvenance", "WHOLE_FILE",
                  "build_gainfile", "gainfile_from_dict", "load_gainfile", "parse_gainfile_bytes", "plant_from_dict",
                  "update_design_section", "update_section", "utc_now", "write_gainfile"]


@pytest.mark.parametrize("module,names,home", [
    ("umbilical_design.plant.file", PLANT_NAMES, "umbilical_design.plant.sections.rig"),
    ("umbilical_design.gainfile.file", GAINFILE_NAMES, "umbilical_design.gainfile.sections"),
])
def test_every_name_stays_importable(module, names, home):
    mod, new = importlib.import_module(module), importlib.import_module(home)
    missing = [n for n in names if not hasattr(mod, n)]
    assert not missing, f"{module} no longer exports {missing}"
    for n in getattr(new, "__all__"):
        assert getattr(mod, n) is getattr(new, n), n
    assert set(mod.__all__) <= set(dir(mod))
