"""The parameter rules of ros2_controllers' ``admittance_controller``, and a validator.

The consumer declares its parameters with generate_parameter_library in
``admittance_controller/src/admittance_controller_parameters.yaml`` of the
ros-controls/ros2_controllers repository (read at commit
a048212b694af6b0c0e5f17fe3e14eb024c3246c, the last commit changing that file before the
repository's snapshot 94e74de35f9d04f313aca8f29df66c3a76004aa7). :data:`RULES` is this
package's own encoding of what that file states: each parameter's type, whether it has a default
(a parameter without one must be given, or the controller does not configure), and its
validators -- ``fixed_size<>`` (array length), ``element_bounds<>`` (every element within
[lo, hi]), ``gt_eq`` (a scalar lower bound) -- plus ``one_of<>`` and ``bounds<>`` which the
validator also understands (the file uses neither today). The upstream file itself is not part
of this package.

Type rules are ROS 2's own: a ``double`` must be written as a floating-point literal (an integer
literal for a double parameter is refused when the node loads the file), a ``double_array`` only
of floats, a ``bool_array`` only of booleans. Parameters the definition does not declare are
refused here (the controller would ignore a misspelt name silently).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

UPSTREAM_REPOSITORY = "ros-controls/ros2_controllers"
UPSTREAM_PATH = "admittance_controller/src/admittance_controller_parameters.yaml"
UPSTREAM_COMMIT = "a048212b694af6b0c0e5f17fe3e14eb024c3246c"

TYPES = ("bool", "double", "string", "bool_array", "double_array", "string_array")


@dataclass(frozen=True)
class Rule:
    """One declared parameter: its generate_parameter_library type, whether the definition
    gives it a default, and its validators (name -> arguments)."""

    type: str
    has_default: bool = False
    validators: dict[str, Any] = field(default_factory=dict)


RULES: dict[str, Rule] = {
    "joints": Rule("string_array"),
    "command_joints": Rule("string_array", has_default=True),
    "command_interfaces": Rule("string_array"),
    "state_interfaces": Rule("string_array"),
    "chainable_command_interfaces": Rule("string_array", has_default=True),
    "kinematics.plugin_name": Rule("string"),
    "kinematics.plugin_package": Rule("string"),
    "kinematics.base": Rule("string"),
    "kinematics.tip": Rule("string"),
    "kinematics.alpha": Rule("double", has_default=True),
    "ft_sensor.name": Rule("string"),
    "ft_sensor.frame.id": Rule("string"),
    "ft_sensor.filter_coefficient": Rule("double", has_default=True),
    "control.frame.id": Rule("string"),
    "fixed_world_frame.frame.id": Rule("string"),
    "gravity_compensation.frame.id": Rule("string"),
    "gravity_compensation.CoG.pos": Rule("double_array", validators={"fixed_size": 3}),
    "gravity_compensation.CoG.force": Rule("double", has_default=True),
    "admittance.selected_axes": Rule("bool_array", validators={"fixed_size": 6}),
    "admittance.mass": Rule("double_array", validators={"fixed_size": 6, "element_bounds": (0.0001, 1000000.0)}),
    "admittance.damping_ratio": Rule("double_array", validators={"fixed_size": 6}),
    "admittance.stiffness": Rule("double_array", validators={"fixed_size": 6, "element_bounds": (0.0, 100000000.0)}),
    "admittance.joint_damping": Rule("double", has_default=True, validators={"gt_eq": 0.0}),
    "enable_parameter_update_without_reactivation": Rule("bool", has_default=True),
}
"""Dotted parameter name (below the controller's ``ros__parameters``) -> :class:`Rule`."""

for _name, _rule in RULES.items():            # the table's own consistency, at import
    assert _rule.type in TYPES, _name


@dataclass(frozen=True)
class Violation:
    """A parameter the consumer would refuse: its dotted name, the value, the rule broken."""

    name: str
    value: Any
    rule: str

    def __str__(self) -> str:
        from ...core.errors import one_line

        return one_line(f"{self.name} = {self.value!r}: {self.rule}", 300)


def flatten(params: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested parameter tables -> dotted names (``{"a": {"b": 1}}`` -> ``{"a.b": 1}``)."""
    out: dict[str, Any] = {}
    for key, value in params.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, name + "."))
        else:
            out[name] = value
    return out


def _type_ok(kind: str, value: Any) -> bool:
    def is_double(v: Any) -> bool:
        return isinstance(v, float) and math.isfinite(v)

    scalar = {"bool": lambda v: isinstance(v, bool), "double": is_double,
              "string": lambda v: isinstance(v, str)}
    if kind in scalar:
        return scalar[kind](value)
    element = scalar[kind.removesuffix("_array")]
    return isinstance(value, list) and all(element(v) for v in value)


def _check_validators(name: str, rule: Rule, value: Any) -> list[Violation]:
    out = []
    for validator, arg in rule.validators.items():
        if validator == "fixed_size" and len(value) != arg:
            out.append(Violation(name, value, f"fixed_size<>: must have exactly {arg} elements, has {len(value)}"))
        elif validator == "element_bounds":
            lo, hi = arg
            bad = [v for v in value if not lo <= v <= hi]
            if bad:
                out.append(Violation(name, value, f"element_bounds<>: every element in [{lo:g}, {hi:g}]; {bad[0]!r} is not"))
        elif validator == "bounds":
            lo, hi = arg
            if not lo <= value <= hi:
                out.append(Violation(name, value, f"bounds<>: must be in [{lo:g}, {hi:g}]"))
        elif validator == "gt_eq" and not value >= arg:
            out.append(Violation(name, value, f"gt_eq: must be >= {arg:g}"))
        elif validator == "one_of" and value not in arg:
            out.append(Violation(name, value, "one_of<>: must be one of " + ", ".join(map(repr, arg))))
    return out


def validate_parameters(params: dict[str, Any], rules: dict[str, Rule] = RULES) -> list[Violation]:
    """Every rule ``params`` (the nested table below ``ros__parameters``) breaks; empty: the
    controller would accept the parameters.

    Examples
    --------
    >>> v = validate_parameters({"admittance": {"mass": [1.0] * 5}})
    >>> any(x.name == "admittance.mass" and "fixed_size" in x.rule for x in v)
    True
    """
    flat = flatten(params)
    out: list[Violation] = []
    for name, value in flat.items():
        if name not in rules:
            out.append(Violation(name, value, "not a parameter of the admittance_controller"))
    for name, rule in rules.items():
        if name not in flat:
            if not rule.has_default:
                out.append(Violation(name, None, f"required ({rule.type}, no default)"))
            continue
        value = flat[name]
        if not _type_ok(rule.type, value):
            out.append(Violation(name, value, f"must be a {rule.type}"
                                 + (" (floating-point literals: 1.0, not 1)" if "double" in rule.type else "")))
            continue
        out.extend(_check_validators(name, rule, value))
    return out


CONTROLLER_TYPE = "admittance_controller/AdmittanceController"
"""The plugin name the controller manager loads (the package's ``admittance_controller.xml``)."""


def validate_file_document(doc: Any, controller: str) -> list[Violation]:
    """Every rule a parsed parameter file breaks: the controller manager's entry (an integer
    ``update_rate`` >= 1 and ``<controller>.type``) and the controller's parameters
    (:func:`validate_parameters`)."""
    if not isinstance(doc, dict):
        return [Violation("(file)", type(doc).__name__, "must be a YAML mapping of node names")]
    out: list[Violation] = []
    cm = doc.get("controller_manager", {}).get("ros__parameters") if isinstance(doc.get("controller_manager"), dict) else None
    if not isinstance(cm, dict):
        out.append(Violation("controller_manager.ros__parameters", None, "required"))
    else:
        rate = cm.get("update_rate")
        if not (isinstance(rate, int) and not isinstance(rate, bool) and rate >= 1):
            out.append(Violation("controller_manager.ros__parameters.update_rate", rate, "must be an integer >= 1 [Hz]"))
        entry = cm.get(controller)
        if not (isinstance(entry, dict) and entry.get("type") == CONTROLLER_TYPE):
            out.append(Violation(f"controller_manager.ros__parameters.{controller}.type",
                                 entry.get("type") if isinstance(entry, dict) else entry, f"must be {CONTROLLER_TYPE!r}"))
    node = doc.get(controller)
    params = node.get("ros__parameters") if isinstance(node, dict) else None
    if not isinstance(params, dict):
        out.append(Violation(f"{controller}.ros__parameters", None, "required"))
        return out
    return out + [Violation(f"{controller}.ros__parameters.{v.name}", v.value, v.rule) for v in validate_parameters(params)]


def validate_yaml_text(text: str, controller: str) -> list[Violation]:
    """:func:`validate_file_document` of a parameter file's text (YAML 1.1, as PyYAML reads it;
    a file that does not parse is one violation)."""
    import yaml

    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        return [Violation("(file)", "(text)", f"not YAML: {str(exc).splitlines()[0]}")]
    return validate_file_document(doc, controller)


__all__ = ["CONTROLLER_TYPE", "RULES", "Rule", "UPSTREAM_COMMIT", "UPSTREAM_PATH", "UPSTREAM_REPOSITORY", "Violation",
           "flatten", "validate_file_document", "validate_parameters", "validate_yaml_text"]
