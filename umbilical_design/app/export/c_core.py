"""The runtime's real-time numeric core as generated C99: ``export GAINS --format c --out DIR``.

Four functions, each evaluated once on CasADi scalars through the very law functions the Python
runtime calls on floats, then written as C by CasADi's code generator (the refresh of D(q) and
the docking impedance: :mod:`.c_impedance`):

- the servo tick's leg servos (``ud_core``): the leg-state observer's prediction and correction
  (``hydraulic.observer``), the three-state command (``hydraulic.command``, eq. 36), the
  leg-space decoupling u = l'/k_sh + D (v - l'/k_sh) and the observer's input of a saturated u
  (``platform.decoupling``), the flow compensation h(p_L) (``hydraulic.valve``, eqs. 22-23), in
  the order ``runtime.legs.LegServos.command`` chains them;
- the force loop's adaptive estimator step (``ud_estimator_core``: ``impedance.adaptive``,
  eqs. 75-80, as ``AdaptiveEstimator.update`` steps it).

The configuration is a symbolic input, so the generated C holds no number of the gain file:
those are in ``ud_config.c`` (every double as ``%.17g``, exact), the working state in a struct
the caller owns, CasADi's work arrays inside it (:mod:`.c_wrapper` writes the header and the
wrappers).

- the refresh of D(q) and D^-1 at a pose (``ud_refresh_core``, ``ConfiguredDecoupling.refresh``);
- the docking force sample of the Cartesian impedance around the estimator
  (``ud_impedance_core``, ``CartesianImpedance.step`` in ``DOCK``).

Not in C (the host keeps them): the LVDT glitch gate (it compares the next reading with
``ud_output.predicted_*``, the next tick's prediction), the jam detector (``hydraulic.jam``, on
the same innovations) and the watchdog; the refresh's schedule
(every ``REFRESH_TICKS`` ticks, when the pose moved); the force loop's other modes (following,
the undock's relax, the withdrawal: set points from the latch, branch-heavy supervisory logic
switched by the phase machine) and the engagement's origin; the reference, the kinematics, the
screens, the plate's inertia and the phase machine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ...core.errors import GainFileError, ParameterError
from ...gainfile.file import GainFile
from ...runtime.activation import activation_checks, decoupling_from, impedance_from
from ...runtime.config import RuntimeConfig
from .c_impedance import impedance_function, impedance_values, refresh_function, refresh_values
from .c_config import ESTIMATOR, FUNCTION, IMPEDANCE, REFRESH, config_vector
from .c_wrapper import c_files

UNBOUNDED = ("force_limit_n", "search_gate_n", "insertion_force_n", "bore_gap_m", "set_point_speed_m_s")
"""Config entries an infinity is a value of (a limit or gate that is off), written ``HUGE_VAL``."""

__all__ = ["CCoreExport", "config_values", "core_function", "estimator_function", "export_c_core", "generate"]


def config_values(cfg: RuntimeConfig) -> dict[str, tuple[float, ...]]:
    """The numbers of each :data:`~.c_wrapper.CONFIG_FIELDS` entry, from the runtime's config
    (the floats the Python runtime's parts multiply by, so the C and the tick agree)."""
    from ...laws.impedance.adaptive import initial_estimates

    k0, kx0 = initial_estimates(cfg.k_e_initial_n_per_m, cfg.x_e_initial_m, cfg.adaptive_stiffness_min_n_per_m,
                                cfg.adaptive_stiffness_max_n_per_m)
    _, impedance = impedance_from(cfg)
    # the refresh's numbers even without the decoupling on (ud_refresh then computes a D unused)
    dec = decoupling_from(cfg if cfg.decoupled else replace(cfg, decoupled=True))
    return {**refresh_values(dec), **impedance_values(impedance),
        "observer": tuple(float(v) for v in cfg.observer_coefficients),
        "k_df": (cfg.k_df,), "k_vf": (cfg.k_vf,), "k_af": (cfg.k_af,), "input_max_v": (cfg.input_max_v,),
        "lvdt_plausible_low_m": (cfg.lvdt_plausible_low_m,), "lvdt_plausible_high_m": (cfg.lvdt_plausible_high_m,),
        "inv_k_sh": (1.0 / float(cfg.k_sh),), "decoupled": (1.0 if cfg.decoupled else 0.0,),
        "compensated": (1.0 if cfg.compensated else 0.0,), "supply_pressure_pa": (cfg.supply_pressure_pa,),
        "compensation_guard_fraction": (cfg.compensation_guard_fraction,),
        "compensation_deadband_v": (cfg.compensation_deadband_v,),
        "adaptive_gamma1": (cfg.adaptive_gamma1,), "adaptive_gamma2": (cfg.adaptive_gamma2,),
        "adaptive_stiffness_min_n_per_m": (cfg.adaptive_stiffness_min_n_per_m,),
        "adaptive_stiffness_max_n_per_m": (cfg.adaptive_stiffness_max_n_per_m,),
        "adaptive_contact_gate_n": (cfg.adaptive_contact_gate_n,),
        "adaptive_freeze": (1.0 if cfg.adaptive_freeze_out_of_contact else 0.0,),
        "desired_force_n": (cfg.desired_force_n,), "force_period_s": (cfg.force_period_s,),
        "k_est_initial_n_per_m": (k0,), "kx_est_initial_n": (kx0,),
    }


def _config_symbols(function: str):
    """``function``'s config vector (SX, :func:`~.c_wrapper.config_vector`) and its scalars by name."""
    import casadi as ca

    fields = config_vector(function)
    p = ca.SX.sym("config", sum(n for _, n in fields))
    at, k = {}, 0
    for name, n in fields:
        at[name] = [p[k + i] for i in range(n)]
        k += n
    return p, at


def estimator_function():
    """The CasADi function of one step of the runtime's adaptive estimator
    (``laws.impedance.adaptive``: ``adaptive_update``, then eq. 80's ``desired_position``, as
    ``AdaptiveEstimator.update`` steps them). Inputs: the config vector, (k_e~, k_e~ x_e~), x [m
    from the origin], f [N]; outputs: the next (k_e~, k_e~ x_e~) and x_d [m from the origin]."""
    import casadi as ca

    from ...core.casadi_ops import CASADI_OPS as ops
    from ...laws.impedance.adaptive import adaptive_update, desired_position

    p, at = _config_symbols(ESTIMATOR)
    one = {name: v[0] for name, v in at.items() if len(v) == 1}
    est, x, f = ca.SX.sym("estimate", 2), ca.SX.sym("x"), ca.SX.sym("f")
    k, kx = adaptive_update(est[0], est[1], x, f, one["force_period_s"], one["adaptive_gamma1"],
                            one["adaptive_gamma2"], one["adaptive_stiffness_min_n_per_m"],
                            one["adaptive_stiffness_max_n_per_m"], one["adaptive_contact_gate_n"],
                            one["adaptive_freeze"], ops)
    return ca.Function(ESTIMATOR, [p, est, x, f], [ca.vertcat(k, kx), desired_position(k, kx, one["desired_force_n"])],
                       ["config", "estimate", "x", "f"], ["estimate_next", "x_d"])


def core_function():
    """The CasADi function of the servo tick's numeric core (SX), from the runtime's laws.

    Inputs: its config vector (:func:`~.c_wrapper.config_vector`), the observer's last
    estimates x^ (l, l', l'' per leg: 18), the observer's last input v (6), this tick's gated
    LVDT lengths (6; NaN: no reading), the leg references (6), the load pressures (6; NaN: none),
    D and D^-1 (36 each, row by row). Outputs: x^ (18), v (6), the linearised valves' commands
    (6), the valve commands (6), the next tick's prediction x- (18).
    """
    import casadi as ca

    from ...core.casadi_ops import CASADI_OPS as ops
    from ...laws.hydraulic.command import ThreeStateGains, three_state_commands
    from ...laws.hydraulic.observer import LegStates, ObserverCoefficients, observer_correct, observer_predict
    from ...laws.hydraulic.valve import FlowCompensation
    from ...laws.platform.decoupling import decoupled_commands, observer_inputs

    p, at = _config_symbols(FUNCTION)
    sym = {name: ca.SX.sym(name, n) for name, n in
           (("x", 18), ("v", 6), ("legs", 6), ("ref", 6), ("pressures", 6), ("d", 36), ("d_inv", 36))}
    col = {name: [s[i] for i in range(s.shape[0])] for name, s in sym.items()}
    one = {name: v[0] for name, v in at.items() if len(v) == 1}
    obs = ObserverCoefficients(*at["observer"])
    x = LegStates(col["x"][0:6], col["x"][6:12], col["x"][12:18])
    pred, est = LegStates.zeros(6), LegStates.zeros(6)
    observer_predict(obs, x, col["v"], pred)
    observer_correct(obs, pred, col["legs"], one["lvdt_plausible_low_m"], one["lvdt_plausible_high_m"], est, ops)
    u_max = one["input_max_v"]
    v = [0.0] * 6
    three_state_commands(ThreeStateGains(one["k_df"], one["k_vf"], one["k_af"], u_max), col["ref"], est.length_m,
                         est.velocity_m_s, est.accel_m_s2, v, ops)
    rows = [col["d"][6 * i:6 * i + 6] for i in range(6)]
    inv_rows = [col["d_inv"][6 * i:6 * i + 6] for i in range(6)]
    drive_d = [0.0] * 6
    saturated = decoupled_commands(rows, v, est.velocity_m_s, one["inv_k_sh"], u_max, drive_d, ops)
    v_seen = list(v)
    observer_inputs(inv_rows, drive_d, est.velocity_m_s, one["inv_k_sh"], v_seen, when=saturated, ops=ops)
    dec = one["decoupled"] > 0.5
    drive = [ops.if_else(dec, drive_d[i], v[i]) for i in range(6)]
    v_out = [ops.if_else(dec, v_seen[i], v[i]) for i in range(6)]
    comp = FlowCompensation(supply_pressure_pa=one["supply_pressure_pa"],
                            guard_fraction=one["compensation_guard_fraction"],
                            deadband_v=one["compensation_deadband_v"], input_max_v=u_max)
    valve_c = list(drive)
    comp.apply_legs(drive, col["pressures"], valve_c, ops)
    valve = [ops.if_else(one["compensated"] > 0.5, valve_c[i], drive[i]) for i in range(6)]
    nxt = LegStates.zeros(6)
    observer_predict(obs, est, v_out, nxt)
    vc = ca.vertcat
    return ca.Function(FUNCTION, [p, sym["x"], sym["v"], sym["legs"], sym["ref"], sym["pressures"], sym["d"],
                                  sym["d_inv"]],
                       [vc(*est.length_m, *est.velocity_m_s, *est.accel_m_s2), vc(*v_out), vc(*drive), vc(*valve),
                        vc(*nxt.length_m, *nxt.velocity_m_s, *nxt.accel_m_s2)],
                       ["config", "x", "v", "legs", "ref", "pressures", "d", "d_inv"],
                       ["x_next", "v_next", "drive", "valve", "predicted"])


def generated_source(*fns) -> str:
    """CasADi's C of ``fns`` (one file, ``double`` and ``int``)."""
    import os
    import tempfile

    import casadi as ca

    with tempfile.TemporaryDirectory() as tmp:
        name = "ud_core_gen.c"
        gen = ca.CodeGenerator(name, {"casadi_int": "int", "with_header": False, "with_mem": False,
                                      "verbose": False})
        for fn in fns:
            gen.add(fn)
        cwd = os.getcwd()
        try:
            os.chdir(tmp)
            gen.generate()
        finally:
            os.chdir(cwd)
        with open(os.path.join(tmp, name), encoding="utf-8") as fh:
            return fh.read()


@dataclass(frozen=True)
class CCoreExport:
    """An export: the activation's checks and, when every one passed, the C files by name."""

    source: str
    checks: tuple
    files: dict[str, str] | None
    work: tuple[int, int] = (0, 0)      # CasADi's work sizes (doubles, ints), in the state struct

    @property
    def ok(self) -> bool:
        return self.files is not None

    @property
    def failed(self) -> list:
        return [c for c in self.checks if not c.ok]

    def error_line(self) -> str:
        return "fails " + ", ".join(c.name for c in self.failed)

    def summary(self) -> str:
        if not self.ok:
            return "\n".join(f"FAIL {c.name}: {c.message}" for c in self.failed)
        names = ", ".join(sorted(self.files))
        return (f"C core of {self.source}: {names} (work arrays {self.work[0]} doubles, {self.work[1]} ints, "
                "in ud_state; no allocation)")


def export_c_core(gf: GainFile, *, source: str, sha256: str, tool_version: str,
                  plant_file: tuple[bytes, str]) -> CCoreExport:
    """The C files of a verified gain file's servo-tick core (refused, with the failing checks,
    when the file fails a check the runtime's activation makes against the rig's plant file,
    ``plant_file`` = (bytes, path): the C core runs on the numbers written, so they are checked
    as ``Controller.from_gain_file(plant=...)`` checks them).

    Raises
    ------
    GainFileError
        The file is incomplete (the runtime needs every section).
    """
    missing = gf.missing_sections
    if missing:
        raise GainFileError("(file)", ", ".join(missing), "a complete gain file (the C core is the runtime's); "
                            "missing section(s)", path=source)
    checks = tuple(activation_checks(gf, plant_file=plant_file))
    if not all(c.ok for c in checks):
        return CCoreExport(source=source, checks=checks, files=None)
    cfg = RuntimeConfig.from_gain_file(gf)
    dec = decoupling_from(cfg)
    d_home = (tuple(v for row in dec.rows for v in row), tuple(v for row in dec.inv_rows for v in row)) \
        if dec is not None else (_identity(), _identity())
    values = config_values(cfg)
    for name, vals in values.items():
        if not all(math.isfinite(v) or (name in UNBOUNDED and not math.isnan(v)) for v in vals):
            raise ParameterError(name, list(vals), "finite numbers (the C core's configuration)")
    files, work = generate(values, d_home, provenance=f"{source} (SHA-256 {sha256}), umbilical-design {tool_version}")
    return CCoreExport(source=source, checks=checks, files=files, work=work)


def generate(values: dict, d_home: tuple, *, provenance: str) -> tuple[dict[str, str], tuple[int, int]]:
    """The C files of :func:`config_values` and D at home (D, D^-1 row by row), and the work
    arrays' sizes (doubles, ints): the four functions share them."""
    fns = (core_function(), estimator_function(), refresh_function(*_config_symbols(REFRESH)),
           impedance_function(*_config_symbols(IMPEDANCE)))
    size = {k: max(int(getattr(f, k)()) for f in fns) for k in ("sz_w", "sz_iw", "sz_arg", "sz_res")}
    files = c_files(generated_source(*fns), values, d_home, provenance=provenance, **size)
    return files, (size["sz_w"], size["sz_iw"])


def _identity() -> tuple[float, ...]:
    return tuple(1.0 if i == j else 0.0 for i in range(6) for j in range(6))
