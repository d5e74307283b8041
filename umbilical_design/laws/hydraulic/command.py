"""The per-leg valve command of the runtime and the simulations: the three-state law (paper
eq. 36) on the observer's estimates, saturated to the valve's range. The flow compensation
h(p_L) that may follow is ``hydraulic.valve.FlowCompensation``.

Written for six (or any number of) legs at once on plain lists: one call per servo tick, no
allocation -- the runtime's hot path.
"""

from __future__ import annotations

from typing import NamedTuple

from ...core.ops import FLOAT_OPS

__all__ = ["ThreeStateGains", "saturate", "three_state_commands"]


class ThreeStateGains(NamedTuple):
    """Gains of eq. 36 and the command range.

    Attributes
    ----------
    k_df, k_vf, k_af
        Position [V/m], velocity [V/(m/s)] and acceleration [V/(m/s^2)] gains.
    input_max_v
        The command saturates at +-input_max_v [V].

    Examples
    --------
    >>> ThreeStateGains(7412.0, 26.7, 0.18, 10.0).input_max_v
    10.0
    """

    k_df: float        #: position gain [V/m]
    k_vf: float        #: velocity gain [V/(m/s)]
    k_af: float        #: acceleration gain [V/(m/s^2)]
    input_max_v: float  #: saturation |u| <= input_max_v [V]


def saturate(u_v: float, limit_v: float) -> float:
    """u clipped to [-limit, limit] [V] (the valve's input range).

    Parameters
    ----------
    u_v
        Command [V].
    limit_v
        Saturation level [V] (> 0).

    Returns
    -------
    float

    Examples
    --------
    >>> saturate(12.0, 10.0), saturate(-3.0, 10.0)
    (10.0, -3.0)
    """
    return limit_v if u_v > limit_v else (-limit_v if u_v < -limit_v else u_v)


def three_state_commands(gains: ThreeStateGains, reference_m, position_m, velocity_m_s, accel_m_s2, out_v,
                         ops=FLOAT_OPS) -> None:
    """u_i = sat(k_df (r_i - l_i) - k_vf l_i' - k_af l_i'') per leg, into ``out_v`` (eq. 36).

    Parameters
    ----------
    gains
        :class:`ThreeStateGains`.
    reference_m, position_m, velocity_m_s, accel_m_s2
        Per leg: the length reference r [m] and the estimates l [m], l' [m/s], l'' [m/s^2]
        (sequences of equal length).
    out_v
        A list of the same length, overwritten with the saturated commands [V].
    ops
        Arithmetic back-end (``core.ops.FLOAT_OPS``, or CasADi's for the generated C core).

    Examples
    --------
    >>> out = [0.0, 0.0]
    >>> three_state_commands(ThreeStateGains(100.0, 1.0, 0.0, 10.0), [0.01, 1.0], [0.0, 0.0],
    ...                      [0.5, 0.0], [0.0, 0.0], out)
    >>> out
    [0.5, 10.0]
    """
    k_df, k_vf, k_af, u_max = gains
    float_ops = ops is FLOAT_OPS     # floats: the saturation inline (no call per leg on the servo tick)
    if float_ops and len(out_v) == 6:     # the servo tick's six legs, unrolled (the same arithmetic)
        r0, r1, r2, r3, r4, r5 = reference_m
        p0, p1, p2, p3, p4, p5 = position_m
        v0, v1, v2, v3, v4, v5 = velocity_m_s
        a0, a1, a2, a3, a4, a5 = accel_m_s2
        lo = -u_max
        for i, u in enumerate((k_df * (r0 - p0) - k_vf * v0 - k_af * a0, k_df * (r1 - p1) - k_vf * v1 - k_af * a1,
                               k_df * (r2 - p2) - k_vf * v2 - k_af * a2, k_df * (r3 - p3) - k_vf * v3 - k_af * a3,
                               k_df * (r4 - p4) - k_vf * v4 - k_af * a4, k_df * (r5 - p5) - k_vf * v5 - k_af * a5)):
            out_v[i] = u_max if u > u_max else (lo if u < lo else u)
        return
    for i in range(len(out_v)):
        u = k_df * (reference_m[i] - position_m[i]) - k_vf * velocity_m_s[i] - k_af * accel_m_s2[i]
        if float_ops:
            out_v[i] = u_max if u > u_max else (-u_max if u < -u_max else u)
        else:
            out_v[i] = ops.clip(u, -u_max, u_max)
