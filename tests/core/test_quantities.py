"""Engineering units of SI values, and margins (core.quantities)."""

from __future__ import annotations

import math

import pytest

from umbilical_design.core.quantities import format_quantity, margin_si


@pytest.mark.parametrize("value, unit, text", [
    (0.0066, "m", "6.60 mm"),              # 6.6 mm, 3 significant figures
    (0.007, "m", "7.00 mm"),
    (1.4e7, "Pa", "14.0 MPa"),
    (2 * math.pi * 200.0, "rad/s", "200 Hz"),   # an angular frequency shown as a frequency: w / 2 pi
    (111.16378, "N", "111 N"),
    (0.03, "s", "0.0300 s"),
    (0.1, "m/s", "100 mm/s"),
    (0.5749, "1", "0.575"),
    (-0.0004, "m", "−0.400 mm"),
    (math.inf, "N", "∞ N"),
    (None, "m", "—"),
    ([0.001, 0.002], "m", "[1.00 mm, 2.00 mm]"),
    (5.0, "furlong", "5.00 furlong"),       # an unknown unit: shown as it is, in its own name
])
def test_format_quantity(value, unit, text):
    assert format_quantity(value, unit) == text


def test_large_and_small_numbers_keep_their_figures():
    assert format_quantity(1.2345e9, "N") == "1.23e+09 N"
    assert format_quantity(1.2345e-5, "1") == "1.23e−05"


@pytest.mark.parametrize("value, limit, sense, margin", [
    (0.0066, 0.007, "<=", 0.0004),        # at most: limit - value
    (0.163, 0.15, ">=", 0.013),           # at least: value - limit
    (0.142, [0.02, 5.0], "in", 0.122),    # in a range: the distance to the nearer end
    (0.008, 0.007, "<=", -0.001),         # outside: negative
])
def test_margin(value, limit, sense, margin):
    assert margin_si(value, limit, sense) == pytest.approx(margin, abs=1e-12)


@pytest.mark.parametrize("value, limit, sense", [
    ("x", 1.0, "<="), (1.0, None, ">="), (3, 3, "=="), (1.0, math.inf, "<="), (1.0, 2.0, "")])
def test_no_margin_without_two_finite_numbers(value, limit, sense):
    assert margin_si(value, limit, sense) is None
