"""The validator of the admittance_controller's parameter rules: a complete rig file passes,
and one-field mutations of it -- together exercising every rule of the table -- are refused by
the name of the parameter and the rule."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from umbilical_design.app.export.ros2_rules import (RULES, Rule, validate_file_document, validate_parameters,
                                                    validate_yaml_text)

FIXTURE = Path(__file__).parent / "data" / "rig_admittance.yaml"
NODE = "umbilical_admittance"
DELETE = object()


def fixture_doc() -> dict:
    return yaml.safe_load(FIXTURE.read_text())


def params_of(doc: dict) -> dict:
    return doc[NODE]["ros__parameters"]


def mutated(name: str, value) -> dict:
    doc = fixture_doc()
    table = params_of(doc)
    *path, last = name.split(".")
    for key in path:
        table = table[key]
    if value is DELETE:
        del table[last]
    else:
        table[last] = value
    return doc


def test_the_rig_file_passes_and_sets_every_parameter():
    assert validate_yaml_text(FIXTURE.read_text(), NODE) == []
    from umbilical_design.app.export.ros2_rules import flatten

    assert set(flatten(params_of(fixture_doc()))) == set(RULES)      # the positive case exercises every rule


# (parameter, mutated value, words of the expected rule): every rule of the table broken once
TYPE_MUTATIONS = [
    ("joints", "leg_1_joint", "must be a string_array"),
    ("joints", ["leg_1_joint", 2], "must be a string_array"),
    ("command_joints", [1.0], "must be a string_array"),
    ("command_interfaces", [True], "must be a string_array"),
    ("state_interfaces", "position", "must be a string_array"),
    ("chainable_command_interfaces", None, "must be a string_array"),
    ("kinematics.plugin_name", 3, "must be a string"),
    ("kinematics.plugin_package", ["a"], "must be a string"),
    ("kinematics.base", True, "must be a string"),
    ("kinematics.tip", 0.5, "must be a string"),
    ("kinematics.alpha", 1, "floating-point literals"),         # an integer literal for a double
    ("ft_sensor.name", None, "must be a string"),
    ("ft_sensor.frame.id", 7, "must be a string"),
    ("ft_sensor.filter_coefficient", "1.0", "must be a double"),
    ("control.frame.id", ["port_axis"], "must be a string"),
    ("fixed_world_frame.frame.id", False, "must be a string"),
    ("gravity_compensation.frame.id", 1.0, "must be a string"),
    ("gravity_compensation.CoG.pos", [0.25, 0, 0.0], "floating-point literals"),   # one integer element
    ("gravity_compensation.CoG.force", float("inf"), "must be a double"),
    ("admittance.selected_axes", [1, 1, 1, 1, 1, 1], "must be a bool_array"),
    ("admittance.mass", 5.0, "must be a double_array"),
    ("admittance.damping_ratio", ["23.2"] * 6, "must be a double_array"),
    ("admittance.stiffness", [2000] * 6, "floating-point literals"),
    ("admittance.joint_damping", True, "must be a double"),
    ("enable_parameter_update_without_reactivation", "false", "must be a bool"),
]
VALIDATOR_MUTATIONS = [
    ("gravity_compensation.CoG.pos", [0.25, 0.0], "fixed_size<>: must have exactly 3"),
    ("admittance.selected_axes", [True] * 5, "fixed_size<>: must have exactly 6"),
    ("admittance.mass", [5.0] * 7, "fixed_size<>: must have exactly 6"),
    ("admittance.damping_ratio", [1.0] * 5, "fixed_size<>: must have exactly 6"),
    ("admittance.stiffness", [1.0] * 3, "fixed_size<>: must have exactly 6"),
    ("admittance.mass", [5.0, 5.0, 5.0, 20.0, 20.0, 0.0], "element_bounds<>: every element in [0.0001, 1e+06]"),
    ("admittance.mass", [5.0, 5.0, 5.0, 20.0, 20.0, 2e6], "element_bounds<>"),
    ("admittance.stiffness", [2000.0, -1.0, 2000.0, 200.0, 200.0, 200.0], "element_bounds<>: every element in [0, 1e+08]"),
    ("admittance.stiffness", [2000.0, 2e8, 2000.0, 200.0, 200.0, 200.0], "element_bounds<>"),
    ("admittance.joint_damping", -0.5, "gt_eq: must be >= 0"),
]
REQUIRED = [name for name, rule in RULES.items() if not rule.has_default]
OPTIONAL = [name for name, rule in RULES.items() if rule.has_default]


@pytest.mark.parametrize("name,value,words", TYPE_MUTATIONS + VALIDATOR_MUTATIONS)
def test_a_one_field_mutation_is_refused_by_name_and_rule(name, value, words):
    v = validate_file_document(mutated(name, value), NODE)
    assert len(v) == 1, v
    assert v[0].name == f"{NODE}.ros__parameters.{name}" and words in v[0].rule, str(v[0])


@pytest.mark.parametrize("name", REQUIRED)
def test_a_required_parameter_left_out_is_refused(name):
    v = validate_file_document(mutated(name, DELETE), NODE)
    assert [(x.name, x.rule.split(" (")[0]) for x in v] == [(f"{NODE}.ros__parameters.{name}", "required")]


@pytest.mark.parametrize("name", OPTIONAL)
def test_a_parameter_with_a_default_may_be_left_out(name):
    assert validate_file_document(mutated(name, DELETE), NODE) == []


def test_the_mutations_exercise_every_rule_of_the_table():
    typed = {n for n, _, _ in TYPE_MUTATIONS}
    assert typed == set(RULES)                                        # every parameter's type
    broken = {(n, kind) for n, _, words in VALIDATOR_MUTATIONS for kind in ("fixed_size", "element_bounds", "gt_eq")
              if words.startswith(kind)}
    declared = {(n, kind) for n, rule in RULES.items() for kind in rule.validators}
    assert broken == declared                                         # every validator of every parameter
    assert {"double", "double_array", "string", "string_array", "bool", "bool_array"} == {r.type for r in RULES.values()}


def test_an_unknown_or_misspelt_parameter_is_refused():
    doc = mutated("admittance.damping", [1.0] * 6)        # the consumer takes damping_ratio, not damping
    v = validate_file_document(doc, NODE)
    assert [x.name for x in v] == [f"{NODE}.ros__parameters.admittance.damping"]
    assert "not a parameter" in v[0].rule


def test_one_of_and_bounds_are_applied():
    """Validators of generate_parameter_library the upstream file does not use today."""
    rules = {"mode": Rule("string", validators={"one_of": ("a", "b")}),
             "gain": Rule("double", validators={"bounds": (0.0, 1.0)})}
    assert validate_parameters({"mode": "a", "gain": 0.5}, rules) == []
    v = validate_parameters({"mode": "c", "gain": 1.5}, rules)
    assert [(x.name, x.rule.split(":")[0]) for x in v] == [("mode", "one_of<>"), ("gain", "bounds<>")]


@pytest.mark.parametrize("where,value,words", [
    ("update_rate", 500.0, "integer >= 1"), ("update_rate", 0, "integer >= 1"), ("update_rate", True, "integer"),
    ("type", "admittance_controller/Admittance", "must be 'admittance_controller/AdmittanceController'"),
])
def test_the_controller_manager_entry_is_checked(where, value, words):
    doc = fixture_doc()
    cm = doc["controller_manager"]["ros__parameters"]
    if where == "type":
        cm[NODE]["type"] = value
    else:
        cm[where] = value
    v = validate_file_document(doc, NODE)
    assert len(v) == 1 and words in v[0].rule, v


def test_a_file_for_another_node_or_not_yaml_is_refused():
    assert any(x.name == "other.ros__parameters" for x in validate_yaml_text(FIXTURE.read_text(), "other"))
    assert validate_yaml_text("a: [1,\n", NODE)[0].rule.startswith("not YAML")
    assert validate_file_document([1, 2], NODE)[0].name == "(file)"
    doc = copy.deepcopy(fixture_doc())
    del doc["controller_manager"]
    assert [x.name for x in validate_file_document(doc, NODE)] == ["controller_manager.ros__parameters"]
