"""Fixtures of the robustness tests: the decoupled example (the design that holds coupled),
a small workspace grid so the coupled evaluation stays fast, and dispersion documents."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PROVEN = REPO / "examples" / "gains.toml"


def breaking_doc() -> dict:
    """Bulk modulus down to 0.3 x (the design's undoing); two parameters barely dispersed."""
    return {"schema": "umbilical-dispersions/1", "description": "bulk modulus down to 0.3 x",
            "criteria": {"force_error_max_fraction": 0.1, "settling_time_max_s": 4.5},
            "parameters": {"bulk_modulus_factor": {"distribution": "uniform", "low": 0.3, "high": 1.0},
                           "payload_mass_factor": {"distribution": "uniform", "low": 0.97, "high": 1.03},
                           "internal_leakage_factor": {"distribution": "uniform", "low": 0.9, "high": 1.1}}}


@pytest.fixture(scope="session")
def proven():
    from umbilical_design.gainfile.file import load_gainfile

    return load_gainfile(PROVEN)


@pytest.fixture(scope="session")
def small_plant(proven):
    """The proven file's rig on the workspace's 8 translation corners (no rotations)."""
    ws = dataclasses.replace(proven.plant.workspace, translation_points=2, rotation_points=1)
    return proven.plant.replace(workspace=ws)


@pytest.fixture(scope="session")
def shipped_dispersions():
    from umbilical_design.robustness.dispersions import load_dispersions

    return load_dispersions()


@pytest.fixture(scope="session")
def breaking():
    from umbilical_design.robustness.dispersions import dispersions_from_dict

    return dispersions_from_dict(breaking_doc(), sha256="breaking")


def context(gf, plant, dispersions, names=("contact", "adaptive"), seed=7):
    from umbilical_design.robustness.context import make_context, select_evaluations

    return make_context(gf, plant, dispersions, seed=seed, evaluations=select_evaluations(names))
