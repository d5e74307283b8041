"""The CasADi back-end for laws written over ``ops`` (see ``umbilical_design.core.ops``)."""

from __future__ import annotations

import casadi as ca


class CasadiOps:
    """CasADi SX/MX expressions."""

    @staticmethod
    def if_else(condition, if_true, if_false):
        return ca.if_else(condition, if_true, if_false)

    @staticmethod
    def fmin(a, b):
        return ca.fmin(a, b)

    @staticmethod
    def fmax(a, b):
        return ca.fmax(a, b)

    @staticmethod
    def copysign(a, b):
        return ca.copysign(a, b)

    @staticmethod
    def clip(a, low, high):
        return ca.if_else(a > high, high, ca.if_else(a < low, low, a))

    @staticmethod
    def inside(low, a, high):
        return ca.logic_and(low < a, a < high)

    @staticmethod
    def either(a, b):
        return ca.logic_or(a, b)

    @staticmethod
    def both(a, b):
        return ca.logic_and(a, b)

    @staticmethod
    def negate(a):
        return ca.logic_not(a)

    sqrt, fabs, sign, tanh, sin, cos = (staticmethod(ca.sqrt), staticmethod(ca.fabs), staticmethod(ca.sign),
                                        staticmethod(ca.tanh), staticmethod(ca.sin), staticmethod(ca.cos))

    @staticmethod
    def vcat(items):
        return ca.vertcat(*items)

    @staticmethod
    def sum(a):
        return ca.sum1(a)

    @staticmethod
    def const(values):
        return ca.DM(list(map(float, values)))

    @staticmethod
    def inv(a):
        """The inverse of a square matrix (CasADi's symbolic factorisation)."""
        return ca.inv(a)

    @staticmethod
    def rows_over(a, column):
        """Row i of ``a`` divided by ``column``'s entry i (``column`` n x 1)."""
        return a / ca.repmat(column, 1, a.shape[1])


CASADI_OPS = CasadiOps()
