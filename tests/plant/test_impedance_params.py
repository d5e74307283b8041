"""THE axis-impedance type: the plant file's and the gain file's [impedance] columns are its
fields (unit, meaning, bounds declared once), and read back per axis."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from umbilical_design.core.errors import ParameterError
from umbilical_design.gainfile.file import ImpedanceSection, load_gainfile
from umbilical_design.design.impedance import check as ck
from umbilical_design.plant.sections.impedance import AXES, AxisImpedance, columns_of
from umbilical_design.plant.file import ImpedanceTargets, default_plant

ROOT = Path(__file__).resolve().parents[2]


def _fields(cls):
    return {f.name: f.metadata for f in dataclasses.fields(cls)}


@pytest.mark.parametrize("section", [ImpedanceTargets, ImpedanceSection])
def test_the_file_columns_are_the_axis_fields(section):
    axis = _fields(AxisImpedance)
    cols = _fields(section)
    for name, meta in axis.items():
        col = cols[meta["column"]]
        assert col["kind"] is list and col["length"] == len(AXES)
        for key in ("unit", "gt", "ge", "lt", "le"):
            assert col[key] == meta[key], (section.__name__, name, key)


def test_plant_axes_read_the_columns_back():
    imp = default_plant().impedance
    for n, a in enumerate(imp.axes):
        assert (a.m_d, a.b_d, a.k_d) == (imp.mass[n], imp.damping[n], imp.stiffness[n])
    assert columns_of(imp.axes) == {"mass": imp.mass, "damping": imp.damping, "stiffness": imp.stiffness}


def test_gain_file_axes_and_the_check_agree():
    gf = load_gainfile(ROOT / "examples" / "gains.toml")
    specs = ck.axes_from_section(gf.plant, gf.impedance)
    assert tuple(s.impedance for s in specs) == gf.impedance.axes
    assert [s.axis for s in specs] == list(AXES)
    assert specs[0].k_e_max == gf.impedance.stiffness_max[0]


def test_axis_impedance_refuses_a_bad_value_by_name():
    with pytest.raises(ParameterError, match="impedance.m_d"):
        AxisImpedance(m_d=0.0, b_d=1.0, k_d=1.0)
    with pytest.raises(ParameterError, match="impedance.b_d"):
        AxisImpedance(m_d=1.0, b_d=-1.0, k_d=1.0)


def test_columns_of_keeps_what_a_section_declares():
    axes = default_plant().impedance.axes
    assert set(columns_of(axes, for_section=ImpedanceSection)) == {"mass", "damping", "stiffness"}
    assert set(columns_of(axes, for_section=dataclasses.make_dataclass("Bare", ["mass"]))) == {"mass"}


def test_columns_of_needs_six_axes():
    with pytest.raises(ValueError, match="6 axes"):
        columns_of([AxisImpedance(m_d=1.0, b_d=1.0, k_d=1.0)] * 5)


def test_the_check_spec_is_an_axis_impedance():
    """impedance-check's per-axis spec extends THE type: its m_d, b_d, k_d are the type's fields
    (bounds checked), ``impedance`` gives the type alone, and equal keys mean equal verdicts."""
    x = ck.axes_from_plant(default_plant())[0]
    assert isinstance(x, AxisImpedance) and x.impedance == default_plant().impedance.axis(0)
    y = dataclasses.replace(x, b_d=2 * x.b_d)
    assert y.impedance.b_d == 2 * x.b_d and y.impedance.m_d == x.m_d
    assert y.design_key != x.design_key and dataclasses.replace(y, b_d=x.b_d).design_key == x.design_key
    with pytest.raises(ParameterError, match="impedance.k_d"):
        dataclasses.replace(x, k_d=-1.0)
