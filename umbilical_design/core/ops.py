"""Arithmetic back-ends for control laws written once.

A law that must run both on the machine (plain floats, every tick, no allocation) and in a
fast simulation (CasADi expressions, compiled into one stepping function) takes an ``ops``
argument and uses only ``+ - * /``, comparisons and the functions below (``if_else``,
``fmin``, ``fmax``; the plant laws also ``sqrt``, ``fabs``, ``sign``, ``tanh``, ``sin``,
``cos``, ``vcat`` (a column of scalars or columns), ``sum`` (of a column) and ``const`` (a
constant vector in the back-end's own type); the runtime's laws also ``clip`` (a saturation),
``inside`` (an open interval's test, False for NaN), ``either``, ``both`` and ``negate`` (logical
or, and, not) and ``copysign``; the matrix back-ends, numpy's and CasADi's, ``inv`` and
``rows_over``). ``FLOAT_OPS`` lives here (standard library only); the CasADi back-end lives in
``core.casadi_ops``, imported only by its callers, so that importing a law never imports CasADi.
"""

from __future__ import annotations


import math


class FloatOps:
    """Plain Python floats."""

    sqrt, fabs, tanh, sin, cos = staticmethod(math.sqrt), staticmethod(math.fabs), staticmethod(math.tanh), \
        staticmethod(math.sin), staticmethod(math.cos)
    copysign = staticmethod(math.copysign)

    @staticmethod
    def sign(a):
        return (a > 0) - (a < 0)

    @staticmethod
    def vcat(items):
        return list(items)

    @staticmethod
    def sum(a):
        return sum(a)

    @staticmethod
    def const(values):
        return list(values)

    @staticmethod
    def if_else(condition, if_true, if_false):
        return if_true if condition else if_false

    @staticmethod
    def fmin(a, b):
        return a if a < b else b

    @staticmethod
    def fmax(a, b):
        return a if a > b else b

    @staticmethod
    def clip(a, low, high):
        return high if a > high else (low if a < low else a)

    @staticmethod
    def inside(low, a, high):
        return low < a < high

    @staticmethod
    def either(a, b):
        return a or b

    @staticmethod
    def both(a, b):
        return a and b

    @staticmethod
    def negate(a):
        return not a


FLOAT_OPS = FloatOps()


class NumpyOps:
    """numpy arrays, elementwise (numpy imported on first use)."""

    def __getattr__(self, name):
        import numpy as np
        table = {"sqrt": np.sqrt, "fabs": np.abs, "copysign": np.copysign, "sign": np.sign, "tanh": np.tanh, "sin": np.sin, "cos": np.cos,
                 "sum": np.sum, "vcat": lambda items: np.hstack([np.ravel(v) for v in items]),
                 "const": lambda values: np.asarray(values, dtype=float)}
        if name not in table:
            raise AttributeError(name)
        return table[name]

    @staticmethod
    def if_else(condition, if_true, if_false):
        import numpy as np
        return np.where(condition, if_true, if_false)

    @staticmethod
    def inv(a):
        """The inverse of a square matrix (LAPACK's LU)."""
        import numpy as np
        return np.linalg.inv(a)

    @staticmethod
    def rows_over(a, column):
        """Row i of ``a`` divided by ``column``'s entry i (``column`` n x 1)."""
        return a / column

    @staticmethod
    def fmin(a, b):
        import numpy as np
        return np.minimum(a, b)

    @staticmethod
    def fmax(a, b):
        import numpy as np
        return np.maximum(a, b)

    @staticmethod
    def clip(a, low, high):
        import numpy as np
        return np.where(a > high, high, np.where(a < low, low, a))

    @staticmethod
    def inside(low, a, high):
        import numpy as np
        return np.logical_and(low < a, a < high)

    @staticmethod
    def either(a, b):
        import numpy as np
        return np.logical_or(a, b)

    @staticmethod
    def both(a, b):
        import numpy as np
        return np.logical_and(a, b)

    @staticmethod
    def negate(a):
        import numpy as np
        return np.logical_not(a)


NUMPY_OPS = NumpyOps()
