"""The noise path's verdicts at the declared sensor noise: the plate's residual force and moment
and the LVDT noise the bounds tolerate (``coupled.plate_noise``), over the proven workspace."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from ...laws.impedance.plate_inertia import low_pass_gain
from .coupled import CoupledModel
from .noise_path import NOISE_SIGMA_MARGIN, NoisePath, noise_path_at, noise_paths, path_options
from .plate_residual import white_residual

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class NoiseVerdict:
    """The noise path over the workspace and its verdicts at the declared sensor noise (SI).

    Attributes
    ----------
    worst
        The :class:`NoisePath` of the pose where the gate's residual per unit noise is largest.
    worst_offset
        That pose minus home [m, rad].
    lvdt_noise_m, plate_noise_n
        The declared noise (``[sensors] lvdt_noise_m``, ``force_noise_n``) [m], [N].
    residual_x_n, residual_norm_n, gate_residual_n
        At the declared noise, the largest over the poses [N]: RMS x residual of a plate sample,
        RMS magnitude of the force residual (what the force screen compares with the limit), RMS
        x residual through the gate's filter (what the contact gate compares).
    gate_n, force_limit_n
        ``[adaptive] contact_gate_n``, ``[limits] contact_force_limit_n`` [N].
    contact_filter_s
        ``[runtime] contact_filter_s``: the gate's low-pass time constant [s].
    sigma_margin
        k of the k-sigma verdicts [1].
    max_lvdt_noise_m
        The largest LVDT noise for which both verdicts hold [m] (0 when the plate's own noise
        alone fails one; inf with the accelerometer: the LVDT noise then leaves the force no
        residual, the accelerometer reads the vibration it causes).
    accelerometer
        ``[sensors] front_accelerometer``: the inertial force measured (``dynamics.plate_residual``).
    accel_noise_m_s2, accel_scale_error
        ``[sensors] accel_noise_m_s2`` [m/s^2], ``accel_scale_error`` [1] (0 without it).
    white_x_n
        The white part of one sample's Fx residual, RMS [N]: the plate's own noise and, with the
        accelerometer, m_f times its noise.
    moment_residual_n_m
        RMS magnitude of the moment residual about the plate's origin at the declared noise, at
        the worst pose (with the accelerometer the moment's, the largest over the poses) [N m]
        (reported, not held to a limit: the force screen compares the force).
    """

    worst: NoisePath
    worst_offset: Array
    lvdt_noise_m: float
    plate_noise_n: float
    residual_x_n: float
    residual_norm_n: float
    gate_residual_n: float
    gate_n: float
    force_limit_n: float
    contact_filter_s: float
    sigma_margin: float
    max_lvdt_noise_m: float
    accelerometer: bool = False
    accel_noise_m_s2: float = 0.0
    accel_scale_error: float = 0.0
    white_x_n: float = math.nan
    moment_residual_n_m: float = math.nan

    @property
    def gate_ok(self) -> bool:
        return self.sigma_margin * self.gate_residual_n <= self.gate_n

    @property
    def limit_ok(self) -> bool:
        return self.sigma_margin * self.residual_norm_n <= self.force_limit_n

    def to_json(self) -> dict:
        w, s = self.worst, self.lvdt_noise_m
        return {"worst_pose_offset": self.worst_offset.tolist(), "lvdt_noise_m": s,
                "plate_noise_n": self.plate_noise_n, "sigma_margin": self.sigma_margin,
                "contact_filter_s": self.contact_filter_s,
                "per_lvdt_noise": {"command_v_per_m": w.command_v_per_m.tolist(),
                                   "acceleration_per_m": w.acceleration_per_m.tolist(),
                                   "residual_n_per_m": w.residual_n_per_m.tolist(),
                                   "residual_norm_n_per_m": w.residual_norm_n_per_m,
                                   "gate_residual_n_per_m": w.gate_residual_n_per_m,
                                   "moment_n_m_per_m": w.moment_n_m_per_m.tolist()},
                "command_rms_v": (w.command_v_per_m * s).tolist(), "acceleration_rms": (w.acceleration_per_m * s).tolist(),
                "residual_x_rms_n": self.residual_x_n, "residual_norm_rms_n": self.residual_norm_n,
                "gate_residual_rms_n": self.gate_residual_n, "contact_gate_n": self.gate_n, "gate_ok": self.gate_ok,
                "contact_force_limit_n": self.force_limit_n, "limit_ok": self.limit_ok,
                "max_lvdt_noise_m": self.max_lvdt_noise_m if math.isfinite(self.max_lvdt_noise_m) else None,
                "front_accelerometer": self.accelerometer, "accel_noise_m_s2": self.accel_noise_m_s2,
                "accel_scale_error": self.accel_scale_error,
                "white_x_rms_n": self.white_x_n, "moment_residual_rms_n_m": self.moment_residual_n_m}

    def summary(self) -> str:
        k = self.sigma_margin
        what = (f"the inertial force measured by the front accelerometer ({self.accel_noise_m_s2:g} m/s^2 RMS, "
                f"{self.accel_scale_error:.3g} scale error): force residual {self.residual_norm_n:.3g} N RMS, "
                f"{self.white_x_n:.3g} N of it per component white" if self.accelerometer else
                f"the front part's modelled inertial residual {self.residual_norm_n:.3g} N RMS")
        tol = ("any LVDT noise passes (the accelerometer reads the vibration it causes)"
               if math.isinf(self.max_lvdt_noise_m) else f"tolerates up to {self.max_lvdt_noise_m * 1e6:.3g} um")
        return (f"LVDT noise {self.lvdt_noise_m * 1e6:.3g} um RMS ([sensors]) at the worst pose: valves "
                f"{np.max(self.worst.command_v_per_m) * self.lvdt_noise_m * 1e3:.3g} mV RMS, {what} "
                f"({k:g} sigma {k * self.residual_norm_n:.3g} N against the {self.force_limit_n:g} N limit), Fx as the "
                f"gate sees it (low-pass {self.contact_filter_s * 1e3:g} ms) {self.gate_residual_n:.3g} N RMS ({k:g} "
                f"sigma {k * self.gate_residual_n:.3g} N against the {self.gate_n:g} N contact gate), moment residual "
                f"{self.moment_residual_n_m:.3g} N m RMS; {tol}")


def tolerable_lvdt_noise(per_m: float, plate_n: float, bound_n: float, sigma: float) -> float:
    """The largest sigma_l with sigma * sqrt((per_m sigma_l)^2 + plate_n^2) <= bound [m]
    (``plate_n``: the plate's own noise as it enters the same RMS) [m]."""
    room = (bound_n / sigma) ** 2 - plate_n**2
    if room <= 0.0:
        return 0.0
    return math.inf if per_m == 0.0 else math.sqrt(room) / per_m


def noise_verdict(cm: CoupledModel, poses: Array, observer, dt_s: float, *, lvdt_noise_m: float,
                  plate_noise_n: float, gate_n: float, force_limit_n: float, force_period: int,
                  contact_filter_s: float, anti_alias_hz: float = 0.0, accel_noise_m_s2: float | None = None,
                  accel_scale_error: float = 0.0, sigma_margin: float = NOISE_SIGMA_MARGIN,
                  stack=None) -> NoiseVerdict:
    """The noise path at every pose of ``poses`` (N x 6; the first is home) and the verdicts:
    each residual is the largest over the poses (``anti_alias_hz``: ``[sensors]
    force_filter_hz``; ``accel_noise_m_s2``: the front accelerometer's noise when it is fitted,
    None when not; ``accel_scale_error`` its sensitivity error). White noise -- the plate's own
    and the accelerometer's times m_f -- is
    added to each sample after the low-pass, in quadrature with the LVDT noise's residual.
    ``stack``: see :func:`noise_paths`."""
    opts = path_options(dt_s, anti_alias_hz=anti_alias_hz, accel_noise_m_s2=accel_noise_m_s2,
                        accel_scale_error=accel_scale_error)
    measured, eps = opts["measured_force"], opts["scale_error"]
    alpha = low_pass_gain(contact_filter_s, force_period * dt_s)
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    # over the poses the force (none with the accelerometer: the moment); else the worst pose's moment
    kw = dict(force_period=force_period, contact_filter=alpha, anti_alias_sections=opts["anti_alias_sections"],
              measured_force=measured, scale_error=eps)
    paths = noise_paths(cm, poses, observer, dt_s, components=opts["components"], stack=stack, **kw)
    worst = max(paths, key=(lambda p: float(np.sum(p.moment_n_m_per_m**2))) if measured and eps == 0.0 else
                (lambda p: p.gate_residual_n_per_m))
    per_x = max(p.residual_n_per_m[0] for p in paths)
    per_norm = max(p.residual_norm_n_per_m for p in paths)
    per_gate = worst.gate_residual_n_per_m
    white = white_residual(cm.plant.body, poses[0], plate_noise_n=plate_noise_n, accel_noise_m_s2=accel_noise_m_s2)
    white_x, white_norm = float(white[0]), float(np.sqrt(np.sum(white[:3] ** 2)))
    plate_gate = worst.gate_plate_factor * white_x
    s = lvdt_noise_m
    tol = min(tolerable_lvdt_noise(per_gate, plate_gate, gate_n, sigma_margin),
              tolerable_lvdt_noise(per_norm, white_norm, force_limit_n, sigma_margin))
    if not (measured and eps == 0.0):
        worst = replace(worst, moment_n_m_per_m=noise_path_at(cm, worst.pose, observer, dt_s, components=(3, 4, 5),
                                                              **kw).moment_n_m_per_m)
    moment = math.sqrt(float(np.sum((worst.moment_n_m_per_m * s) ** 2)))
    moment = math.sqrt(moment**2 + float(np.sum(white[3:] ** 2)))
    return NoiseVerdict(worst=worst, worst_offset=worst.pose - poses[0], lvdt_noise_m=s, plate_noise_n=plate_noise_n,
                        residual_x_n=math.hypot(per_x * s, white_x),
                        residual_norm_n=math.hypot(per_norm * s, white_norm),
                        gate_residual_n=math.hypot(per_gate * s, plate_gate), gate_n=gate_n,
                        force_limit_n=force_limit_n, contact_filter_s=contact_filter_s, sigma_margin=sigma_margin,
                        max_lvdt_noise_m=tol, accelerometer=measured,
                        accel_noise_m_s2=float(accel_noise_m_s2) if measured else 0.0, accel_scale_error=eps,
                        white_x_n=white_x,
                        moment_residual_n_m=moment)
