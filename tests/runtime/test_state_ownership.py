"""The controller owns every value its tick changes: after a closed-loop docking (latched,
unlatched, the return with the pin engaged) every part object is as it was built, apart from its
state struct and its declared per-call scratch; and a deep copy of ``Controller.state`` taken at
a tick, restored into a controller built afresh from the same file, gives the following ticks'
commands bit for bit (what a snapshot and restore on a rig needs)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.laws.impedance.plate_inertia import ContactGateFilter
from umbilical_design.runtime import Controller, Measurement
from umbilical_design.runtime.phases import Phase
from umbilical_design.runtime.state import PART_TYPES, ControllerState

from tests.conftest import REPO
from tests.runtime.test_config_state import _docking_stream, _snapshot

GAINS = REPO / "examples" / "gains.toml"
SECONDS = 7.0            # dock, latch at 4 s, unlatch at 4.9 s, undock at 5 s, the return's withdrawal


@pytest.fixture(scope="module")
def stream():
    return _docking_stream(load_gainfile(GAINS), SECONDS)


def _controller(force_sensor: str) -> Controller:
    return Controller(load_gainfile(GAINS), force_sensor=force_sensor, unverified_for_tests=True)   # (verified in _docking_stream)


def _feed(m: Measurement, row: dict) -> None:
    for n, v in row.items():
        if isinstance(v, np.ndarray):
            getattr(m, n)[:] = v
        else:
            setattr(m, n, v)


# -- what a part holds outside its state ---------------------------------------------------------

def _ids_in(obj, seen: set) -> set:
    """The ids of every object reachable from the state struct ``obj``."""
    if id(obj) in seen or isinstance(obj, (int, float, str, bool, type(None))):
        return seen
    seen.add(id(obj))
    if dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            _ids_in(getattr(obj, f.name), seen)
    elif isinstance(obj, (list, tuple)) or type(obj).__name__ == "deque":
        for v in obj:
            _ids_in(v, seen)
    return seen


def _attributes(obj) -> dict:
    names = list(getattr(obj, "__dict__", {}))
    for cls in type(obj).__mro__:
        names += [n for n in getattr(cls, "__slots__", ()) if n != "__dict__"]
    return {n: getattr(obj, n) for n in dict.fromkeys(names) if hasattr(obj, n)}


def _fingerprint(obj, state_ids: set, path: str, out: dict, seen: set) -> None:
    """``out[path]``: a value-by-value picture of ``obj`` -- identity only for what lives in the
    state (a part may refer to its state, never keep a copy of it), recursing into the package's
    own objects, skipping each one's ``state`` and its ``SCRATCH``."""
    if id(obj) in state_ids:
        out[path] = ("in the state", id(obj))
        return
    if isinstance(obj, float):
        out[path] = obj.hex() if obj == obj else "nan"
    elif isinstance(obj, (int, str, bool, type(None))):
        out[path] = obj
    elif isinstance(obj, np.ndarray):
        out[path] = (obj.dtype.str, obj.shape, obj.tobytes())
    elif isinstance(obj, (list, tuple)):
        out[path] = (type(obj).__name__, len(obj))
        for i, v in enumerate(obj):
            _fingerprint(v, state_ids, f"{path}[{i}]", out, seen)
    elif callable(obj) and hasattr(obj, "__self__"):                 # a bound method kept for speed
        out[path] = ("bound", id(obj.__self__), obj.__name__)
    elif type(obj).__module__.startswith(("umbilical_design", "tests")) and not isinstance(obj, type):
        if id(obj) in seen:
            out[path] = ("seen", id(obj))
            return
        seen.add(id(obj))
        skip = {"state", *getattr(type(obj), "SCRATCH", ())}
        for name, v in _attributes(obj).items():
            if name not in skip:
                _fingerprint(v, state_ids, f"{path}.{name}", out, seen)
    else:
        out[path] = repr(obj)


def _outside_the_state(c: Controller) -> dict:
    out: dict = {}
    ids = _ids_in(c.state, set())
    for name, part in _attributes(c).items():
        if name not in ("state", "cmd"):
            _fingerprint(part, ids, name, out, set())
    return out


def _run(c: Controller, rows) -> None:
    m = Measurement()
    for row in rows:
        _feed(m, row)
        c.tick(m)


def _changed(before: dict, after: dict) -> list:
    return sorted(k for k in before.keys() | after.keys() if before.get(k, "missing") != after.get(k, "missing"))


@pytest.mark.parametrize("force_sensor", ["contact", "plate"])
def test_no_part_keeps_working_state_outside_the_state_struct(stream, force_sensor):
    """Every attribute of the controller and of each part (and sub-part: the tracker in the pose
    estimator, the model in the plate compensation, ...), other than its state struct and its
    declared scratch, is value for value what it was at activation after the docking's ticks."""
    rows, _ = stream
    c = _controller(force_sensor)
    assert (c.plate is not None) == (force_sensor == "plate")
    before = _outside_the_state(c)
    _run(c, rows)
    phases = {tr.target for tr in c.machine.log}
    if force_sensor == "contact":                      # (the closed loop ran this controller's twin)
        assert {Phase.DOCKING, Phase.FOLLOWING, Phase.RETURNING} <= phases
    assert len(before) > 200                           # the walk reached into the parts
    assert _changed(before, _outside_the_state(c)) == []


def test_the_check_sees_a_value_kept_outside_the_state(stream):
    """A contact gate filter that counts its calls on itself -- working state outside the struct
    -- is what the check above reports."""

    class Counting(ContactGateFilter):
        __slots__ = ("calls",)

        def __call__(self, stamp_s, fx_n):
            self.calls += 1
            return super().__call__(stamp_s, fx_n)

    c = _controller("contact")
    gate = Counting(c.config.contact_filter_s, c.config.force_period_s, state=c.state.gate)
    gate.calls = 0
    c.gate_filter = gate
    before = _outside_the_state(c)
    _run(c, stream[0][:50])
    assert _changed(before, _outside_the_state(c)) == ["gate_filter.calls"]


# -- snapshot and restore ------------------------------------------------------------------------

def _scramble_scratch(c: Controller) -> None:
    """Every declared scratch list of every part set to NaN: what a restore must not need."""
    seen = set()

    def walk(obj):
        if id(obj) in seen or not type(obj).__module__.startswith("umbilical_design"):
            return
        seen.add(id(obj))
        for name in getattr(type(obj), "SCRATCH", ()):
            v = getattr(obj, name)
            if isinstance(v, list) and all(isinstance(x, float) for x in v):
                v[:] = [float("nan")] * len(v)
        for name, v in _attributes(obj).items():
            if name not in ("state", "cmd") and not isinstance(v, (int, float, str, list, tuple, np.ndarray)):
                walk(v)

    walk(c)


@pytest.mark.parametrize("force_sensor", ["contact", "plate"])
@pytest.mark.parametrize("at_s", [0.6, 2.0, 4.2, 5.3])       # approach, docking, following, the return's withdrawal
def test_a_restored_snapshot_gives_the_same_commands_bit_for_bit(stream, force_sensor, at_s):
    rows, _ = stream
    n, follow = int(at_s * 500), 400
    a = _controller(force_sensor)
    m = Measurement()
    snap = None
    expected = []
    for k, row in enumerate(rows[:n + follow]):
        if k == n:
            snap = a.snapshot()
        _feed(m, row)
        cmd = a.tick(m)
        if k >= n:
            expected.append(_snapshot(cmd))
    assert isinstance(snap, ControllerState) and snap is not a.state
    b = _controller(force_sensor)
    _scramble_scratch(b)
    b.restore(snap)
    assert b.state is not snap                          # (copied: the snapshot can be restored again)
    for k, row in enumerate(rows[n:n + follow]):
        _feed(m, row)
        got = _snapshot(b.tick(m))
        assert got == expected[k], f"tick {n + k} after a restore at {n}: {got[4] or 'the commands differ'}"
    # and the whole state agrees, not only the commands
    assert _outside_the_state(b).keys() == _outside_the_state(a).keys()
    fa, fb = {}, {}
    _fingerprint_state(a.state, "state", fa)
    _fingerprint_state(b.state, "state", fb)
    assert _changed(fa, fb) == []


def _fingerprint_state(obj, path: str, out: dict) -> None:
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            _fingerprint_state(getattr(obj, f.name), f"{path}.{f.name}", out)
    elif type(obj).__name__ == "deque":
        out[path] = repr(list(obj))
    elif type(obj).__name__ == "Command":
        out[path] = _snapshot(obj)
    else:
        _fingerprint(obj, set(), path, out, set())


def test_restore_refuses_a_snapshot_of_another_shape():
    plate, contact = _controller("plate"), _controller("contact")
    with pytest.raises(ValueError, match="another shape"):
        contact.restore(plate.snapshot())


def test_every_part_works_in_its_member_of_the_state():
    c = _controller("plate")
    parts = {"screen": c.screen, "legs": c.legs, "pose": c.pose_estimator, "reference": c.reference,
             "impedance": c.impedance, "estimator": c.estimator, "tracker": c.port_tracker, "machine": c.machine,
             "undock": c.undock, "plate": c.plate, "gate": c.gate_filter}
    assert set(parts) == set(PART_TYPES)
    for name, part in parts.items():
        member = getattr(c.state, name)
        assert part.state is member and type(member) is PART_TYPES[name], name
        assert type(member).__dataclass_params__ and not hasattr(member, "__dict__"), name    # slotted
    assert c.impedance.estimator.state is c.state.estimator
    assert c.pose_estimator.tracker.state is c.state.pose.tracker
    assert c.plate.model.state is c.state.plate.model and c.plate.inertia.state is c.state.plate.tare
    assert c.cmd is c.state.command
