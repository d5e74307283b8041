"""Vision's noise in the port offset, and the false-alarm rate of a speed screen on it.

The offset (port minus the platform's origin in {B}, eqs. 1-10) comes from the camera's target
centre (x_d, y_d [px]) and the three laser ranges [m]. Each of these carries independent
Gaussian noise (the plant file's ``[sensors] vision_noise_px`` and ``laser_noise_m``); the
offset's noise is their covariance through the chain's Jacobian at the geometry of interest
(:func:`offset_noise_m`). Along x it is the lasers' (their mean range); sideways it is the
camera's and the lasers' tilt through the target's lever (``[vision] port_in_target_m``).

A speed read from the offset as the chord over a time T has per-axis noise sqrt(2) sigma / T
(two independent frames); its magnitude exceeds a limit L by noise alone with at most the
probability of a three-dimensional Gaussian of the largest axis's deviation leaving a sphere of
radius L (:func:`speed_false_alarm`).
"""

from __future__ import annotations

import math

from ...plant.sections.vision import Vision
from .chain import VisionChain
from .synthetic import frame_for_port

__all__ = ["offset_noise_m", "speed_false_alarm"]


def offset_noise_m(vision: Vision, pose, offset_m, vision_noise_px: float, laser_noise_m: float,
                   step_px: float = 1e-4, step_m: float = 1e-7) -> tuple[float, float, float]:
    """The standard deviation of vision's port offset per axis (x, y, z in {B}) [m], with the
    platform at ``pose`` and the port at ``offset_m`` from it (the target untilted), from the
    image noise ``vision_noise_px`` [px] per axis and the range noise ``laser_noise_m`` [m] per
    laser: the chain's Jacobian by central differences (steps ``step_px``, ``step_m``), the
    variances summed through it.

    Examples
    --------
    >>> from umbilical_design.plant.file import default_plant
    >>> p = default_plant()
    >>> sx, sy, sz = offset_noise_m(p.vision, [1.2, 0, 0, 0, 0, 0], [0.097, 0.0, 0.0], 0.0, 0.0)
    >>> (sx, sy, sz)
    (0.0, 0.0, 0.0)
    """
    q = [float(v) for v in pose]
    port = [q[0] + offset_m[0], q[1] + offset_m[1], q[2] + offset_m[2]]
    raw = list(frame_for_port(vision, q, port))
    chain = VisionChain(vision)
    var = [0.0, 0.0, 0.0]
    for i, (sigma, h) in enumerate(((vision_noise_px, step_px), (vision_noise_px, step_px), (0.0, 0.0),
                                    (laser_noise_m, step_m), (laser_noise_m, step_m), (laser_noise_m, step_m))):
        if sigma == 0.0:
            continue
        out = []
        for sign in (1.0, -1.0):
            r = list(raw)
            r[i] += sign * h
            fault = chain.port_offset(*r, q)
            if fault:
                raise ValueError(f"vision chain at the offset {list(offset_m)}: {fault}")
            out.append(list(chain.offset))
        for j in range(3):
            d = (out[0][j] - out[1][j]) / (2.0 * h)
            var[j] += (d * sigma) ** 2
    return tuple(math.sqrt(v) for v in var)


def speed_false_alarm(limit_m_s: float, sigma_m_s: float) -> float:
    """The probability [1] that a speed whose three components carry independent Gaussian noise
    of standard deviation at most ``sigma_m_s`` [m/s] (and no true speed) reads above
    ``limit_m_s`` [m/s]: the chi distribution's tail with three degrees of freedom at
    u = limit / sigma, erfc(u / sqrt 2) + sqrt(2 / pi) u exp(-u^2 / 2).

    Examples
    --------
    >>> round(speed_false_alarm(1.0, 1.0), 4)         # P(chi_3 > 1)
    0.8013
    >>> speed_false_alarm(0.1, 0.0)
    0.0
    """
    if sigma_m_s <= 0.0:
        return 0.0
    u = limit_m_s / sigma_m_s
    return math.erfc(u / math.sqrt(2.0)) + math.sqrt(2.0 / math.pi) * u * math.exp(-0.5 * u * u)
