"""Linear valve-cylinder model (paper eqs. 21, 25-34): areas, V_t, omega_h, zeta_h, k_sh.

The numbers are computed with ``math``/``numpy``; :meth:`ServoModel.open_loop_tf` and
:meth:`ServoModel.state_space` return python-control objects and import python-control only
when called.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from ...plant.file import Plant
from .valve import ValveModel
from ...core.errors import ParameterError

CylinderModel = Literal["symmetric", "asymmetric"]


def chamber_volumes_m3(plant: Plant, position_m: float) -> tuple[float, float]:
    """Cap- and rod-side chamber volumes V1, V2 [m^3] at a piston position [m] from retracted."""
    c = plant.cylinder
    v1 = c.dead_volume_cap_m3 + c.cap_area_m2 * position_m
    v2 = c.dead_volume_rod_m3 + c.rod_side_area_m2 * (c.stroke_m - position_m)
    return v1, v2


def omega_h_symmetric(bulk_modulus_pa: float, area_m2: float, total_volume_m3: float,
                      mass_kg: float) -> float:
    """Hydraulic natural frequency omega_h = sqrt(4 beta_e A^2 / (V_t m)) [rad/s] (eq. 26)."""
    return math.sqrt(4.0 * bulk_modulus_pa * area_m2**2 / (total_volume_m3 * mass_kg))


def omega_h_asymmetric(bulk_modulus_pa: float, cap_area_m2: float, rod_area_m2: float,
                       v1_m3: float, v2_m3: float, mass_kg: float) -> float:
    """Single-rod omega_h = sqrt(beta_e/m (A1^2/V1 + A2^2/V2)) [rad/s].

    Notes
    -----
    erratum to eq. 19 (docs/errata.md): Table 1's cylinder is single-rod (A2/A1 = 0.51); the force is
    A1 p1 - A2 p2 and the two chamber stiffnesses add. With A1 = A2 = A and V1 = V2 = V_t/2 this
    reduces to eq. 26.
    """
    return math.sqrt(bulk_modulus_pa / mass_kg * (cap_area_m2**2 / v1_m3 + rod_area_m2**2 / v2_m3))


def zeta_h_eq27(k_ce: float, area_m2: float, bulk_modulus_pa: float, mass_kg: float,
                total_volume_m3: float) -> float:
    """zeta_h = (k_ce/A) sqrt(beta_e m / V_t) (eq. 27, no viscous friction)."""
    return k_ce / area_m2 * math.sqrt(bulk_modulus_pa * mass_kg / total_volume_m3)


def damping_ratio(k_ce: float, area_m2: float, mass_kg: float, omega_h: float,
                  viscous_friction_n_s_per_m: float) -> float:
    """Hydraulic damping ratio from the flow-pressure and friction terms [1].

    zeta_h = k_ce m omega_h / (2 A^2) + B_p / (2 m omega_h).

    Notes
    -----
    With the symmetric omega_h of eq. 26 the first term is exactly eq. 27,
    (k_ce/A) sqrt(beta_e m/V_t); the second is the usual viscous-friction term, zero in the
    paper. Writing it through omega_h lets the single-rod model use the same law.
    """
    return (k_ce * mass_kg * omega_h / (2.0 * area_m2**2)
            + viscous_friction_n_s_per_m / (2.0 * mass_kg * omega_h))


def servo_state_matrices(omega_h_rad_s: float, zeta_h: float, k_sh: float):
    """A (3x3) and B (3x1) of eqs. 31-32 for g = [l, l', l'']."""
    w, z = omega_h_rad_s, zeta_h
    return (np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -w * w, -2.0 * z * w]]),
            np.array([[0.0], [0.0], [w * w * k_sh]]))


@dataclass(frozen=True, kw_only=True)
class ServoModel:
    """Third-order valve-cylinder model L/U = k_sh / (s (s^2/w_h^2 + 2 z_h s / w_h + 1)) (eq. 25).

    Attributes
    ----------
    omega_h_rad_s
        Hydraulic natural frequency [rad/s].
    zeta_h
        Hydraulic damping ratio [1].
    k_sh
        Open-loop velocity gain k_sv k_q / A [(m/s)/V].
    area_m2
        Effective area A used for k_sh and zeta_h (A1, eq. 19) [m^2].
    total_volume_m3
        V_t = V1 + V2 at the design position [m^3].
    flow_pressure_coefficient
        k_ce = k_c + c_tc actually used [m^3/(s Pa)] (k_c = 0 when compensated).
    cylinder_model
        'symmetric' (eq. 26) or 'asymmetric' (single-rod).
    compensated
        Whether h(p_L) is applied (removes k_c).

    Examples
    --------
    >>> m = servo_model(__import__("umbilical_design.plant.file", fromlist=["x"]).default_plant())
    >>> round(m.omega_h_rad_s, 2), m.cylinder_model, m.compensated
    (124.35, 'symmetric', True)
    """

    omega_h_rad_s: float
    zeta_h: float
    k_sh: float
    area_m2: float
    total_volume_m3: float
    flow_pressure_coefficient: float
    cylinder_model: str
    compensated: bool

    @property
    def a_matrix(self) -> npt.NDArray[np.float64]:
        """State matrix A of eq. 31 for g = [l, l', l''] (3x3)."""
        return servo_state_matrices(self.omega_h_rad_s, self.zeta_h, self.k_sh)[0]

    @property
    def b_matrix(self) -> npt.NDArray[np.float64]:
        """Input matrix B of eq. 32 (3x1)."""
        return servo_state_matrices(self.omega_h_rad_s, self.zeta_h, self.k_sh)[1]

    @property
    def c_matrix(self) -> npt.NDArray[np.float64]:
        """Output matrix C_g of eq. 34 (1x3)."""
        return np.array([[1.0, 0.0, 0.0]])

    def transfer_coefficients(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Numerator and denominator of eq. 25 (descending powers of s)."""
        w, z = self.omega_h_rad_s, self.zeta_h
        return (np.array([self.k_sh * w * w]), np.array([1.0, 2.0 * z * w, w * w, 0.0]))

    def open_loop_tf(self) -> Any:
        """Eq. 25 as a ``control.TransferFunction`` (imports python-control)."""
        import control

        num, den = self.transfer_coefficients()
        return control.tf(num, den)

    def state_space(self) -> Any:
        """Eqs. 29-34 as a ``control.StateSpace`` (imports python-control)."""
        import control

        return control.ss(self.a_matrix, self.b_matrix, self.c_matrix, np.zeros((1, 1)))


def servo_model(plant: Plant, *, cylinder_model: CylinderModel | None = None,
                compensated: bool | None = None, position_m: float | None = None,
                flow_gain_factor: float = 1.0) -> ServoModel:
    """Linear servo model of one actuator of ``plant``.

    Parameters
    ----------
    cylinder_model
        'symmetric' (eq. 26, A = A1, V1 = V2 assumed) or 'asymmetric' (single-rod omega_h);
        default: the plant file's ``design.cylinder_model``.
    compensated
        Whether h(p_L) is applied; default ``compensation.enabled``. Compensation removes k_c
        from k_ce (errata to eqs. 22-24 (docs/errata.md)).
    position_m
        Piston position from the retracted end [m]; default ``cylinder.design_position_m``.
    flow_gain_factor
        k_sh = k_sv k_q / A1 times this factor [1]; 1 (default): eq. 24's no-load k_q alone (the
        symmetric cylinder's law of the paper). The design places the servo for the single-rod
        legs' largest small-signal gain (``design.servo.flow_gain.placed_servo_model``).

    Returns
    -------
    ServoModel

    Examples
    --------
    The symmetric model's omega_h^2 = 4 beta_e A^2 / (V_t m) (eq. 26) at the design position:

    >>> import math
    >>> from umbilical_design.plant.file import default_plant
    >>> p = default_plant()
    >>> m = servo_model(p, cylinder_model="symmetric")
    >>> w2 = 4 * p.fluid.bulk_modulus_pa * m.area_m2**2 / (m.total_volume_m3 * p.cylinder.load_mass_kg)
    >>> math.isclose(m.omega_h_rad_s, math.sqrt(w2), rel_tol=1e-12)
    True
    """
    c, fl = plant.cylinder, plant.fluid
    model = cylinder_model or plant.design.cylinder_model
    comp = plant.compensation.enabled if compensated is None else compensated
    y = c.design_position_m if position_m is None else position_m
    v1, v2 = chamber_volumes_m3(plant, y)
    vt = v1 + v2
    area = c.cap_area_m2
    if model == "symmetric":
        w_h = omega_h_symmetric(fl.bulk_modulus_pa, area, vt, c.load_mass_kg)
    elif model == "asymmetric":
        w_h = omega_h_asymmetric(fl.bulk_modulus_pa, c.cap_area_m2, c.rod_side_area_m2, v1, v2,
                                 c.load_mass_kg)
    else:
        raise ParameterError("cylinder_model", model, "must be 'symmetric' or 'asymmetric'")
    c_tc = c.total_leakage_m3_per_s_pa
    k_c = 0.0 if comp else plant.valve.flow_pressure_coefficient_m3_per_s_pa
    k_ce = k_c + c_tc
    z_h = damping_ratio(k_ce, area, c.load_mass_kg, w_h, c.viscous_friction_n_s_per_m)
    valve = ValveModel.from_plant(plant)
    k_sh = valve.spool_gain_m_per_v * valve.flow_gain_m2_s / area * flow_gain_factor
    return ServoModel(omega_h_rad_s=w_h, zeta_h=z_h, k_sh=k_sh, area_m2=area, total_volume_m3=vt,
                      flow_pressure_coefficient=k_ce, cylinder_model=model, compensated=comp)
