"""Plant-file section ``[sensors]``: what the rig's sensors deliver besides the truth -- noise,
bias, latency and dropouts of the LVDTs (500 Hz, paper §4.6), the load-pressure transducers,
the 6-axis force plate (100 Hz, §5.1's BERTEC FP9090), the camera (25 Hz, §5.1's 658 x 492 px
CCD) and the three laser rangefinders (§5.1's TFN-0130, 1 mm accuracy). Declared once with unit,
meaning and bounds (loaded strictly by ``plant``); every value is an assumption the paper does
not give, and the shipped plant files say where each number comes from.

One declaration of each fact: the docking simulation's sensors (``sim.sensors.SensorSettings``
is this class plus a scenario's faults, its fields and defaults taken from here), the single-axis
design simulation (``design``'s adaptive proving run: ``force_noise_n`` and
``lvdt_noise_m`` as its force and position noise), the contact gate's margin and the noise-path
analysis (``dynamics.noise_path``, check-gains' ``coupled.plate_noise``) all read this section.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...core.schema import check_bounds, derived, param


@dataclass(frozen=True, kw_only=True)
class Sensors:
    """The rig's sensors as the runtime sees them (SI; standard deviations of white Gaussian noise)."""

    lvdt_noise_m: float = param(unit="m", doc="LVDT (leg length) noise per reading, RMS", ge=0, le=0.01, default=2e-06,
                                why='a 16-bit read-out of a 392 mm stroke (1.73 um RMS quantisation) with 1 um of transducer noise')
    lvdt_bias_m: float = param(unit="m", doc="constant LVDT offset on every leg", ge=-0.01, le=0.01, default=0.0,
                               why="each LVDT zeroed at its leg's retracted stop at commissioning")
    pressure_sensors: bool = param(unit="", doc="load-pressure transducers fitted (the flow compensation "
                                   "h(p_L) needs them; false: the runtime runs uncompensated)", kind=bool, default=True,
                                   why='fitted: the flow compensation h(p_L) needs them')
    pressure_noise_pa: float = param(unit="Pa", doc="load-pressure noise per reading, RMS", ge=0, le=1e7, default=20000.0,
                                     why="0.1 % of a 20 MPa transducer's span")
    force_noise_n: float = param(unit="N", doc="force-plate noise per force component, RMS (moments get 0.1 m "
                                 "times it [N m])", ge=0, le=1e3, default=0.05,
                                 why="the force plate's x channel behind a 16-bit converter plus its amplifier (section 5.1's FP9090 class)")
    force_bias_n: float = param(unit="N", doc="constant force-plate offset on Fx (0: tared before the run)",
                                ge=-1e3, le=1e3, default=0.0,
                                why='tared at rest before the run')
    force_latency_s: float = param(unit="s", doc="force-plate sample to controller", ge=0, le=1, default=0.002,
                                   why='one CAN frame')
    force_filter_hz: float = param(unit="Hz", doc="cut-off of the force plate's anti-aliasing low-pass (second-order "
                                   "Butterworth ahead of its sampling; 0: none, each sample the instantaneous "
                                   "wrench)", ge=0, le=1e4,
                                   default=derived("0.4 x rates.force_hz (0.8 of the force plate's Nyquist "
                                                   "frequency: the anti-aliasing low-pass)",
                                                   'rates.force_hz',
                                                   compute=lambda f: 0.4 * f))
    front_accelerometer: bool = param(unit="", doc="a triaxial accelerometer at the front part's centre of gravity, "
                                      "read with the force plate (same anti-aliasing low-pass, same sample): the "
                                      "runtime measures the inertial force in front of the plate instead of "
                                      "modelling it (false: the servo-loop model of runtime.plate)", kind=bool, default=True,
                                      why="fitted: the runtime measures the front part's inertial force instead of modelling it")
    accel_noise_m_s2: float = param(unit="m/s^2", doc="accelerometer noise per axis per sample, RMS", ge=0, le=10, default=0.0015,
                                    why='a 22.5 ug/sqrt(Hz) MEMS part over the 44.4 Hz noise bandwidth of the 40 Hz low-pass')
    accel_scale_error: float = param(unit="1", doc="accelerometer sensitivity error (its zero is set at rest at "
                                     "the tare pose, so the error acts on the change of specific force)",
                                     ge=-0.2, le=0.2, default=0.01,
                                     why='1 % sensitivity error of a calibrated MEMS part over temperature')
    vision_noise_px: float = param(unit="px", doc="camera target-centre noise per image axis, RMS", ge=0, le=100, default=0.5,
                                   why="sub-pixel bull's-eye fitting")
    vision_bias_px: float = param(unit="px", doc="constant offset on both image coordinates", ge=-100, le=100, default=0.0,
                                  why='a calibrated camera')
    laser_noise_m: float = param(unit="m", doc="laser range noise, RMS", ge=0, le=0.1, default=0.00033,
                                 why="section 5.1's 1 mm laser accuracy as 3 sigma")
    vision_latency_s: float = param(unit="s", doc="exposure to controller", ge=0, le=1, default=0.02,
                                    why='half a 25 Hz frame of image processing')
    vision_dropout: float = param(unit="1", doc="probability that a camera frame is lost", ge=0, lt=1, default=0.02,
                                  why="2 % of the frames lost (a missed bull's-eye, a dropped bus frame)")

    def __post_init__(self) -> None:
        check_bounds(self, "sensors.")
