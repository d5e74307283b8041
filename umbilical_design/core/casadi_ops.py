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
