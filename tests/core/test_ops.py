"""The back-ends' saturation, interval test, logical or and copysign agree on floats, numpy and
CasADi, NaN included (a NaN is never inside an interval and passes a saturation unchanged)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from umbilical_design.core.ops import FLOAT_OPS, NUMPY_OPS

VALUES = [-12.0, -10.0, -3.5, -0.0, 0.0, 2.0, 10.0, 11.0, math.inf, -math.inf, math.nan]


def _casadi(fn, *args):
    casadi = pytest.importorskip("casadi")
    from umbilical_design.core.casadi_ops import CASADI_OPS

    syms = [casadi.SX.sym(f"a{i}") for i in range(len(args))]
    f = casadi.Function("f", syms, [fn(CASADI_OPS, *syms)])
    return float(f(*args))


def _same(a, b):
    return (math.isnan(a) and math.isnan(b)) or a == b


@pytest.mark.parametrize("x", VALUES)
def test_clip_and_inside(x):
    want = 10.0 if x > 10.0 else (-10.0 if x < -10.0 else x)
    assert _same(FLOAT_OPS.clip(x, -10.0, 10.0), want)
    assert _same(float(NUMPY_OPS.clip(np.float64(x), -10.0, 10.0)), want)
    assert _same(_casadi(lambda o, a: o.clip(a, -10.0, 10.0), x), want)
    inside = -10.0 < x < 10.0
    assert FLOAT_OPS.inside(-10.0, x, 10.0) is inside
    assert bool(NUMPY_OPS.inside(-10.0, np.float64(x), 10.0)) is inside
    assert _casadi(lambda o, a: o.inside(-10.0, a, 10.0), x) == float(inside)


@pytest.mark.parametrize("x", [v for v in VALUES if not math.isnan(v)])
def test_copysign_and_either(x):
    want = math.copysign(1.0, x)
    assert FLOAT_OPS.copysign(1.0, x) == want == float(NUMPY_OPS.copysign(1.0, x))
    assert _casadi(lambda o, a: o.copysign(1.0, a), x) == want
    for a, b in ((False, False), (False, True), (True, False), (True, True)):
        assert bool(FLOAT_OPS.either(a, b)) == (a or b)
        assert _casadi(lambda o, p, q: o.either(p > 0.5, q > 0.5), float(a), float(b)) == float(a or b)
