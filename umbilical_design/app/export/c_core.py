"""The runtime's leg servos as generated C99: ``export GAINS --format c --out DIR``.

The numeric core of the servo tick -- the leg-state observer's prediction and correction
(``hydraulic.observer``), the three-state command (``hydraulic.command``, eq. 36), the
leg-space decoupling u = l'/k_sh + D (v - l'/k_sh) and the observer's input of a saturated u
(``platform.decoupling``), the flow compensation h(p_L) (``hydraulic.valve``, eqs. 22-23) --
is evaluated once on CasADi scalars, through the very functions the Python runtime calls on
floats (``runtime.legs.LegServos.command`` chains them in this order), and CasADi's code
generator writes it as C. The configuration is a symbolic input, so the C holds no number of
the gain file: those are in ``ud_config.c`` (every double as ``%.17g``, exact), the working
state in a struct the caller owns, CasADi's work arrays inside it (:mod:`.c_wrapper` writes the
header and the ``ud_step`` wrapper).

Not in the core (the host keeps them, at the servo rate or below): the LVDT glitch gate (it
compares the next reading with ``ud_output.predicted_*``, the next tick's prediction) and the
watchdog; the refresh of D(q) (``ud_set_decoupling`` takes D and D^-1); the Cartesian impedance
with the adaptive estimator, the reference, the kinematics, the screens and the phase machine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...core.errors import GainFileError, ParameterError
from ...gainfile.file import GainFile
from ...runtime.activation import activation_checks, decoupling_from
from ...runtime.config import RuntimeConfig
from .c_wrapper import CONFIG_FIELDS, FUNCTION, c_files

__all__ = ["CCoreExport", "config_values", "core_function", "export_c_core"]


def config_values(cfg: RuntimeConfig) -> dict[str, tuple[float, ...]]:
    """The numbers of each :data:`~.c_wrapper.CONFIG_FIELDS` entry, from the runtime's config
    (the floats the Python runtime's parts multiply by, so the C and the tick agree)."""
    return {
        "observer": tuple(float(v) for v in cfg.observer_coefficients),
        "k_df": (cfg.k_df,), "k_vf": (cfg.k_vf,), "k_af": (cfg.k_af,), "input_max_v": (cfg.input_max_v,),
        "lvdt_plausible_low_m": (cfg.lvdt_plausible_low_m,), "lvdt_plausible_high_m": (cfg.lvdt_plausible_high_m,),
        "inv_k_sh": (1.0 / float(cfg.k_sh),), "decoupled": (1.0 if cfg.decoupled else 0.0,),
        "compensated": (1.0 if cfg.compensated else 0.0,), "supply_pressure_pa": (cfg.supply_pressure_pa,),
        "compensation_guard_fraction": (cfg.compensation_guard_fraction,),
        "compensation_deadband_v": (cfg.compensation_deadband_v,),
    }


def core_function():
    """The CasADi function of the servo tick's numeric core (SX), from the runtime's laws.

    Inputs: the config vector (:data:`~.c_wrapper.CONFIG_FIELDS` in order), the observer's last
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

    n_cfg = sum(n for _, n in CONFIG_FIELDS)
    p = ca.SX.sym("config", n_cfg)
    at, k = {}, 0
    for name, n in CONFIG_FIELDS:
        at[name] = [p[k + i] for i in range(n)]
        k += n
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


def generated_source(fn) -> str:
    """CasADi's C of ``fn`` (one file, ``double`` and ``int``; its helpers static)."""
    import os
    import tempfile

    import casadi as ca

    with tempfile.TemporaryDirectory() as tmp:
        name = "ud_core_gen.c"
        gen = ca.CodeGenerator(name, {"casadi_int": "int", "with_header": False, "with_mem": False,
                                      "verbose": False})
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


def export_c_core(gf: GainFile, *, source: str, sha256: str, tool_version: str) -> CCoreExport:
    """The C files of a verified gain file's servo-tick core (refused, with the failing checks,
    when the file fails a check the runtime's activation makes).

    Raises
    ------
    GainFileError
        The file is incomplete (the runtime needs every section).
    """
    missing = gf.missing_sections
    if missing:
        raise GainFileError("(file)", ", ".join(missing), "a complete gain file (the C core is the runtime's); "
                            "missing section(s)", path=source)
    checks = tuple(activation_checks(gf))
    if not all(c.ok for c in checks):
        return CCoreExport(source=source, checks=checks, files=None)
    cfg = RuntimeConfig.from_gain_file(gf)
    dec = decoupling_from(cfg)
    d_home = (tuple(v for row in dec.rows for v in row), tuple(v for row in dec.inv_rows for v in row)) \
        if dec is not None else (_identity(), _identity())
    values = config_values(cfg)
    for name, vals in values.items():
        if not all(math.isfinite(v) for v in vals):
            raise ParameterError(name, list(vals), "finite numbers (the C core's configuration)")
    fn = core_function()
    files = c_files(generated_source(fn), values, d_home, sz_w=int(fn.sz_w()), sz_iw=int(fn.sz_iw()),
                    sz_arg=int(fn.sz_arg()), sz_res=int(fn.sz_res()),
                    provenance=f"{source} (SHA-256 {sha256}), umbilical-design {tool_version}")
    return CCoreExport(source=source, checks=checks, files=files, work=(int(fn.sz_w()), int(fn.sz_iw())))


def _identity() -> tuple[float, ...]:
    return tuple(1.0 if i == j else 0.0 for i in range(6) for j in range(6))
