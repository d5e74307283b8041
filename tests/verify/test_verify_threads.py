"""The gate on one thread and on two (``numerics.stacks``: the workspace stacks split, the
flow-gain cases beside the other coupled checks) gives the same records, value for value, for
a file that passes and for one that fails on the platform."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.design.coupled import deadband, workspace
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.numerics import stacks
from umbilical_design.verify import coupled, flow_gain, noise, plate_loop, verify_gainfile

from tests.conftest import REPO

pytestmark = pytest.mark.slow      # the coupled proof four times over


def _cold(gf, n_threads: int):
    for cached in (coupled._coupled_checks, flow_gain._flow_gain_check, noise._verdict, plate_loop._cached,
                   deadband._command_rms, workspace._prove_workspace):
        cached.cache_clear()
    stacks.set_threads(n_threads)
    try:
        with np.errstate(all="ignore"):
            return verify_gainfile(gf, require_docking=False)
    finally:
        stacks.set_threads(None)


@pytest.mark.parametrize("name", ["gains.toml", "undecoupled/per_leg_only.toml"])
def test_one_thread_and_two_give_the_same_records(name):
    gf = load_gainfile(REPO / "examples" / name)
    one, two = _cold(gf, 1), _cold(gf, 2)
    assert [c.name for c in one] == [c.name for c in two]
    for a, b in zip(one, two):
        assert (a.ok, repr(a.value), repr(a.limit), a.message) == (b.ok, repr(b.value), repr(b.limit), b.message), a.name
    assert any(c.name == "coupled.flow_gain" for c in one)
