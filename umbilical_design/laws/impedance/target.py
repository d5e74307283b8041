"""The target-impedance filter (paper eq. 45) as one discrete step, shared by the design
simulation (``sim.single_axis``, also compiled by CasADi) and the runtime's Cartesian
impedance.

Per axis, m_d x_c'' + b_d x_c' + k_d x_c = w with the drive w = k_d x_d + f_r - f held over one
force period dt (eq. 45 driven by the force error; x_d enters as the spring's set point, and the
runtime adds b_d x_d' with the port's tracked speed, ``laws.impedance.port_tracker``: the drive is then
w = k_d x_d + b_d x_d' + f_r - f). Its exact zero-order hold is

    [x_c; x_c']_{k+1} = Phi [x_c; x_c']_k + Gamma w_k

``impedance_filter`` computes (Phi, Gamma) once; ``impedance_step`` and ``impedance_drive`` use
only ``+ - *``, so they run on floats and on CasADi symbols alike.
"""

from __future__ import annotations

from typing import NamedTuple

from ...numerics.zoh import zoh

__all__ = ["ImpedanceFilter", "impedance_drive", "impedance_filter", "impedance_step", "target_impedance_zoh"]


class ImpedanceFilter(NamedTuple):
    """Exact ZOH of one axis' target impedance for the state [x_c, x_c'] and the drive w [N].

    Attributes
    ----------
    a00, a01, a10, a11
        Phi = [[a00, a01], [a10, a11]] [1, s; 1/s, 1].
    g0, g1
        Gamma = [g0, g1] [m/N, m/(N s)].

    Examples
    --------
    >>> impedance_filter(1.0, 20.0, 100.0, 0.01).a00 < 1.0
    True
    """

    a00: float
    a01: float
    a10: float
    a11: float
    g0: float
    g1: float


def target_impedance_zoh(m_d: float, b_d: float, k_d: float, dt_s: float):
    """Exact ZOH of m_d x_c'' + b_d x_c' + k_d x_c = w over ``dt_s``.

    Parameters
    ----------
    m_d, b_d, k_d
        Target mass [kg], damping [N s/m] and stiffness [N/m] of one axis (rotations: kg m^2,
        N m s/rad, N m/rad).
    dt_s
        Force-loop period [s].

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Phi (2 x 2) and Gamma (2,) for [x_c, x_c'].

    Examples
    --------
    >>> phi, gam = target_impedance_zoh(1.0, 20.0, 100.0, 0.01)
    >>> phi.shape, gam.shape
    ((2, 2), (2,))
    """
    import numpy as np

    a = np.array([[0.0, 1.0], [-k_d / m_d, -b_d / m_d]])
    b = np.array([[0.0], [1.0 / m_d]])
    phi, gam = zoh(a, b, dt_s)
    return phi, gam[:, 0]


def impedance_filter(m_d: float, b_d: float, k_d: float, dt_s: float) -> ImpedanceFilter:
    """:func:`target_impedance_zoh` as plain floats (what a tick multiplies by).

    Parameters
    ----------
    m_d, b_d, k_d
        Target mass [kg], damping [N s/m], stiffness [N/m] (or their rotational units).
    dt_s
        Force-loop period [s].

    Returns
    -------
    ImpedanceFilter

    Examples
    --------
    >>> f = impedance_filter(1.0, 20.0, 100.0, 0.01)
    >>> x, v = impedance_step(f, 0.0, 0.0, 100.0)   # w = k_d * 1 m: x_c heads for 1 m
    >>> 0.0 < x < 0.01
    True
    """
    phi, gam = target_impedance_zoh(m_d, b_d, k_d, dt_s)
    return ImpedanceFilter(float(phi[0, 0]), float(phi[0, 1]), float(phi[1, 0]), float(phi[1, 1]),
                           float(gam[0]), float(gam[1]))


def impedance_drive(k_d, x_d, f_r, f, b_d=0.0, v_d=0.0):
    """The filter's drive w = k_d x_d + b_d x_d' + f_r - f [N] (eq. 45 with the force error
    f_r - f; with ``b_d``, ``v_d`` the desired position's rate enters as eq. 45 has it, so the
    impedance acts on the error relative to a moving port: Erratum (docs/errata.md) on eq. 45).

    Parameters
    ----------
    k_d
        Target stiffness [N/m].
    x_d
        Desired position [m] (eq. 80 from the estimates while docking).
    f_r, f
        Desired and measured contact force [N].
    b_d, v_d
        Target damping [N s/m] and the desired position's rate x_d' [m/s] (default 0: the
        set point without its rate).

    Returns
    -------
    float
        w [N] (a CasADi expression for symbolic inputs).

    Examples
    --------
    >>> impedance_drive(1000.0, 0.01, 10.0, 4.0)
    16.0
    >>> impedance_drive(1000.0, 0.01, 10.0, 4.0, 2000.0, 0.05)   # + b_d x_d' = 100 N
    116.0
    """
    return k_d * x_d + b_d * v_d + f_r - f


def impedance_step(flt: ImpedanceFilter, x, v, w):
    """One force period of the target impedance: (x_c [m], x_c' [m/s]) -> the next, with the
    drive ``w`` [N] held (exact ZOH, eq. 45).

    Parameters
    ----------
    flt
        The axis' :class:`ImpedanceFilter` (from :func:`impedance_filter`).
    x, v
        Filter position [m] and velocity [m/s] now.
    w
        Drive [N] from :func:`impedance_drive`.

    Returns
    -------
    tuple
        (x_c, x_c') one period later.

    Examples
    --------
    >>> impedance_step(ImpedanceFilter(1.0, 0.0, 0.0, 1.0, 0.0, 0.0), 2.0, 3.0, 5.0)
    (2.0, 3.0)
    """
    a00, a01, a10, a11, g0, g1 = flt
    return a00 * x + a01 * v + g0 * w, a10 * x + a11 * v + g1 * w
