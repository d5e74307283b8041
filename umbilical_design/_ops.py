"""Arithmetic back-ends for control laws written once.

A law that must run both on the machine (plain floats, every tick, no allocation) and in a
fast simulation (CasADi expressions, compiled into one stepping function) takes an ``ops``
argument and uses only ``+ - * /``, comparisons and the three functions below. ``FLOAT_OPS``
lives here (standard library only); the CasADi back-end lives in ``sim`` so that importing a
law never imports CasADi.
"""

from __future__ import annotations


class FloatOps:
    """Plain Python floats."""

    @staticmethod
    def if_else(condition, if_true, if_false):
        return if_true if condition else if_false

    @staticmethod
    def fmin(a, b):
        return a if a < b else b

    @staticmethod
    def fmax(a, b):
        return a if a > b else b


FLOAT_OPS = FloatOps()


class NumpyOps:
    """numpy arrays, elementwise (numpy imported on first use)."""

    @staticmethod
    def if_else(condition, if_true, if_false):
        import numpy as np
        return np.where(condition, if_true, if_false)

    @staticmethod
    def fmin(a, b):
        import numpy as np
        return np.minimum(a, b)

    @staticmethod
    def fmax(a, b):
        import numpy as np
        return np.maximum(a, b)


NUMPY_OPS = NumpyOps()
