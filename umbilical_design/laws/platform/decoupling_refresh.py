"""The refresh of D(q) = w_nom^2 K_h(q)^-1 J^-T M(q) J^-1 (``decoupling``) from its parts, written
once for the runtime's refresh (floats and numpy: ``runtime.legs.ConfiguredDecoupling``) and the
generated C core's (CasADi scalars and matrices: ``app.export.c_core``):

- :func:`body_mass_entries`: eq. 14's mass matrix of the body alone, assembled from its blocks
  M = m [[I, A], [A^T, A^T A]] + [[0, 0], [0, E^T I_B E]] with A = -[R r_c]x E and I_B = R I R^T
  (``PlatformDynamics.mass_matrix``'s, without its arrays);
- :func:`cylinder_stiffness`: K_i = beta_e (A1^2/V1 + A2^2/V2) of the single-rod cylinder at each
  leg's extension, clipped to the stroke;
- :func:`decoupling_of`: the legs' moving mass m_leg J^T J added, M_l = J^-T M J^-1 symmetrised,
  D = w_nom^2 M_l / K_i row by row.

J(q) and the leg lengths come from ``stewart.leg_jacobian_rows``. The scalar laws take ``ops``
(``core.ops``); :func:`decoupling_of` the matrix back-end's ``inv`` and ``rows_over`` (numpy's
LAPACK inverse on the runtime's floats, CasADi's on its symbols: the two agree to rounding).
"""

from __future__ import annotations

from ...core.ops import FLOAT_OPS
from .stewart import _rotation_entries

__all__ = ["body_mass_entries", "cylinder_stiffness", "decoupling_of"]


def body_mass_entries(q, body, ops=FLOAT_OPS) -> tuple:
    """M(q) of the body alone (6 x 6, row by row) at the pose ``q`` [m, rad].

    ``body`` = (m [kg], m_leg [kg] (unused here), r_c (3) [m], I (9, row by row) [kg m^2]).

    Examples
    --------
    >>> m = body_mass_entries([0.0] * 6, (2.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0))
    >>> m[0], m[7], m[21], m[35]
    (2.0, 2.0, 1.0, 1.0)
    """
    m, _, cx, cy, cz, i00, i01, i02, i10, i11, i12, i20, i21, i22 = body
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = _rotation_entries(q[3], q[4], q[5], ops.cos, ops.sin)
    cp, sp, cyw, syw = ops.cos(q[4]), ops.sin(q[4]), ops.cos(q[5]), ops.sin(q[5])
    # E (euler rates -> angular velocity): columns (cy cp, sy cp, -sp), (-sy, cy, 0), (0, 0, 1)
    e00, e01, e10, e11, e20 = cyw * cp, -syw, syw * cp, cyw, -sp
    rx = r00 * cx + r01 * cy + r02 * cz          # rho = R r_c
    ry = r10 * cx + r11 * cy + r12 * cz
    rz = r20 * cx + r21 * cy + r22 * cz
    # A = -[rho]x E, [rho]x = [[0, -rz, ry], [rz, 0, -rx], [-ry, rx, 0]]
    a00, a01, a02 = rz * e10 - ry * e20, rz * e11, -ry
    a10, a11, a12 = -rz * e00 + rx * e20, -rz * e01, rx
    a20, a21, a22 = ry * e00 - rx * e10, ry * e01 - rx * e11, 0.0
    # I_B = R I R^T: T = R I first
    t00 = r00 * i00 + r01 * i10 + r02 * i20
    t01 = r00 * i01 + r01 * i11 + r02 * i21
    t02 = r00 * i02 + r01 * i12 + r02 * i22
    t10 = r10 * i00 + r11 * i10 + r12 * i20
    t11 = r10 * i01 + r11 * i11 + r12 * i21
    t12 = r10 * i02 + r11 * i12 + r12 * i22
    t20 = r20 * i00 + r21 * i10 + r22 * i20
    t21 = r20 * i01 + r21 * i11 + r22 * i21
    t22 = r20 * i02 + r21 * i12 + r22 * i22
    b00 = t00 * r00 + t01 * r01 + t02 * r02
    b01 = t00 * r10 + t01 * r11 + t02 * r12
    b02 = t00 * r20 + t01 * r21 + t02 * r22
    b11 = t10 * r10 + t11 * r11 + t12 * r12
    b12 = t10 * r20 + t11 * r21 + t12 * r22
    b22 = t20 * r20 + t21 * r21 + t22 * r22
    # I_B E (E's third column is e_z), then E^T (I_B E)
    c00 = b00 * e00 + b01 * e10 + b02 * e20
    c01 = b00 * e01 + b01 * e11
    c10 = b01 * e00 + b11 * e10 + b12 * e20
    c11 = b01 * e01 + b11 * e11
    c20 = b02 * e00 + b12 * e10 + b22 * e20
    c21 = b02 * e01 + b12 * e11
    g00 = e00 * c00 + e10 * c10 + e20 * c20
    g01 = e00 * c01 + e10 * c11 + e20 * c21
    g02 = e00 * b02 + e10 * b12 + e20 * b22
    g11 = e01 * c01 + e11 * c11
    g12 = e01 * b02 + e11 * b12
    g22 = b22
    h00 = m * (a00 * a00 + a10 * a10 + a20 * a20) + g00      # m A^T A + E^T I_B E
    h01 = m * (a00 * a01 + a10 * a11 + a20 * a21) + g01
    h02 = m * (a00 * a02 + a10 * a12 + a20 * a22) + g02
    h11 = m * (a01 * a01 + a11 * a11 + a21 * a21) + g11
    h12 = m * (a01 * a02 + a11 * a12 + a21 * a22) + g12
    h22 = m * (a02 * a02 + a12 * a12 + a22 * a22) + g22
    ma0, ma1, ma2, ma3, ma4, ma5, ma6, ma7, ma8 = (m * a00, m * a01, m * a02, m * a10, m * a11, m * a12,
                                                   m * a20, m * a21, m * a22)
    return (m, 0.0, 0.0, ma0, ma1, ma2,
            0.0, m, 0.0, ma3, ma4, ma5,
            0.0, 0.0, m, ma6, ma7, ma8,
            ma0, ma3, ma6, h00, h01, h02,
            ma1, ma4, ma7, h01, h11, h12,
            ma2, ma5, ma8, h02, h12, h22)


def cylinder_stiffness(lengths, cylinder, length_min_m, ops=FLOAT_OPS) -> list:
    """K_i [N/m] at the leg ``lengths`` [m], each extension clipped to the stroke.

    ``cylinder`` = (beta_e [Pa], A1 [m^2], A2 [m^2], V1 dead [m^3], V2 dead [m^3], stroke [m]);
    ``length_min_m``: the leg length at zero extension [m].

    Examples
    --------
    >>> k = cylinder_stiffness([0.9, 1.25], (1e9, 1e-3, 5e-4, 1e-4, 1e-4, 0.5), 1.0)   # below the stroke: 0
    >>> [round(v) for v in k]       # 1e9 (1e-6/1e-4 + 2.5e-7/3.5e-4); mid-stroke: 1e9 (1e-6/3.5e-4 + 2.5e-7/2.25e-4)
    [10714286, 3968254]
    """
    beta, a1, a2, v1_dead, v2_dead, stroke = cylinder
    out = []
    for length in lengths:
        y = ops.clip(length - length_min_m, 0.0, stroke)
        out.append(beta * (a1 * a1 / (v1_dead + a1 * y) + a2 * a2 / (v2_dead + a2 * (stroke - y))))
    return out


def decoupling_of(jacobian, body_mass, stiffness_column, omega_nom_sq, leg_mass_kg, la):
    """D = w_nom^2 K_h^-1 sym(J^-T (M + m_leg J^T J) J^-1) (6 x 6, dimensionless).

    ``jacobian``, ``body_mass``: J(q) and :func:`body_mass_entries` as 6 x 6 matrices of the
    back-end ``la`` (numpy arrays, CasADi SX), ``stiffness_column`` K_i as a 6 x 1 one [N/m];
    ``omega_nom_sq`` [rad^2/s^2]; ``leg_mass_kg`` each leg's moving mass (a float 0: none).
    ``la.inv`` inverts, ``la.rows_over(x, k)`` divides row i of x by k_i.

    Examples
    --------
    >>> import numpy as np
    >>> from umbilical_design.core.ops import NUMPY_OPS
    >>> d = decoupling_of(np.eye(2), 100.0 * np.eye(2), np.array([[1e6], [2e6]]), 1e4, 0.0, NUMPY_OPS)
    >>> d.diagonal().tolist()
    [1.0, 0.5]
    """
    mm = body_mass
    if not (isinstance(leg_mass_kg, (int, float)) and not leg_mass_kg):
        mm = mm + leg_mass_kg * (jacobian.T @ jacobian)
    ji = la.inv(jacobian)
    ml = ji.T @ mm @ ji
    return la.rows_over(omega_nom_sq * (0.5 * (ml + ml.T)), stiffness_column)
