"""A criterion as a person reads it (core.criteria): engineering units, the limit's sense, the
margin; a statement for a flag."""

from __future__ import annotations

import math

import pytest

from umbilical_design.core.criteria import CriterionSpec, criterion_line, describe


def test_a_numeric_criterion_reads_in_engineering_units_with_its_margin():
    t = describe(CriterionSpec("tracking error y (near)", "m", "<="), True, 0.006603978266047444, 0.007)
    assert (t.value, t.limit, t.margin, t.numeric) == ("6.60 mm", "≤ 7.00 mm", "0.396 mm", True)
    assert criterion_line(t) == "ok    tracking error y (near)  6.60 mm  ≤ 7.00 mm  margin 0.396 mm"


def test_a_failed_criterion_has_a_negative_margin_and_its_reason():
    t = describe(CriterionSpec("peak contact force", "N", "<="), False, 180.0, 150.0)
    assert criterion_line(t, detail="over the limit") == \
        "FAIL  peak contact force  180 N  ≤ 150 N  margin −30.0 N: over the limit"


@pytest.mark.parametrize("spec, value, limit, text", [
    (CriterionSpec("clock tolerance", "s", "<", display="ms"), 0.001, 0.002, ("1.00 ms", "< 2.00 ms", "1.00 ms")),
    (CriterionSpec("ω_nc", "rad/s", "<=", display="rad/s"), 124.4, 200.0, ("124 rad/s", "≤ 200 rad/s", "75.6 rad/s")),
    (CriterionSpec("ω_nc", "rad/s", "<="), 2 * math.pi * 20.0, 2 * math.pi * 100.0, ("20.0 Hz", "≤ 100 Hz", "80.0 Hz")),
    (CriterionSpec("supply", "Pa", ">="), 14e6, 10e6, ("14.0 MPa", "≥ 10.0 MPa", "4.00 MPa")),
    (CriterionSpec("deadband", "V", "in"), 0.142, [0.02, 5.0], ("0.142 V", "[0.0200 V, 5.00 V]", "0.122 V")),
    (CriterionSpec("lag, force", ("m", "N"), "<="), [0.005, 20.0], [0.007, 150.0],
     ("5.00 mm, 20.0 N", "≤ 7.00 mm, 150 N", "2.00 mm, 130 N")),
])
def test_display_units_and_senses(spec, value, limit, text):
    t = describe(spec, True, value, limit)
    assert (t.value, t.limit, t.margin) == text


def test_a_statement_has_no_fake_limit():
    t = describe(CriterionSpec("finite", "", "", holds="every value finite"), True, None, None)
    assert not t.numeric and t.margin == "—"
    assert criterion_line(t, detail="every value finite") == "ok    finite: every value finite"
    # an equality (a digest, a count of agreeing figures) is a statement: its message says it
    t = describe(CriterionSpec("stored verdicts re-derived", "", "=="), True, 5, 5)
    assert criterion_line(t, name="impedance.evidence", detail="5 agree") == \
        "ok    impedance.evidence  stored verdicts re-derived: 5 agree"


def test_an_unknown_display_unit_is_a_programming_error():
    with pytest.raises(ValueError, match="no conversion from 'm' to 'furlong'"):
        describe(CriterionSpec("x", "m", "<=", display="furlong"), True, 1.0, 2.0)
