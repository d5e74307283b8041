"""The lateral (y, z) speed and acceleration the legs can deliver: the limits of the approach's
port following, from the rig rather than set by hand.

Speed. A leg's piston moves at most at the smaller of the cylinder's ``max_speed_m_s`` and
the valve's flow capacity at full opening against no load, Q / A (a single-rod leg: the lower of
extending, K sqrt(A1 p_s / S3), and retracting, K sqrt(A2 p_s / S3), with K the fully open
valve's flow per root pascal and S3 = A1^3 + A2^3). A lateral speed v moves leg i at
|J_i,yz| v (J = dl/dq); the Cartesian limit is the least v_leg / |J_i,yz| over the legs and the
proven workspace's grid poses.

Acceleration. With the valve open in the direction the piston moves, the two orifices' flows
match the chambers' volume rates, and the piston force F = A1 p1 - A2 p2 fixes both pressures
(eqs. 15-16 and the force of eq. 19 at steady flow, compressibility left out). With
s = (l' / (K x_v / x_max))^2 >= (l' / K)^2:

    extending (l' > 0):  p1 = p_s - A1^2 s,  p2 = A2^2 s,   F = A1 p_s - S3 s
    retracting (l' < 0): p1 = A1^2 s,  p2 = p_s - A2^2 s,   F = -A2 p_s + S3 s

so the load pressure p1 - p2 is affine in F (S2 = A1^2 + A2^2): p_s - S2 (A1 p_s - F) / S3
extending, S2 (F + A2 p_s) / S3 - p_s retracting. Holding it within +-P (P = p_s less the
margin) and the opening within the valve's stroke bounds F to a window per direction of
motion; a leg that may move either way at up to its speed at the lateral speed limit is held to
the intersection of the two::

    F_max = min(A1 p_s - S3 max((v/K)^2, (p_s - P) / S2),  -A2 p_s + S3 (p_s + P) / S2)
    F_min = max(-A2 p_s + S3 max((v/K)^2, (p_s - P) / S2), A1 p_s - S3 (p_s + P) / S2)

(at P = p_s and v = 0: the stall forces A1 p_s and -A2 p_s). The leg forces a lateral
acceleration a = (a_y, a_z) asks for are eq. 14's f = J^-T (M(q) (0, a_y, a_z, 0, 0, 0) + G(q))
plus the leg's viscous friction at its speed; affine in a, so the largest |a| every direction
of which keeps every leg inside its window is, per pose, min over the legs of
min(F_max - f0_i, f0_i - F_min) / |B_i| with f0 the static (gravity and friction) part and
B = J^-T M[:, y, z]. The least over the grid poses, with the body's mass (and inertia) scaled to
the heaviest it may be, is the limit.

The margin on the pressure: the legs' loop follows the reference with its own error dynamics,
and the fluid's compliance rings after every change of demand, so the quasi-static pressure is
not the peak. :func:`lateral_limits` takes the margin as the fraction ``1 - margin`` of p_s the
quasi-static demand may use (the caller states it and where it comes from).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ...plant.file import Plant
from .rigid_body import PlatformDynamics
from .stewart import Stewart

__all__ = ["LateralLimits", "leg_speed_max_m_s", "leg_force_window_n", "lateral_limits", "open_valve_flow_coefficient",
           "runtime_lateral_limits", "RUNTIME_PRESSURE_FRACTION"]

RUNTIME_PRESSURE_FRACTION = 1.0
"""The share of p_s the runtime's lateral following may ask of a leg's quasi-static load
pressure: all of it. The margin left for the loop's transients is the runtime's own
``[runtime] pressure_tolerance_pa`` above p_s, where a load pressure stops the docking as no
reading (the world has no relief valve)."""


def open_valve_flow_coefficient(plant: Plant) -> float:
    """K [m^3/(s sqrt(Pa))]: one land's flow per root of its pressure drop with the spool fully
    open (the rated flow at the rated two-land drop: a land's drop is half of it)."""
    v = plant.valve
    return v.rated_flow_m3_per_s / math.sqrt(0.5 * v.rated_pressure_drop_pa)


def _areas(plant: Plant) -> tuple[float, float, float, float]:
    a1, a2 = plant.cylinder.cap_area_m2, plant.cylinder.rod_side_area_m2
    return a1, a2, a1 * a1 + a2 * a2, a1 ** 3 + a2 ** 3


def leg_speed_max_m_s(plant: Plant) -> tuple[float, str]:
    """(The fastest a leg's piston moves either way [m/s], what bounds it): the cylinder's
    ``max_speed_m_s`` or the fully open valve's no-load flow over the area (the slower way).

    Examples
    --------
    >>> from umbilical_design.plant.file import default_plant
    >>> leg_speed_max_m_s(default_plant())
    (0.25, 'cylinder.max_speed_m_s')
    """
    a1, a2, _, s3 = _areas(plant)
    k, ps = open_valve_flow_coefficient(plant), plant.supply.supply_pressure_pa
    v_valve = k * math.sqrt(min(a1, a2) * ps / s3)
    v_cyl = plant.cylinder.max_speed_m_s
    return (v_cyl, "cylinder.max_speed_m_s") if v_cyl <= v_valve else (v_valve, "valve flow Q/A")


def leg_force_window_n(plant: Plant, leg_speed_m_s, pressure_max_pa: float) -> tuple:
    """(F_min, F_max) [N] (arrays like ``leg_speed_m_s``): the piston force a leg moving either
    way at up to ``leg_speed_m_s`` [m/s] gives with its load pressure within +-``pressure_max_pa``
    and its valve within its stroke (module docstring).

    Examples
    --------
    At rest with the whole supply pressure: the stall forces A1 p_s and -A2 p_s.

    >>> from umbilical_design.plant.file import default_plant
    >>> p = default_plant()
    >>> lo, hi = leg_force_window_n(p, 0.0, p.supply.supply_pressure_pa)
    >>> ps = p.supply.supply_pressure_pa
    >>> bool(np.isclose(hi, p.cylinder.cap_area_m2 * ps)), bool(np.isclose(lo, -p.cylinder.rod_side_area_m2 * ps))
    (True, True)
    """
    a1, a2, s2, s3 = _areas(plant)
    k, ps = open_valve_flow_coefficient(plant), plant.supply.supply_pressure_pa
    pm = float(pressure_max_pa)
    v = np.asarray(leg_speed_m_s, dtype=float)
    s_low = np.maximum((v / k) ** 2, (ps - pm) / s2)
    s_high = (ps + pm) / s2
    f_max = np.minimum(a1 * ps - s3 * s_low, -a2 * ps + s3 * s_high)
    f_min = np.maximum(-a2 * ps + s3 * s_low, a1 * ps - s3 * s_high)
    return f_min, f_max


@dataclass(frozen=True)
class LateralLimits:
    """The approach's lateral limits the legs allow (SI).

    Attributes
    ----------
    speed_m_s
        The largest lateral (y, z) speed no leg exceeds its speed at [m/s].
    speed_bound
        What bounds a leg's speed (``cylinder.max_speed_m_s`` or the valve's flow).
    accel_m_s2
        The largest lateral acceleration in any y, z direction that keeps every leg's load
        pressure within the allowed pressure at ``speed_m_s`` [m/s^2].
    pressure_max_pa
        That allowed pressure [Pa].
    mass_factor
        The body's mass and inertia were scaled by this (the heaviest it may be).
    worst_pose, worst_leg
        The grid pose (absolute, x, y, z [m], roll, pitch, yaw [rad]) and the leg (0-5) that
        bound ``accel_m_s2``.
    """

    speed_m_s: float
    speed_bound: str
    accel_m_s2: float
    pressure_max_pa: float
    mass_factor: float
    worst_pose: tuple
    worst_leg: int


def lateral_limits(plant: Plant, *, pressure_fraction: float, mass_factor: float = 1.0,
                   speed_cap_m_s: float = math.inf, poses=None) -> LateralLimits:
    """The lateral speed and acceleration limits over the plant's workspace grid (module
    docstring).

    Parameters
    ----------
    plant
        The rig.
    pressure_fraction
        The share of p_s the quasi-static load pressure may use (0 < it <= 1).
    mass_factor
        The body's mass, inertia and the legs' moving mass are scaled by this (>= 1: the
        heaviest the rig may be).
    speed_cap_m_s
        A lower speed the caller holds the reference to [m/s]: the pressure window is taken at
        the lesser of it and the legs' limit.
    poses
        Absolute poses (n x 6) to take instead of the plant's workspace grid about home.

    Returns
    -------
    LateralLimits
    """
    if not 0.0 < pressure_fraction <= 1.0:
        raise ValueError(f"pressure_fraction {pressure_fraction!r}: in (0, 1]")
    st = Stewart.from_plant(plant)
    b = plant.body
    dyn = PlatformDynamics(st, mass_kg=b.mass_kg * mass_factor, cog_m=b.cog_m,
                           inertia_kg_m2=np.asarray(b.inertia) * mass_factor, gravity_m_s2=b.gravity_m_s2,
                           leg_moving_mass_kg=b.leg_moving_mass_kg * mass_factor)
    poses = (st.home[None, :] + np.asarray(plant.workspace.offsets()) if poses is None
             else np.atleast_2d(np.asarray(poses, dtype=float)))
    v_leg, bound = leg_speed_max_m_s(plant)
    states = [dyn.state(q) for q in poses]
    norms = [np.hypot(s.jacobian[:, 1], s.jacobian[:, 2]) for s in states]
    v_cart = min(float(v_leg / np.max(n)) for n in norms)
    v_ref = min(v_cart, speed_cap_m_s)
    pm = pressure_fraction * plant.supply.supply_pressure_pa
    friction = plant.cylinder.viscous_friction_n_s_per_m
    best, worst_pose, worst_leg = math.inf, None, -1
    for q, s, n in zip(poses, states, norms):
        jt = s.jacobian.T
        speed = n * v_ref
        f_min, f_max = leg_force_window_n(plant, speed, pm)
        f0 = np.linalg.solve(jt, dyn.gravity_force(q, s))
        slack = np.minimum(f_max - f0 - friction * speed, f0 - friction * speed - f_min)
        gain = np.linalg.norm(np.linalg.solve(jt, dyn.mass_matrix(q, s)[:, 1:3]), axis=1)
        a = slack / gain
        i = int(np.argmin(a))
        if a[i] < best:
            best, worst_pose, worst_leg = float(a[i]), tuple(float(x) for x in q), i
    return LateralLimits(speed_m_s=v_cart, speed_bound=bound, accel_m_s2=max(best, 0.0), pressure_max_pa=pm,
                         mass_factor=float(mass_factor), worst_pose=worst_pose, worst_leg=worst_leg)


@functools.lru_cache(maxsize=8)
def runtime_lateral_limits(plant: Plant, accel_cap_m_s2: float, speed_cap_m_s: float) -> tuple[float, LateralLimits]:
    """(The approach's lateral acceleration limit the runtime uses [m/s^2], the legs' limits):
    the smaller of ``accel_cap_m_s2`` (``[limits] tracking_accel_max_m_s2``, a cap the user may
    set lower) and the legs' (:func:`lateral_limits` at :data:`RUNTIME_PRESSURE_FRACTION`, the
    plant's body, the workspace grid, the leg speeds at ``speed_cap_m_s``, ``[runtime]
    reference_speed_max_m_s``). The runtime's activation and check-gains both take it from here
    (kept for the last few plants: a frozen plant gives the same figures every time)."""
    legs = lateral_limits(plant, pressure_fraction=RUNTIME_PRESSURE_FRACTION, speed_cap_m_s=speed_cap_m_s)
    return min(accel_cap_m_s2, legs.accel_m_s2), legs
