"""Fixtures of the docking simulation's tests: a gain file proven on the coupled platform (the
file decoupled through M_l(q), whichever example holds it), short runs."""

from __future__ import annotations

import pytest

from umbilical_design.gainfile.file import load_gainfile

from tests.conftest import REPO


def coupled_gains_path():
    """The example gain file whose leg law is decoupled through M_l(q) (proven coupled)."""
    for p in (REPO / "examples" / "gains.toml", REPO / "examples" / "decoupled" / "proven.toml"):
        if p.exists() and load_gainfile(p).hydraulic.decoupling == "leg-space-mass":
            return p
    raise FileNotFoundError("no example gain file decoupled through M_l(q)")


@pytest.fixture(scope="session")
def gains_path():
    return coupled_gains_path()


@pytest.fixture(scope="session")
def gains(gains_path):
    return load_gainfile(gains_path)


WORLD = "reference"
"""The plant physics the tests drive (``sim.docking_job.world_class``)."""
