"""The package's one fixed-step integrator step: classical Runge-Kutta (RK4) on numpy states.

Used by the contact-step simulation of the impedance verdicts (``impedance.stability``) and by
the reference docking plant (``sim.reference_plant``). The docking plant (``sim.world_sx``) writes its RK4 stages
symbolically, each stage with its own valve and port inputs (Hermite-interpolated in the step):
a different function, compiled, not this one.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

__all__ = ["rk4_step"]


def rk4_step(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """One classical RK4 step of x' = f(x).

    Parameters
    ----------
    f
        The right-hand side (autonomous: any time dependence is the caller's, inside ``f``).
    x
        The state at the start of the step.
    h
        The step [s].

    Returns
    -------
    x_next : ndarray
        x + h/6 (k1 + 2 k2 + 2 k3 + k4), a new array.
    k4 : ndarray
        The last stage's derivative, f(x + h k3): the docking plant reads its end-of-step
        accelerations from it.

    Examples
    --------
    >>> import math
    >>> x, _ = rk4_step(lambda x: -x, np.array([1.0]), 0.1)
    >>> abs(x[0] - math.exp(-0.1)) < 1e-7
    True
    """
    k1 = f(x)
    k2 = f(x + 0.5 * h * k1)
    k3 = f(x + 0.5 * h * k2)
    k4 = f(x + h * k3)
    return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4), k4
