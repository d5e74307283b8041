"""Flow-compensation study (paper §3.2, Figs. 8-9): the nonlinear valve-cylinder model
tracking sinusoids with and without h(p_L), under a load that moves the operating point.

Model (symmetric load-pressure form, eqs. 19-21, with the valve's own dynamics):

    x_v'' = w_v^2 (k_sv u* - x_v) - 2 z_v w_v x_v'          second-order servo valve
    q_L   = C_d w x_v sqrt((p_s - sign(x_v) p_L)/rho)        eq. 20 (nonlinear)
    p_L'  = 4 beta_e / V_t (q_L - A l' - c_tc p_L)           eq. 21
    m l'' = A p_L - B_p l' - F_load                          eq. 19 with friction and load
    u     = k_df r - k_df l - k_vf l' - k_af l''             eq. 36 (three-state law)
    u*    = sat(h(p_L) u)  or  sat(u)                        eqs. 22-23 (guarded), or none

The constant load F_load = ratio * p_s * A holds the operating point at p_L0 = ratio * p_s,
where the uncompensated flow gain differs between extension and retraction by
sqrt((1 + ratio)/(1 - ratio)) -- the asymmetry the compensation removes.

Integration: SciPy ``solve_ivp`` with the implicit Radau method (the model is stiff), rtol
1e-7 and per-state absolute tolerances; a sinusoid starts after a 0.2 s settling period and
the figures use the last four full periods. Distortion is the total harmonic distortion of
the acceleration l'' (harmonics 2-10 against the fundamental, by projection on exact
harmonics over whole periods).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ...plant.file import Plant
from ...laws.hydraulic.servo import ServoModel
from ...laws.hydraulic.valve import FlowCompensation, ValveModel

Array = npt.NDArray[np.float64]

DEFAULT_FREQUENCIES_HZ = (5.0, 10.0, 20.0, 30.0)
SETTLE_S = 0.2
MEASURED_PERIODS = 4


@dataclass(frozen=True, kw_only=True)
class ToneResult:
    """One sinusoid, with and without compensation.

    Attributes
    ----------
    frequency_hz, amplitude_m
        The reference sinusoid.
    thd_compensated_pct, thd_uncompensated_pct
        Acceleration THD [%].
    accel_error_compensated_pct, accel_error_uncompensated_pct
        RMS of (measured - ideal closed-loop) acceleration over the fundamental amplitude [%];
        the ideal is the measured signal's own fundamental, so this is the distortion alone.
    t_s, reference_accel_m_s2, accel_compensated_m_s2, accel_uncompensated_m_s2
        The measured periods, for plots.
    """

    frequency_hz: float
    amplitude_m: float
    thd_compensated_pct: float
    thd_uncompensated_pct: float
    accel_error_compensated_pct: float
    accel_error_uncompensated_pct: float
    t_s: Array
    reference_accel_m_s2: Array
    accel_compensated_m_s2: Array
    accel_uncompensated_m_s2: Array


@dataclass(frozen=True, kw_only=True)
class FlowStudy:
    """All tones and the conditions they were run under."""

    load_pressure_ratio: float
    load_force_n: float
    tones: tuple[ToneResult, ...]
    method: str


def harmonic_amplitudes(t: Array, y: Array, frequency_hz: float, n: int = 10) -> Array:
    """Amplitudes of harmonics 1..n of ``y`` sampled uniformly over whole periods."""
    amps = np.empty(n)
    for k in range(1, n + 1):
        wk = 2.0 * math.pi * k * frequency_hz
        c = 2.0 * np.mean(y * np.cos(wk * t))
        s = 2.0 * np.mean(y * np.sin(wk * t))
        amps[k - 1] = math.hypot(c, s)
    return amps


def thd_pct(t: Array, y: Array, frequency_hz: float) -> float:
    """Total harmonic distortion [%] (harmonics 2-10 over the fundamental)."""
    a = harmonic_amplitudes(t, y, frequency_hz)
    return float(100.0 * math.sqrt(float(np.sum(a[1:] ** 2))) / a[0])


def _fundamental_residual_pct(t: Array, y: Array, frequency_hz: float) -> float:
    w = 2.0 * math.pi * frequency_hz
    c = 2.0 * np.mean(y * np.cos(w * t))
    s = 2.0 * np.mean(y * np.sin(w * t))
    fit = c * np.cos(w * t) + s * np.sin(w * t) + np.mean(y)
    return float(100.0 * np.sqrt(np.mean((y - fit) ** 2)) / math.hypot(c, s))


class NonlinearLoop:
    """The three-state loop on the nonlinear valve-cylinder model of the module docstring.

    State [l, l', p_L, x_v, x_v'] (m, m/s, Pa, m, m/s); ``rhs(x, reference, load)`` is the
    time derivative for a reference [m] and an external load force [N] (pushing against
    extension). Shared by the flow-compensation study and the adaptive simulation's
    ``--servo nonlinear``.
    """

    ATOL = (1e-9, 1e-7, 1.0, 1e-10, 1e-7)

    def __init__(self, plant: Plant, servo: ServoModel, gains: tuple[float, float, float], *,
                 compensated: bool, deadband_v: float | None = None) -> None:
        from dataclasses import replace

        self.valve = ValveModel.from_plant(plant)
        self.comp = FlowCompensation.from_plant(plant)
        if deadband_v is not None:        # a gain file's [hydraulic] compensation_deadband_v
            self.comp = replace(self.comp, deadband_v=deadband_v)
        c = plant.cylinder
        self.area = servo.area_m2
        self.m = c.load_mass_kg
        self.bp = c.viscous_friction_n_s_per_m
        self.c_tc = c.total_leakage_m3_per_s_pa
        self.kp_hyd = 4.0 * plant.fluid.bulk_modulus_pa / servo.total_volume_m3
        self.w_v = 2.0 * math.pi * plant.valve.natural_frequency_hz
        self.z_v = plant.valve.damping_ratio
        self.k_sv = self.valve.spool_gain_m_per_v
        self.u_max = plant.valve.input_max_v
        self.gains = gains
        self.compensated = compensated

    def accel(self, v: float, p_l: float, load: float) -> float:
        return (self.area * p_l - self.bp * v - load) / self.m

    def rhs(self, x, reference: float, load: float) -> list[float]:
        l, v, p_l, xv, xvd = x
        kdf, kvf, kaf = self.gains
        a = self.accel(v, p_l, load)
        u = kdf * (reference - l) - kvf * v - kaf * a
        u_star = self.comp.apply(u, p_l) if self.compensated else max(-self.u_max, min(self.u_max, u))
        q_l = self.valve.load_flow(xv, p_l)
        return [v, a, self.kp_hyd * (q_l - self.area * v - self.c_tc * p_l),
                xvd, self.w_v * self.w_v * (self.k_sv * u_star - xv) - 2.0 * self.z_v * self.w_v * xvd]

    def rest_state(self, position_m: float, load: float) -> list[float]:
        """At rest at ``position_m`` with the load carried by p_L."""
        return [position_m, 0.0, load / self.area, 0.0, 0.0]


def simulate_tone(plant: Plant, servo: ServoModel, gains: tuple[float, float, float], *,
                  frequency_hz: float, amplitude_m: float, load_force_n: float,
                  compensated: bool, samples_per_period: int = 200, deadband_v: float | None = None
                  ) -> tuple[Array, Array, Array]:
    """Simulate one sinusoid; return (t, reference acceleration, measured acceleration) over
    the measured periods, with t starting at 0."""
    from scipy.integrate import solve_ivp

    loop = NonlinearLoop(plant, servo, gains, compensated=compensated, deadband_v=deadband_v)
    w = 2.0 * math.pi * frequency_hz

    def reference(t: float) -> float:
        return amplitude_m * math.sin(w * (t - SETTLE_S)) if t > SETTLE_S else 0.0

    period = 1.0 / frequency_hz
    t_end = SETTLE_S + math.ceil(0.15 / period + 1) * period + MEASURED_PERIODS * period
    t_meas0 = t_end - MEASURED_PERIODS * period
    n = MEASURED_PERIODS * samples_per_period
    t_eval = t_meas0 + np.arange(n) * (period / samples_per_period)
    sol = solve_ivp(lambda t, x: loop.rhs(x, reference(t), load_force_n), (0.0, t_end),
                    loop.rest_state(0.0, load_force_n), method="Radau", t_eval=t_eval, rtol=1e-7,
                    atol=list(loop.ATOL), max_step=period / 20)
    if not sol.success:  # pragma: no cover - integrator failure is reported, not hidden
        raise RuntimeError(f"integration failed at {frequency_hz} Hz: {sol.message}")
    acc = np.array([loop.accel(v, p, load_force_n) for v, p in zip(sol.y[1], sol.y[2])])
    t_rel = t_eval - t_meas0
    ref_acc = -amplitude_m * w * w * np.sin(w * (t_eval - SETTLE_S))
    return t_rel, ref_acc, acc


def tone_amplitude_m(plant: Plant, frequency_hz: float, *, max_amplitude_m: float = 0.002,
                     speed_fraction: float = 0.5) -> float:
    """Reference amplitude: 2 mm, reduced so the peak speed stays at half of v_max."""
    return min(max_amplitude_m,
               speed_fraction * plant.cylinder.max_speed_m_s / (2.0 * math.pi * frequency_hz))


def run_flow_study(plant: Plant, servo: ServoModel, gains: tuple[float, float, float], *,
                   frequencies_hz: tuple[float, ...] = DEFAULT_FREQUENCIES_HZ,
                   load_pressure_ratio: float = 0.4, progress=None, deadband_v: float | None = None) -> FlowStudy:
    """Run every tone with and without compensation.

    ``progress``, if given, is called with no argument after each simulation. ``deadband_v``
    [V]: the compensation's deadband (a gain file's ``[hydraulic] compensation_deadband_v``,
    derived from the sensor noise); default the plant's ``[compensation]`` floor.
    """
    load_force = load_pressure_ratio * plant.supply.supply_pressure_pa * servo.area_m2
    tones = []
    for f in frequencies_hz:
        amp = tone_amplitude_m(plant, f)
        t, ref, acc_c = simulate_tone(plant, servo, gains, frequency_hz=f, amplitude_m=amp,
                                      load_force_n=load_force, compensated=True, deadband_v=deadband_v)
        if progress:
            progress()
        _, _, acc_u = simulate_tone(plant, servo, gains, frequency_hz=f, amplitude_m=amp,
                                    load_force_n=load_force, compensated=False)
        if progress:
            progress()
        tones.append(ToneResult(
            frequency_hz=f, amplitude_m=amp,
            thd_compensated_pct=thd_pct(t, acc_c, f), thd_uncompensated_pct=thd_pct(t, acc_u, f),
            accel_error_compensated_pct=_fundamental_residual_pct(t, acc_c, f),
            accel_error_uncompensated_pct=_fundamental_residual_pct(t, acc_u, f),
            t_s=t, reference_accel_m_s2=ref, accel_compensated_m_s2=acc_c,
            accel_uncompensated_m_s2=acc_u))
    return FlowStudy(load_pressure_ratio=load_pressure_ratio, load_force_n=load_force,
                     tones=tuple(tones),
                     method="scipy solve_ivp Radau, rtol 1e-7, max step T/20; 4 measured periods")
