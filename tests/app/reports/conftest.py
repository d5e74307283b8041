"""The sign-off reports of both shipped gain files, built once per session (each re-runs its
docking proof, some 10-30 s)."""

from __future__ import annotations

import pytest

from tests.conftest import REPO

SHIPPED = {"table1": (REPO / "examples" / "gains.toml", REPO / "examples" / "plant.toml"),
           "section5": (REPO / "examples" / "section5" / "gains.toml", REPO / "examples" / "section5" / "plant.toml")}


@pytest.fixture(scope="session", params=sorted(SHIPPED))
def shipped_report(request):
    """(name, gain file path, plant path, Report) of one shipped gain file."""
    from umbilical_design.app.reports.html_report import build_report

    gains, plant = SHIPPED[request.param]
    return request.param, gains, plant, build_report(str(gains), plant_path=str(plant), command="test")
