"""Servo-valve flow law (paper eqs. 15, 16, 20) and flow compensation h(p_L) (eqs. 22-24).

Pure scalar functions on floats (``math`` only), so the runtime controller and the ODE
right-hand sides call the same code without allocating.

Conventions: x_v > 0 extends the cylinder (flow into the cap chamber 1, out of the rod chamber
2); p_L = p1 - p2; pressures are absolute-from-return in Pa; flows in m^3/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...core.ops import FLOAT_OPS
from ...plant.file import Plant
from .command import saturate

_TINY = 5e-324     # the least positive double: |u| + _TINY is |u| for any |u| > 1e-307


def _signed_sqrt(x: float) -> float:
    """sign(x) sqrt(|x|): orifice flow reverses when the pressure drop does."""
    return math.copysign(math.sqrt(abs(x)), x)


@dataclass(frozen=True, kw_only=True)
class ValveModel:
    """The valve's flow law, with the derived constants precomputed.

    Attributes
    ----------
    discharge_coefficient
        C_d [1].
    area_gradient_m
        w [m]: orifice area per unit spool travel, from the rated flow.
    density_kg_per_m3
        rho.
    supply_pressure_pa, return_pressure_pa
        p_s, p_r [Pa].
    spool_gain_m_per_v
        k_sv [m/V] = x_v,max / u_max.
    input_max_v
        u_max [V].

    Examples
    --------
    At p_L = 0 the load flow is C_d w x_v sqrt(p_s / rho) (eq. 20), linear in the spool travel:

    >>> import math
    >>> from umbilical_design.plant.file import default_plant
    >>> v = ValveModel.from_plant(default_plant())
    >>> q = v.load_flow(1e-4, 0.0)
    >>> math.isclose(q, v.discharge_coefficient * v.area_gradient_m * 1e-4
    ...              * math.sqrt(v.supply_pressure_pa / v.density_kg_per_m3), rel_tol=1e-12)
    True
    >>> math.isclose(v.load_flow(-2e-4, 0.0), -2 * q, rel_tol=1e-12)
    True
    """

    discharge_coefficient: float
    area_gradient_m: float
    density_kg_per_m3: float
    supply_pressure_pa: float
    return_pressure_pa: float
    spool_gain_m_per_v: float
    input_max_v: float

    @classmethod
    def from_plant(cls, plant: Plant) -> "ValveModel":
        v, f = plant.valve, plant.fluid
        # Rated flow at the rated valve drop (both lands), full spool: eq. 20 with p_s - p_L = dp.
        w = v.rated_flow_m3_per_s / (v.discharge_coefficient * v.spool_stroke_m
                                     * math.sqrt(v.rated_pressure_drop_pa / f.density_kg_per_m3))
        return cls(discharge_coefficient=v.discharge_coefficient, area_gradient_m=w,
                   density_kg_per_m3=f.density_kg_per_m3,
                   supply_pressure_pa=plant.supply.supply_pressure_pa,
                   return_pressure_pa=plant.supply.return_pressure_pa,
                   spool_gain_m_per_v=v.spool_stroke_m / v.input_max_v,
                   input_max_v=v.input_max_v)

    @property
    def flow_gain_m2_s(self) -> float:
        """No-load flow gain k_q = C_d w sqrt(p_s/rho) [m^3/s per m of spool] (eq. 24)."""
        return self.discharge_coefficient * self.area_gradient_m * math.sqrt(
            self.supply_pressure_pa / self.density_kg_per_m3)

    def chamber_flows(self, x_v_m: float, p1_pa: float, p2_pa: float) -> tuple[float, float]:
        """Flows q1 into the cap chamber and q2 out of the rod chamber [m^3/s] (eqs. 15, 16).

        The paper writes the orifice law with 2/rho and the land pressure drop; a drop that
        reverses (a chamber above supply, or below return) reverses the flow.
        """
        k = self.discharge_coefficient * self.area_gradient_m * math.sqrt(2.0 / self.density_kg_per_m3)
        ps, pr = self.supply_pressure_pa, self.return_pressure_pa
        if x_v_m >= 0.0:
            q1 = k * x_v_m * _signed_sqrt(ps - p1_pa)
            q2 = k * x_v_m * _signed_sqrt(p2_pa - pr)
        else:
            q1 = k * x_v_m * _signed_sqrt(p1_pa - pr)
            q2 = k * x_v_m * _signed_sqrt(ps - p2_pa)
        return q1, q2

    def chamber_flows_array(self, x_v_m, p1_pa, p2_pa, ops=None, laminar_pa: float = 0.0):
        """:meth:`chamber_flows` elementwise over the legs (numpy arrays, or CasADi columns with
        ``ops`` = ``sim.casadi_ops.CASADI_OPS``), with the powers the energy balance needs:
        (q1, q2 [m^3/s], the supply's power p_s q_s - p_r q_r [W], the throttling loss in the
        lands, supply power - (p1 q1 - p2 q2) [W], >= 0).

        ``laminar_pa`` > 0 makes each land's flow linear in its drop below that drop (matched in
        value at it): a laminar regime that bounds d q / d p as a chamber nears supply or return,
        where the orifice law's slope is infinite (a regularisation for an explicit integrator).

        Examples
        --------
        The same flows as the scalar law:

        >>> import numpy as np
        >>> from umbilical_design.plant.file import default_plant
        >>> v = ValveModel.from_plant(default_plant())
        >>> q1, q2, _, loss = v.chamber_flows_array(np.array([2e-4, -1e-4]), np.array([8e6, 5e6]), np.array([6e6, 9e6]))
        >>> bool(np.allclose([q1[0], q2[0]], v.chamber_flows(2e-4, 8e6, 6e6), rtol=1e-12)), bool(np.all(loss >= 0))
        (True, True)
        """
        if ops is None:
            from ...core.ops import NUMPY_OPS as ops
        k = self.discharge_coefficient * self.area_gradient_m * math.sqrt(2.0 / self.density_kg_per_m3)
        ps, pr = self.supply_pressure_pa, self.return_pressure_pa

        def root(drop):
            turbulent = ops.sign(drop) * ops.sqrt(ops.fabs(drop))
            if laminar_pa <= 0.0:
                return turbulent
            return ops.if_else(ops.fabs(drop) < laminar_pa, drop / math.sqrt(laminar_pa), turbulent)

        opening = x_v_m >= 0.0
        q1 = k * x_v_m * root(ops.if_else(opening, ps - p1_pa, p1_pa - pr))
        q2 = k * x_v_m * root(ops.if_else(opening, p2_pa - pr, ps - p2_pa))
        supply = ops.if_else(opening, ps * q1 - pr * q2, pr * q1 - ps * q2)
        return q1, q2, supply, supply - (p1_pa * q1 - p2_pa * q2)

    def load_flow(self, x_v_m: float, p_load_pa: float) -> float:
        """Load flow q_L = C_d w x_v sqrt((p_s - sign(x_v) p_L)/rho) [m^3/s] (eq. 20, p_r = 0)."""
        s = 1.0 if x_v_m >= 0.0 else -1.0
        return (self.discharge_coefficient * self.area_gradient_m * x_v_m
                * _signed_sqrt((self.supply_pressure_pa - s * p_load_pa) / self.density_kg_per_m3))


@dataclass(frozen=True, kw_only=True)
class FlowCompensation:
    """Flow compensation x_v* = h(p_L) x_v (eqs. 22-23), with the guards of docs/errata.md.

    Attributes
    ----------
    supply_pressure_pa
        p_s [Pa].
    guard_fraction
        epsilon [1]: the denominator p_s - sign(x_v) p_L is held at >= epsilon p_s, so
        h <= 1/sqrt(epsilon) even at and beyond p_L = p_s (where eq. 23 is infinite or undefined).
    deadband_v
        d [V]: the correction h - 1 acts on the part of the command beyond the deadband,
        u* = u + (h(p_L, sign u) - 1) sign(u) max(|u| - d, 0). Inside it h = 1, so neither noise
        on p_L nor noise on the command (the LVDT's, through the observer) can switch the branch;
        outside it the incremental gain is h (between 1 and h, never above: no gain bump), and the
        correction falls short of eq. 22's by (h - 1) d. The gain file's ``[hydraulic]
        compensation_deadband_v`` is derived from the declared sensor noise
        (``hydraulic.compensation_noise``): a sign(u) branch switch on zero-mean noise rectifies it
        into a flow that grows with p_L (:meth:`noise_flow_v`), a negative flow-pressure
        coefficient that undamps the legs.
    input_max_v
        The compensated command is saturated to +-u_max [V].

    Notes
    -----
    Compensation makes q_L independent of p_L, which removes the valve's flow-pressure
    coefficient k_c from the linear model: zeta_h (eq. 27) must be recomputed without it.

    Examples
    --------
    h = sqrt(p_s / (p_s - p_L)) for a positive command: sqrt(2) at p_L = p_s / 2, and the guard
    caps it at 1/sqrt(epsilon) at and beyond p_s:

    >>> fc = FlowCompensation(supply_pressure_pa=14e6, guard_fraction=0.05, deadband_v=0.0, input_max_v=10.0)
    >>> round(fc.gain(1.0, 7e6), 12), round(fc.gain(1.0, 20e6), 12) == round(1 / 0.05 ** 0.5, 12)
    (1.414213562373, True)
    >>> fc = FlowCompensation(supply_pressure_pa=14e6, guard_fraction=0.05, deadband_v=0.5, input_max_v=10.0)
    >>> fc.gain(0.3, 7e6)            # inside the deadband: h = 1
    1.0
    >>> round(fc.apply(2.0, 7e6), 12) == round(2.0 + (2 ** 0.5 - 1) * 1.5, 12)
    True
    """

    supply_pressure_pa: float
    guard_fraction: float
    deadband_v: float
    input_max_v: float

    @classmethod
    def from_plant(cls, plant: Plant) -> "FlowCompensation":
        c = plant.compensation
        return cls(supply_pressure_pa=plant.supply.supply_pressure_pa,
                   guard_fraction=c.guard_fraction,
                   deadband_v=c.deadband_fraction * plant.valve.input_max_v,
                   input_max_v=plant.valve.input_max_v)

    @classmethod
    def from_section(cls, supply_pressure_pa: float, *, guard_fraction: float, deadband_v: float,
                     input_max_v: float) -> "FlowCompensation":
        """The compensation a gain file's ``[hydraulic]`` section stores (guard, deadband and
        range verified there), for the supply pressure of its ``[plant]`` copy.

        Parameters
        ----------
        supply_pressure_pa
            p_s [Pa].
        guard_fraction
            epsilon [1] (``compensation_guard_fraction``).
        deadband_v
            |u| [V] below which h = 1 (``compensation_deadband_v``).
        input_max_v
            Saturation [V] (``input_max_v``).

        Returns
        -------
        FlowCompensation

        Examples
        --------
        >>> c = FlowCompensation.from_section(14e6, guard_fraction=0.05, deadband_v=0.1, input_max_v=10.0)
        >>> c.apply(1.0, 0.0), c.apply(0.05, 13e6)
        (1.0, 0.05)
        """
        return cls(supply_pressure_pa=supply_pressure_pa, guard_fraction=guard_fraction,
                   deadband_v=deadband_v, input_max_v=input_max_v)

    @property
    def max_gain(self) -> float:
        """Largest h the guard allows, 1/sqrt(epsilon)."""
        return 1.0 / math.sqrt(self.guard_fraction)

    def gain(self, u_v: float, p_load_pa: float, ops=FLOAT_OPS) -> float:
        """The effective gain u*/u: 1 + (h - 1)(1 - d/|u|) beyond the deadband d, 1 inside it,
        with h of eq. 23 for the command sign of ``u_v``, guarded. Finite for any finite input.

        ``ops``: the arithmetic back-end. Floats branch (the servo tick); a symbolic back-end
        (CasADi's, the generated C core) evaluates both sides and selects, so there the ratio
        d/|u| is d / (|u| + tiny) (the same double beyond the deadband, where |u| > d >= 0; no
        division by zero inside it) and the branch's sign copysign(1, u) (+-1 as here beyond the
        deadband; they differ only at u = 0, inside it)."""
        d = self.deadband_v
        if ops is FLOAT_OPS:
            a = abs(u_v)
            if a <= d:
                return 1.0
            h = self.branch_gain(1.0 if u_v > 0.0 else -1.0, p_load_pa)
            return 1.0 + (h - 1.0) * (1.0 - d / a)
        a = ops.fabs(u_v)
        h = self.branch_gain(ops.copysign(1.0, u_v), p_load_pa, ops)
        return ops.if_else(a <= d, 1.0, 1.0 + (h - 1.0) * (1.0 - d / (a + _TINY)))

    def branch_gain(self, sign: float, p_load_pa: float, ops=FLOAT_OPS) -> float:
        """h = sqrt(p_s / (p_s - sign p_L)) of eq. 23 for a command of that sign (+-1), with the
        denominator held at >= epsilon p_s (docs/errata.md)."""
        ps = self.supply_pressure_pa
        if ops is FLOAT_OPS:
            return math.sqrt(ps / max(ps - sign * p_load_pa, self.guard_fraction * ps))
        return ops.sqrt(ps / ops.fmax(ps - sign * p_load_pa, self.guard_fraction * ps))

    def noise_flow_v(self, sigma_v: float, p_load_pa: float) -> float:
        """E[u* - u] [V] for a zero-mean Gaussian command u of RMS ``sigma_v`` (no saturation):
        the mean command the law rectifies out of noise,
        (h+ - h-) sigma (phi(a) - a Q(a)), a = d/sigma (phi, Q: the standard normal density and
        upper tail). With d = 0 it is (h+ - h-) sigma/sqrt(2 pi): the sign switch's full bias."""
        hp, hm = self.branch_gain(1.0, p_load_pa), self.branch_gain(-1.0, p_load_pa)
        if sigma_v <= 0.0:
            return 0.0
        a = self.deadband_v / sigma_v
        tail = math.exp(-0.5 * a * a) / math.sqrt(2.0 * math.pi) - a * 0.5 * math.erfc(a / math.sqrt(2.0))
        return (hp - hm) * sigma_v * tail

    def apply(self, u_v: float, p_load_pa: float, ops=FLOAT_OPS) -> float:
        """Compensated, saturated command u* = sat(h(p_L) u) [V] (eq. 22)."""
        if ops is FLOAT_OPS:
            return saturate(self.gain(u_v, p_load_pa) * u_v, self.input_max_v)
        return ops.clip(self.gain(u_v, p_load_pa, ops) * u_v, -self.input_max_v, self.input_max_v)

    def apply_legs(self, u_v, p_load_pa, out_v, ops=FLOAT_OPS) -> None:
        """:meth:`apply` per leg, into ``out_v``, for the legs whose load pressure is a number
        (NaN: no sensor fitted; that leg's ``out_v`` entry is left as it is). The runtime's
        per-tick form: one loop, the law's own :meth:`gain` and ``saturate``.

        Parameters
        ----------
        u_v
            Commands u [V] per leg.
        p_load_pa
            Load pressures p_L [Pa] per leg (NaN: none).
        out_v
            A list as long as ``u_v``: overwritten with u* [V] where p_L is given.
        ops
            Arithmetic back-end (CasADi's for the generated C core: the NaN test a selection).

        Examples
        --------
        >>> fc = FlowCompensation(supply_pressure_pa=14e6, guard_fraction=0.05, deadband_v=0.01, input_max_v=10.0)
        >>> out = [1.0, 1.0, 9.0]
        >>> fc.apply_legs([1.0, 1.0, 9.0], [7e6, float("nan"), 7e6], out)
        >>> out == [fc.apply(1.0, 7e6), 1.0, 10.0]
        True
        """
        if ops is FLOAT_OPS:
            gain, sat, u_max = self.gain, saturate, self.input_max_v
            for i in range(len(out_v)):
                pl = p_load_pa[i]
                if pl == pl:
                    u = u_v[i]
                    out_v[i] = sat(gain(u, pl) * u, u_max)
            return
        apply = self.apply
        for i in range(len(out_v)):       # (|p_L| <= inf: p_L == p_L, which a symbolic back-end folds to true)
            pl = p_load_pa[i]
            out_v[i] = ops.if_else(ops.fabs(pl) <= math.inf, apply(u_v[i], pl, ops), out_v[i])
