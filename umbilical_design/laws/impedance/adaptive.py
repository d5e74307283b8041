"""Adaptive impedance: online estimation of environment stiffness and position (paper §4.4,
eqs. 64-82, with the corrections of docs/errata.md).

The estimate is kept in the coordinates of the Lyapunov analysis, phi = [k_e~, k_e~ x_e~]
(eq. 74), where the law is linear in the prediction error (eqs. 72, 75-77):

    e      = f~ - f = k_e~ x - k_e~ x_e~ - f                     eqs. 67-68
    k_e~'  = -gamma1 x e                                         eq. 78
    (k_e~ x_e~)' = gamma2 e   (which gives eq. 79 for x_e~')     eqs. 75-77, 79
    x_d    = x_e~ + f_r / k_e~                                   eq. 80

and V = (k_e~ - k_e)^2 / gamma1 + (k_e~ x_e~ - k_e x_e)^2 / gamma2 (eq. 71, Gamma of eq. 77).

Discretisation: one explicit step per control period dt, in phi. In contact (f = k_e (x - x_e))
it changes V by exactly -2 e^2 dt + e^2 dt^2 (gamma1 x^2 + gamma2), so V never increases while
dt <= 2 / (gamma1 x^2 + gamma2) -- about 0.45 s for the paper's gains at x = 0.05 m.

Corrections and guards (docs/errata.md):
- eq. 69's left side is f~; in eq. 70 -K is -k_d and b is b_d.
- eq. 73 holds only in contact: with f = 0 the Lyapunov function can grow, so the estimator is
  frozen while the measured force is at or below ``contact_gate_n`` (on by default).
- k_e~ is kept in [stiffness_min, stiffness_max] (> 0): the projection clips phi_k and keeps
  phi_x, which cannot increase V when the true k_e lies inside the bounds.
- The law uses the absolute position x, so its behaviour depends on the coordinate origin.
  Origin here: x is measured along the insertion axis from the connector's position when the
  force loop engages (end of the approach), positive towards the port.

The update is one pure function written once over an ``ops`` back-end (``_ops``): the runtime
calls it with floats, the simulation compiles it with CasADi. Nothing here allocates.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...core.ops import FLOAT_OPS
from ...core.statefields import delegate, state_field as _f
from ...plant.sections.adaptive import AdaptiveParams

__all__ = ["ORIGIN", "AdaptiveEstimator", "AdaptiveParams", "EstimatorState", "adaptive_update", "desired_position",
           "initial_estimates", "lyapunov"]

ORIGIN = ("x along the insertion axis from the connector's position when the force loop "
          "engages (end of the approach), positive towards the port")
"""The coordinate origin of the estimator's x (the law depends on it; the gain file states it)."""




def adaptive_update(k_est, kx_est, x, f, dt, gamma1, gamma2, k_min, k_max, gate, freeze, ops=FLOAT_OPS):
    """One estimator step: (k_e~, k_e~ x_e~) -> updated (eqs. 75-79 in phi coordinates, see the
    module docstring).

    Parameters
    ----------
    k_est, kx_est
        k_e~ [N/m] and k_e~ x_e~ [N].
    x, f, dt
        Position from the origin [m], measured contact force [N], period [s].
    gamma1, gamma2
        Adaptation gains [1/(m^2 s)], [1/s].
    k_min, k_max
        Bounds of k_e~ [N/m].
    gate, freeze
        Force [N] at or below which a ``freeze`` (0/1, a float so that CasADi compiles it)
        estimator holds.
    ops
        Arithmetic back-end.

    Returns
    -------
    tuple
        The updated ``(k_est, kx_est)``.

    Examples
    --------
    >>> adaptive_update(1e4, 0.0, 0.01, 50.0, 0.01, 1.0, 1.0, 1e3, 1e5, 0.5, 1.0)   # e = 100 - 0 - 50 N
    (9999.995, 0.5)
    """
    e = k_est * x - kx_est - f                           # f~ - f, eqs. 67-68
    k_new = ops.fmin(ops.fmax(k_est - gamma1 * x * e * dt, k_min), k_max)   # eq. 78, bounded
    kx_new = kx_est + gamma2 * e * dt                    # eqs. 75-77
    active = ops.if_else(f > gate, 1.0, 1.0 - freeze)   # 1 in contact, or when not freezing
    return (ops.if_else(active > 0.5, k_new, k_est), ops.if_else(active > 0.5, kx_new, kx_est))


def initial_estimates(k_e_initial: float, x_e_initial: float, k_min: float, k_max: float) -> tuple[float, float]:
    """The estimator's initial state (k_e~, k_e~ x_e~): k_e~(0) held inside the projection's
    bounds [k_min, k_max], as every later estimate is.

    Parameters
    ----------
    k_e_initial
        k_e~(0) [N/m].
    x_e_initial
        x_e~(0) [m from the origin].
    k_min, k_max
        The stiffness bounds [N/m].

    Returns
    -------
    tuple of float
        (k_e~ [N/m], k_e~ x_e~ [N]).

    Examples
    --------
    >>> initial_estimates(5e5, 0.048, 1e3, 1e5)
    (100000.0, 4800.0)
    """
    k = min(max(k_e_initial, k_min), k_max)
    return k, k * x_e_initial


def desired_position(k_est, kx_est, f_r):
    """x_d = x_e~ + f_r / k_e~ [m] (eq. 80).

    Parameters
    ----------
    k_est, kx_est
        k_e~ [N/m] and k_e~ x_e~ [N].
    f_r
        Desired force [N].

    Returns
    -------
    float
        x_d [m] from the origin.

    Examples
    --------
    >>> desired_position(1e4, 100.0, 10.0)
    0.011
    """
    return (kx_est + f_r) / k_est


def lyapunov(k_est, kx_est, k_e, x_e, gamma1, gamma2):
    """V = phi^T Gamma phi with Gamma = diag(1/gamma1, 1/gamma2) (eqs. 71, 74, 77).

    Parameters
    ----------
    k_est, kx_est
        k_e~ [N/m] and k_e~ x_e~ [N].
    k_e, x_e
        The true stiffness [N/m] and position [m] (known in simulation only).
    gamma1, gamma2
        Adaptation gains.

    Returns
    -------
    float
        V [N^2 s].

    Examples
    --------
    >>> lyapunov(1.1e4, 0.0, 1e4, 0.0, 10.0, 1.0)
    100000.0
    """
    dk = k_est - k_e
    dkx = kx_est - k_e * x_e
    return dk * dk / gamma1 + dkx * dkx / gamma2


@dataclass(slots=True, kw_only=True)
class EstimatorState:
    """The estimator's working values (eq. 78's two estimates); the fields' metadata give their
    units and meaning."""

    k_est: float = _f("N/m", "k_e~, the environment's stiffness estimate", 0.0)
    kx_est: float = _f("N", "(k_e x_e)~, the stiffness times the contact position estimate", 0.0)


@delegate("k_est", "kx_est")
class AdaptiveEstimator:
    """The estimator with its state, for the runtime and for step-by-step use.

    ``update(x, f, dt)`` performs one step and returns the new x_d; it allocates nothing and
    raises nothing for finite input (the caller screens non-finite data).

    Parameters
    ----------
    params
        :class:`~umbilical_design.plant.sections.adaptive.AdaptiveParams` (or a gain file's ``[adaptive]``).
    k_e_initial, x_e_initial
        Initial estimates [N/m], [m from the origin].
    f_r
        Desired force [N].
    state
        The :class:`EstimatorState` it works in (default: its own; ``k_est``, ``kx_est`` read
        and write it).

    Examples
    --------
    >>> est = AdaptiveEstimator(AdaptiveParams(gamma1=10.0, gamma2=10.0, stiffness_min=1e3, stiffness_max=1e5,
    ...                         contact_gate_n=0.5, freeze_out_of_contact=True), k_e_initial=1e4,
    ...                         x_e_initial=0.002, f_r=10.0)
    >>> est.update(0.0, 0.0, 0.01)      # no contact: frozen, x_d = x_e~ + f_r / k_e~
    0.003
    """

    __slots__ = ("params", "f_r", "state", "_g1", "_g2", "_kmin", "_kmax", "_gate", "_freeze")

    def __init__(self, params: AdaptiveParams, *, k_e_initial: float, x_e_initial: float,
                 f_r: float, state: EstimatorState | None = None) -> None:
        self.state = EstimatorState() if state is None else state
        self.params = params
        self.f_r = f_r
        self._g1, self._g2 = params.gamma1, params.gamma2
        self._kmin, self._kmax = params.stiffness_min, params.stiffness_max
        self._gate = params.contact_gate_n
        self._freeze = 1.0 if params.freeze_out_of_contact else 0.0
        self.reset(k_e_initial, x_e_initial)

    def reset(self, k_e_initial: float, x_e_initial: float) -> None:
        s = self.state
        s.k_est, s.kx_est = initial_estimates(k_e_initial, x_e_initial, self._kmin, self._kmax)

    @property
    def stiffness_estimate(self) -> float:
        """k_e~ [N/m]."""
        return self.state.k_est

    @property
    def position_estimate(self) -> float:
        """x_e~ [m]."""
        s = self.state
        return s.kx_est / s.k_est

    @property
    def desired_position(self) -> float:
        """x_d of eq. 80 [m]."""
        s = self.state
        return desired_position(s.k_est, s.kx_est, self.f_r)

    def update(self, x: float, f: float, dt: float) -> float:
        s = self.state
        s.k_est, s.kx_est = k, kx = adaptive_update(s.k_est, s.kx_est, x, f, dt, self._g1, self._g2,
                                                    self._kmin, self._kmax, self._gate, self._freeze)
        return (kx + self.f_r) / k

    def lyapunov(self, k_e: float, x_e: float) -> float:
        """V of eq. 71 against the true k_e [N/m], x_e [m] (known only in simulation)."""
        s = self.state
        return lyapunov(s.k_est, s.kx_est, k_e, x_e, self._g1, self._g2)
