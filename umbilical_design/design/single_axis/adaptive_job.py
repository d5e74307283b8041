"""The simulate-adaptive job: scenarios of paper §4.5 and beyond, the adaptive loop against
its non-adaptive baseline, figures and the JSON document."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import numpy as np

from ...core.errors import ParameterError
from ...laws.impedance.adaptive import ORIGIN, AdaptiveParams
from ..impedance.stability import ServoTF
from .single_axis import (EnvironmentSeries, ForceMetrics, SimResult, SingleAxisModel,
                          baseline_of, force_metrics, simulate)
from .single_axis import CasadiStepper



@dataclass(frozen=True, kw_only=True)
class Scenario:
    """The environment truth, the task and the initial estimates of one run (SI units).

    ``paper`` is §4.5: k_e = 10 000 N/m, x_e = 0.05 m, f_r = 10 N, x_e~(0) = 0.048 m,
    k_e~(0) = 10 000 N/m; the connector starts 5 mm short of the port at rest.
    """

    name: str
    k_e_n_per_m: float = 1.0e4
    x_e_m: float = 0.05
    f_r_n: float = 10.0
    k_e_initial: float = 1.0e4
    x_e_initial: float = 0.048
    x_start_m: float = 0.045
    duration_s: float = 5.0
    stiffness_step_factor: float = 1.0
    stiffness_step_time_s: float = 2.5
    port_amplitude_m: float = 0.0
    port_speed_m_s: float = 0.0
    port_wave: str = "triangle"

    def validate(self) -> None:
        for name in ("k_e_n_per_m", "x_e_m", "f_r_n", "k_e_initial", "x_e_initial", "x_start_m",
                     "duration_s", "stiffness_step_factor", "stiffness_step_time_s",
                     "port_amplitude_m", "port_speed_m_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ParameterError(name, v, "must be a finite number")
        for name in ("k_e_n_per_m", "k_e_initial", "duration_s", "stiffness_step_factor"):
            if getattr(self, name) <= 0:
                raise ParameterError(name, getattr(self, name), "must be > 0")
        for name in ("port_amplitude_m", "port_speed_m_s"):
            if getattr(self, name) < 0:
                raise ParameterError(name, getattr(self, name), "must be >= 0")
        if self.port_wave not in ("triangle", "sine"):
            raise ParameterError("port_wave", self.port_wave, "must be 'triangle' or 'sine'")
        if self.f_r_n <= 0:
            raise ParameterError("f_r_n", self.f_r_n, "must be > 0 (a pushing contact force)")

    def port_position(self, t: np.ndarray) -> np.ndarray:
        """x_e(t) [m]: fixed, or swaying about x_e with the given amplitude and peak speed."""
        a, v = self.port_amplitude_m, self.port_speed_m_s
        if a == 0.0 or v == 0.0:
            return np.full_like(t, self.x_e_m)
        if self.port_wave == "triangle":
            period = 4.0 * a / v
            phase = np.mod(t / period, 1.0)
            tri = np.where(phase < 0.25, 4 * phase, np.where(phase < 0.75, 2 - 4 * phase, 4 * phase - 4))
            return self.x_e_m + a * tri
        return self.x_e_m + a * np.sin(v / a * t)

    def stiffness(self, t: np.ndarray) -> np.ndarray:
        """k_e(t) [N/m]: k_e, times ``stiffness_step_factor`` from ``stiffness_step_time_s``."""
        return np.where(t >= self.stiffness_step_time_s, self.k_e_n_per_m * self.stiffness_step_factor,
                        self.k_e_n_per_m)

    def environment(self, dt_s: float, *, seed: int, force_noise_n: float,
                    position_noise_m: float) -> EnvironmentSeries:
        n = int(round(self.duration_s / dt_s))
        t = np.arange(n) * dt_s
        rng = np.random.default_rng(seed)
        return EnvironmentSeries(x_e_m=self.port_position(t), k_e_n_per_m=self.stiffness(t),
                                 force_noise_n=rng.normal(0.0, 1.0, n) * force_noise_n,
                                 position_noise_m=rng.normal(0.0, 1.0, n) * position_noise_m)


SCENARIOS: dict[str, Scenario] = {
    "paper": Scenario(name="paper"),
    # the port seats harder half way: k_e triples at 2.5 s
    "stiffness-step": Scenario(name="stiffness-step", stiffness_step_factor=3.0, stiffness_step_time_s=2.5),
    # after docking the rocket sways along the insertion axis: a triangle wave like §5's target
    # motion, scaled down (+-5 mm at 2 mm/s, a 10 s period). A port receding at v pulls b_d v
    # off the contact force, so beyond f_r / b_d the connector separates whatever the estimator
    # does: 2.2 mm/s with the shipped rig's b_d = 4640 N s/m (this scenario is at the edge; try
    # --port-speed-m-s 0.001), 3.9 mm/s with the 2540 N s/m of examples/undecoupled/.
    "moving-port": Scenario(name="moving-port", port_amplitude_m=0.005, port_speed_m_s=0.002, duration_s=20.0),
}


@dataclass(frozen=True)
class AdaptiveRun:
    """An adaptive run and its baseline, with their figures."""

    scenario: Scenario
    model: SingleAxisModel
    adaptive: SimResult
    baseline: SimResult
    metrics: ForceMetrics
    baseline_metrics: ForceMetrics
    seed: int
    force_noise_n: float
    position_noise_m: float

    @property
    def lyapunov_initial(self) -> float:
        return float(self.adaptive["lyapunov"][0])

    @property
    def lyapunov_final(self) -> float:
        return float(self.adaptive["lyapunov"][-1])

    def lyapunov_max_increase_in_contact(self) -> float | None:
        """Largest one-tick rise of V over ticks where the measured force was above the gate
        and the environment did not change (0 when V never rose there; None when there is no
        such tick: with a moving port every tick changes the environment, and eq. 73's claim
        is not tested -- :meth:`lyapunov_rise_moving_environment` says what V did then)."""
        v = self.adaptive["lyapunov"]
        rises = np.diff(v)[self._in_contact() & self._same_environment()]
        return float(max(0.0, rises.max())) if len(rises) else None

    def lyapunov_rise_moving_environment(self) -> dict[str, float | int]:
        """In contact while the environment moved (x_e or k_e changed in the tick): the ticks,
        the largest one-tick rise of V and the sum of its rises (0 without such ticks). Eq. 73
        does not bound V there: V is measured from the moving environment."""
        dv = np.diff(self.adaptive["lyapunov"])[self._in_contact() & ~self._same_environment()]
        up = dv[dv > 0.0]
        return {"ticks": int(dv.size), "max_rise": float(up.max()) if up.size else 0.0,
                "total_rise": float(up.sum()) if up.size else 0.0}

    def _in_contact(self) -> np.ndarray:
        return self.adaptive["force_measured_n"][:-1] > self.model.adaptive.contact_gate_n

    def _same_environment(self) -> np.ndarray:
        return (np.diff(self.adaptive.x_e_m) == 0) & (np.diff(self.adaptive.k_e_n_per_m) == 0)

    def _lyapunov_text(self) -> str:
        """The summary's account of V in contact, consistent with V(t) whatever the port does."""
        rise = self.lyapunov_max_increase_in_contact()
        moving = self.lyapunov_rise_moving_environment()
        parts = []
        if rise is not None:
            parts.append(f"largest rise in contact {rise:.3g}")
        if moving["ticks"]:
            parts.append(f"in contact while the port moved ({moving['ticks']} ticks; eq. 73 does not bound V "
                         f"there) V rose by {moving['total_rise']:.3g} in all, {moving['max_rise']:.3g} at most "
                         "in one tick")
        return "; ".join(parts) if parts else "never in contact"

    def estimate_bounds(self) -> dict[str, list[float]]:
        """What V(t) <= V(0) allows (in contact, noise-free): |k_e~ - k_e| <= sqrt(gamma1 V0),
        |k_e~ x_e~ - k_e x_e| <= sqrt(gamma2 V0)."""
        v0 = self.lyapunov_initial
        p = self.model.adaptive
        k, x = self.scenario.k_e_n_per_m, self.scenario.x_e_m
        dk, dkx = math.sqrt(p.gamma1 * v0), math.sqrt(p.gamma2 * v0)
        return {"k_e_n_per_m": [k - dk, k + dk], "k_e_x_e_n": [k * x - dkx, k * x + dkx]}

    def to_json(self) -> dict[str, Any]:
        s, m, p = self.scenario, self.model, self.model.adaptive
        doc = self.metrics.to_json()
        doc.update({
            "k_e_estimate_n_per_m": float(self.adaptive["k_e_estimate_n_per_m"][-1]),
            "x_e_estimate_m": float(self.adaptive["x_e_estimate_m"][-1]),
            "lyapunov_initial": self.lyapunov_initial,
            "lyapunov_final": self.lyapunov_final,
            "lyapunov_max_increase_in_contact": self.lyapunov_max_increase_in_contact(),
            "lyapunov_rise_moving_environment": self.lyapunov_rise_moving_environment(),
            "estimate_bounds_from_lyapunov": self.estimate_bounds(),
            "baseline": self.baseline_metrics.to_json(),
            "scenario": {"name": s.name, "k_e_n_per_m": s.k_e_n_per_m, "x_e_m": s.x_e_m, "f_r_n": s.f_r_n,
                         "k_e_initial_n_per_m": s.k_e_initial, "x_e_initial_m": s.x_e_initial,
                         "x_start_m": s.x_start_m, "duration_s": s.duration_s,
                         "stiffness_step_factor": s.stiffness_step_factor,
                         "stiffness_step_time_s": s.stiffness_step_time_s,
                         "port_amplitude_m": s.port_amplitude_m, "port_speed_m_s": s.port_speed_m_s,
                         "port_wave": s.port_wave, "origin": ORIGIN},
            "impedance": {"m_d": m.m_d, "b_d": m.b_d, "k_d": m.k_d},
            "adaptive": {"gamma1": p.gamma1, "gamma2": p.gamma2, "stiffness_min": p.stiffness_min,
                         "stiffness_max": p.stiffness_max, "contact_gate_n": p.contact_gate_n,
                         "freeze_out_of_contact": p.freeze_out_of_contact},
            "servo": m.servo_name, "dt_s": m.dt_s, "seed": self.seed,
            "force_noise_n": self.force_noise_n, "position_noise_m": self.position_noise_m,
            "method": (("sampled-data loop, exact zero-order-hold transition matrix for the impedance filter; "
                        "the servo on the nonlinear valve-cylinder model integrated by Radau (rtol 1e-7) "
                        f"over each dt = {m.dt_s:g} s; plain Python") if m.nonlinear is not None else
                       ("sampled-data loop, exact zero-order-hold transition matrices for the impedance "
                        f"filter and servo, dt = {m.dt_s:g} s; evaluated by {self.adaptive.engine}")),
        })
        return doc

    def summary(self) -> str:
        m, b, s = self.metrics, self.baseline_metrics, self.scenario

        def settle(x):
            return "never" if x is None else f"{x:.3f} s"

        return "\n".join([
            f"scenario     {s.name}: k_e = {s.k_e_n_per_m:g} N/m, x_e = {s.x_e_m:g} m, f_r = {s.f_r_n:g} N; "
            f"estimates start at k_e~ = {s.k_e_initial:g} N/m, x_e~ = {s.x_e_initial:g} m",
            f"loop         {self.model.servo_name} servo, m_d = {self.model.m_d:g} kg, b_d = {self.model.b_d:g} N s/m, "
            f"k_d = {self.model.k_d:g} N/m, gamma1 = {self.model.adaptive.gamma1:g}, gamma2 = {self.model.adaptive.gamma2:g}, "
            f"dt = {self.model.dt_s * 1e3:g} ms, {s.duration_s:g} s",
            f"{'':13}{'final f [N]':>12}{'error [N]':>11}{'peak [N]':>10}{'settle (1 %)':>14}{'rms err, 2nd half [N]':>23}",
            f"{'adaptive':13}{m.final_force_n:12.4f}{m.force_error_n:11.4f}{m.peak_force_n:10.3f}"
            f"{settle(m.settling_time_s):>14}{m.rms_force_error_n:23.4f}",
            f"{'baseline':13}{b.final_force_n:12.4f}{b.force_error_n:11.4f}{b.peak_force_n:10.3f}"
            f"{settle(b.settling_time_s):>14}{b.rms_force_error_n:23.4f}",
            f"estimates    k_e~ = {self.adaptive['k_e_estimate_n_per_m'][-1]:.2f} N/m, "
            f"x_e~ = {self.adaptive['x_e_estimate_m'][-1]:.6f} m",
            f"Lyapunov     V(0) = {self.lyapunov_initial:.4g}, V(end) = {self.lyapunov_final:.4g}, "
            + self._lyapunov_text(),
        ])

    def csv(self) -> str:
        a, b = self.adaptive, self.baseline
        cols = [("t_s", a.t_s), ("x_e_m", a.x_e_m), ("k_e_n_per_m", a.k_e_n_per_m)]
        cols += [(n, a[n]) for n in ("x_m", "force_n", "force_measured_n", "k_e_estimate_n_per_m",
                                      "x_e_estimate_m", "x_d_m", "x_c_m", "lyapunov")]
        cols += [("baseline_x_m", b["x_m"]), ("baseline_force_n", b["force_n"])]
        data = np.column_stack([c for _, c in cols])
        lines = [",".join(n for n, _ in cols)]
        lines += [",".join(f"{v:.10g}" for v in row) for row in data]
        return "\n".join(lines) + "\n"


def run_adaptive(scenario: Scenario, *, m_d: float, b_d: float, k_d: float, servo: ServoTF | None,
                 adaptive: AdaptiveParams, dt_s: float, seed: int, force_noise_n: float,
                 position_noise_m: float, engine: str = "casadi", nonlinear: Any = None,
                 progress=None) -> AdaptiveRun:
    """Simulate the scenario with the adaptive law and with its non-adaptive baseline.

    ``nonlinear`` (a ``hydraulic.flow_study.NonlinearLoop``) runs the servo on the nonlinear
    valve-cylinder model, the contact force loading the cylinder (plain Python, Radau)."""
    scenario.validate()
    for name, v, low in (("m_d", m_d, 0.0), ("k_d", k_d, 0.0), ("dt_s", dt_s, 0.0)):
        if not (math.isfinite(v) and v > low):
            raise ParameterError(name, v, "must be a finite number > 0")
    if not (math.isfinite(b_d) and b_d >= 0):
        raise ParameterError("b_d", b_d, "must be a finite number >= 0")
    if dt_s > scenario.duration_s:
        raise ParameterError("dt_s", dt_s, f"must not exceed the duration {scenario.duration_s:g} s")
    model = SingleAxisModel(m_d=m_d, b_d=b_d, k_d=k_d, f_r=scenario.f_r_n, servo=servo, dt_s=dt_s,
                            adaptive=adaptive, adaptive_on=True, k_e_initial=scenario.k_e_initial,
                            x_e_initial=scenario.x_e_initial, x_start_m=scenario.x_start_m,
                            nonlinear=nonlinear)
    env = scenario.environment(dt_s, seed=seed, force_noise_n=force_noise_n, position_noise_m=position_noise_m)
    stepper = None
    if engine == "casadi" and nonlinear is None:
        stepper = CasadiStepper(model, chunk=max(1, min(1000, env.ticks)))
    res = simulate(model, env, engine=engine, stepper=stepper, progress=progress)
    base = simulate(baseline_of(model), env, engine=engine, stepper=stepper, progress=progress)
    return AdaptiveRun(scenario=scenario, model=model, adaptive=res, baseline=base,
                       metrics=force_metrics(res), baseline_metrics=force_metrics(base), seed=seed,
                       force_noise_n=force_noise_n, position_noise_m=position_noise_m)


def with_overrides(scenario: Scenario, **overrides: Any) -> Scenario:
    """The scenario with the given fields replaced (None values are ignored)."""
    return replace(scenario, **{k: v for k, v in overrides.items() if v is not None})


def physics_failures(result: SimResult, *, force_limit_n: float) -> list[str]:
    """What makes a run a failure whatever its settling (each a sentence with the numbers):
    a non-finite state, contact lost after the first contact (the force back to 0 N), or a
    true contact force above ``force_limit_n`` [N]. Empty for a run that stays physical."""
    t = result.t_s
    out: list[str] = []
    bad = np.zeros(len(t), dtype=bool)
    for name in result.series:
        bad |= ~np.isfinite(result[name])
    if bad.any():
        i = int(np.argmax(bad))
        return [f"non-finite state from t = {t[i]:.4g} s (force {float(result['force_n'][i])!r} N, "
                f"k_e~ {float(result['k_e_estimate_n_per_m'][i])!r} N/m, x_c {float(result['x_c_m'][i])!r} m)"]
    f = result["force_n"]
    contact = np.nonzero(f > 0.0)[0]
    if len(contact):
        lost = np.nonzero(f[contact[0]:] <= 0.0)[0]
        if len(lost):
            i = contact[0] + lost[0]
            share = len(lost) / (len(f) - contact[0])
            out.append(f"contact lost at t = {t[i]:.4g} s (first contact {t[contact[0]]:.4g} s; out of contact "
                       f"{100 * share:.3g} % of the time after it)")
    peak = float(np.max(f))
    if peak > force_limit_n:
        i = int(np.argmax(f))
        out.append(f"peak contact force {peak:.4g} N at t = {t[i]:.4g} s exceeds the force limit {force_limit_n:g} N")
    return out


@lru_cache(maxsize=256)
def _proving_run(inputs: tuple) -> SimResult:
    (gamma1, gamma2, k_min, k_max, gate, freeze, k0, x0, f_r, dt, k_e, x_e, x_start, duration, m_d, b_d, k_d,
     noise_f, noise_x, seed, num, den) = inputs
    servo = None if num is None else ServoTF(num=np.array(num), den=np.array(den))
    params = AdaptiveParams(gamma1=gamma1, gamma2=gamma2, stiffness_min=k_min, stiffness_max=k_max,
                            contact_gate_n=gate, freeze_out_of_contact=freeze)
    model = SingleAxisModel(m_d=m_d, b_d=b_d, k_d=k_d, f_r=f_r, servo=servo, dt_s=dt, adaptive=params,
                            adaptive_on=True, k_e_initial=k0, x_e_initial=x0, x_start_m=x_start)
    sc = Scenario(name="proving", k_e_n_per_m=k_e, x_e_m=x_e, f_r_n=f_r, k_e_initial=k0, x_e_initial=x0,
                  x_start_m=x_start, duration_s=duration)
    env = sc.environment(dt, seed=seed, force_noise_n=noise_f, position_noise_m=noise_x)
    return simulate(model, env, engine="python")


def rerun_proving_simulation(section: Any, servo: ServoTF | None) -> SimResult:
    """The adaptive run an ``[adaptive]`` gain-file section states, re-simulated from its stored
    inputs (static port, the adaptive loop only, plain-Python engine: 500 ticks in about 6 ms).
    Results are cached per inputs (the same file checked twice simulates once)."""
    coeffs = (None, None) if servo is None else (tuple(float(v) for v in servo.num),
                                                 tuple(float(v) for v in servo.den))
    s = section
    return _proving_run((s.gamma1, s.gamma2, s.stiffness_min, s.stiffness_max, s.contact_gate_n,
                         s.freeze_out_of_contact, s.k_e_initial, s.x_e_initial, s.desired_force_n,
                         s.control_period_s, s.scenario_k_e_n_per_m, s.scenario_x_e_m, s.x_start_m,
                         s.duration_s, s.impedance_m_d, s.impedance_b_d, s.impedance_k_d, s.force_noise_n,
                         s.position_noise_m, s.seed, *coeffs))


def is_static(scenario: Scenario) -> bool:
    """A fixed port of constant stiffness: the scenario a gain file's [adaptive] proof re-runs."""
    return scenario.stiffness_step_factor == 1.0 and (scenario.port_amplitude_m == 0.0
                                                      or scenario.port_speed_m_s == 0.0)
