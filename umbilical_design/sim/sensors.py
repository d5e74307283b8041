"""The rig's sensors as the runtime's :class:`~umbilical_design.runtime.Measurement` sees them
(paper §4.6, Fig. 17; §5.1): the six LVDTs every servo tick (500 Hz), the 6-axis force plate at
the force rate (100 Hz; the wrench the plate measures, contact plus the inertial force of what is
in front of it, Fig. 19c), load-pressure transducers, and the vision at its rate (25 Hz): the
camera's target offset and roll and the three laser ranges computed from the TRUE geometry by
:func:`~umbilical_design.laws.vision.synthetic.frame_for_port`, handed to the runtime RAW -- the runtime
turns them into the port estimate through eqs. 1-10 (``vision.chain``).

The force plate is tared on its first sample (the platform at rest at t = 0): it then reads the
contact wrench plus the CHANGE of the inertial force and weight of what is in front of it.
Each has noise (Gaussian, standard deviation), a constant bias and a latency (a sample taken at
its stamp arrives that many ticks later, still carrying its capture stamp); vision frames drop
out at random and in scheduled outages. Every random number comes from generators seeded from
``seed`` (one per sensor), so one seed gives one run.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from ..core.errors import ParameterError
from ..laws.impedance.plate_inertia import ModelRates, anti_alias_poles
from ..laws.platform.stewart import rotation
from ..laws.vision.chain import target_rotation
from ..plant.sections.vision import Vision
from ..laws.vision.pose import Tilt
from ..laws.vision.synthetic import frame_for_port
from ..verify.sensor_settings import SensorSettings

__all__ = ["SensorSettings", "SensorSuite", "target_angles"]

def target_angles(vision: Vision, pose, port_pose) -> tuple[float, float, float]:
    """The target's tilt (alpha, beta) and roll gamma in {C} [rad] for the platform at ``pose``
    and the port at ``port_pose`` (both x, y, z [m], roll, pitch, yaw [rad] in {B}).

    The target is mounted so that it faces the camera squarely (alpha = beta = gamma = 0) when
    port and platform are both level; a port rotation R_port turns it by R_C' = R_PC^T R_BP^T
    R_port R_PC, read back in :func:`~umbilical_design.laws.vision.chain.target_rotation`'s
    convention (R(z_C -> n) Rz(gamma)).

    Examples
    --------
    >>> from umbilical_design.plant.file import default_plant
    >>> [round(a, 12) + 0.0 for a in target_angles(default_plant().vision, [0] * 6, [1, 0, 0, 0, 0, 0])]
    [0.0, 0.0, 0.0]
    """
    r_pc = rotation(*vision.camera_rotation_rad)
    r_bp = rotation(*[float(v) for v in pose[3:6]])
    r_port = rotation(*[float(v) for v in port_pose[3:6]])
    r_ct = r_pc.T @ r_bp.T @ r_port @ r_pc
    n = r_ct[:, 2]
    alpha, beta = math.atan(-n[0] / n[2]), math.atan(-n[1] / n[2])
    tilt_only = np.array(target_rotation(Tilt(alpha, beta, math.nan), 0.0)).reshape(3, 3)
    rz = tilt_only.T @ r_ct
    return alpha, beta, math.atan2(rz[1, 0], rz[0, 0])


class SensorSuite:
    """Fills a :class:`~umbilical_design.runtime.Measurement` from the world's truth, tick by tick.

    Parameters
    ----------
    vision
        The rig's ``[vision]`` (the camera the synthetic frames are taken with).
    servo_hz, force_hz, vision_hz
        The rates [Hz] (``[rates]``); the force and vision periods are whole servo ticks.
    settings
        :class:`SensorSettings`.
    seed
        Seeds the sensors' generators.
    """

    def __init__(self, vision: Vision, *, servo_hz: float, force_hz: float, vision_hz: float,
                 settings: SensorSettings, seed: int) -> None:
        self.vision = vision
        self.settings = s = settings
        self.dt = 1.0 / servo_hz
        self.force_period = max(1, int(round(servo_hz / force_hz)))
        self.vision_period = max(1, int(round(servo_hz / vision_hz)))
        self.force_latency = int(round(s.force_latency_s * servo_hz))
        self.vision_latency = int(round(s.vision_latency_s * servo_hz))
        ss = np.random.SeedSequence(seed).spawn(5)
        self.rng_lvdt, self.rng_force, self.rng_vision, self.rng_pressure, self.rng_accel = (
            np.random.default_rng(x) for x in ss)
        self._accel = settings.front_accelerometer
        self._lvdt_block = np.empty((0, 12))
        self._pressures = settings.pressure_sensors
        self._lvdt_i = 0
        self._force: deque = deque()
        self._frames: deque = deque()
        self.force_now = np.zeros(6)
        self.accel_now = np.full(3, np.nan)
        self.accel_rest = np.zeros(3)      # the accelerometer at rest (its first sample)
        self.force_t = -1.0 / force_hz     # a tared zero sample one period before the run
        self.raw_now = np.full(6, np.nan)
        self.vision_t = -math.inf
        self.frames_taken = 0
        self.frames_dropped = 0
        self.spiked = False
        self.tare: np.ndarray | None = None
        self._aa = self._aa_accel = None    # the plate's anti-aliasing low-pass, at the servo rate
        if s.force_filter_hz > 0.0:
            if s.force_filter_hz >= 0.5 * servo_hz:
                raise ParameterError("force_filter_hz", s.force_filter_hz,
                                     f"below half the servo rate, {0.5 * servo_hz:g} Hz (it runs at the servo rate)")
            self._aa = ModelRates(*anti_alias_poles(s.force_filter_hz), self.dt)
            self._aa_accel = ModelRates(*anti_alias_poles(s.force_filter_hz), self.dt)   # the same conditioner

    def _tick_noise(self) -> np.ndarray:
        """This tick's LVDT (6) and pressure (6) noise, drawn in blocks (a draw per tick costs)."""
        if self._lvdt_i >= len(self._lvdt_block):
            s = self.settings
            scale = np.r_[[s.lvdt_noise_m] * 6, [s.pressure_noise_pa if s.pressure_sensors else 0.0] * 6]
            self._lvdt_block = np.hstack([self.rng_lvdt.normal(0.0, 1.0, (4096, 6)),
                                          self.rng_pressure.normal(0.0, 1.0, (4096, 6))]) * scale
            self._lvdt_i = 0
        row = self._lvdt_block[self._lvdt_i]
        self._lvdt_i += 1
        return row

    def measure(self, k: int, truth, m) -> None:
        """Fill ``m`` for tick ``k`` (time ``k / servo_hz``) from ``truth`` (a ``WorldTruth``)."""
        s = self.settings
        t = k * self.dt
        m.t_s = t
        noise = self._tick_noise()
        np.add(truth.leg_lengths_m, noise[:6], out=m.leg_lengths_m)
        if s.lvdt_bias_m:
            m.leg_lengths_m += s.lvdt_bias_m
        if self._pressures:
            np.add(truth.load_pressures_pa, noise[6:], out=m.load_pressures_pa)
        else:
            m.load_pressures_pa[:] = math.nan
        wrench = truth.plate_wrench if s.force_reads == "plate" else [-v for v in truth.contact_wrench]
        accel = None
        sf = getattr(truth, "front_specific_force", None) if self._accel else None
        if sf is not None:              # (a truth without one, e.g. the reference world's: none read)
            accel = [float(sf[0]), float(sf[1]), float(sf[2]), 0.0, 0.0, 0.0]
        if self._aa is not None:                # the conditioner's low-pass runs continuously
            if k == 0:
                self._aa.reset(wrench)          # at rest before the run
                if accel is not None:
                    self._aa_accel.reset(accel)
            wrench = self._aa.update(wrench)
            if accel is not None:
                accel = self._aa_accel.update(accel)
        if k % self.force_period == 0:
            w = np.array(wrench, dtype=float)
            if self.tare is None:
                self.tare = w.copy()             # tared at rest before the run: the weight in front
            w -= self.tare
            noise = self.rng_force.normal(0.0, s.force_noise_n, 6)
            noise[3:] *= 0.1
            w += noise
            w[0] += s.force_bias_n
            if s.force_spike is not None and not self.spiked and t >= s.force_spike[0]:
                w[0] = s.force_spike[1]
                self.spiked = True
            if accel is not None:
                a = np.array(accel[:3])
                if k == 0:
                    self.accel_rest = a.copy()
                    self.accel_now = a.copy()              # the sample before the run, at rest
                a += s.accel_scale_error * (a - self.accel_rest) + self.rng_accel.normal(0.0, s.accel_noise_m_s2, 3)
            else:
                a = np.full(3, np.nan)
            self._force.append((k + self.force_latency, t, w, a))
        while self._force and self._force[0][0] <= k:
            _, self.force_t, self.force_now, self.accel_now = self._force.popleft()
        m.force_n[:] = self.force_now
        m.front_accel_m_s2[:] = self.accel_now
        m.force_t_s = self.force_t
        if k % self.vision_period == 0:
            self._capture(k, t, truth)
        while self._frames and self._frames[0][0] <= k:
            _, self.vision_t, self.raw_now = self._frames.popleft()
        m.camera_target[:] = self.raw_now[:3]
        m.laser_ranges_m[:] = self.raw_now[3:]
        m.port_offset_m[:] = 0.0            # no processed offset: the raw data are the vision
        m.vision_t_s = self.vision_t

    def _capture(self, k: int, t: float, truth) -> None:
        s = self.settings
        dropped = self.rng_vision.random() < s.vision_dropout
        noise = self.rng_vision.normal(0.0, 1.0, 5)      # drawn for every frame: one seed, one stream
        out = s.vision_outage_s
        if dropped or (out is not None and out[0] <= t < out[1]):
            self.frames_dropped += 1
            return
        raw = np.array(frame_for_port(self.vision, truth.pose, truth.port_pose[:3],
                                      *target_angles(self.vision, truth.pose, truth.port_pose)))
        if abs(raw[0]) > self.vision.image_half_width_px or abs(raw[1]) > self.vision.image_half_height_px:
            self.frames_dropped += 1        # the target is out of the camera's view: no frame, not a wild one
            return
        raw[0] += s.vision_bias_px + s.vision_noise_px * noise[0]
        raw[1] += s.vision_bias_px + s.vision_noise_px * noise[1]
        raw[3:] += s.laser_noise_m * noise[2:]
        self.frames_taken += 1
        self._frames.append((k + self.vision_latency, t, raw))
