"""The runtime's two structs: the frozen RuntimeConfig built once at activation (every number the
tick reads) and the ControllerState the tick changes; the tick reads nothing else of the gain file."""

from __future__ import annotations

import ast
import copy
import dataclasses
import math

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller, Measurement
from umbilical_design.runtime.config import DOCS_BEGIN, DOCS_END, RuntimeConfig, docs_tables, field_table
from umbilical_design.runtime.phases import Phase
from umbilical_design.runtime.state import ControllerState, SubPhase
from umbilical_design.runtime.state import field_table as state_field_table
from umbilical_design.sim.reference_plant import ReferencePlant

from tests.conftest import REPO

RUNTIME = REPO / "umbilical_design" / "runtime"
GAIN_FILES = (REPO / "examples" / "gains.toml", REPO / "examples" / "section5" / "gains.toml")

# The range each unit's scalar fields must lie in: physical signs (a time, a speed, a force limit,
# a mass are >= 0), fractions within [0, 1] (zeta_h below 2), and magnitudes far outside any rig
# (a bound that only catches a unit slip: mm for m, kPa for Pa, Hz for rad/s).
UNIT_RANGES = {
    "s": (0.0, 100.0), "Hz": (0.0, 1e5), "rad/s": (0.0, 1e5), "rad/s^2": (0.0, 1e5), "m/s": (0.0, 10.0),
    "m/s^2": (0.0, 1e3), "N": (0.0, 1e5), "Pa": (0.0, 1e9), "kg": (0.0, 1e6), "m^2": (0.0, 1.0),
    "m^3": (0.0, 1.0), "m": (-10.0, 10.0), "rad": (0.0, 2.0 * math.pi), "px": (0.0, 1e6), "V": (0.0, 100.0),
    "1": (0.0, 2.0), "N/m": (0.0, 1e9), "(m/s)/V": (0.0, 10.0), "V/m": (0.0, 1e6), "V s/m": (0.0, 1e6),
    "V s^2/m": (0.0, 1e6), "1/(m^2 s)": (0.0, 1e12), "1/s": (0.0, 1e6), "ticks": (1, 1e6),
    "kg m^2": (0.0, 1e6), "N s/m": (0.0, 1e7), "m^3/(s Pa)": (0.0, 1e-6),
}
# the fields documented as infinite when their feature is off ([plant.compliance] disabled)
MAY_BE_INFINITE = {"insertion_speed_m_s"}


@pytest.fixture(scope="module", params=GAIN_FILES, ids=("examples", "section5"))
def gains(request):
    return load_gainfile(request.param)


def test_the_config_is_frozen_and_slotted(gains):
    cfg = RuntimeConfig.from_gain_file(gains)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.servo_period_s = 0.001
    assert not hasattr(cfg, "__dict__")
    assert dataclasses.replace(cfg, servo_period_s=0.001).servo_period_s == 0.001 != cfg.servo_period_s


def test_every_field_is_finite_and_in_its_units_range(gains):
    cfg = RuntimeConfig.from_gain_file(gains)
    for name, unit, _, _ in field_table():
        v = getattr(cfg, name)
        if unit == "-":
            assert isinstance(v, (bool, str, tuple)), name
            if isinstance(v, tuple):
                assert all(math.isfinite(x) for x in v), name
            continue
        if isinstance(v, tuple):
            assert v and all(type(x) is float and math.isfinite(x) for x in v), (name, v)
            continue
        assert type(v) in (float, int), (name, type(v))
        if math.isinf(v) and name in MAY_BE_INFINITE:
            continue
        assert math.isfinite(v), (name, v)
        lo, hi = UNIT_RANGES[unit.split(" |")[0]]
        assert lo <= v <= hi, f"{name} = {v} {unit}: outside [{lo}, {hi}]"


def test_every_unit_has_a_range_and_every_field_a_source():
    for name, unit, source, doc in field_table():
        assert unit == "-" or unit.split(" |")[0] in UNIT_RANGES, (name, unit)
        assert source and doc, name
    # the fields that carry their unit in the name agree with the metadata's
    suffix = {"_s": "s", "_m": "m", "_pa": "Pa", "_n": "N", "_kg": "kg", "_hz": "Hz", "_rad_s": "rad/s",
              "_m_s": "m/s", "_m_s2": "m/s^2", "_n_per_m": "N/m", "_px": "px", "_m2": "m^2", "_m3": "m^3",
              "_kg_m2": "kg m^2", "_n_s_per_m": "N s/m", "_rad_s2": "rad/s^2", "_rad": "rad"}
    for name, unit, _, _ in field_table():
        ends = [s for s in suffix if name.endswith(s)]
        if ends:
            assert unit.split(" |")[0] == suffix[max(ends, key=len)], (name, unit)


def test_building_twice_gives_equal_configs(gains):
    path = next(p for p in GAIN_FILES if load_gainfile(p).plant == gains.plant)
    a, b = RuntimeConfig.from_gain_file(gains), RuntimeConfig.from_gain_file(load_gainfile(path))
    assert a == b and hash(a) == hash(b)
    assert RuntimeConfig.from_gain_file(gains, force_sensor="contact") != a


def test_the_controllers_config_is_the_files():
    gains = load_gainfile(GAIN_FILES[0])
    c = Controller(gains, unverified_for_tests=True, force_sensor="contact")
    assert c.config == RuntimeConfig.from_gain_file(gains, force_sensor="contact")
    assert c.config.bulk_modulus_pa == gains.plant.fluid.bulk_modulus_pa
    assert c.legs.decoupling is None or c.legs.decoupling.plant is None     # D(q) holds no plant copy


def test_docs_list_every_field_of_both_structs():
    text = (REPO / "docs" / "runtime.md").read_text()
    block = text[text.index(DOCS_BEGIN):text.index(DOCS_END) + len(DOCS_END)]
    assert block == docs_tables(), "docs/runtime.md's tables are not docs_tables()'s output: regenerate them"
    for name, *_ in field_table() + state_field_table():
        assert f"| `{name}` |" in block, name
    assert {f.name for f in dataclasses.fields(ControllerState)} == {n for n, *_ in state_field_table()}


# -- the tick reads the config and the state only ------------------------------------------------------

class _Poison:
    """Any use of a gain-file value after activation raises."""

    def __getattr__(self, name):
        raise AssertionError(f"the tick read the gain file (.{name})")

    def _use(self, *args, **kwargs):
        raise AssertionError("the tick used a gain-file value")

    for _name in ("__add__", "__radd__", "__sub__", "__rsub__", "__mul__", "__rmul__", "__truediv__",
                  "__rtruediv__", "__pow__", "__neg__", "__abs__", "__float__", "__int__", "__index__", "__bool__",
                  "__eq__", "__ne__", "__lt__", "__le__", "__gt__", "__ge__", "__iter__", "__len__", "__getitem__",
                  "__contains__"):
        locals()[_name] = _use
    __hash__ = None


def _poison(obj, seen: set) -> None:
    """Every field of every section reachable from ``obj`` replaced by a :class:`_Poison`."""
    if id(obj) in seen:
        return
    seen.add(id(obj))
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            _poison(getattr(obj, f.name), seen)
            object.__setattr__(obj, f.name, _Poison())
    elif isinstance(obj, dict):
        for k in list(obj):
            _poison(obj[k], seen)
            obj[k] = _Poison()


def _docking_stream(gains, seconds: float):
    """A docking, latched, unlatched and undocked with the pin engaged, on the coupled platform:
    (measurements, commands) per tick of the controller that ran it."""
    c = Controller(gains, plant=gains.plant, force_sensor="contact", allow_unproven=True)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.13, 0.008, -0.004]),
                                port_stiffness_n_per_m=1.5e4, force_noise_n=0.05, pin_stiffness_n_per_m=1.5e4)
    m = Measurement()
    names = [n for n in Measurement.__slots__]
    stream, commands = [], []
    for _ in range(int(seconds * 500)):
        plant.measure(m)
        t = plant.t_s
        m.request = "dock" if abs(t - 0.02) < 1e-6 else ("undock" if abs(t - 5.0) < 1e-6 else "")
        m.latched = 4.0 <= t < 4.9
        stream.append({n: np.copy(getattr(m, n)) if isinstance(getattr(m, n), np.ndarray) else getattr(m, n)
                       for n in names})
        cmd = c.tick(m)
        commands.append(_snapshot(cmd))
        plant.step(cmd.valve_v)
    return stream, commands


def _snapshot(cmd) -> tuple:
    return (cmd.valve_v.tobytes(), cmd.leg_reference_m.tobytes(), cmd.pose_reference.tobytes(), int(cmd.phase),
            cmd.fault, cmd.release_latch, cmd.force_error_n, cmd.k_e_estimate_n_per_m, cmd.x_e_estimate_m)


def test_the_tick_reads_no_gain_file():
    """The closed-loop run's measurements replayed into a controller whose gain file is poisoned
    after activation (every section's every field raises on use) give bit-identical commands; the
    run passes docking, following, the return's withdrawal with the pin engaged and home."""
    stream, expected = _docking_stream(load_gainfile(GAIN_FILES[0]), 10.0)
    gains = copy.deepcopy(load_gainfile(GAIN_FILES[0]))       # (the loader's cached file stays as it is)
    c = Controller(gains, force_sensor="contact", unverified_for_tests=True)     # (verified above)
    _poison(gains, set())
    with pytest.raises(AssertionError):
        gains.plant.fluid.bulk_modulus_pa + 0.0
    m = Measurement()
    sub_phases, phases = set(), set()
    for k, row in enumerate(stream):
        for n, v in row.items():
            if isinstance(v, np.ndarray):
                getattr(m, n)[:] = v
            else:
                setattr(m, n, v)
        got = _snapshot(c.tick(m))
        assert got == expected[k], f"tick {k}: {got[4] or 'the commands differ'}"
        sub_phases.add(c.state.sub_phase)
        phases.add(c.machine.phase)
    assert {Phase.DOCKING, Phase.FOLLOWING, Phase.RETURNING, Phase.PREPARATION} <= phases
    assert {SubPhase.NONE, SubPhase.WITHDRAWING} <= sub_phases
    assert not any("internal error" in tr.reason for tr in c.machine.log)


def _self_attributes(node) -> set:
    return {n.attr for n in ast.walk(node) if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name)
            and n.value.id == "self"}


def test_no_runtime_step_reads_a_gain_file_section():
    """Statically: outside ``config.py`` (and ``trust.py``, at activation only: the rig's plant
    against the file's copy) no runtime module names a ``.plant`` or imports the gain
    file (``controller.py``, ``loading.py``, ``activation.py`` and ``trust.py`` at activation only, ``config_spec.py`` for the
    keys' declared bounds), and no method the tick
    runs reads the file the controller keeps for callers (``self.gains``, ``.limits``, ``.rates``,
    ``.settings``)."""
    for path in sorted(RUNTIME.glob("*.py")):
        if path.name in ("config.py", "trust.py"):
            continue
        tree = ast.parse(path.read_text())
        plant = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr == "plant"]
        assert not plant, f"{path.name} reads .plant (lines {plant})"
        imports = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
        if path.name not in ("controller.py", "loading.py", "activation.py", "config_spec.py"):    # (config_spec: the keys' bounds)
            assert not any(m.startswith("gainfile") for m in imports), path.name
    kept = {"gains", "limits", "rates", "settings"}
    for name in ("controller.py", "realtime.py", "transitions.py", "pin.py", "standby.py", "undock.py"):
        tree = ast.parse((RUNTIME / name).read_text())
        for cls in (n for n in tree.body if isinstance(n, ast.ClassDef)):
            for fn in (n for n in cls.body if isinstance(n, ast.FunctionDef)):
                if fn.name in ("__init__", "_activate", "from_gain_file", "from_config", "_bind",
                               "prepare_realtime"):   # (activation; _bind: restore too; the set-up before the loop)
                    continue
                assert not (_self_attributes(fn) & kept), f"{name} {cls.name}.{fn.name} reads the gain file"
                if cls.name != "UndockSequence":
                    # what the steps change is the state's (or a part's), never the controller's own attribute
                    written = [t.attr for n in ast.walk(fn) if isinstance(n, (ast.Assign, ast.AugAssign))
                               for t in (n.targets if isinstance(n, ast.Assign) else [n.target])
                               for t in (t.elts if isinstance(t, ast.Tuple) else [t])
                               if isinstance(t, ast.Attribute) and isinstance(t.value, ast.Name)
                               and t.value.id == "self"]
                    assert not written, f"{name} {cls.name}.{fn.name} writes self.{written}"


def test_sub_phase_predicates_cover_the_old_flags():
    """compliant / withdrawing / withdraw-started, the three flags the sub-phase replaces."""
    table = {SubPhase.NONE: (False, False, False), SubPhase.COMPLIANT_HOLD: (True, False, False),
             SubPhase.COMPLIANT_WITHDRAW: (True, True, True), SubPhase.WITHDRAW_PENDING: (False, True, False),
             SubPhase.WITHDRAWING: (False, True, True)}
    assert set(table) == set(SubPhase)
    for s, flags in table.items():
        assert (s.compliant, s.withdrawing, s.withdraw_started) == flags, s


def test_the_state_modules_examples_run():
    import doctest

    import umbilical_design.runtime.state as state

    failed, tried = doctest.testmod(state, optionflags=doctest.ELLIPSIS)
    assert tried >= 3 and failed == 0
