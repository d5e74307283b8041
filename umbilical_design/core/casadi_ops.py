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


CASADI_OPS = CasadiOps()
