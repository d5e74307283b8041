"""The runtime configuration as JSON (``runtime.config_spec``, ``runtime.config_json``): a spec
per field, every float back bit for bit, the strict reader's one-line refusals, and a
controller built from the document alone."""

from __future__ import annotations

import dataclasses
import json
import math
import struct

import pytest
from hypothesis import given
from hypothesis import strategies as st

from umbilical_design.core.errors import ParameterError
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller, RuntimeConfig
from umbilical_design.runtime.config_json import (FORMAT, SCHEMA_VERSION, ConfigDocumentError, config_sha256,
                                                  document, document_text, load_document, read_document)
from umbilical_design.runtime.config_spec import ARRAY_LENGTHS, INFINITY, field_specs

from tests.conftest import REPO

SHIPPED = {"table1": REPO / "examples" / "gains.toml", "section5": REPO / "examples" / "section5" / "gains.toml"}


@pytest.fixture(scope="module")
def configs():
    """(name, force sensor) -> the RuntimeConfig of both shipped gain files, both force inputs."""
    out = {}
    for name, path in SHIPPED.items():
        gf = load_gainfile(path)
        for sensor in ("plate", "contact"):
            out[name, sensor] = RuntimeConfig.from_gain_file(gf, force_sensor=sensor)
    return out


def _doc(cfg):
    return document(cfg, package_version="test", gain_file_sha256="a" * 64, plant_sha256="b" * 64,
                    checks=["sections.complete", "hydraulic.gains"])


def _bits(v):
    return [struct.pack("<d", x) for x in v] if isinstance(v, tuple) else (
        struct.pack("<d", v) if isinstance(v, float) else v)


def test_every_field_has_a_spec_and_every_array_its_fixed_length(configs):
    specs = field_specs()
    names = [f.name for f in dataclasses.fields(RuntimeConfig)]
    assert [s.name for s in specs] == names and len(names) == 128
    arrays = {f.name for f in dataclasses.fields(RuntimeConfig) if f.type == "tuple"}
    assert arrays == set(ARRAY_LENGTHS)
    for cfg in configs.values():
        for s in specs:
            v = getattr(cfg, s.name)
            if s.length is not None:
                assert len(v) == s.length and all(s.check(x) for x in v), (s.name, v)
            elif s.kind in ("number", "integer"):
                assert s.check(v), (s.name, v, s.accepted())        # the shipped values inside the stated bounds


def test_the_bounds_are_the_gain_files_declared_ones():
    spec = {s.name: s for s in field_specs()}
    assert spec["observer_pole"].bounds == {"ge": 0.0, "lt": 1.0}           # [hydraulic] observer_pole
    assert spec["impedance_mass"].bounds == {"gt": 0.0}                     # [impedance] mass, per element
    assert spec["sensor_fault_ticks"].kind == "integer"
    assert spec["force_sensor"].choices == ("plate", "contact")
    assert spec["insertion_speed_m_s"].infinite and not spec["search_speed_m_s"].infinite
    assert spec["k_vf"].bounds == {} and spec["lead_s"].bounds == {}         # no bound stated: none invented


@pytest.mark.parametrize("key", [("table1", "plate"), ("section5", "plate"), ("table1", "contact")])
def test_every_float_comes_back_bit_for_bit(configs, key):
    cfg = configs[key]
    back = read_document(document_text(_doc(cfg))).config
    assert back == cfg
    for f in dataclasses.fields(RuntimeConfig):
        a, b = getattr(cfg, f.name), getattr(back, f.name)
        assert type(a) is type(b) and _bits(a) == _bits(b), f.name


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_json_repr_floats_round_trip_exactly(x):
    """What the exactness rests on: json writes a float with repr (the shortest text that parses
    back to the same double)."""
    assert struct.pack("<d", json.loads(json.dumps(x))) == struct.pack("<d", x)


def test_infinity_is_written_inf_and_read_back(configs):
    cfg = dataclasses.replace(configs["table1", "plate"], insertion_speed_m_s=math.inf)
    doc = _doc(cfg)
    assert doc["config"]["insertion_speed_m_s"] == INFINITY
    assert "Infinity" not in document_text(doc)                            # strict JSON for any consumer
    assert read_document(document_text(doc)).config.insertion_speed_m_s == math.inf
    with pytest.raises(ConfigDocumentError, match="config.k_df"):
        document(dataclasses.replace(cfg, k_df=math.nan), package_version="t", gain_file_sha256="a" * 64,
                 plant_sha256="b" * 64, checks=["c"])


def _set(path, value):
    def edit(doc):
        *head, last = path
        obj = doc
        for k in head:
            obj = obj[k]
        obj[last] = value
    return edit


def _drop(path):
    def edit(doc):
        *head, last = path
        obj = doc
        for k in head:
            obj = obj[k]
        del obj[last]
    return edit


REFUSED = [
    (_drop(("config", "k_df")), "config.k_df = None: missing"),
    (_set(("config", "k_dff"), 1.0), "config.k_dff = 1: unknown key"),
    (_set(("config", "k_df"), "300"), "config.k_df = '300': must be a finite number > 0 [V/m]"),
    (_set(("config", "compensated"), 1), "config.compensated = 1: must be true or false"),
    (_set(("config", "observer_pole"), 1.0), "config.observer_pole = 1: must be a finite number >= 0 and < 1"),
    (_set(("config", "sensor_fault_ticks"), 2.5), "config.sensor_fault_ticks = 2.5: must be an integer"),
    (_set(("config", "body_cog_m"), [0.0, 0.0]), "config.body_cog_m = [0.0, 0.0]: must be a list of 3 finite"),
    (_set(("config", "impedance_mass"), [5.0, 5.0, 5.0, -1.0, 5.0, 5.0]), "config.impedance_mass[3] = -1: must be"),
    (_set(("config", "k_df"), INFINITY), "config.k_df = 'inf'"),
    (_set(("config", "force_sensor"), "both"), "config.force_sensor = 'both': must be one of 'plate', 'contact'"),
    (_set(("header", "schema_version"), 2), "header.schema_version = 2: must be 1"),
    (_set(("header", "format"), "other"), f"header.format = 'other': must be '{FORMAT}'"),
    (_set(("header", "units"), "mm"), "header.units = 'mm': must be 'SI'"),
    (_set(("header", "plant_sha256"), "x"), "header.plant_sha256 = 'x': must be 64"),
    (_set(("header", "verification", "passed"), False), "header.verification.passed = False: must be true"),
    (_set(("header", "verification", "checks_passed"), 3), "checks_passed = 3: must be the number of checks listed (2)"),
    (_set(("header", "extra"), 1), "header.extra = 1: unknown key"),
    (_set(("extra",), 1), "extra = 1: unknown key; accepted keys: header, config"),
    (_set(("config", "k_df"), 301.0), "header.config_sha256"),            # in range, but not what was exported
]


@pytest.mark.parametrize("edit,words", REFUSED, ids=[w.split(":")[0][:40] for _, w in REFUSED])
def test_the_reader_refuses_in_one_line_naming_the_field(configs, edit, words):
    doc = _doc(configs["table1", "plate"])
    edit(doc)
    with pytest.raises(ConfigDocumentError) as exc:
        read_document(json.dumps(doc), source="runtime.json")
    msg = str(exc.value)
    assert msg.startswith("runtime.json: ") and words in msg and "\n" not in msg, msg
    assert isinstance(exc.value, ParameterError)                          # the CLI's exit 2


@pytest.mark.parametrize("text,words", [
    ('{"header": {}, "header": {}}', "header"),
    ('{"a": NaN}', "NaN: not JSON"),
    ("[" * 100_000, "not a JSON document"),
    ('{"header": 1, "config": {}}', "header = 'int': must be an object"),
    (b"\xff", "not a JSON document (UTF-8)"),
])
def test_the_reader_refuses_what_is_no_document(text, words):
    with pytest.raises(ConfigDocumentError, match="^x.json: ") as exc:
        read_document(text, source="x.json")
    assert words in str(exc.value), str(exc.value)


def test_a_number_written_as_an_integer_is_read_as_the_same_float(configs):
    cfg = dataclasses.replace(configs["table1", "plate"], x_e_initial_m=0.0)
    doc = _doc(cfg)
    text = document_text(doc).replace('"x_e_initial_m": 0.0', '"x_e_initial_m": 0')
    assert '"x_e_initial_m": 0,' in text
    back = read_document(text).config
    assert type(back.x_e_initial_m) is float and back == cfg
    assert config_sha256(doc["config"]) == doc["header"]["config_sha256"]


def test_the_controller_is_built_from_the_document_alone(configs, tmp_path):
    cfg = configs["section5", "plate"]
    path = tmp_path / "runtime.json"
    path.write_text(document_text(_doc(cfg)))
    c = Controller.from_runtime_config_json(path, allow_unsigned=True)
    assert c.config == cfg and c.gains is None and c.limits is None
    assert c.provenance["schema_version"] == SCHEMA_VERSION and c.provenance["plant_sha256"] == "b" * 64
    assert c.provenance["verification"]["checks"] == ["sections.complete", "hydraulic.gains"]
    assert c.dt == cfg.servo_period_s and c.plate is not None               # the parts built from it
    loaded = load_document(path)
    assert loaded.config == cfg


def test_an_unreadable_file_is_one_line(tmp_path):
    for target in (tmp_path / "missing.json", tmp_path):
        with pytest.raises(ConfigDocumentError, match="cannot be read") as exc:
            Controller.from_runtime_config_json(target, allow_unsigned=True)
        assert str(exc.value).startswith(str(target)) and "\n" not in str(exc.value)
