"""The docking proof's stored figures against what the gate (and the runtime's activation)
recomputes without a run: each edit below is re-sealed, so only ``docking.criteria`` can see it."""

from __future__ import annotations

import copy
import tomllib

import pytest
import tomli_w

from umbilical_design.gainfile.file import parse_gainfile_bytes
from umbilical_design.verify import check_bytes

from tests.conftest import REPO

SHIPPED = tomllib.loads((REPO / "examples" / "gains.toml").read_text())


def _resealed(edit) -> bytes:
    doc = copy.deepcopy(SHIPPED)
    edit(doc["docking"])
    gf = parse_gainfile_bytes(tomli_w.dumps(doc).encode())
    doc["docking"]["result_sha256"] = gf.docking.seal()
    return tomli_w.dumps(doc).encode()


def _criteria(data: bytes):
    report = check_bytes(data, "g.toml", coupled=False)
    failed = {c.name: c for c in report.checks if not c.ok}
    return failed, next(c for c in report.checks if c.name == "docking.criteria")


def test_the_shipped_proof_agrees_with_every_recomputation():
    failed, c = _criteria((REPO / "examples" / "gains.toml").read_bytes())
    assert not failed and c.ok, c.message
    # the closed forms it is held to, on the shipped figures: |F| of the peak wrench is the peak force
    d = SHIPPED["docking"]
    assert sum(v * v for v in d["peak_contact_wrench"][:3]) ** 0.5 == pytest.approx(d["peak_contact_force_n"], rel=1e-12)


def _set(key, value):
    return lambda d: d.__setitem__(key, value)


@pytest.mark.parametrize("what, edit, says", [
    ("peak force 50 N, its wrench still the run's", _set("peak_contact_force_n", 50.0),
     "peak contact force 50 N, its stored wrench's force "),
    ("a duration not the scenario's", _set("duration_s", 60.0), "duration 60 s, the scenario's 70 s"),
    ("a force criterion not the scenario's", _set("force_criterion_n", 140.0),
     "force criterion 140 N, the scenario's 150 N"),
    ("a simulated time off the 2 ms tick", _set("simulated_s", 25.3925),
     "simulated time 25.3925 s is not a whole number of servo ticks of 2 ms"),
    ("a phase off the tick", lambda d: d.__setitem__("phases", d["phases"].replace("docking@3.546000", "docking@3.546700")),
     "phase docking 3.5467 s is not a whole number of servo ticks"),
    ("phases out of order", lambda d: d.__setitem__("phases", d["phases"].replace("docking@3.546000", "docking@30.000000")),
     "phase times out of order"),
    ("a final phase not the last entered", _set("phases", "approach@0.020000; docking@3.546000; following@11.780000"),
     "final phase preparation, the last phase entered following"),
    ("an RMS above the largest error", _set("tracking_error_rms_m", [0.012, 0.0013358197353476537]),
     "y error RMS 12 mm above its largest"),
    ("phases that do not parse", _set("phases", "approach at 0.02"), "not 'phase@time_s; ...'"),
])
def test_a_resealed_figure_that_contradicts_a_recomputation_fails(what, edit, says):
    failed, c = _criteria(_resealed(edit))
    assert set(failed) == {"docking.criteria"}, (what, set(failed))
    assert says in c.message, (what, c.message)
