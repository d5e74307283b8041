"""Single-axis closed loop of the docking contact (paper §4.4-4.5): target impedance driven
by the force error, a position servo, a spring(-damper) environment, and the adaptive
estimator -- one sampled-data model, stepped once per control period dt.

Per tick k (t_k = k dt):

1. the servo output x_k is measured (plus seeded noise); the contact force is
   f_k = max(k_e (x_k - x_e) + b_e x_k', 0) while x_k > x_e, else 0 (eq. 55, with damping),
   measured with seeded noise;
2. the estimator updates (k_e~, k_e~ x_e~) from the measured x_k, f_k (eqs. 75-79) -- or, for
   the non-adaptive baseline, keeps its initial estimates;
3. x_d = x_e~ + f_r / k_e~ (eq. 80, ``impedance.adaptive.desired_position``);
4. the target impedance (``impedance.target.impedance_step``, the runtime's step) m_d x_c'' + b_d x_c' + k_d (x_c - x_d) = f_r - f (eq. 45 driven by the
   force error; x_d enters as the spring's set point, i.e. without its derivatives, since the
   estimator moves it in steps) is advanced over dt with the input held;
5. the servo is advanced over dt with the new command x_c held: ideal (x = x_c, the paper's
   G_p = 1) or the three-state hydraulic closed loop (eq. 37) from the gain file.

Integration: every continuous part is linear between ticks, so the filter and the servo are
advanced with their exact zero-order-hold transition matrices (``numerics.zoh``); no stiffness
restriction applies to the step, and the only approximation is the sampling itself, which is
what the controller on the machine does. A finer dt converges to the continuous-time loop
(tested at dt and dt/10).

The tick is written once over an ``ops`` back-end and evaluated either by CasADi
(``mapaccum``: the whole run in one compiled call, the default) or by plain Python.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Callable, NamedTuple

import numpy as np
import numpy.typing as npt

from ...numerics import lti
from ...numerics.zoh import zoh
from ...core.ops import FLOAT_OPS
from ...laws.impedance.adaptive import AdaptiveParams, adaptive_update, desired_position, initial_estimates, lyapunov
from ...laws.impedance.contact import spring_damper_force
from ...laws.impedance.target import ImpedanceFilter, impedance_drive, impedance_step, target_impedance_zoh
from ..impedance.stability import ServoTF

Array = npt.NDArray[np.float64]

OUTPUTS = ("x_m", "force_n", "force_measured_n", "k_e_estimate_n_per_m", "x_e_estimate_m",
           "x_d_m", "x_c_m", "lyapunov")


@dataclass(frozen=True, kw_only=True)
class SingleAxisModel:
    """Everything one run needs except the environment's time series.

    Positions are along the insertion axis from the stated origin (the connector's position
    when the force loop engages), in m; forces in N.
    """

    m_d: float
    b_d: float
    k_d: float
    f_r: float
    servo: ServoTF | None           # None: ideal servo, x = x_c
    dt_s: float
    adaptive: AdaptiveParams
    adaptive_on: bool
    k_e_initial: float
    x_e_initial: float
    x_start_m: float
    environment_damping: float = 0.0
    nonlinear: Any = None           # a hydraulic.flow_study.NonlinearLoop: the servo on the nonlinear valve

    @property
    def servo_name(self) -> str:
        if self.nonlinear is not None:
            return "nonlinear"
        return "ideal" if self.servo is None else "hydraulic"


@dataclass(frozen=True, kw_only=True)
class EnvironmentSeries:
    """The environment and sensor noise per tick (length N each)."""

    x_e_m: Array
    k_e_n_per_m: Array
    force_noise_n: Array
    position_noise_m: Array

    @property
    def ticks(self) -> int:
        return len(self.x_e_m)

    def matrix(self) -> Array:
        return np.vstack([self.x_e_m, self.k_e_n_per_m, self.force_noise_n, self.position_noise_m])


@dataclass(frozen=True)
class Discretised:
    """The model's numbers for the tick: filter and servo transition matrices as nested lists."""

    filt_phi: list[list[float]]
    filt_gamma: list[float]
    servo_phi: list[list[float]]
    servo_gamma: list[float]
    servo_c: list[float]
    servo_ca: list[float]
    servo_cb: float
    state0: list[float]


def discretise(model: SingleAxisModel) -> Discretised:
    """Exact ZOH matrices for the target-impedance filter and the servo, and the initial state."""
    fphi, fgam = target_impedance_zoh(model.m_d, model.b_d, model.k_d, model.dt_s)
    x0 = model.x_start_m
    k0, kx0 = initial_estimates(model.k_e_initial, model.x_e_initial, model.adaptive.stiffness_min,
                                model.adaptive.stiffness_max)
    state0 = [x0, 0.0, k0, kx0]
    if model.servo is None:
        return Discretised(fphi.tolist(), fgam.tolist(), [], [], [], [], 0.0, state0)
    a, b, c, _ = lti.companion(model.servo.num, model.servo.den)
    sphi, sgam = zoh(a, b, model.dt_s)
    q0 = (-np.linalg.solve(a, b[:, 0]) * x0 / float(c[0] @ -np.linalg.solve(a, b[:, 0])))
    ca = (c @ a)[0]
    cb = float((c @ b)[0, 0])
    return Discretised(fphi.tolist(), fgam.tolist(), sphi.tolist(), sgam[:, 0].tolist(),
                       c[0].tolist(), ca.tolist(), cb, state0 + q0.tolist())


class TickNumbers(NamedTuple):
    """Every number the tick multiplies by, named (floats; or CasADi symbols where
    :class:`CasadiStepper` keeps one an input). The field order is stable."""

    gamma1: Any            # the estimator (eqs. 78-79): gains [1/(m^2 s)], [1/s]
    gamma2: Any
    k_min: Any             # k_e~ bounds [N/m]
    k_max: Any
    gate: Any              # contact gate [N]
    freeze: Any            # 1.0: frozen out of contact
    adapt: Any             # 1.0: the estimator runs (0.0: the baseline without it)
    k_d: Any               # impedance stiffness [N/m]
    f_r: Any               # desired force [N]
    b_e: Any               # environment damping [N s/m]
    dt: Any                # control period [s]
    f00: Any               # the impedance filter (eq. 45): Phi (2 x 2) and Gamma (2)
    f01: Any
    f10: Any
    f11: Any
    g0: Any
    g1: Any
    c_b: Any               # the servo's C B (x' = C A q + C B x_c)
    servo_phi: tuple       # n x n rows, n the servo's order (0: ideal servo)
    servo_gamma: tuple     # n
    servo_c: tuple         # n
    servo_ca: tuple        # n


def tick_numbers(model: SingleAxisModel, disc: Discretised) -> TickNumbers:
    """The tick's numbers of ``model`` discretised as ``disc``."""
    p = model.adaptive
    return TickNumbers(
        gamma1=p.gamma1, gamma2=p.gamma2, k_min=p.stiffness_min, k_max=p.stiffness_max, gate=p.contact_gate_n,
        freeze=1.0 if p.freeze_out_of_contact else 0.0, adapt=1.0 if model.adaptive_on else 0.0,
        k_d=model.k_d, f_r=model.f_r, b_e=model.environment_damping, dt=model.dt_s,
        f00=disc.filt_phi[0][0], f01=disc.filt_phi[0][1], f10=disc.filt_phi[1][0], f11=disc.filt_phi[1][1],
        g0=disc.filt_gamma[0], g1=disc.filt_gamma[1], c_b=disc.servo_cb,
        servo_phi=tuple(tuple(row) for row in disc.servo_phi), servo_gamma=tuple(disc.servo_gamma),
        servo_c=tuple(disc.servo_c), servo_ca=tuple(disc.servo_ca))


class NonlinearServoStep:
    """Advances the nonlinear valve-cylinder loop over one tick with x_c held and the contact
    force acting on the cylinder (Radau, rtol 1e-7; plain Python only)."""

    def __init__(self, loop: Any, dt_s: float, environment_damping: float) -> None:
        self.loop, self.dt, self.be = loop, dt_s, environment_damping
        self.n_states = 5

    def output(self, q):
        return q[0], q[1]

    def advance(self, q, x_c: float, x_e: float, k_e: float):
        from scipy.integrate import solve_ivp

        be, loop = self.be, self.loop

        def rhs(t, x):
            return loop.rhs(x, x_c, spring_damper_force(x[0] - x_e, x[1], k_e, be))

        sol = solve_ivp(rhs, (0.0, self.dt), list(q), method="Radau", rtol=1e-7, atol=list(loop.ATOL))
        return list(sol.y[:, -1])


def make_tick(numbers: TickNumbers, order: int, ops=FLOAT_OPS,
              servo_step: NonlinearServoStep | None = None) -> Callable:
    """The tick as a function ``(state, inputs) -> (new_state, outputs)`` over ``ops``.

    ``numbers`` is :func:`tick_numbers`' :class:`TickNumbers` (floats, or CasADi symbols
    in place of some); ``order`` is the servo's order (0: ideal servo, x = x_c). ``servo_step``
    (plain Python only) replaces the linear servo by the nonlinear valve-cylinder loop.
    state = [x_c, x_c', k_e~, k_e~ x_e~, servo states...]; inputs = [x_e, k_e, force noise,
    position noise]; outputs as in ``OUTPUTS``.
    """
    t = numbers
    g1, g2, kmin, kmax, gate, freeze, adapt = t.gamma1, t.gamma2, t.k_min, t.k_max, t.gate, t.freeze, t.adapt
    kd, fr, be, dt, scb = t.k_d, t.f_r, t.b_e, t.dt, t.c_b
    n = order
    sphi, sgam, sc, sca = t.servo_phi, t.servo_gamma, t.servo_c, t.servo_ca
    flt = ImpedanceFilter(t.f00, t.f01, t.f10, t.f11, t.g0, t.g1)

    def tick(state, inputs):
        xc, vc, k, kx = state[0], state[1], state[2], state[3]
        x_e, k_e, noise_f, noise_x = inputs[0], inputs[1], inputs[2], inputs[3]
        if servo_step is not None:
            q = state[4:]
            x, xdot = servo_step.output(q)
        elif n == 0:
            x, xdot = xc, vc
        else:
            q = state[4:4 + n]
            x = sum(sc[i] * q[i] for i in range(n))
            xdot = sum(sca[i] * q[i] for i in range(n)) + scb * xc
        f = spring_damper_force(x - x_e, xdot, k_e, be, ops)
        fm = f + noise_f
        xm = x + noise_x
        v = lyapunov(k, kx, k_e, x_e, g1, g2)
        k_a, kx_a = adaptive_update(k, kx, xm, fm, dt, g1, g2, kmin, kmax, gate, freeze, ops)
        k = ops.if_else(adapt > 0.5, k_a, k)
        kx = ops.if_else(adapt > 0.5, kx_a, kx)
        xd = desired_position(k, kx, fr)
        xc2, vc2 = impedance_step(flt, xc, vc, impedance_drive(kd, xd, fr, fm))
        new = [xc2, vc2, k, kx]
        if servo_step is not None:
            new += servo_step.advance(q, xc2, x_e, k_e)
        elif n:
            new += [sum(sphi[i][j] * q[j] for j in range(n)) + sgam[i] * xc2 for i in range(n)]
        return new, [x, f, fm, k, kx / k, xd, xc, v]

    return tick


class CasadiStepper:
    """The tick of one model compiled once with CasADi: its numbers are folded into the
    expression graph (the fastest evaluation), except the adaptive on/off flag, which stays an
    input so that one build serves the adaptive run and its baseline. ``run`` evaluates
    ``chunk`` ticks per call with ``mapaccum`` (CasADi's virtual machine; no C compiler)."""

    def __init__(self, model: SingleAxisModel, chunk: int = 1000) -> None:
        import casadi as ca

        from ...core.casadi_ops import CASADI_OPS

        disc = discretise(model)
        self.chunk = chunk
        self._numbers = tick_numbers(model, disc)
        order = len(disc.servo_gamma)
        n_state = 4 + order
        s = ca.SX.sym("s", n_state)
        u = ca.SX.sym("u", 4)
        a = ca.SX.sym("adapt")
        tick = make_tick(self._numbers._replace(adapt=a), order, CASADI_OPS)
        new, out = tick([s[i] for i in range(n_state)], [u[i] for i in range(4)])
        f = ca.Function("tick", [s, u, a], [ca.vertcat(*new), ca.vertcat(*out)])
        self._fn = f.mapaccum("ticks", chunk, [0], [0])

    def run(self, model: SingleAxisModel, env: EnvironmentSeries, *, progress=None) -> "SimResult":
        import casadi as ca

        disc = discretise(model)
        numbers = tick_numbers(model, disc)
        if numbers._replace(adapt=0.0) != self._numbers._replace(adapt=0.0):
            raise ValueError("this stepper was built for another model (only adaptive_on may differ)")
        adapt = ca.DM(numbers.adapt)
        chunk = self.chunk
        u = env.matrix()
        state = ca.DM(disc.state0)
        pieces = []
        for start in range(0, env.ticks, chunk):
            block = u[:, start:start + chunk]
            width = block.shape[1]
            if width < chunk:
                block = np.hstack([block, np.repeat(block[:, -1:], chunk - width, axis=1)])
            states, outs = self._fn(state, block, adapt)
            pieces.append(outs.full()[:, :width])
            state = states[:, width - 1]
            if progress is not None:
                progress(width)
        return _result(model, env, np.hstack(pieces).T, "casadi")


@dataclass(frozen=True, kw_only=True)
class SimResult:
    """Time series of one run (arrays of length N, t_k = k dt) and the model that made it."""

    model: SingleAxisModel
    t_s: Array
    x_e_m: Array
    k_e_n_per_m: Array
    series: dict[str, Array]
    engine: str

    def __getitem__(self, name: str) -> Array:
        return self.series[name]


def servo_order(model: SingleAxisModel) -> int:
    """0 for the ideal servo, else the order of its transfer function."""
    return 0 if model.servo is None else len(np.trim_zeros(np.asarray(model.servo.den, float), "f")) - 1


def run_python(model: SingleAxisModel, env: EnvironmentSeries, *, progress=None) -> SimResult:
    """Step the tick in plain Python (the reference evaluator)."""
    disc = discretise(model)
    step = None
    state = list(disc.state0)
    if model.nonlinear is not None:
        step = NonlinearServoStep(model.nonlinear, model.dt_s, model.environment_damping)
        state = state[:4] + model.nonlinear.rest_state(model.x_start_m, 0.0)
    tick = make_tick(tick_numbers(model, disc), len(disc.servo_gamma), servo_step=step)
    u = env.matrix().T.tolist()
    out = np.empty((env.ticks, len(OUTPUTS)))
    every = max(1, env.ticks // 50)
    for i, inp in enumerate(u):
        state, o = tick(state, inp)
        out[i] = o
        if progress is not None and (i + 1) % every == 0:
            progress(every)
    return _result(model, env, out, "python")


def run_casadi(model: SingleAxisModel, env: EnvironmentSeries, *, stepper: CasadiStepper | None = None,
               progress=None) -> SimResult:
    """The tick compiled with CasADi (build a :class:`CasadiStepper` once to reuse it)."""
    stepper = stepper or CasadiStepper(model, chunk=max(1, min(1000, env.ticks)))
    return stepper.run(model, env, progress=progress)


def _result(model: SingleAxisModel, env: EnvironmentSeries, out: Array, engine: str) -> SimResult:
    t = np.arange(env.ticks) * model.dt_s
    return SimResult(model=model, t_s=t, x_e_m=env.x_e_m, k_e_n_per_m=env.k_e_n_per_m,
                     series={name: out[:, i] for i, name in enumerate(OUTPUTS)}, engine=engine)


def simulate(model: SingleAxisModel, env: EnvironmentSeries, *, engine: str = "casadi",
             stepper: CasadiStepper | None = None, progress=None) -> SimResult:
    """Run the model over the environment series with the chosen evaluator."""
    if engine not in ("casadi", "python"):
        raise ValueError(f"engine must be 'casadi' or 'python', not {engine!r}")
    if engine == "casadi" and model.nonlinear is None:
        return run_casadi(model, env, stepper=stepper, progress=progress)
    return run_python(model, env, progress=progress)  # the nonlinear servo always runs here


@dataclass(frozen=True)
class ForceMetrics:
    """Figures of one run (SI). ``settling_time_s`` is the last time |f - f_r| > 1 % of f_r
    (None if it never settles); the RMS is over the second half of the run."""

    final_force_n: float
    force_error_n: float
    settling_time_s: float | None
    peak_force_n: float
    rms_force_error_n: float
    first_contact_s: float | None

    def to_json(self) -> dict[str, Any]:
        return {"final_force_n": self.final_force_n, "force_error_n": self.force_error_n,
                "settling_time_s": self.settling_time_s, "peak_force_n": self.peak_force_n,
                "rms_force_error_n": self.rms_force_error_n, "first_contact_s": self.first_contact_s}


def force_metrics(result: SimResult) -> ForceMetrics:
    f = result["force_n"]
    t = result.t_s
    fr = result.model.f_r
    outside = np.nonzero(np.abs(f - fr) > 0.01 * abs(fr))[0]
    if len(outside) == 0:
        settle: float | None = 0.0
    elif outside[-1] >= len(f) - 1:
        settle = None
    else:
        settle = float(t[outside[-1] + 1])
    contact = np.nonzero(f > 0)[0]
    half = len(f) // 2
    with np.errstate(over="ignore", invalid="ignore"):    # a diverged run: inf/nan, judged by the caller
        rms = float(np.sqrt(np.mean((f[half:] - fr) ** 2)))
    return ForceMetrics(final_force_n=float(f[-1]), force_error_n=float(fr - f[-1]),
                        settling_time_s=settle, peak_force_n=float(np.max(f)),
                        rms_force_error_n=rms,
                        first_contact_s=float(t[contact[0]]) if len(contact) else None)


def baseline_of(model: SingleAxisModel) -> SingleAxisModel:
    """The non-adaptive baseline: same impedance and initial estimates, estimator off."""
    return replace(model, adaptive_on=False)
