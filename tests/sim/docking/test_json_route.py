"""The JSON route in closed loop: a controller built from the exported runtime-config JSON alone
(no gain file, no plant file) gives bit-identical commands to the one built from the gain file.

Both controllers run in lockstep on the docking simulation (``sim.docking_job.run_docking``,
as ``simulate-docking`` drives its controller): the world follows the gain-file controller's
valves, the JSON controller gets a copy of every measurement, and every field of the two
commands is compared bit for bit at every tick. As long as they are equal, the JSON
controller's own closed loop would be the same run, so one simulation proves both.
"""

from __future__ import annotations

import hashlib
import math
import struct

import numpy as np
import pytest

from umbilical_design.app.export.runtime_json import export_runtime_json
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller, Measurement, Phase, RuntimeConfig
from umbilical_design.runtime.config_json import document, document_text
from umbilical_design.sim.docking_job import run_docking
from umbilical_design.sim.docking_proof import proof_scenario
from umbilical_design.verify.docking_scenarios import SCENARIOS, with_overrides

from tests.conftest import REPO

PLANT = REPO / "examples" / "plant.toml"
SHIPPED = REPO / "examples" / "gains.toml"


def _bits(v):
    """A command field as bytes: arrays by their float64 bytes, floats by their IEEE bits."""
    if isinstance(v, np.ndarray):
        return v.astype(np.float64).tobytes()
    if isinstance(v, float):
        return struct.pack("<d", v)
    return repr(v).encode()


class Lockstep:
    """The gain-file controller to the world; the JSON controller beside it on a copy of every
    measurement, each command compared field by field, bit for bit."""

    def __init__(self, from_gains: Controller, from_json: Controller) -> None:
        self.a, self.b = from_gains, from_json
        self.copy = Measurement()
        self.ticks = 0
        self.phases: set[Phase] = set()

    def __getattr__(self, name):
        return getattr(self.a, name)          # home, machine, port, screen: what run_docking reads

    def tick(self, m):
        for slot in Measurement.__slots__:
            v = getattr(m, slot)
            setattr(self.copy, slot, v.copy() if isinstance(v, np.ndarray) else v)
        ca, cb = self.a.tick(m), self.b.tick(self.copy)
        for slot in type(ca).__slots__:
            va, vb = getattr(ca, slot), getattr(cb, slot)
            assert _bits(va) == _bits(vb), f"tick {self.ticks}: command.{slot} {va!r} (gain file) != {vb!r} (JSON)"
        self.ticks += 1
        self.phases.add(ca.phase)
        return ca


def _json_controller(tmp_path, gains, force_sensor):
    """A controller of the document written to disk (the reader's route), from a config the
    activation's gate is not re-run for here (the export's own test runs it)."""
    cfg = RuntimeConfig.from_gain_file(gains, force_sensor=force_sensor)
    doc = document(cfg, package_version="test", gain_file_sha256=hashlib.sha256(SHIPPED.read_bytes()).hexdigest(),
                   plant_sha256=gains.plant_sha256, checks=["(not re-run in this test)"])
    path = tmp_path / "runtime.json"
    path.write_text(document_text(doc))
    return Controller.from_runtime_config_json(path, allow_unsigned=True)


def test_a_safe_stop_run_gives_the_same_commands_tick_for_tick(tmp_path):
    """The approach, a force spike (twice the contact-force limit) and the safe stop: preparation,
    approach and safe stop, with the force plate's compensation on (the rig's sensor)."""
    gains = load_gainfile(SHIPPED)
    twin = Lockstep(Controller(gains, unverified_for_tests=True, force_sensor="plate"),
                    _json_controller(tmp_path, gains, "plate"))
    sc = with_overrides(proof_scenario(gains.plant).fitted, fault="force-spike", fault_t_s=2.0, duration_s=5.0,
                        expect_safe_stop=True)
    run = run_docking(gains, sc, world="world", controller=twin)
    assert twin.ticks == len(run.data) > 1000
    assert {Phase.PREPARATION, Phase.APPROACH, Phase.SAFE_STOP} <= twin.phases, twin.phases


@pytest.mark.slow
def test_the_docking_proof_run_from_the_exported_json_is_bit_identical(tmp_path):
    """The docking proof's scenario (the inserting run fitted to the rig), the JSON from the
    exporter itself (the activation's gate run), every phase of a docking: preparation,
    approach, docking, following (latched), the undock, returning, home again (the safe stop:
    the test above). About 10-15 s on one core."""
    gains = load_gainfile(SHIPPED)
    data = SHIPPED.read_bytes()
    export = export_runtime_json(gains, source=str(SHIPPED), sha256=hashlib.sha256(data).hexdigest(),
                                 tool_version="test", force_sensor="plate",
                                 plant_file=(PLANT.read_bytes(), str(PLANT)))
    assert export.ok, export.error_line()
    path = tmp_path / "runtime.json"
    path.write_text(export.text)
    from_json = Controller.from_runtime_config_json(path, allow_unsigned=True)
    assert from_json.gains is None and from_json.provenance["verification"]["checks_passed"] == len(export.checks)
    twin = Lockstep(Controller.from_gain_file(SHIPPED, plant=SHIPPED.parent / "plant.toml", force_sensor="plate"), from_json)
    run = run_docking(gains, proof_scenario(gains.plant).fitted, world="world", controller=twin)
    assert run.ok, run.failure_text(next(c for c in run.criteria() if not c.ok))
    expected = {Phase.PREPARATION, Phase.APPROACH, Phase.DOCKING, Phase.FOLLOWING, Phase.RETURNING}
    assert expected <= twin.phases, twin.phases
    targets = [t.target for t in run.transitions]
    assert targets[-1] == Phase.PREPARATION and Phase.RETURNING in targets        # home again after the undock
    assert twin.ticks == len(run.data) and math.isclose(twin.ticks * from_json.config.servo_period_s,
                                                        run.data[-1, 0], rel_tol=1e-2)


def test_the_lockstep_would_see_a_single_bit(tmp_path):
    """The comparison can fail: a config one ulp off in one gain makes the commands differ."""
    gains = load_gainfile(SHIPPED)
    cfg = RuntimeConfig.from_gain_file(gains, force_sensor="plate")
    from dataclasses import replace

    off = Controller.from_config(replace(cfg, k_df=math.nextafter(cfg.k_df, math.inf)))
    twin = Lockstep(Controller(gains, unverified_for_tests=True, force_sensor="plate"), off)
    sc = with_overrides(SCENARIOS["inserting"], duration_s=1.0)
    with pytest.raises(AssertionError, match="command.valve_v"):
        run_docking(gains, sc, world="world", controller=twin)
