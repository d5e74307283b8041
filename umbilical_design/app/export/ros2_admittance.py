"""A gain file's target impedance as the parameter file of ros2_controllers' admittance_controller.

Every number written comes from the gain file: ``admittance.mass`` = m_d, ``admittance.stiffness``
= k_d, ``admittance.damping_ratio`` = b_d / (2 sqrt(m_d k_d)) per axis (the controller rebuilds
D = damping_ratio 2 sqrt(M K), which is b_d again), the gravity compensation of the part in front
of the force plate from ``[plant.body]``; ``admittance.joint_damping`` = 0 and
``ft_sensor.filter_coefficient`` = 1 (no smoothing) so the controller adds nothing the impedance
was not proven with. Names only the rig knows (joints, frames, the kinematics plugin, the
sensor) are placeholders starting with :data:`PLACEHOLDER_PREFIX`, listed in the file's header.

The file is checked before it is written: against the consumer's parameter rules
(:mod:`.ros2_rules`) and, at the update rate it states, the consumer's discrete integration of
every axis in free space and against the stiffest port of the ``[impedance]`` environment range
(:mod:`.ros2_discrete`). :func:`export_ros2_admittance` returns the text and the evidence;
the text is only for a passing export.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

from ...core.errors import DesignError
from ...plant.sections.impedance import AXES
from . import ros2_discrete as rd
from .ros2_rules import CONTROLLER_TYPE, UPSTREAM_COMMIT, UPSTREAM_PATH, UPSTREAM_REPOSITORY, Violation, validate_yaml_text

PLACEHOLDER_PREFIX = "RIG_"
"""Strings starting with this are names the rig must supply before loading the file."""

CONTROLLER_NAME = "admittance_controller"
"""The controller's name in the controller manager (and the node the parameters are for)."""

ROS_AXES = ("x", "y", "z", "rx", "ry", "rz")
"""The consumer's axis names, in the order of :data:`~umbilical_design.plant.sections.impedance.AXES`."""

NOT_EXPORTED = (
    "the adaptive estimator of the port's stiffness and position ([adaptive])",
    "the docking phase machine and its transitions (approach, contact, insertion, withdraw, safe stop)",
    "the leg servos: three-state feedback, leg observer, decoupling D(q) and its refresh ([hydraulic])",
    "the flow compensation h(p_L)",
    "the safety gates: contact-force limit, staleness and watchdog, sensor-fault and tracking-error checks "
    "([limits], [runtime])",
    "the inertial compensation of the front part (only its weight is compensated here)",
)


class ExportRefused(DesignError):
    """The gain file cannot become a parameter file the consumer runs as proven (exit 1)."""


@dataclass(frozen=True)
class AxisColumns:
    """The per-axis numbers the export reads (SI units of each axis)."""

    mass: tuple[float, ...]
    damping: tuple[float, ...]
    stiffness: tuple[float, ...]
    stiffness_max: tuple[float, ...]
    environment_damping: tuple[float, ...]
    environment_mass: tuple[float, ...]
    desired_force: tuple[float, ...]

    @classmethod
    def from_section(cls, imp: Any) -> "AxisColumns":
        """From a gain file's :class:`~umbilical_design.gainfile.file.ImpedanceSection`."""
        return cls(tuple(imp.mass), tuple(imp.damping), tuple(imp.stiffness), tuple(imp.stiffness_max),
                   tuple(imp.environment_damping), tuple(imp.environment_mass), tuple(imp.desired_force))


def damping_ratios(cols: AxisColumns, selected: tuple[bool, ...] = (True,) * 6) -> tuple[float, ...]:
    """zeta = b_d / (2 sqrt(m_d k_d)) per axis.

    Raises
    ------
    ExportRefused
        When a selected axis has k_d <= 0 (its damping ratio would be 0/undefined: the
        controller would rebuild D = 0 whatever b_d is), naming the axis.

    Examples
    --------
    >>> c = AxisColumns((5.0,) * 6, (100.0,) * 6, (2000.0,) * 6, (1e5,) * 6, (0.0,) * 6, (0.0,) * 6, (0.0,) * 6)
    >>> round(damping_ratios(c)[0], 6)
    0.5
    """
    out = []
    for n, (m, b, k) in enumerate(zip(cols.mass, cols.damping, cols.stiffness)):
        if selected[n] and not k > 0.0:
            unit = "N/m" if n < 3 else "N m/rad"
            raise ExportRefused(f"[impedance] stiffness on axis {AXES[n]} = {k:g} {unit}: the admittance_controller takes a "
                                f"damping ratio, b_d / (2 sqrt(m_d k_d)), undefined for k_d = 0 (it would rebuild D = 0 "
                                f"instead of b_d = {b:g}); accepted: k_d > 0 on every selected axis")
        out.append(b / (2.0 * math.sqrt(m * k)) if k > 0.0 else 0.0)
    return tuple(out)


def gravity_compensation(body: Any) -> tuple[tuple[float, float, float], float]:
    """(CoG.pos [m], CoG.force [N]) of the part in front of the force plate: its centre of
    gravity from the plate's measuring origin ({P} axes) and its weight m_f |g|."""
    pos = tuple(float(c - o) for c, o in zip(body.front_cog_m, body.force_plate_m))
    g = math.sqrt(sum(v * v for v in body.gravity_m_s2))
    return pos, float(body.front_mass_kg * g)   # type: ignore[return-value]


def parameters(cols: AxisColumns, body: Any) -> dict[str, Any]:
    """The controller's parameters (the table below ``ros__parameters``)."""
    zeta = damping_ratios(cols)
    pos, weight = gravity_compensation(body)
    p = PLACEHOLDER_PREFIX
    return {
        "joints": [f"{p}leg_{i}" for i in range(1, 7)],
        "command_interfaces": ["position"],
        "state_interfaces": ["position", "velocity"],
        "kinematics": {"plugin_name": f"{p}stewart_kinematics_plugin", "plugin_package": f"{p}kinematics_package",
                       "base": f"{p}base_frame", "tip": f"{p}connector_frame"},
        "ft_sensor": {"name": f"{p}force_plate", "frame": {"id": f"{p}force_plate_frame"}, "filter_coefficient": 1.0},
        "control": {"frame": {"id": f"{p}impedance_frame"}},
        "fixed_world_frame": {"frame": {"id": f"{p}world_frame"}},
        "gravity_compensation": {"frame": {"id": f"{p}force_plate_frame"},
                                 "CoG": {"pos": list(pos), "force": weight}},
        "admittance": {"selected_axes": [True] * 6, "mass": [float(v) for v in cols.mass],
                       "damping_ratio": [float(v) for v in zeta], "stiffness": [float(v) for v in cols.stiffness],
                       "joint_damping": 0.0},
        "enable_parameter_update_without_reactivation": False,
    }


PLACEHOLDER_MEANING = {
    "joints": "the rig's six leg joints, as its ros2_control hardware names them",
    "kinematics.plugin_name": "a kinematics_interface plugin of the Stewart platform (a serial-chain solver such as "
                              "KDL cannot do a parallel mechanism)",
    "kinematics.plugin_package": "the package that provides it",
    "kinematics.base": "the fixed base's frame",
    "kinematics.tip": "the connector's frame",
    "ft_sensor.name": "the force plate",
    "ft_sensor.frame.id": "the force plate's measuring frame",
    "control.frame.id": "the frame of the impedance axes: x along the insertion into the port",
    "fixed_world_frame.frame.id": "a frame in which gravity points along -z",
    "gravity_compensation.frame.id": "the force plate's measuring frame (CoG.pos is in it)",
}


def placeholders(params: dict[str, Any], prefix: str = "") -> list[str]:
    """Dotted names of the parameters still holding a placeholder."""
    out = []
    for key, value in params.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out += placeholders(value, name + ".")
        elif isinstance(value, str) and value.startswith(PLACEHOLDER_PREFIX):
            out.append(name)
        elif isinstance(value, list) and any(isinstance(v, str) and v.startswith(PLACEHOLDER_PREFIX) for v in value):
            out.append(name)
    return out


# -- YAML, written by hand: ROS 2 refuses an integer literal for a double, so every float is
# written with a decimal point (and an exponent with its sign, which YAML 1.1 also needs)

def yaml_scalar(value: Any) -> str:
    """One scalar as YAML both ROS 2's parser and YAML 1.1 read with its type.

    Examples
    --------
    >>> [yaml_scalar(v) for v in (True, 3, 2.0, 1e-05, 1e20, "a b")]
    ['true', '3', '2.0', '1.0e-05', '1.0e+20', '"a b"']
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"not a finite number: {value!r}")  # pragma: no cover - the numbers are checked upstream
        text = repr(value)
        mant, _, exp = text.partition("e")
        if "." not in mant:
            mant += ".0"
        if exp and exp[0] not in "+-":
            exp = "+" + exp
        return mant + ("e" + exp if exp else "")
    if isinstance(value, str):
        return json.dumps(value)
    raise TypeError(type(value).__name__)  # pragma: no cover - programming error


def yaml_lines(table: dict[str, Any], indent: int = 0) -> list[str]:
    """Nested tables as block mappings, lists as flow sequences."""
    out = []
    pad = " " * indent
    for key, value in table.items():
        if isinstance(value, dict):
            out.append(f"{pad}{key}:")
            out += yaml_lines(value, indent + 2)
        elif isinstance(value, list):
            out.append(f"{pad}{key}: [" + ", ".join(yaml_scalar(v) for v in value) + "]")
        else:
            out.append(f"{pad}{key}: {yaml_scalar(value)}")
    return out


@dataclass(frozen=True, kw_only=True)
class Ros2Export:
    """The export at one update rate: the document, the consumer-rule violations, the discrete
    verdicts per axis, the lowest passing rate; ``text`` is the file (header and YAML)."""

    update_rate_hz: int
    params: dict[str, Any]
    violations: tuple[Violation, ...]
    axes: tuple[rd.AxisRate, ...]
    lowest_rate_hz: int | None
    closed_form_rate_hz: float | None     # the stability boundary in closed form (a pure-spring port only)
    text: str
    failures: tuple[str, ...] = field(default=())

    @property
    def ok(self) -> bool:
        return not self.failures

    def error_line(self) -> str:
        """The failures in one line: the failing axes with their spectral radii and least
        penetration, the rules broken, the lowest passing rate."""
        parts = [f"the admittance_controller would refuse {v}" for v in self.violations]
        bad = [a for a in self.axes if not a.ok]
        if bad:
            parts.append(f"its tick at {self.update_rate_hz} Hz fails on " + ", ".join(
                f"{a.axis} (spectral radius {a.rho_free:.6g} free, {a.rho_contact:.6g} at k_e = {a.port.stiffness:g}; "
                f"least penetration / step {a.contact_min:.4g})" for a in bad))
            parts.append("no update rate up to 1e7 Hz passes" if self.lowest_rate_hz is None
                         else f"the lowest update rate that passes is {self.lowest_rate_hz} Hz")
        return "; ".join(parts)

    def summary(self) -> str:
        from ...core.table import format_table

        rows = [[a.axis, f"{a.rho_free:.6f}", f"{a.port.stiffness:.4g}", f"{a.rho_contact:.6f}",
                 f"{a.contact_min:.4g}", f"{a.contact_min_continuous:.4g}", "ok" if a.ok else "FAIL"] for a in self.axes]
        lines = [f"admittance_controller at {self.update_rate_hz} Hz (semi-implicit Euler, ideal position servo):"]
        lines += format_table(["axis", "rho free", "k_e max", "rho contact", "min p/step", "continuous", "verdict"], rows)
        lines.append("rho: spectral radius of one tick (< 1 stable); k_e max in N/m (x, y, z) or N m/rad (rx, ry, rz); "
                     "min p/step: least penetration after a step into the port (>= 0: contact kept)")
        low = "none up to 1e7 Hz" if self.lowest_rate_hz is None else f"{self.lowest_rate_hz} Hz"
        closed = ("" if self.closed_form_rate_hz is None else
                  f"; the stability boundary alone, closed form: {self.closed_form_rate_hz:.2f} Hz")
        lines.append(f"lowest passing update rate: {low} (bisection over integer rates{closed})")
        lines += [f"FAIL  {f}" for f in self.failures]
        return "\n".join(lines)


def _header(*, source: str, sha256: str, tool_version: str, rate: int, result_lines: list[str],
            cols: AxisColumns, params: dict[str, Any], weight: float) -> list[str]:
    out = [f"# Parameters of ros2_controllers' admittance_controller ({CONTROLLER_TYPE}),",
           f"# exported by umbilical-design {tool_version} from the gain file {source}",
           f"# (SHA-256 {sha256}).",
           f"# Checked against the controller's parameter definition ({UPSTREAM_REPOSITORY} {UPSTREAM_PATH},",
           f"# commit {UPSTREAM_COMMIT}) and, at update_rate = {rate} Hz, its discrete integration of every axis:",
           *[f"#   {line}" for line in result_lines],
           "#",
           "# Exported: the target impedance of [impedance], axes x y z rx ry rz of the impedance frame, SI units:",
           "#   admittance.mass = m_d; admittance.stiffness = k_d; admittance.damping_ratio = b_d / (2 sqrt(m_d k_d))",
           "#   (the controller rebuilds D = damping_ratio 2 sqrt(M K) = b_d); every axis selected;",
           "#   joint_damping = 0.0 and ft_sensor.filter_coefficient = 1.0 (no smoothing): nothing added that the",
           "#   impedance was not proven with; gravity compensation of the part in front of the force plate",
           f"#   ([plant.body]: CoG.force = front_mass_kg |g| = {weight:.6g} N, CoG.pos = front_cog_m - force_plate_m).",
           "#   kinematics.alpha keeps the controller's default.",
           "# f_r, the desired contact force ([impedance] desired_force), is not a parameter of this controller. It is a",
           "#   wrench-reference offset: the controller integrates M a + D v + K X = F with F the wrench the port exerts",
           "#   on the connector (negative along +x when the port pushes back), the gain file's impedance",
           "#   m_d e'' + b_d e' + k_d e = f - f_r; so add +f_r to the measured wrench on that axis before the",
           "#   controller reads it, or, f_r being constant, move the reference pose by +f_r/k_d along that axis:"]
    for n, f in enumerate(cols.desired_force):
        if f != 0.0:
            unit, off = ("N", f"{1e3 * f / cols.stiffness[n]:.6g} mm") if n < 3 else ("N m", f"{f / cols.stiffness[n]:.6g} rad")
            out.append(f"#     {ROS_AXES[n]}: f_r = {f:g} {unit}, reference offset {off}")
    if all(f == 0.0 for f in cols.desired_force):
        out.append("#     (f_r = 0 on every axis: no offset)")
    out.append("# NOT exported (this controller has no place for them; the rig keeps them or loses them):")
    out += [f"#   - {item}" for item in NOT_EXPORTED]
    out.append(f"# PLACEHOLDERS: every string starting with {PLACEHOLDER_PREFIX} is a name the rig must supply:")
    for name in placeholders(params):
        out.append(f"#   {name}: {PLACEHOLDER_MEANING.get(name, 'the rig name')}")
    return out


def export_ros2_admittance(gf: Any, *, source: str, sha256: str, update_rate_hz: int, tool_version: str,
                           controller: str = CONTROLLER_NAME) -> Ros2Export:
    """Build and check the parameter file of ``gf`` (a :class:`~umbilical_design.gainfile.file.GainFile`
    with an ``[impedance]`` section) for ``update_rate_hz``.

    Raises
    ------
    GainFileError
        The file has no [impedance] section (bad input).
    ExportRefused
        A selected axis has k_d <= 0.
    """
    if gf.impedance is None:
        from ...core.errors import GainFileError

        raise GainFileError("impedance", None, "missing section; the export needs the target impedance "
                            "(`umbilical-design impedance-check --write` or `umbilical-design design`)", path=source)
    cols = AxisColumns.from_section(gf.impedance)
    params = parameters(cols, gf.plant.body)
    consumer = {}
    for n, name in enumerate(ROS_AXES):
        a = params["admittance"]
        axis = rd.ConsumerAxis(mass=a["mass"][n], damping_ratio=a["damping_ratio"][n], stiffness=a["stiffness"][n],
                               joint_damping=a["joint_damping"], filter_coefficient=params["ft_sensor"]["filter_coefficient"])
        consumer[name] = (axis, rd.Port(stiffness=cols.stiffness_max[n], damping=cols.environment_damping[n],
                                        mass=cols.environment_mass[n]))
    axes = tuple(rd.check_axis_rate(n, a, p, update_rate_hz) for n, (a, p) in consumer.items())
    lowest = rd.lowest_passing_rate(consumer)
    springs = all(p.damping == 0.0 and p.mass == 0.0 for _, p in consumer.values())
    closed = max(rd.closed_form_stable_rate_hz(a, p.stiffness) for a, p in consumer.values()) if springs else None
    _, weight = gravity_compensation(gf.plant.body)
    result_lines = [f"{a.axis}: spectral radius {a.rho_free:.6f} free, {a.rho_contact:.6f} at k_e = {a.port.stiffness:g}; "
                    f"least penetration / step {a.contact_min:.4g} ({'ok' if a.ok else 'FAIL'})" for a in axes]
    result_lines.append("lowest passing update rate: "
                        + ("none" if lowest is None else f"{lowest} Hz") + " (bisection over integer rates)")
    header = _header(source=source, sha256=sha256, tool_version=tool_version, rate=update_rate_hz,
                     result_lines=result_lines, cols=cols, params=params, weight=weight)
    doc = {"controller_manager": {"ros__parameters": {"update_rate": int(update_rate_hz),
                                                      controller: {"type": CONTROLLER_TYPE}}},
           controller: {"ros__parameters": params}}
    body = yaml_lines({"controller_manager": doc["controller_manager"]}) + [""] + yaml_lines({controller: doc[controller]})
    text = "\n".join(header + [""] + body) + "\n"
    violations = tuple(validate_yaml_text(text, controller))
    failures = [f"the admittance_controller would refuse {v}" for v in violations]
    for a in axes:
        failures += a.failures()
    if any(not a.ok for a in axes):
        failures.append("no update rate up to 1e7 Hz passes" if lowest is None
                        else f"the lowest update rate that passes is {lowest} Hz")
    return Ros2Export(update_rate_hz=int(update_rate_hz), params=params, violations=violations, axes=axes,
                      lowest_rate_hz=lowest, closed_form_rate_hz=closed, text=text, failures=tuple(failures))


__all__ = ["AxisColumns", "CONTROLLER_NAME", "ExportRefused", "NOT_EXPORTED", "PLACEHOLDER_PREFIX", "ROS_AXES", "Ros2Export",
           "damping_ratios", "export_ros2_admittance", "gravity_compensation", "parameters", "placeholders", "yaml_lines",
           "yaml_scalar"]
