"""The §5 rig's committed files (examples/section5/): the gain file ``design`` wrote passes
check-gains against its plant file, the coupled proof included, as CI runs it."""

from __future__ import annotations

import json

from click.testing import CliRunner

from umbilical_design.app.cli import main

from tests.conftest import REPO
import pytest

pytestmark = pytest.mark.slow      # closed-loop runs of the docking plant, or sweeps

SECTION5 = REPO / "examples" / "section5"


def _check_gains(*extra):
    return CliRunner().invoke(main, ["check-gains", "--plant", str(SECTION5 / "plant.toml"), *extra,
                                     str(SECTION5 / "gains.toml")])


def test_section5_gains_pass_check_gains_against_their_plant():
    r = _check_gains()
    assert r.exit_code == 0, r.output
    assert "ok: " in r.output, r.output


def test_section5_gains_hold_the_coupled_loop_as_the_runtime_samples_it():
    r = _check_gains("--coupled", "--json")
    assert r.exit_code == 0, r.output
    checks = {}

    def walk(o):
        if isinstance(o, dict):
            if "name" in o and "ok" in o:
                checks[o["name"]] = o
            for v in o.values():
                walk(v)
        elif isinstance(o, list):
            for v in o:
                walk(v)

    walk(json.loads(r.stdout))
    assert r.exit_code == 0
    damping = checks["coupled.damping"]
    assert damping["ok"] and damping["value"] >= damping["limit"] == 0.15
    # the figure the plant file's comments quote (2 kHz servo rate, observer pole 0.65)
    # the box about home 75 mm back, the design placed for the single-rod legs' largest flow gain
    assert abs(damping["value"] - 0.227) < 0.005
    assert checks["coupled.reach"]["ok"]
