"""The docking run's verdicts as a person reads them (sim.docking_criteria): engineering units
and the margin for a number, the statement for a flag, no fake limit."""

from __future__ import annotations

import pytest

from umbilical_design.sim.docking_criteria import CRITERIA, Criterion


@pytest.mark.parametrize("criterion, line", [
    (Criterion("tracking_error_y_near", True, 0.006603978266047444, 0.007),
     "ok    tracking error y (near)  6.60 mm  ≤ 7.00 mm  margin 0.396 mm"),
    (Criterion("tracking_error_z_far", False, 0.0123, 0.01),
     "FAIL  tracking error z (far)  12.3 mm  ≤ 10.0 mm  margin −2.30 mm"),
    (Criterion("peak_contact_force", True, 100.55627260812746, 150.0),
     "ok    peak contact force  101 N  ≤ 150 N  margin 49.4 N"),
    (Criterion("port_path_within_workspace", False, 0.093, 0.0),
     "FAIL  port path's excess over the proven workspace  93.0 mm  ≤ 0 mm  margin −93.0 mm"),
    (Criterion("finite", True, None, None), "ok    finite: every value finite"),
    (Criterion("finite", False, None, None), "FAIL  finite: not met: every value finite"),
    (Criterion("no_safe_stop", False, "vision lost for 0.3 s", "no safe stop"),
     "FAIL  no safe stop: not met: no safe stop (vision lost for 0.3 s)"),
    (Criterion("converged", True, 0.418, "y and z errors under 0.01 m (0.007 m within 0.15 m)"),
     "ok    converged: y and z errors under the thresholds from 0.418 s on"),
    (Criterion("pins_captured", True, 0.00134, 0.0085),
     "ok    pins' lateral error at chamfer entry  1.34 mm  ≤ 8.50 mm  margin 7.16 mm"),
    (Criterion("latched", True, True, True), "ok    latched: the connector latched"),
    (Criterion("returned_home", False, "safe_stop", "preparation, home reached"),
     "FAIL  returned home: not met: preparation, home reached (safe_stop)"),
])
def test_a_criterion_line(criterion, line):
    assert criterion.line() == line
    assert "(limit" not in line and "None" not in line


def test_every_criterion_a_run_makes_is_declared():
    import inspect

    from umbilical_design.sim import docking_result

    src = inspect.getsource(docking_result.DockingRun.criteria)
    for name in ("finite", "platform_within_workspace", "port_path_within_workspace", "safe_stop_reached",
                 "peak_contact_force", "reference_rate", "reference_held", "no_safe_stop", "converged", "pins_captured",
                 "latched",
                 "returned_home"):
        assert f'"{name}"' in src and name in CRITERIA, name
    assert {f"tracking_error_{a}_{w}" for a in "yz" for w in ("far", "near")} <= set(CRITERIA)
