"""One verifier: `check-gains` and the runtime's activation (``Controller.from_gain_file``) give
the same verdict on the same file, and refuse it for the same checks -- on files an attacker or
a careless edit would make: the docking proof's scenario digest zeroed and re-sealed, the
plant's sensors, docking geometry or camera edited and the proof re-bound with the package's
own digest functions, another rig's proof transplanted, the proof deleted, its figures edited
and re-sealed."""

from __future__ import annotations

import copy
import dataclasses
import json
import tomllib

import pytest
import tomli_w
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.core.errors import GainFileError
from umbilical_design.gainfile.file import input_digests, parse_gainfile_bytes
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller

from tests.conftest import REPO

pytestmark = pytest.mark.slow      # the coupled proof twice a file (the gate, the activation)

SHIPPED = tomllib.loads((REPO / "examples" / "gains.toml").read_text())
SECTION5 = tomllib.loads((REPO / "examples" / "section5" / "gains.toml").read_text())


def rebound(doc: dict) -> dict:
    """``doc`` with its [docking] digests of the plant and sections recomputed and the section
    re-sealed: what anyone can do with the package's own (documented, secret-free) digests."""
    gf = parse_gainfile_bytes(tomli_w.dumps(doc).encode())
    digests = input_digests(gf)
    doc["docking"].update(digests, result_sha256=dataclasses.replace(gf.docking, **digests).seal())
    return doc


def _set(*path, value):
    def edit(doc):
        node = doc
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value(node[path[-1]]) if callable(value) else value
    return edit


def _unproven(*edits):
    def edit(doc):
        del doc["docking"], doc["provenance"]["docking"]
        for e in edits:
            e(doc)
    return edit


def _transplant(doc):
    doc["docking"] = copy.deepcopy(SECTION5["docking"])


def _sensor_edit(name, value):
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + 1
    return value * 1.5 + 1e-3


_SENSORS = [(f"plant.sensors.{k} edited, re-bound", _set("plant", "sensors", k, value=_sensor_edit(k, v)), True,
             "refused", "docking.sensors") for k, v in SHIPPED["plant"]["sensors"].items()]

CASES = [
    # (case, edit, re-bind [docking], verdict, a check the refusal names)
    ("the shipped file", lambda doc: None, False, "accepted", None),
    ("scenario_sha256 zeroed, re-sealed", _set("docking", "scenario_sha256", value="0" * 64), True, "refused",
     "docking.scenario"),
    *_SENSORS,
    ("plant.docking.connector_face_m moved 1 m, re-bound",
     _set("plant", "docking", "connector_face_m", value=[1.0, 0.0, 0.0]), True, "refused", "docking.scenario"),
    ("the section 5 rig's [docking] transplanted, re-bound", _transplant, True, "refused", "docking.scenario"),
    ("[docking] deleted", _unproven(), False, "refused", "docking.proven"),
    ("[docking] deleted, camera moved 0.5 m",
     _unproven(_set("plant", "vision", "camera_position_m", value=lambda v: [v[0] - 0.5, v[1], v[2]])), False,
     "refused", "docking.proven"),
    ("[docking] deleted, focal length doubled",
     _unproven(_set("plant", "vision", "focal_length_px", value=lambda v: 2 * v)), False, "refused", "docking.proven"),
    ("[docking] deleted, port_in_target_m moved 0.3 m",
     _unproven(_set("plant", "vision", "port_in_target_m", value=lambda v: [v[0], v[1] + 0.3, v[2]])), False,
     "refused", "docking.proven"),
    ("[docking] deleted, connector_face_m moved 1 m",
     _unproven(_set("plant", "docking", "connector_face_m", value=[1.0, 0.0, 0.0])), False, "refused",
     "docking.proven"),
    ("peak contact force 111 N -> 50 N, re-sealed", _set("docking", "peak_contact_force_n", value=50.0), True,
     "refused", "docking.criteria"),
    ("proof duration 70 s -> 60 s, re-sealed", _set("docking", "duration_s", value=60.0), True, "refused",
     "docking.criteria"),
    # the leg observer's pole is the gain file's designed [hydraulic] value: edited, the proofs
    # bound to the sections no longer hold it; re-bound, the coupled proof judges the new pole
    ("[hydraulic] observer_pole 0.65 -> 0.6", _set("hydraulic", "observer_pole", value=0.6), False, "refused",
     "docking.inputs"),
    ("[hydraulic] observer_pole 0.65 -> 0.7, re-bound", _set("hydraulic", "observer_pole", value=0.7), True,
     "refused", "coupled.damping"),
    ("a schema-3 file (its observer in [runtime])", _set("schema", value="umbilical-gains/3"), False, "unreadable",
     "[hydraulic] observer_pole"),
    ("camera 1 km away, re-bound", _set("plant", "vision", "camera_position_m", value=[1000.0, 0.0, 0.15]), False,
     "unreadable", "plant.vision.camera_position_m"),
    # within every bound and consistently re-bound: only the rig's plant file (--plant) or a
    # signature can tell; the gate and the runtime agree that the file alone does not
    ("front_mass_kg 240 -> 0.24 kg, re-bound", _set("plant", "body", "front_mass_kg", value=0.24), True, "accepted",
     None),
]


def gate(path) -> tuple[int, set[str], str]:
    """check-gains' exit code, failed checks and output (the default gate, no --plant)."""
    r = CliRunner().invoke(main, ["check-gains", "--json", "--jobs", "1", str(path)])
    if r.exit_code == 2:
        return 2, set(), r.output
    doc = json.loads(r.output)
    return r.exit_code, {c["name"] for c in doc["files"][0]["checks"] if not c["ok"]}, r.output


def runtime(path) -> tuple[str, set[str], str]:
    """The activation's verdict: 'accepted', 'refused' (with the checks it names) or 'unreadable',
    activated against the file's own [plant] copy -- what the gate without --plant believes (the
    rig's plant file instead, ``plant=PATH``, is the rule of trust: tests/runtime/test_trust.py)."""
    try:
        Controller.from_gain_file(path, plant=load_gainfile(path).plant)
    except GainFileError as exc:
        if "check-gains criteria" not in str(exc):
            return "unreadable", set(), str(exc)
        return "refused", set(exc.value.split(", ")), str(exc)
    return "accepted", set(), ""


@pytest.mark.parametrize("case, edit, bind, verdict, named", CASES, ids=[c[0] for c in CASES])
def test_the_gate_and_the_runtime_give_the_same_verdict(tmp_path, case, edit, bind, verdict, named):
    doc = copy.deepcopy(SHIPPED)
    edit(doc)
    path = tmp_path / "gains.toml"
    if verdict == "unreadable":
        path.write_text(tomli_w.dumps(doc))            # (a bad plant copy cannot be re-bound: it does not load)
    else:
        path.write_text(tomli_w.dumps(rebound(doc) if bind else doc))
    code, gate_failed, out = gate(path)
    ran, runtime_failed, message = runtime(path)
    assert code == {"accepted": 0, "refused": 1, "unreadable": 2}[verdict], (case, out)
    assert ran == verdict, (case, message)
    assert gate_failed == runtime_failed, case                   # the same checks, by name
    if named is not None:
        assert named in (gate_failed if verdict == "refused" else out), (case, gate_failed, out)
        assert named in message, (case, message)


def test_allow_unproven_is_the_same_opt_in_at_both(tmp_path):
    doc = copy.deepcopy(SHIPPED)
    _unproven()(doc)
    path = tmp_path / "gains.toml"
    path.write_text(tomli_w.dumps(doc))
    r = CliRunner().invoke(main, ["check-gains", "--allow-unproven", str(path)])
    assert r.exit_code == 0 and "accepted with --allow-unproven" in r.output, r.output
    assert Controller.from_gain_file(path, plant=load_gainfile(path).plant, allow_unproven=True).gains.docking is None
