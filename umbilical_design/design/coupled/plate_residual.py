"""What the runtime's plate compensation leaves of the front part's inertial wrench, linearised at
rest at a pose: the map from the platform's pose accelerations q'' to the part of the plate's
reading the compensation does NOT measure (``runtime.plate``, ``impedance.plate_inertia``).

The plate reads (``impedance.plate_inertia``'s Newton-Euler, at rest: no centripetal or
gyroscopic term)::

    F = m_f a_f,   a_f = c'' + alpha x rho_f,   alpha = E(q) phi'',  rho_f = R front_cog_m
    M = s x F + I_B alpha,   s = R (front_cog_m - force_plate_m),  I_B = R I_f R^T

- Without the front part's accelerometer (``[sensors] front_accelerometer = false``) the runtime
  subtracts a MODEL of all of it (the reference through the designed servo loop): whatever the
  platform does beyond the model is left in the reading, the whole wrench map W (6 x 6) applies.
- With it, F and the lever term s x F are measured (the accelerometer reads a_f - g through the
  plate's own low-pass at the same instant: they cancel up to its noise and its sensitivity
  error e, of which -e [F; s x F] is left); only the front part's own rotational inertia
  I_B alpha is modelled: W's force rows are -e F, its moment rows -e s x F + [0 | I_B E].

(The runtime's lever s uses its pose estimate, not the true pose: at rest that adds
s(q^) - s(q) times the weight, second order in the LVDT noise -- left out.)
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from ...laws.platform.stewart import rotation
from ...laws.platform.rigid_body import euler_rate_matrix
from ...laws.platform.rigid_body import skew

Array = npt.NDArray[np.float64]

__all__ = ["inertia_in_base", "measured_wrench_map", "residual_wrench_map", "white_residual"]


def inertia_in_base(body, pose: Array) -> Array:
    """I_B = R I_f R^T [kg m^2] (3 x 3) of ``[body] front_inertia_kg_m2`` (Ixx, Iyy, Izz, Ixy,
    Ixz, Iyz about its centre of gravity in {P} axes) at ``pose``."""
    ixx, iyy, izz, ixy, ixz, iyz = (float(v) for v in body.front_inertia_kg_m2)
    i_p = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    r = rotation(pose[3], pose[4], pose[5])
    return r @ i_p @ r.T


def residual_wrench_map(body, pose: Array, *, measured_force: bool, scale_error: float = 0.0) -> Array:
    """W (6 x 6): the plate's unmeasured inertial wrench W q'' [N, N m about the plate's origin,
    {B} axes] per pose acceleration q'' [m/s^2, rad/s^2 of roll, pitch, yaw] at rest at
    ``pose`` (module docstring); ``measured_force``: the accelerometer is fitted, with the
    sensitivity error ``scale_error`` (``[sensors] accel_scale_error``: it reads s_rest + (1 + e)
    (s - s_rest), so e times the measured part is left, with the opposite sign)."""
    q = np.asarray(pose, dtype=float)
    out = np.zeros((6, 6))
    out[3:, 3:] = inertia_in_base(body, q) @ euler_rate_matrix(*q[3:])
    if not measured_force:
        return out - measured_wrench_map(body, q)
    return out + scale_error * measured_wrench_map(body, q)


def measured_wrench_map(body, pose: Array) -> Array:
    """-[F; s x F] (6 x 6): minus the part of the inertial wrench the accelerometer measures, the
    force m_f a_f = m_f (c'' + alpha x rho_f) and its lever moment, per pose acceleration."""
    q = np.asarray(pose, dtype=float)
    r = rotation(q[3], q[4], q[5])
    e = euler_rate_matrix(*q[3:])
    cog = np.asarray(body.front_cog_m, dtype=float)
    force = np.zeros((3, 6))
    force[:, :3] = np.eye(3)
    force[:, 3:] = -skew(r @ cog) @ e
    force *= float(body.front_mass_kg)
    return -np.vstack([force, skew(r @ (cog - np.asarray(body.force_plate_m, dtype=float))) @ force])


def white_residual(body, pose: Array, *, plate_noise_n: float, accel_noise_m_s2: float | None) -> Array:
    """RMS per component (6) of the white part of the plate's residual, one sample [N, N m]: the
    plate's own noise (force ``plate_noise_n`` per component, moments 0.1 m times it, as
    ``sim.sensors`` draws them) and, with the accelerometer (``accel_noise_m_s2`` not None),
    m_f times its noise per axis in the force and through the lever s x m_f n in the moment."""
    var = np.r_[np.full(3, plate_noise_n**2), np.full(3, (0.1 * plate_noise_n) ** 2)]
    if accel_noise_m_s2 is not None:
        m_n = float(body.front_mass_kg) * float(accel_noise_m_s2)
        r = rotation(pose[3], pose[4], pose[5])
        lever = skew(r @ (np.asarray(body.front_cog_m, dtype=float) - np.asarray(body.force_plate_m, dtype=float)))
        var[:3] += m_n**2
        var[3:] += m_n**2 * np.sum(lever**2, axis=1)
    return np.sqrt(var)
